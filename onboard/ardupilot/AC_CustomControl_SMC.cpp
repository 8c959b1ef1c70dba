// SPDX-License-Identifier: MIT
// Copyright (c) the smc_offboard authors. Our own code, not ArduPilot's; see onboard/LICENSE.
// Licence: MIT alone. MIT is GPLv3-compatible, so this file may be compiled into ArduPilot; the
// firmware so built is then distributed under ArduPilot's GPLv3 as a whole, no dual licence needed.
//
// AC_CustomControl_SMC: the sliding-mode inner law (smc_inner.h) as an ArduCopter custom
// controller. What it reads, how it maps torques and when it hands back: the header.

#include "AC_CustomControl_SMC.h"

#if AP_CUSTOMCONTROL_SMC_ENABLED

#include <AP_Math/AP_Math.h>
#include <GCS_MAVLink/GCS.h>

// Defaults: the tuned gains of smc_offboard (configs/gains/tuned.yaml; roll and pitch share
// theirs, yaw keeps Table II's numbers with the Moreno-Osorio integral), the inertia and torque
// scales of ArduPilot SITL's default quad (--model quad: a + frame, 3 kg, 0.35 m "diagonal",
// hover at 0.39 of full thrust; libraries/SITL/SIM_Frame.cpp, SIM_Motor.cpp). SITL puts each
// motor at the diagonal's full length from the centre but takes the inertia from half of it.
const AP_Param::GroupInfo AC_CustomControl_SMC::var_info[] = {
    // @Param: JX
    // @DisplayName: Roll inertia
    // @Description: Moment of inertia about body x, kg m^2, of the model in G_att^-1 = diag(J) W, which turns the law's angular accelerations into torques. The default is ArduPilot SITL's estimate for its default quad (3 kg, 0.35 m diagonal): m (d/2)^2 / 4
    // @Range: 0.0001 10
    // @User: Advanced
    AP_GROUPINFO("JX", 1, AC_CustomControl_SMC, _jx, 0.023f),

    // @Param: JY
    // @DisplayName: Pitch inertia
    // @Description: Moment of inertia about body y, kg m^2
    // @Range: 0.0001 10
    // @User: Advanced
    AP_GROUPINFO("JY", 2, AC_CustomControl_SMC, _jy, 0.023f),

    // @Param: JZ
    // @DisplayName: Yaw inertia
    // @Description: Moment of inertia about body z, kg m^2 (SITL's default quad: m (d/2)^2 / 2)
    // @Range: 0.0001 10
    // @User: Advanced
    AP_GROUPINFO("JZ", 3, AC_CustomControl_SMC, _jz, 0.046f),

    // @Param: RLL_NM
    // @DisplayName: Roll torque scale
    // @Description: Roll torque, N m, that a roll mixer input of 1 produces: the law's torque is divided by this. ArduPilot's roll factors are at most 0.5 in magnitude, so for a quad X it is 4 x 0.5 f_max l_y and for a quad + 2 x 0.5 f_max l (f_max one motor's full thrust, l_y a motor's lateral offset, l the arm). SITL's default quad (+, motors 0.35 m out, f_max = 3 kg g / 4 / 0.39 = 18.9 N): 18.9 N x 0.35 m
    // @Range: 0.01 100
    // @User: Advanced
    AP_GROUPINFO("RLL_NM", 4, AC_CustomControl_SMC, _roll_nm, 6.6f),

    // @Param: PIT_NM
    // @DisplayName: Pitch torque scale
    // @Description: Pitch torque, N m, of a pitch mixer input of 1; for a quad X 4 x 0.5 f_max l_x, for a quad + f_max l; SITL's default quad: 18.9 N x 0.35 m
    // @Range: 0.01 100
    // @User: Advanced
    AP_GROUPINFO("PIT_NM", 5, AC_CustomControl_SMC, _pitch_nm, 6.6f),

    // @Param: YAW_NM
    // @DisplayName: Yaw torque scale
    // @Description: Yaw torque, N m, of a yaw mixer input of 1; for a quad, 4 x 0.5 f_max c = 2 f_max c (c a rotor's drag torque per newton of thrust, m). SITL's default quad: its rotor torque is 0.05 x 0.35 m x command x thrust, which near hover gives 0.6. Check it with a yaw step
    // @Range: 0.001 100
    // @User: Advanced
    AP_GROUPINFO("YAW_NM", 6, AC_CustomControl_SMC, _yaw_nm, 0.6f),

    // @Param: ENV_DEG
    // @DisplayName: Tilt envelope
    // @Description: Beyond this tilt, acos(cos roll cos pitch), the law refuses its input and the main controller's output flies that loop (W^-1 is singular at 90 deg pitch)
    // @Range: 10 85
    // @Units: deg
    // @User: Advanced
    AP_GROUPINFO("ENV_DEG", 7, AC_CustomControl_SMC, _envelope_deg, 75.0f),

    // @Param: FF_ENAB
    // @DisplayName: Rate feed-forward
    // @Description: Feed the attitude target's angular velocity forward, as Euler-rate references (recommended with ATC_RATE_FF_ENAB = 1)
    // @Values: 0:Disabled,1:Enabled
    // @User: Advanced
    AP_GROUPINFO("FF_ENAB", 8, AC_CustomControl_SMC, _ff_enable, 1),

    // @Param: RLL_KP
    // @DisplayName: Roll surface slope
    // @Description: Kp of the roll channel's sliding surface S = de/dt + Kp e (+ Ki int e), e = angle - target
    // @Range: 0 50
    // @Units: 1/s
    // @User: Advanced
    AP_GROUPINFO("RLL_KP", 10, AC_CustomControl_SMC, _roll.kp, 8.648490f),

    // @Param: RLL_K1
    // @DisplayName: Roll root gain
    // @Description: K1 of the roll channel's super-twisting term -K1 |S|^1/2 sign(S), rad^1/2 s^-3/2
    // @Range: 0 50
    // @User: Advanced
    AP_GROUPINFO("RLL_K1", 11, AC_CustomControl_SMC, _roll.k1, 0.019392f),

    // @Param: RLL_K2
    // @DisplayName: Roll linear gain
    // @Description: K2 of the roll channel's linear term -K2 S
    // @Range: 0 100
    // @Units: 1/s
    // @User: Advanced
    AP_GROUPINFO("RLL_K2", 12, AC_CustomControl_SMC, _roll.k2, 6.667223f),

    // @Param: RLL_K3
    // @DisplayName: Roll switching gain
    // @Description: K3 of the roll channel's integral, d/dt integral = -K3 sign(S) - K4 (...), rad/s^3: what outpaces a changing disturbance
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("RLL_K3", 13, AC_CustomControl_SMC, _roll.k3, 4.570528f),

    // @Param: RLL_K4
    // @DisplayName: Roll integral gain
    // @Description: K4 of the roll channel's integral: the leak -K4 integral (form 0, 1/s) or the Moreno-Osorio term -K4 S (form 1, 1/s^2)
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("RLL_K4", 14, AC_CustomControl_SMC, _roll.k4, 3.893576f),

    // @Param: RLL_FORM
    // @DisplayName: Roll integral form
    // @Description: The roll channel's integral: the paper's leak, or Moreno-Osorio, which holds a constant disturbance torque
    // @Values: 0:Leak,1:Moreno-Osorio
    // @User: Advanced
    AP_GROUPINFO("RLL_FORM", 15, AC_CustomControl_SMC, _roll.form, 1),

    // @Param: RLL_ILIM
    // @DisplayName: Roll integral limit
    // @Description: Anti-windup of the roll channel's integral: at most this in magnitude
    // @Range: 0 500
    // @Units: rad/s/s
    // @User: Advanced
    AP_GROUPINFO("RLL_ILIM", 16, AC_CustomControl_SMC, _roll.ilim, 50.0f),

    // @Param: RLL_KI
    // @DisplayName: Roll integral surface
    // @Description: Ki of the roll channel's integral sliding surface, 1/s^2; 0 keeps S = de/dt + Kp e. Keep Ki at most Kp^2/4
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("RLL_KI", 17, AC_CustomControl_SMC, _roll.ki, 0.0f),

    // @Param: RLL_SILIM
    // @DisplayName: Roll surface integral limit
    // @Description: Anti-windup of the roll channel's integral surface: |Ki int e| at most this
    // @Range: 0 50
    // @Units: rad/s
    // @User: Advanced
    AP_GROUPINFO("RLL_SILIM", 18, AC_CustomControl_SMC, _roll.silim, 3.0f),

    // @Param: PIT_KP
    // @DisplayName: Pitch surface slope
    // @Description: Kp of the pitch channel's sliding surface S = de/dt + Kp e (+ Ki int e), e = angle - target
    // @Range: 0 50
    // @Units: 1/s
    // @User: Advanced
    AP_GROUPINFO("PIT_KP", 20, AC_CustomControl_SMC, _pitch.kp, 8.648490f),

    // @Param: PIT_K1
    // @DisplayName: Pitch root gain
    // @Description: K1 of the pitch channel's super-twisting term -K1 |S|^1/2 sign(S), rad^1/2 s^-3/2
    // @Range: 0 50
    // @User: Advanced
    AP_GROUPINFO("PIT_K1", 21, AC_CustomControl_SMC, _pitch.k1, 0.019392f),

    // @Param: PIT_K2
    // @DisplayName: Pitch linear gain
    // @Description: K2 of the pitch channel's linear term -K2 S
    // @Range: 0 100
    // @Units: 1/s
    // @User: Advanced
    AP_GROUPINFO("PIT_K2", 22, AC_CustomControl_SMC, _pitch.k2, 6.667223f),

    // @Param: PIT_K3
    // @DisplayName: Pitch switching gain
    // @Description: K3 of the pitch channel's integral, d/dt integral = -K3 sign(S) - K4 (...), rad/s^3: what outpaces a changing disturbance
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("PIT_K3", 23, AC_CustomControl_SMC, _pitch.k3, 4.570528f),

    // @Param: PIT_K4
    // @DisplayName: Pitch integral gain
    // @Description: K4 of the pitch channel's integral: the leak -K4 integral (form 0, 1/s) or the Moreno-Osorio term -K4 S (form 1, 1/s^2)
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("PIT_K4", 24, AC_CustomControl_SMC, _pitch.k4, 3.893576f),

    // @Param: PIT_FORM
    // @DisplayName: Pitch integral form
    // @Description: The pitch channel's integral: the paper's leak, or Moreno-Osorio, which holds a constant disturbance torque
    // @Values: 0:Leak,1:Moreno-Osorio
    // @User: Advanced
    AP_GROUPINFO("PIT_FORM", 25, AC_CustomControl_SMC, _pitch.form, 1),

    // @Param: PIT_ILIM
    // @DisplayName: Pitch integral limit
    // @Description: Anti-windup of the pitch channel's integral: at most this in magnitude
    // @Range: 0 500
    // @Units: rad/s/s
    // @User: Advanced
    AP_GROUPINFO("PIT_ILIM", 26, AC_CustomControl_SMC, _pitch.ilim, 50.0f),

    // @Param: PIT_KI
    // @DisplayName: Pitch integral surface
    // @Description: Ki of the pitch channel's integral sliding surface, 1/s^2; 0 keeps S = de/dt + Kp e. Keep Ki at most Kp^2/4
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("PIT_KI", 27, AC_CustomControl_SMC, _pitch.ki, 0.0f),

    // @Param: PIT_SILIM
    // @DisplayName: Pitch surface integral limit
    // @Description: Anti-windup of the pitch channel's integral surface: |Ki int e| at most this
    // @Range: 0 50
    // @Units: rad/s
    // @User: Advanced
    AP_GROUPINFO("PIT_SILIM", 28, AC_CustomControl_SMC, _pitch.silim, 3.0f),

    // @Param: YAW_KP
    // @DisplayName: Yaw surface slope
    // @Description: Kp of the yaw channel's sliding surface S = de/dt + Kp e (+ Ki int e), e = angle - target
    // @Range: 0 50
    // @Units: 1/s
    // @User: Advanced
    AP_GROUPINFO("YAW_KP", 30, AC_CustomControl_SMC, _yaw.kp, 5.0f),

    // @Param: YAW_K1
    // @DisplayName: Yaw root gain
    // @Description: K1 of the yaw channel's super-twisting term -K1 |S|^1/2 sign(S), rad^1/2 s^-3/2
    // @Range: 0 50
    // @User: Advanced
    AP_GROUPINFO("YAW_K1", 31, AC_CustomControl_SMC, _yaw.k1, 1.0f),

    // @Param: YAW_K2
    // @DisplayName: Yaw linear gain
    // @Description: K2 of the yaw channel's linear term -K2 S
    // @Range: 0 100
    // @Units: 1/s
    // @User: Advanced
    AP_GROUPINFO("YAW_K2", 32, AC_CustomControl_SMC, _yaw.k2, 5.0f),

    // @Param: YAW_K3
    // @DisplayName: Yaw switching gain
    // @Description: K3 of the yaw channel's integral, d/dt integral = -K3 sign(S) - K4 (...), rad/s^3: what outpaces a changing disturbance
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("YAW_K3", 33, AC_CustomControl_SMC, _yaw.k3, 5.0f),

    // @Param: YAW_K4
    // @DisplayName: Yaw integral gain
    // @Description: K4 of the yaw channel's integral: the leak -K4 integral (form 0, 1/s) or the Moreno-Osorio term -K4 S (form 1, 1/s^2)
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("YAW_K4", 34, AC_CustomControl_SMC, _yaw.k4, 5.0f),

    // @Param: YAW_FORM
    // @DisplayName: Yaw integral form
    // @Description: The yaw channel's integral: the paper's leak, or Moreno-Osorio, which holds a constant disturbance torque
    // @Values: 0:Leak,1:Moreno-Osorio
    // @User: Advanced
    AP_GROUPINFO("YAW_FORM", 35, AC_CustomControl_SMC, _yaw.form, 1),

    // @Param: YAW_ILIM
    // @DisplayName: Yaw integral limit
    // @Description: Anti-windup of the yaw channel's integral: at most this in magnitude
    // @Range: 0 500
    // @Units: rad/s/s
    // @User: Advanced
    AP_GROUPINFO("YAW_ILIM", 36, AC_CustomControl_SMC, _yaw.ilim, 50.0f),

    // @Param: YAW_KI
    // @DisplayName: Yaw integral surface
    // @Description: Ki of the yaw channel's integral sliding surface, 1/s^2; 0 keeps S = de/dt + Kp e. Keep Ki at most Kp^2/4
    // @Range: 0 100
    // @User: Advanced
    AP_GROUPINFO("YAW_KI", 37, AC_CustomControl_SMC, _yaw.ki, 0.0f),

    // @Param: YAW_SILIM
    // @DisplayName: Yaw surface integral limit
    // @Description: Anti-windup of the yaw channel's integral surface: |Ki int e| at most this
    // @Range: 0 50
    // @Units: rad/s
    // @User: Advanced
    AP_GROUPINFO("YAW_SILIM", 38, AC_CustomControl_SMC, _yaw.silim, 3.0f),


    AP_GROUPEND
};

