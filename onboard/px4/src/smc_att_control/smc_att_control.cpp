// SPDX-License-Identifier: MIT
// Copyright (c) the smc_offboard authors. Our own code, not PX4's; see onboard/LICENSE.
// Licence: MIT alone. MIT is BSD-3-compatible, so this file may be compiled into PX4; no PX4
// code is copied here.
//
// smc_att_control: the φ, θ, ψ super-twisting law of smc_offboard (onboard/core/smc_inner.h,
// SPEC §5) as a PX4 module that replaces mc_att_control and mc_rate_control on a multicopter.
//
// Every new vehicle_angular_velocity sample (the rate controller's trigger), it reads
//   vehicle_attitude           q (FRD body to NED)  -> ZYX Euler angles
//   vehicle_angular_velocity   xyz (body rates, rad/s), timestamp_sample -> dt
//   vehicle_attitude_setpoint  q_d -> Euler reference (rate and acceleration references zero,
//                              as the reference's onboard loop), thrust_body, reset_integral
//   vehicle_control_mode       flag_armed, flag_control_attitude_enabled
//   vehicle_land_detected      landed / maybe_landed
// runs smc_attitude_update with the measured dt and publishes
//   vehicle_torque_setpoint    xyz = τ / (torque of a normalized 1), clipped to [-1, 1]
//   vehicle_thrust_setpoint    xyz = the setpoint's thrust_body (normalized, as mc_rate_control)
// which control_allocator turns into motor commands.
//
// Torque scales: control_allocator's normalized torque. For the SIH quad X (airframe 10040:
// CA_ROTORi at (±1, ±1), KM ±0.05; SIH_T_MAX 5 N, SIH_Q_MAX 0.1 N m, SIH_L_ROLL/PITCH 0.2 m)
// the pseudo-inverse normalized by ControlAllocationPseudoInverse puts ±1/√2 on every motor
// per unit of roll or pitch and ±1 per unit of yaw, so a normalized 1 is
//   roll, pitch: 4 × (1/√2) × T_MAX × L = 2√2 × 5 N × 0.2 m = 2.828 N m
//   yaw:         4 × 1 × Q_MAX                              = 0.4 N m
// (a quad X in general: 2√2 f_max l_xy and 4 q_max, l_xy a rotor's lateral/longitudinal offset).
//
// When it does not fly: disarmed, or without attitude control in the mode (rate-only modes
// such as Acro are not supported: the module publishes zero torque and the setpoint's thrust),
// the integrals are held reset. Landed: reset every sample (nothing builds up on the ground).
// A refused sample (non-finite input, tilt beyond the envelope) republishes the last torque
// and is counted (`status`).
//
// Commands:
//   smc_att_control start [-g tuned|paper] [-r ROLL_NM] [-p PITCH_NM] [-y YAW_NM]
//                         [-x JX] [-Y JY] [-z JZ]
//   smc_att_control stop | status
// The gains: configs/gains/tuned.yaml (default) or paper.yaml (Table II, leak); J defaults to
// the SIH quad's 0.025, 0.025, 0.030 kg m².
//
// Written only against uORB's C interface and px4_task_spawn_cmd, so the same source builds
// into the px4 binary and as a dynamic module (`dyn smc_att_control.px4mod start`), whose
// loader resolves only the C symbols px4 exports.

#include <px4_platform_common/px4_config.h>
#include <px4_platform_common/defines.h>
#include <px4_platform_common/log.h>
#include <px4_platform_common/posix.h>
#include <px4_platform_common/tasks.h>
#include <px4_platform_common/time.h>
#include <drivers/drv_hrt.h>
#include <uORB/uORB.h>
#include <uORB/topics/vehicle_angular_velocity.h>
#include <uORB/topics/vehicle_attitude.h>
#include <uORB/topics/vehicle_attitude_setpoint.h>
#include <uORB/topics/vehicle_control_mode.h>
#include <uORB/topics/vehicle_land_detected.h>
#include <uORB/topics/vehicle_thrust_setpoint.h>
#include <uORB/topics/vehicle_torque_setpoint.h>
#include <lib/mathlib/mathlib.h>
#include <matrix/math.hpp>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "smc_inner.h"

extern "C" __EXPORT int smc_att_control_main(int argc, char *argv[]);

