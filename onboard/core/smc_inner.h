/* SPDX-License-Identifier: MIT
 * Copyright (c) the smc_offboard authors. See onboard/LICENSE.
 *
 * smc_inner — the inner loop of the cascade sliding-mode controller (Paiva et al.), portable.
 *
 * The same equations as the Python reference smc_offboard/control/ (altitude.py, attitude.py,
 * sta.py, surface.py, mixer.py, cascade.py), which cite ../shared/SPEC.md §1–6:
 *
 *   surface      S = ė + Kp e            (eq. 12)      or, with Ki > 0,  S = ė + Kp e + Ki ∫e
 *   reaching     v = −K1 |S|^½ sign(S) − K2 S + ϖ    (eq. 14, sign(0) = 0)
 *   integral     ϖ̇ = −K3 sign(S) − K4 ϖ   (leak, the paper's)
 *                ϖ̇ = −K3 sign(S) − K4 S   (Moreno–Osorio: holds a constant disturbance)
 *                forward Euler at the loop's own rate, |ϖ| ≤ integral_limit
 *   Z            z̈_cmd = z̈* − Kp ė (− Ki e) + v,   τ1 = m (z̈_cmd − g) / (cφ cθ),
 *                clipped to [−4 f_max, −thrust_min_n]                         (eq. 7, 17)
 *   φ, θ, ψ      Θ̈_cmd = Θ̈* − Kp Θ̇e (− Ki e) + v,  τ = G_att⁻¹ Θ̈_cmd = diag(J) W Θ̈_cmd
 *                (the corrected eq. 10, SPEC §4); Euler rates from body rates by W⁻¹,
 *                the yaw error wrapped to (−π, π]
 *   mixer        f = T⁻¹ [τ1, τφ, τθ, τψ], each rotor clipped to [0, f_max]  (eq. 3–4)
 *
 * Integral surface (Ki > 0): the first update after a reset sets Ki ∫e = −(ė + Kp e) (clipped
 * to ±surface_integral_limit), so S starts at zero and the switching term does not step; then
 * Ki ∫e += Ki e dt, clipped, and in Z frozen while τ1 is clipped if integrating would grow |S|.
 *
 * Frames and units (SPEC §1): world NED, body FRD, Euler ZYX (roll φ, pitch θ, yaw ψ) in rad,
 * body rates (p, q, r) in rad/s (not Euler rates), SI units. τ1 ≤ 0 points along body −z; hover
 * is τ1 ≈ −m g. Rotors: 1 front-left, 2 front-right, 3 rear-right, 4 rear-left.
 *
 * Call rate: one update per control period with its measured dt_s. The gains of the paper and
 * of configs/gains/ were designed at 250 Hz (SPEC §5); ϖ and ∫e are forward-Euler, so a faster
 * loop (ArduCopter's 400 Hz) integrates the same law more finely, a much slower one (< 100 Hz)
 * chatters more. dt_s = 0 is allowed (nothing integrates).
 *
 * Refusal rules (the reference's): an update refuses — returns a nonzero smc_status_t and
 * leaves every state and output untouched — on a non-finite input (for Z: any of the 12 state
 * components, not only those it uses), dt_s < 0, or a tilt acos(cφ cθ) beyond
 * envelope_tilt_rad (where 1/(cφ cθ) and W⁻¹ blow up); smc_onboard_update also refuses a
 * non-finite or positive thrust. A refused call must not be executed: hold the last output or
 * hand over to another controller.
 *
 * float32 throughout (state, parameters, arithmetic; no double), no allocation, no globals, no
 * library beyond <math.h> (sinf, cosf, sqrtf, fabsf, fmodf, isfinite). Compiles as C99 and
 * as C++11. The caller owns every struct; functions are reentrant on distinct controllers.
 *
 * Checked against golden vectors written by the Python reference (`smc-offboard golden`,
 * onboard/tests/): torques and thrust within 1e-4 relative, refusals identical.
 */
#ifndef SMC_INNER_H
#define SMC_INNER_H