AC_CustomControl_SMC::AC_CustomControl_SMC(AC_CustomControl& frontend, AP_AHRS_View*& ahrs, AC_AttitudeControl*& att_control, AP_MotorsMulticopter*& motors, float dt) :
    AC_CustomControl_Backend(frontend, ahrs, att_control, motors, dt),
    _dt(dt),
    _smc(),
    _initialised(false),
    _params_ok(true),
    _refusing(false),
    _active_axes(0),
    _axis_mask_param(nullptr),
    _axis_mask_looked_up(false)
{
    AP_Param::setup_object_defaults(this, var_info);
}

Vector3f AC_CustomControl_SMC::update()
{
    // ArduCopter's rate controller has run this loop: its mixer inputs are both the fallback
    // and the torque a newly handed-over axis starts from.
    const Vector3f main_out(_motors->get_roll(), _motors->get_pitch(), _motors->get_yaw());

    if (!load_params()) {
        _active_axes = 0;
        return main_out;
    }

    switch (_motors->get_spool_state()) {
    case AP_Motors::SpoolState::SHUT_DOWN:
    case AP_Motors::SpoolState::GROUND_IDLE:
        // On the ground nothing may build up in the integrals; the main controller flies.
        smc_attitude_reset(&_smc);
        _active_axes = 0;
        return main_out;
    case AP_Motors::SpoolState::SPOOLING_UP:
    case AP_Motors::SpoolState::THROTTLE_UNLIMITED:
    case AP_Motors::SpoolState::SPOOLING_DOWN:
        break;
    }

    float euler_rad[3];
    float rates_frd_radps[3];
    smc_attitude_ref_t ref;
    read_inputs(euler_rad, rates_frd_radps, ref);

    const float scale_nm[3] = {_roll_nm.get(), _pitch_nm.get(), _yaw_nm.get()};
    const uint8_t mask = axis_mask();
    const uint8_t fresh = mask & uint8_t(~_active_axes);
    if (fresh != 0) {
        // Bumpless handover: these axes start from the main controller's torque. A refusal
        // here is also the update's below, which then hands the loop back.
        const float held_nm[3] = {main_out.x * scale_nm[0], main_out.y * scale_nm[1], main_out.z * scale_nm[2]};
        smc_attitude_reset_to_torque(&_smc, euler_rad, rates_frd_radps, &ref, held_nm, fresh);
    }
    for (uint8_t axis = 0; axis < 3; axis++) {
        if ((mask & (1U << axis)) == 0) {
            // The main controller flies this axis: hold it reset, ready for a handover.
            smc_attitude_reset_axis(&_smc, axis);
        }
    }

    const smc_status_t status = smc_attitude_update(&_smc, euler_rad, rates_frd_radps, &ref, _dt);
    if (status != SMC_OK) {
        // Non-finite input or a tilt beyond CC3_ENV_DEG: this loop flies on the main
        // controller's output, and the next accepted one takes over from it again.
        if (!_refusing) {
            GCS_SEND_TEXT(MAV_SEVERITY_WARNING, "CC SMC: input refused (%d), main controller flies", int(status));
        }
        _refusing = true;
        _active_axes = 0;
        return main_out;
    }
    if (_refusing) {
        GCS_SEND_TEXT(MAV_SEVERITY_INFO, "CC SMC: flying again");
        _refusing = false;
    }
    _active_axes = mask;

    Vector3f out = main_out;
    for (uint8_t axis = 0; axis < 3; axis++) {
        if ((mask & (1U << axis)) != 0) {
            out[axis] = constrain_float(_smc.torque_frd_nm[axis] / scale_nm[axis], -1.0f, 1.0f);
        }
    }
    return out;
}