namespace
{

struct Config {
	smc_inner_params_t params;
	float scale_nm[3];
	const char *gains_name;
};

volatile bool g_running = false;
volatile bool g_should_exit = false;
px4_task_t g_task = -1;
Config g_config;

// Counters for `status` (written by the task only).
volatile uint32_t g_updates = 0;
volatile uint32_t g_refusals = 0;
volatile uint32_t g_saturations = 0;
volatile float g_last_torque_nm[3] = {0.f, 0.f, 0.f};
volatile float g_last_dt_s = 0.f;

void set_gains(smc_sta_gains_t &g, float kp, float k1, float k2, float k3, float k4, int form)
{
	g.kp_per_s = kp;
	g.k1 = k1;
	g.k2_per_s = k2;
	g.k3 = k3;
	g.k4 = k4;
	g.integral_form = form;
	g.integral_limit = 50.f;
	g.ki_per_s2 = 0.f;
	g.surface_integral_limit = 3.f;
}

bool default_config(Config &c, const char *gains)
{
	memset(&c, 0, sizeof(c));
	smc_vehicle_t &v = c.params.vehicle;
	// SIH quad X: 1 kg, J 0.025/0.025/0.030 kg m², rotors 0.2 m out on x and y, 5 N, 0.1 N m.
	// Only J enters the attitude law (G_att⁻¹ = diag(J) W); Z and the mixer are PX4's
	// (thrust from the setpoint, control_allocator), so the rest just has to be valid.
	v.mass_kg = 1.f;
	v.jx_kgm2 = 0.025f;
	v.jy_kgm2 = 0.025f;
	v.jz_kgm2 = 0.030f;
	v.l1_m = 0.2f;
	v.l2_m = 0.2f;
	v.yaw_moment_m = 0.02f;
	v.rotor_force_max_n = 5.f;
	v.gravity_mps2 = 9.80665f;
	c.params.limits.thrust_min_n = 0.f;
	c.params.limits.envelope_tilt_rad = 1.3089969f; // 75°

	if (gains == nullptr || strcmp(gains, "tuned") == 0) {
		// configs/gains/tuned.yaml: roll and pitch share the tuned φ gains, yaw Table II's
		// numbers with Moreno–Osorio.
		set_gains(c.params.roll, 8.648490f, 0.019392f, 6.667223f, 4.570528f, 3.893576f, SMC_INTEGRAL_MORENO_OSORIO);
		set_gains(c.params.pitch, 8.648490f, 0.019392f, 6.667223f, 4.570528f, 3.893576f, SMC_INTEGRAL_MORENO_OSORIO);
		set_gains(c.params.yaw, 5.f, 1.f, 5.f, 5.f, 5.f, SMC_INTEGRAL_MORENO_OSORIO);
		c.gains_name = "tuned";

	} else if (strcmp(gains, "paper") == 0) {
		// configs/gains/paper.yaml: Table II, the leak.
		set_gains(c.params.roll, 5.f, 1.5f, 7.5f, 7.5f, 7.5f, SMC_INTEGRAL_LEAK);
		set_gains(c.params.pitch, 5.f, 0.1f, 1.f, 1.f, 1.f, SMC_INTEGRAL_LEAK);
		set_gains(c.params.yaw, 5.f, 1.f, 5.f, 5.f, 5.f, SMC_INTEGRAL_LEAK);
		c.gains_name = "paper";

	} else {
		return false;
	}

	c.scale_nm[0] = 2.828427f; // 2√2 × 5 N × 0.2 m
	c.scale_nm[1] = 2.828427f;
	c.scale_nm[2] = 0.4f;      // 4 × 0.1 N m
	return true;
}

template<typename T>
bool copy_if_updated(int sub, const orb_metadata *meta, T &out)
{
	bool updated = false;

	if (orb_check(sub, &updated) == PX4_OK && updated) {
		return orb_copy(meta, sub, &out) == PX4_OK;
	}

	return false;
}

void euler_of(const float q[4], float euler_rad[3])
{
	const matrix::Eulerf e{matrix::Quatf(q)};
	euler_rad[0] = e.phi();
	euler_rad[1] = e.theta();
	euler_rad[2] = e.psi();
}

int task_main(int argc, char *argv[])
{
	smc_inner_t smc;

	if (smc_inner_init(&smc, &g_config.params) != SMC_OK) {
		PX4_ERR("invalid parameters");
		g_running = false;
		return 1;
	}

	const int rates_sub = orb_subscribe(ORB_ID(vehicle_angular_velocity));
	const int att_sub = orb_subscribe(ORB_ID(vehicle_attitude));
	const int att_sp_sub = orb_subscribe(ORB_ID(vehicle_attitude_setpoint));
	const int mode_sub = orb_subscribe(ORB_ID(vehicle_control_mode));
	const int land_sub = orb_subscribe(ORB_ID(vehicle_land_detected));

	vehicle_angular_velocity_s rates{};
	vehicle_attitude_s att{};
	vehicle_attitude_setpoint_s att_sp{};
	vehicle_control_mode_s mode{};
	vehicle_land_detected_s land{};
	land.landed = true;
	bool have_att = false;
	bool have_sp = false;
	bool flying_before = false;
	hrt_abstime last_sample = 0;

	orb_advert_t torque_pub = nullptr;
	orb_advert_t thrust_pub = nullptr;
	vehicle_torque_setpoint_s torque_sp{};
	vehicle_thrust_setpoint_s thrust_sp{};

	px4_pollfd_struct_t fds[1] {};
	fds[0].fd = rates_sub;
	fds[0].events = POLLIN;

	while (!g_should_exit) {
		const int ret = px4_poll(fds, 1, 100);

		if (ret <= 0 || !(fds[0].revents & POLLIN)) {
			continue;
		}

		if (orb_copy(ORB_ID(vehicle_angular_velocity), rates_sub, &rates) != PX4_OK) {
			continue;
		}

		have_att |= copy_if_updated(att_sub, ORB_ID(vehicle_attitude), att);
		const bool new_sp = copy_if_updated(att_sp_sub, ORB_ID(vehicle_attitude_setpoint), att_sp);
		have_sp |= new_sp;
		copy_if_updated(mode_sub, ORB_ID(vehicle_control_mode), mode);
		copy_if_updated(land_sub, ORB_ID(vehicle_land_detected), land);

		// dt from the gyro samples, as the rate controller; bounded against gaps.
		float dt_s = 0.f;

		if (last_sample != 0 && rates.timestamp_sample > last_sample) {
			dt_s = math::constrain((rates.timestamp_sample - last_sample) * 1e-6f, 0.0002f, 0.02f);
		}

		last_sample = rates.timestamp_sample;

		const bool flying = mode.flag_armed && mode.flag_control_attitude_enabled && have_att && have_sp;
		float torque_norm[3] = {0.f, 0.f, 0.f};

		if (flying) {
			float euler_rad[3];
			smc_attitude_ref_t ref;
			memset(&ref, 0, sizeof(ref));
			euler_of(att.q, euler_rad);
			euler_of(att_sp.q_d, ref.euler_rad);

			if (!flying_before || land.landed || land.maybe_landed || (new_sp && att_sp.reset_integral)) {
				smc_attitude_reset(&smc);
			}

			if (smc_attitude_update(&smc, euler_rad, rates.xyz, &ref, dt_s) != SMC_OK) {
				g_refusals = g_refusals + 1;
			}

			// A refused sample leaves smc.torque_frd_nm at the last accepted one.
			for (int axis = 0; axis < 3; axis++) {
				const float u = smc.torque_frd_nm[axis] / g_config.scale_nm[axis];
				torque_norm[axis] = math::constrain(u, -1.f, 1.f);

				if (fabsf(u) > 1.f) {
					g_saturations = g_saturations + 1;
				}

				g_last_torque_nm[axis] = smc.torque_frd_nm[axis];
			}

			g_updates = g_updates + 1;
			g_last_dt_s = dt_s;

		} else if (flying_before || !mode.flag_armed) {
			smc_attitude_reset(&smc);
		}

		flying_before = flying;

		const hrt_abstime now = hrt_absolute_time();
		torque_sp.timestamp = now;
		torque_sp.timestamp_sample = rates.timestamp_sample;
		torque_sp.xyz[0] = torque_norm[0];
		torque_sp.xyz[1] = torque_norm[1];
		torque_sp.xyz[2] = torque_norm[2];

		thrust_sp.timestamp = now;
		thrust_sp.timestamp_sample = rates.timestamp_sample;

		for (int i = 0; i < 3; i++) {
			thrust_sp.xyz[i] = (mode.flag_armed && have_sp && PX4_ISFINITE(att_sp.thrust_body[i])) ? att_sp.thrust_body[i] : 0.f;
		}

		if (torque_pub == nullptr) {
			torque_pub = orb_advertise(ORB_ID(vehicle_torque_setpoint), &torque_sp);

		} else {
			orb_publish(ORB_ID(vehicle_torque_setpoint), torque_pub, &torque_sp);
		}

		if (thrust_pub == nullptr) {
			thrust_pub = orb_advertise(ORB_ID(vehicle_thrust_setpoint), &thrust_sp);

		} else {
			orb_publish(ORB_ID(vehicle_thrust_setpoint), thrust_pub, &thrust_sp);
		}
	}

	orb_unsubscribe(rates_sub);
	orb_unsubscribe(att_sub);
	orb_unsubscribe(att_sp_sub);
	orb_unsubscribe(mode_sub);
	orb_unsubscribe(land_sub);

	if (torque_pub != nullptr) {
		orb_unadvertise(torque_pub);
	}

	if (thrust_pub != nullptr) {
		orb_unadvertise(thrust_pub);
	}

	g_running = false;
	return 0;
}

void usage()
{
	PX4_INFO("usage: smc_att_control start [-g tuned|paper] [-r ROLL_NM] [-p PITCH_NM] [-y YAW_NM] "
		 "[-x JX] [-Y JY] [-z JZ] | stop | status");
}

bool parse_float(const char *text, float &out)
{
	char *end = nullptr;
	const float v = strtof(text, &end);

	if (end == text || *end != '\0' || !PX4_ISFINITE(v) || v <= 0.f) {
		return false;
	}

	out = v;
	return true;
}

int start(int argc, char *argv[])
{
	if (g_running) {
		PX4_WARN("already running");
		return 0;
	}

	const char *gains = "tuned";

	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "-g") == 0 && i + 1 < argc) {
			gains = argv[++i];
		}
	}

	Config c;

	if (!default_config(c, gains)) {
		PX4_ERR("unknown gain set %s", gains);
		return 1;
	}

	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "-g") == 0) {
			i++;
			continue;
		}

		float *target = nullptr;

		if (strcmp(argv[i], "-r") == 0) { target = &c.scale_nm[0]; }

		else if (strcmp(argv[i], "-p") == 0) { target = &c.scale_nm[1]; }

		else if (strcmp(argv[i], "-y") == 0) { target = &c.scale_nm[2]; }

		else if (strcmp(argv[i], "-x") == 0) { target = &c.params.vehicle.jx_kgm2; }

		else if (strcmp(argv[i], "-Y") == 0) { target = &c.params.vehicle.jy_kgm2; }

		else if (strcmp(argv[i], "-z") == 0) { target = &c.params.vehicle.jz_kgm2; }

		if (target == nullptr || i + 1 >= argc || !parse_float(argv[i + 1], *target)) {
			usage();
			return 1;
		}

		i++;
	}

	g_config = c;
	g_should_exit = false;
	g_updates = 0;
	g_refusals = 0;
	g_saturations = 0;
	g_running = true;
	g_task = px4_task_spawn_cmd("smc_att_control", SCHED_DEFAULT, SCHED_PRIORITY_MAX, 2000,
				    (px4_main_t)&task_main, nullptr);

	if (g_task < 0) {
		g_running = false;
		PX4_ERR("task start failed");
		return 1;
	}

	PX4_INFO("started: gains %s, torque scales %.3f %.3f %.3f N m, J %.4f %.4f %.4f kg m^2",
		 c.gains_name, (double)c.scale_nm[0], (double)c.scale_nm[1], (double)c.scale_nm[2],
		 (double)c.params.vehicle.jx_kgm2, (double)c.params.vehicle.jy_kgm2, (double)c.params.vehicle.jz_kgm2);
	return 0;
}

} // namespace

int smc_att_control_main(int argc, char *argv[])
{
	if (argc < 2) {
		usage();
		return 1;
	}

	if (strcmp(argv[1], "start") == 0) {
		return start(argc - 1, argv + 1);
	}

	if (strcmp(argv[1], "stop") == 0) {
		if (!g_running) {
			PX4_INFO("not running");
			return 0;
		}

		g_should_exit = true;

		for (int i = 0; i < 50 && g_running; i++) {
			px4_usleep(20000);
		}

		PX4_INFO(g_running ? "stop requested" : "stopped");
		return 0;
	}

	if (strcmp(argv[1], "status") == 0) {
		if (!g_running) {
			PX4_INFO("not running");
			return 0;
		}

		PX4_INFO("running: gains %s, %u updates, %u refused, %u saturated axis-samples",
			 g_config.gains_name, (unsigned)g_updates, (unsigned)g_refusals, (unsigned)g_saturations);
		PX4_INFO("last dt %.4f s, last torque %.4f %.4f %.4f N m", (double)g_last_dt_s,
			 (double)g_last_torque_nm[0], (double)g_last_torque_nm[1], (double)g_last_torque_nm[2]);
		return 0;
	}

	usage();
	return 1;
}