#ifdef __cplusplus
extern "C" {
#endif

#define SMC_INNER_VERSION 1

/* What a call returns. SMC_OK is 0; anything else means the output was not updated. */
typedef enum {
    SMC_OK = 0,
    SMC_REFUSED_NONFINITE = 1, /* a NaN or infinite input */
    SMC_REFUSED_DT = 2,        /* dt_s < 0 */
    SMC_REFUSED_ENVELOPE = 3,  /* tilt acos(cos φ cos θ) > envelope_tilt_rad */
    SMC_REFUSED_THRUST = 4,    /* smc_onboard_update: thrust_n not finite or > 0 */
    SMC_ERR_PARAMS = 5         /* smc_inner_init / smc_inner_set_params: a parameter is invalid */
} smc_status_t;

/* The two integral forms of SPEC §5. */
typedef enum {
    SMC_INTEGRAL_LEAK = 0,         /* ϖ̇ = −K3 sign(S) − K4 ϖ (the paper's; Table II needs it) */
    SMC_INTEGRAL_MORENO_OSORIO = 1 /* ϖ̇ = −K3 sign(S) − K4 S */
} smc_integral_form_t;

/* One super-twisting channel (Z, φ, θ or ψ). "u" is the channel's unit: m for Z, rad for the
 * attitude channels. All gains ≥ 0. */
typedef struct {
    float kp_per_s;               /* Kp in S = ė + Kp e: the sliding surface's slope, 1/s */
    float k1;                     /* K1 on |S|^½ sign(S), u^½ / s^(3/2): the STA's root term */
    float k2_per_s;               /* K2 on S, 1/s: the linear reaching term */
    float k3;                     /* K3, u/s³: the switching gain of ϖ (what beats d's rate) */
    float k4;                     /* K4: 1/s for the leak (−K4 ϖ), 1/s² for Moreno–Osorio (−K4 S) */
    int integral_form;            /* smc_integral_form_t */
    float integral_limit;         /* |ϖ| ≤ this, u/s² (anti-windup) */
    float ki_per_s2;              /* Ki of the integral surface, 1/s²; 0 keeps eq. 12's S */
    float surface_integral_limit; /* |Ki ∫e| ≤ this, u/s (anti-windup) */
} smc_sta_gains_t;

/* The controller's vehicle model (SPEC §2, paper Table I). */
typedef struct {
    float mass_kg;           /* m */
    float jx_kgm2;           /* inertia about body x */
    float jy_kgm2;           /* inertia about body y */
    float jz_kgm2;           /* inertia about body z */
    float l1_m;              /* rotor x offset (pitch arm) */
    float l2_m;              /* rotor y offset (roll arm) */
    float yaw_moment_m;      /* c: yaw torque per newton of rotor force (the paper's T: 1) */
    float rotor_force_max_n; /* f_max per rotor; the thrust range is [−4 f_max, −thrust_min_n] */
    float gravity_mps2;      /* g */
} smc_vehicle_t;

typedef struct {
    float thrust_min_n;      /* τ1 ≤ −thrust_min_n (keeps the rotors spinning) */
    float envelope_tilt_rad; /* refuse beyond this tilt, in (0, π/2); the reference: 75° */
} smc_limits_t;

typedef struct {
    smc_vehicle_t vehicle;
    smc_limits_t limits;
    smc_sta_gains_t z;     /* u = m */
    smc_sta_gains_t roll;  /* u = rad */
    smc_sta_gains_t pitch; /* u = rad */
    smc_sta_gains_t yaw;   /* u = rad */
} smc_inner_params_t;

/* A channel's memory. */
typedef struct {
    float varpi;                  /* ϖ, u/s² */
    float surface_integral;       /* Ki ∫e, u/s */
    int seed_surface_integral;    /* 1: the next update sets Ki ∫e so that S = 0 */
    float surface;                /* S of the last update, u/s */
} smc_channel_t;

/* The measured vehicle state, as the laws read it (the reference's VehicleState). */
typedef struct {
    float pos_ned_m[3];
    float vel_ned_mps[3];
    float euler_rad[3];       /* roll, pitch, yaw (ZYX) */
    float rates_frd_radps[3]; /* body rates p, q, r */
} smc_vehicle_state_t;

/* Z's reference (the down components of the position reference). */
typedef struct {
    float pos_down_m;
    float vel_down_mps;
    float acc_down_mps2;
} smc_altitude_ref_t;

/* Θ* with its Euler-rate and Euler-acceleration references (zero when not fed forward). */
typedef struct {
    float euler_rad[3];
    float euler_rates_radps[3];
    float euler_accs_radps2[3];
} smc_attitude_ref_t;

/* The controller: parameters (a copy), what they imply, memory and outputs. Read the outputs;
 * write nothing here except through the functions below. */
typedef struct {
    smc_inner_params_t params;
    float cos_envelope; /* cos(envelope_tilt_rad) */
    float inv_4l1_per_m, inv_4l2_per_m, inv_4c_per_m; /* 1/(4 l1), 1/(4 l2), 1/(4 c): T⁻¹ */
    smc_channel_t z, roll, pitch, yaw;
    /* outputs */
    float thrust_n;         /* τ1 of the last Z update (≤ 0); hover at the reset tilt after a reset */
    int thrust_saturated;   /* 1 when the last Z update clipped τ1 */
    float torque_frd_nm[3]; /* τφ, τθ, τψ of the last attitude update; zero after a reset */
    float forces_n[4];      /* rotor force commands of the last smc_onboard/inner update */
} smc_inner_t;

/* Validate and copy the parameters, then reset (level, hover). Rotor commands start at m g / 4.
 * SMC_ERR_PARAMS (controller untouched) on a non-finite, negative or out-of-range value:
 * mass, J, l1, l2, c, f_max > 0; g, gains, limits ≥ 0; 0 < envelope < π/2; a known form. */
smc_status_t smc_inner_init(smc_inner_t *ctrl, const smc_inner_params_t *params);

/* Replace the parameters (e.g. a parameter changed in flight), keeping the memory. On
 * SMC_ERR_PARAMS the old parameters stay. */
smc_status_t smc_inner_set_params(smc_inner_t *ctrl, const smc_inner_params_t *params);

/* Bumpless handover at the measured state (the reference's PaperCascade.reset, inner part):
 * smc_altitude_reset at its roll and pitch, then smc_attitude_reset. forces_n are kept. */
void smc_inner_reset(smc_inner_t *ctrl, const smc_vehicle_state_t *state);

/* Z: ϖ3 cleared, the integral surface re-seeded at the next update, τ1 = −m g / max(cφ cθ,
 * cos envelope) (hover at this tilt). Expects a finite attitude. */
void smc_altitude_reset(smc_inner_t *ctrl, float roll_rad, float pitch_rad);

/* φ, θ, ψ: ϖ4..ϖ6 cleared, the integral surfaces re-seeded at the next update, torque zero. */
void smc_attitude_reset(smc_inner_t *ctrl);

/* One attitude channel only (0 roll, 1 pitch, 2 yaw; others ignored): its ϖ cleared, its
 * integral surface re-seeded, its torque zero. For a channel another controller flies. */
void smc_attitude_reset_axis(smc_inner_t *ctrl, int axis);

/* Axis bits of smc_attitude_reset_to_torque. */
#define SMC_AXIS_ROLL 1u
#define SMC_AXIS_PITCH 2u
#define SMC_AXIS_YAW 4u

/* Bumpless switch-in from another controller, on the axes in `axes` (SMC_AXIS_* bits): reset
 * each such channel, then set its ϖ (within its limit) so that an attitude update with these
 * same inputs outputs that axis of torque_frd_nm (what the other controller was commanding).
 * The other channels are not touched. Refuses like smc_attitude_update (the channels are then
 * reset only). Not in the Python reference (it has no other controller to hand over from). */
smc_status_t smc_attitude_reset_to_torque(smc_inner_t *ctrl, const float euler_rad[3],
                                          const float rates_frd_radps[3],
                                          const smc_attitude_ref_t *ref,
                                          const float torque_frd_nm[3], unsigned axes);

/* Z (the reference's AltitudeLaw.update): thrust_n, thrust_saturated. */
smc_status_t smc_altitude_update(smc_inner_t *ctrl, const smc_vehicle_state_t *state,
                                 const smc_altitude_ref_t *ref, float dt_s);

/* φ, θ, ψ (the reference's AttitudeLaw.update): torque_frd_nm. */
smc_status_t smc_attitude_update(smc_inner_t *ctrl, const float euler_rad[3],
                                 const float rates_frd_radps[3], const smc_attitude_ref_t *ref,
                                 float dt_s);

/* Attitude and mixer from a given τ1 (the reference's OnboardController.update, SPEC §6's
 * onboard part): torque_frd_nm, forces_n. thrust_n (the Z output) is not changed. */
smc_status_t smc_onboard_update(smc_inner_t *ctrl, const float euler_rad[3],
                                const float rates_frd_radps[3], const smc_attitude_ref_t *ref,
                                float thrust_n, float dt_s);

/* The inner loop of the paper's split (the reference's PaperCascade.update_inner): Z, then
 * attitude and mixer with Z's τ1. If Z refuses nothing changes; if the attitude refuses, Z
 * has already updated (as in the reference) and torques and forces are kept. */
smc_status_t smc_inner_update(smc_inner_t *ctrl, const smc_vehicle_state_t *state,
                              const smc_altitude_ref_t *altitude_ref,
                              const smc_attitude_ref_t *attitude_ref, float dt_s);

/* T⁻¹ [τ1, τ] with each rotor clipped to [0, f_max] (eq. 3–4), for ctrl's vehicle. */
void smc_mixer_forces(const smc_inner_t *ctrl, float thrust_n, const float torque_frd_nm[3],
                      float forces_n[4]);

/* Euler rates (φ̇, θ̇, ψ̇) from body rates (p, q, r) at attitude (φ, θ): W⁻¹ ω (SPEC §1).
 * Singular at θ = ±π/2. E.g. for an attitude target's angular velocity in its own frame. */
void smc_euler_rates_from_body_rates(const float euler_rad[3], const float rates_frd_radps[3],
                                     float euler_rates_radps[3]);

#ifdef __cplusplus
}
#endif

#endif /* SMC_INNER_H */