void AC_CustomControl_SMC::reset(void)
{
    // Called when the pilot switches the custom controller in: every axis in CC_AXIS_MASK
    // starts, at the next update, from the torque the main controller is commanding then.
    if (_initialised) {
        smc_attitude_reset(&_smc);
    }
    _active_axes = 0;
}

bool AC_CustomControl_SMC::load_params()
{
    // Parameters may change in flight: the core gets them every loop (a few dozen floats).
    const Axis *axes[3] = {&_roll, &_pitch, &_yaw};
    smc_inner_params_t p {};
    smc_sta_gains_t *gains[3] = {&p.roll, &p.pitch, &p.yaw};
    // Z and the mixer are not used here (ArduPilot's throttle and AP_Motors do them): any
    // valid values; Z's gains stay zero.
    p.vehicle.mass_kg = 1.0f;
    p.vehicle.jx_kgm2 = _jx.get();
    p.vehicle.jy_kgm2 = _jy.get();
    p.vehicle.jz_kgm2 = _jz.get();
    p.vehicle.l1_m = 1.0f;
    p.vehicle.l2_m = 1.0f;
    p.vehicle.yaw_moment_m = 1.0f;
    p.vehicle.rotor_force_max_n = 1.0f;
    p.vehicle.gravity_mps2 = GRAVITY_MSS;
    p.limits.thrust_min_n = 0.0f;
    p.limits.envelope_tilt_rad = radians(_envelope_deg.get());
    for (uint8_t i = 0; i < 3; i++) {
        gains[i]->kp_per_s = axes[i]->kp.get();
        gains[i]->k1 = axes[i]->k1.get();
        gains[i]->k2_per_s = axes[i]->k2.get();
        gains[i]->k3 = axes[i]->k3.get();
        gains[i]->k4 = axes[i]->k4.get();
        gains[i]->integral_form = axes[i]->form.get();
        gains[i]->integral_limit = axes[i]->ilim.get();
        gains[i]->ki_per_s2 = axes[i]->ki.get();
        gains[i]->surface_integral_limit = axes[i]->silim.get();
    }
    const smc_status_t status = _initialised ? smc_inner_set_params(&_smc, &p) : smc_inner_init(&_smc, &p);
    if (status == SMC_OK) {
        _initialised = true;
    }
    const bool scales_ok = is_positive(_roll_nm.get()) && is_positive(_pitch_nm.get()) && is_positive(_yaw_nm.get());
    const bool ok = _initialised && status == SMC_OK && scales_ok;
    if (!ok && _params_ok) {
        GCS_SEND_TEXT(MAV_SEVERITY_WARNING, "CC SMC: CC3_ parameters invalid, main controller flies");
    }
    _params_ok = ok;
    return ok;
}

void AC_CustomControl_SMC::read_inputs(float euler_rad[3], float rates_frd_radps[3], smc_attitude_ref_t &ref) const
{
    // The vehicle: the AHRS attitude as ZYX Euler angles, the latest gyro (body FRD, rad/s).
    Quaternion attitude_body;
    _ahrs->get_quat_body_to_ned(attitude_body);
    attitude_body.to_euler(euler_rad[0], euler_rad[1], euler_rad[2]);
    const Vector3f gyro = _ahrs->get_gyro_latest();
    rates_frd_radps[0] = gyro.x;
    rates_frd_radps[1] = gyro.y;
    rates_frd_radps[2] = gyro.z;

    // The target: the attitude controller's (input-shaped) attitude target, and its angular
    // velocity, given in the target's frame, as Euler rates at the target attitude (W^-1).
    // ArduPilot gives no angular-acceleration target: that reference stays zero (SPEC 5).
    const Quaternion attitude_target = _att_control->get_attitude_target_quat();
    attitude_target.to_euler(ref.euler_rad[0], ref.euler_rad[1], ref.euler_rad[2]);
    for (uint8_t i = 0; i < 3; i++) {
        ref.euler_rates_radps[i] = 0.0f;
        ref.euler_accs_radps2[i] = 0.0f;
    }
    if (_ff_enable.get() != 0) {
        const Vector3f &ang_vel_target = _att_control->get_attitude_target_ang_vel();
        const float ang_vel_target_radps[3] = {ang_vel_target.x, ang_vel_target.y, ang_vel_target.z};
        smc_euler_rates_from_body_rates(ref.euler_rad, ang_vel_target_radps, ref.euler_rates_radps);
    }
}

uint8_t AC_CustomControl_SMC::axis_mask()
{
    // CC_AXIS_MASK is the frontend's (protected there): found once by name. The frontend
    // applies it to the outputs too; here it decides which axes the core flies.
    if (!_axis_mask_looked_up) {
        enum ap_var_type type;
        _axis_mask_param = AP_Param::find("CC_AXIS_MASK", &type);
        if (_axis_mask_param != nullptr && type != AP_PARAM_INT8) {
            _axis_mask_param = nullptr;
        }
        _axis_mask_looked_up = true;
    }
    if (_axis_mask_param == nullptr) {
        return SMC_AXIS_ROLL | SMC_AXIS_PITCH | SMC_AXIS_YAW;
    }
    return uint8_t(static_cast<AP_Int8 *>(_axis_mask_param)->get()) & (SMC_AXIS_ROLL | SMC_AXIS_PITCH | SMC_AXIS_YAW);
}

#endif  // AP_CUSTOMCONTROL_SMC_ENABLED
