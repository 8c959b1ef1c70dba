/* SPDX-License-Identifier: MIT
 * Copyright (c) the smc_offboard authors. See onboard/LICENSE.
 *
 * The inner law of SPEC §4–5 in float32; the interface and the equations are in smc_inner.h.
 * Each function names the Python reference it mirrors (smc_offboard/control/), in the same
 * order of operations, so that float32 rounding is the only difference.
 */
#include "smc_inner.h"

#include <math.h>

#define SMC_PI_F 3.14159265358979f
/* 2π as a float pair: TWO_PI_HI is the float nearest 2π, TWO_PI_LO the rest (2π − HI). */
#define SMC_TWO_PI_HI 6.28318548202514648f
#define SMC_TWO_PI_LO (-1.7484556e-07f)
#define SMC_HALF_PI_F 1.57079632679490f

static int finite3(const float v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static float clipf(float x, float lo, float hi)
{
    /* As the reference's xmath.clip: NaN stays NaN. */
    return x < lo ? lo : (x > hi ? hi : x);
}

static float signf(float x)
{
    /* sign(0) = 0 (paper eq. 16). */
    return x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f);
}

/* s + e = a + b exactly (Knuth's TwoSum). */
static float two_sum(float a, float b, float *e)
{
    float s = a + b;
    float bv = s - a;
    *e = (a - (s - bv)) + (b - bv);
    return s;
}

/* a − b wrapped to (−π, π] (the reference's surface.yaw_error). The difference and 2π are
 * carried as float pairs so that the wrap adds no rounding of its own: the reference wraps in
 * double, and across the wrap (a yaw setpoint of 180°) one bit can decide sign(S). */
static float wrap_pi_diff(float a, float b)
{
    float lo;
    float hi = two_sum(a, -b, &lo);
    if (!(fabsf(hi) <= 64.0f * SMC_PI_F)) {
        /* Many turns apart: reduce first; a few ulps of 2π are moot there. */
        hi = fmodf(hi, SMC_TWO_PI_HI);
        lo = 0.0f;
    }
    while (hi + lo > SMC_PI_F) {
        float e;
        hi = two_sum(hi, -SMC_TWO_PI_HI, &e);
        lo = (lo - SMC_TWO_PI_LO) + e;
    }
    while (hi + lo <= -SMC_PI_F) {
        float e;
        hi = two_sum(hi, SMC_TWO_PI_HI, &e);
        lo = (lo + SMC_TWO_PI_LO) + e;
    }
    return hi + lo;
}

static int gains_valid(const smc_sta_gains_t *g)
{
    const float v[8] = {g->kp_per_s, g->k1, g->k2_per_s, g->k3, g->k4, g->integral_limit,
                        g->ki_per_s2, g->surface_integral_limit};
    int i;
    for (i = 0; i < 8; ++i) {
        if (!(isfinite(v[i]) && v[i] >= 0.0f)) {
            return 0;
        }
    }
    return g->integral_form == SMC_INTEGRAL_LEAK || g->integral_form == SMC_INTEGRAL_MORENO_OSORIO;
}

static int params_valid(const smc_inner_params_t *p)
{
    const smc_vehicle_t *v = &p->vehicle;
    const float positive[8] = {v->mass_kg, v->jx_kgm2, v->jy_kgm2, v->jz_kgm2,
                               v->l1_m, v->l2_m, v->yaw_moment_m, v->rotor_force_max_n};
    int i;
    for (i = 0; i < 8; ++i) {
        if (!(isfinite(positive[i]) && positive[i] > 0.0f)) {
            return 0;
        }
    }
    if (!(isfinite(v->gravity_mps2) && v->gravity_mps2 >= 0.0f)) {
        return 0;
    }
    if (!(isfinite(p->limits.thrust_min_n) && p->limits.thrust_min_n >= 0.0f)) {
        return 0;
    }
    if (!(p->limits.envelope_tilt_rad > 0.0f && p->limits.envelope_tilt_rad < SMC_HALF_PI_F)) {
        return 0;
    }
    return gains_valid(&p->z) && gains_valid(&p->roll) && gains_valid(&p->pitch) &&
           gains_valid(&p->yaw);
}

smc_status_t smc_inner_set_params(smc_inner_t *ctrl, const smc_inner_params_t *params)
{
    if (!params_valid(params)) {
        return SMC_ERR_PARAMS;
    }
    ctrl->params = *params;
    ctrl->cos_envelope = cosf(params->limits.envelope_tilt_rad);
    ctrl->inv_4l1_per_m = 0.25f / params->vehicle.l1_m;
    ctrl->inv_4l2_per_m = 0.25f / params->vehicle.l2_m;
    ctrl->inv_4c_per_m = 0.25f / params->vehicle.yaw_moment_m;
    return SMC_OK;
}

static void channel_reset(smc_channel_t *ch)
{
    ch->varpi = 0.0f;
    ch->surface_integral = 0.0f;
    ch->seed_surface_integral = 1;
    ch->surface = 0.0f;
}

smc_status_t smc_inner_init(smc_inner_t *ctrl, const smc_inner_params_t *params)
{
    float hover_n;
    int i;
    if (smc_inner_set_params(ctrl, params) != SMC_OK) {
        return SMC_ERR_PARAMS;
    }
    smc_altitude_reset(ctrl, 0.0f, 0.0f);
    smc_attitude_reset(ctrl);
    hover_n = params->vehicle.mass_kg * params->vehicle.gravity_mps2 / 4.0f;
    for (i = 0; i < 4; ++i) {
        ctrl->forces_n[i] = hover_n;
    }
    return SMC_OK;
}

void smc_altitude_reset(smc_inner_t *ctrl, float roll_rad, float pitch_rad)
{
    /* AltitudeLaw.reset: the thrust output becomes the hover thrust at this tilt. */
    const smc_vehicle_t *v = &ctrl->params.vehicle;
    float tilt_cos = cosf(roll_rad) * cosf(pitch_rad);
    tilt_cos = ctrl->cos_envelope > tilt_cos ? ctrl->cos_envelope : tilt_cos;
    channel_reset(&ctrl->z);
    ctrl->thrust_n = -v->mass_kg * v->gravity_mps2 / tilt_cos;
    ctrl->thrust_saturated = 0;
}

void smc_attitude_reset_axis(smc_inner_t *ctrl, int axis)
{
    smc_channel_t *channels[3] = {&ctrl->roll, &ctrl->pitch, &ctrl->yaw};
    if (axis < 0 || axis > 2) {
        return;
    }
    channel_reset(channels[axis]);
    ctrl->torque_frd_nm[axis] = 0.0f;
}

void smc_attitude_reset(smc_inner_t *ctrl)
{
    /* AttitudeLaw.reset. */
    smc_attitude_reset_axis(ctrl, 0);
    smc_attitude_reset_axis(ctrl, 1);
    smc_attitude_reset_axis(ctrl, 2);
}

void smc_inner_reset(smc_inner_t *ctrl, const smc_vehicle_state_t *state)
{
    smc_altitude_reset(ctrl, state->euler_rad[0], state->euler_rad[1]);
    smc_attitude_reset(ctrl);
}

/* ErrorIntegral.start: Ki ∫e for this step; after a reset, the value that makes S zero. The
 * seed is consumed only when `consume` (smc_attitude_reset_to_torque looks ahead). */
static float integral_start(smc_channel_t *ch, const smc_sta_gains_t *g, float e, float de,
                            int consume)
{
    if (ch->seed_surface_integral) {
        float lim = g->surface_integral_limit;
        float value = g->ki_per_s2 > 0.0f ? clipf(-(de + g->kp_per_s * e), -lim, lim) : 0.0f;
        if (!consume) {
            return value;
        }
        ch->seed_surface_integral = 0;
        ch->surface_integral = value;
    }
    return ch->surface_integral;
}

/* ErrorIntegral.advance: Ki ∫e += Ki e dt, unless the output saturates and that would grow
 * |S|; then clip. */
static void integral_advance(smc_channel_t *ch, const smc_sta_gains_t *g, float e, float s,
                             int saturated, float dt_s)
{
    float lim = g->surface_integral_limit;
    float step = g->ki_per_s2 * e * dt_s;
    int frozen = saturated && step * s > 0.0f;
    ch->surface_integral = clipf(ch->surface_integral + (frozen ? 0.0f : step), -lim, lim);
}

/* SuperTwisting.update: the reaching term v for this step; then ϖ advances by dt. */
static float sta_update(smc_channel_t *ch, const smc_sta_gains_t *g, float s, float dt_s)
{
    float sgn = signf(s);
    float varpi = ch->varpi;
    float v = -g->k1 * sqrtf(fabsf(s)) * sgn - g->k2_per_s * s + varpi;
    float leak = g->k4 * (g->integral_form == SMC_INTEGRAL_MORENO_OSORIO ? s : varpi);
    float lim = g->integral_limit;
    ch->varpi = clipf(varpi - dt_s * (g->k3 * sgn + leak), -lim, lim);
    return v;
}

static int state_finite(const smc_vehicle_state_t *s)
{
    return finite3(s->pos_ned_m) && finite3(s->vel_ned_mps) && finite3(s->euler_rad) &&
           finite3(s->rates_frd_radps);
}

static int attitude_ref_finite(const smc_attitude_ref_t *r)
{
    return finite3(r->euler_rad) && finite3(r->euler_rates_radps) && finite3(r->euler_accs_radps2);
}

smc_status_t smc_altitude_update(smc_inner_t *ctrl, const smc_vehicle_state_t *state,
                                 const smc_altitude_ref_t *ref, float dt_s)
{
    /* AltitudeLaw.update. */
    const smc_sta_gains_t *g = &ctrl->params.z;
    const smc_vehicle_t *veh = &ctrl->params.vehicle;
    smc_channel_t *ch = &ctrl->z;
    float tilt_cos, ez, dez, kp, s, acc_cmd, thrust, lo, hi;
    int integrate, saturated;
    if (!(state_finite(state) && isfinite(ref->pos_down_m) && isfinite(ref->vel_down_mps) &&
          isfinite(ref->acc_down_mps2) && isfinite(dt_s))) {
        return SMC_REFUSED_NONFINITE;
    }
    if (dt_s < 0.0f) {
        return SMC_REFUSED_DT;
    }
    tilt_cos = cosf(state->euler_rad[0]) * cosf(state->euler_rad[1]);
    if (!(tilt_cos >= ctrl->cos_envelope)) {
        return SMC_REFUSED_ENVELOPE;
    }
    ez = state->pos_ned_m[2] - ref->pos_down_m;
    dez = state->vel_ned_mps[2] - ref->vel_down_mps;
    kp = g->kp_per_s;
    integrate = g->ki_per_s2 > 0.0f;
    if (integrate) {
        s = dez + kp * ez + integral_start(ch, g, ez, dez, 1);
        acc_cmd = ref->acc_down_mps2 - kp * dez - g->ki_per_s2 * ez + sta_update(ch, g, s, dt_s);
    } else {
        s = dez + kp * ez;
        acc_cmd = ref->acc_down_mps2 - kp * dez + sta_update(ch, g, s, dt_s);
    }
    thrust = veh->mass_kg * (acc_cmd - veh->gravity_mps2) / tilt_cos;
    lo = -4.0f * veh->rotor_force_max_n;
    hi = -ctrl->params.limits.thrust_min_n;
    saturated = thrust < lo || thrust > hi;
    if (integrate) {
        integral_advance(ch, g, ez, s, saturated, dt_s);
    }
    ctrl->thrust_n = clipf(thrust, lo, hi);
    ctrl->thrust_saturated = saturated;
    ch->surface = s;
    return SMC_OK;
}

/* What the attitude law needs before the STA: per channel the error e, its rate ė, the
 * command without v (Θ̈* − Kp ė − Ki e) and S; and the trigonometry of W. */
typedef struct {
    float cr, sr, cp, sp;
    float e[3], de[3], acc[3], s[3];
} attitude_terms_t;

static smc_status_t attitude_terms(smc_inner_t *ctrl, const float euler_rad[3],
                                   const float rates_frd_radps[3], const smc_attitude_ref_t *ref,
                                   float dt_s, int consume_seed, attitude_terms_t *t)
{
    const smc_sta_gains_t *gains[3] = {&ctrl->params.roll, &ctrl->params.pitch,
                                       &ctrl->params.yaw};
    smc_channel_t *channels[3] = {&ctrl->roll, &ctrl->pitch, &ctrl->yaw};
    float euler_rates[3];
    int i;
    if (!(finite3(euler_rad) && finite3(rates_frd_radps) && attitude_ref_finite(ref) &&
          isfinite(dt_s))) {
        return SMC_REFUSED_NONFINITE;
    }
    if (dt_s < 0.0f) {
        return SMC_REFUSED_DT;
    }
    t->cr = cosf(euler_rad[0]);
    t->sr = sinf(euler_rad[0]);
    t->cp = cosf(euler_rad[1]);
    t->sp = sinf(euler_rad[1]);
    /* Beyond the envelope W (singular at θ = ±π/2) is ill-conditioned: refuse. */
    if (!(t->cr * t->cp >= ctrl->cos_envelope)) {
        return SMC_REFUSED_ENVELOPE;
    }
    smc_euler_rates_from_body_rates(euler_rad, rates_frd_radps, euler_rates);
    t->e[0] = euler_rad[0] - ref->euler_rad[0];
    t->e[1] = euler_rad[1] - ref->euler_rad[1];
    t->e[2] = wrap_pi_diff(euler_rad[2], ref->euler_rad[2]);
    for (i = 0; i < 3; ++i) {
        const smc_sta_gains_t *g = gains[i];
        float kp = g->kp_per_s;
        t->de[i] = euler_rates[i] - ref->euler_rates_radps[i];
        t->acc[i] = ref->euler_accs_radps2[i] - kp * t->de[i];
        if (g->ki_per_s2 > 0.0f) {
            t->s[i] = t->de[i] + kp * t->e[i] +
                      integral_start(channels[i], g, t->e[i], t->de[i], consume_seed);
            t->acc[i] = t->acc[i] - g->ki_per_s2 * t->e[i];
        } else {
            t->s[i] = t->de[i] + kp * t->e[i];
        }
    }
    return SMC_OK;
}

smc_status_t smc_attitude_update(smc_inner_t *ctrl, const float euler_rad[3],
                                 const float rates_frd_radps[3], const smc_attitude_ref_t *ref,
                                 float dt_s)
{
    /* AttitudeLaw.update. */
    const smc_sta_gains_t *gains[3] = {&ctrl->params.roll, &ctrl->params.pitch,
                                       &ctrl->params.yaw};
    smc_channel_t *channels[3] = {&ctrl->roll, &ctrl->pitch, &ctrl->yaw};
    const smc_vehicle_t *veh = &ctrl->params.vehicle;
    attitude_terms_t t;
    float acc[3];
    int i;
    smc_status_t status = attitude_terms(ctrl, euler_rad, rates_frd_radps, ref, dt_s, 1, &t);
    if (status != SMC_OK) {
        return status;
    }
    for (i = 0; i < 3; ++i) {
        if (gains[i]->ki_per_s2 > 0.0f) {
            /* The attitude's torques are not clipped here, so the integral never freezes. */
            integral_advance(channels[i], gains[i], t.e[i], t.s[i], 0, dt_s);
        }
    }
    for (i = 0; i < 3; ++i) {
        acc[i] = t.acc[i] + sta_update(channels[i], gains[i], t.s[i], dt_s);
        channels[i]->surface = t.s[i];
    }
    /* τ = G_att⁻¹ Θ̈_cmd = diag(J) W Θ̈_cmd (the corrected eq. 10). */
    ctrl->torque_frd_nm[0] = veh->jx_kgm2 * (acc[0] - t.sp * acc[2]);
    ctrl->torque_frd_nm[1] = veh->jy_kgm2 * (t.cr * acc[1] + t.cp * t.sr * acc[2]);
    ctrl->torque_frd_nm[2] = veh->jz_kgm2 * (-t.sr * acc[1] + t.cp * t.cr * acc[2]);
    return SMC_OK;
}

/* x with m x = b by Cramer's rule; 0 if m is singular. */
static int solve3(float m[3][3], const float b[3], float x[3])
{
    float det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    int k, i;
    if (!(fabsf(det) > 0.0f)) {
        return 0;
    }
    for (k = 0; k < 3; ++k) {
        float c[3][3];
        for (i = 0; i < 3; ++i) {
            c[i][0] = k == 0 ? b[i] : m[i][0];
            c[i][1] = k == 1 ? b[i] : m[i][1];
            c[i][2] = k == 2 ? b[i] : m[i][2];
        }
        x[k] = (c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) -
                c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
                c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0])) /
               det;
    }
    return 1;
}

smc_status_t smc_attitude_reset_to_torque(smc_inner_t *ctrl, const float euler_rad[3],
                                          const float rates_frd_radps[3],
                                          const smc_attitude_ref_t *ref,
                                          const float torque_frd_nm[3], unsigned axes)
{
    const smc_sta_gains_t *gains[3] = {&ctrl->params.roll, &ctrl->params.pitch,
                                       &ctrl->params.yaw};
    smc_channel_t *channels[3] = {&ctrl->roll, &ctrl->pitch, &ctrl->yaw};
    const smc_vehicle_t *veh = &ctrl->params.vehicle;
    attitude_terms_t t;
    float base[3], m[3][3], b[3], acc[3];
    int i;
    smc_status_t status;
    for (i = 0; i < 3; ++i) {
        if (axes & (1u << i)) {
            smc_attitude_reset_axis(ctrl, i);
        }
    }
    if (!finite3(torque_frd_nm)) {
        return SMC_REFUSED_NONFINITE;
    }
    /* dt 0: only the terms are wanted; the seeds stay for the update to consume. */
    status = attitude_terms(ctrl, euler_rad, rates_frd_radps, ref, 0.0f, 0, &t);
    if (status != SMC_OK) {
        return status;
    }
    /* The next update's Θ̈_cmd is base + ϖ, base = Θ̈* − Kp ė − Ki e − K1 |S|^½ sign S − K2 S,
     * and its torque diag(J) W Θ̈_cmd. Each asked-for axis must give its torque; the others
     * keep their ϖ, so their Θ̈_cmd is fixed: three linear equations in Θ̈_cmd (W couples the
     * axes; the system is regular while cos θ ≠ 0, which the envelope ensures). */
    for (i = 0; i < 3; ++i) {
        const smc_sta_gains_t *g = gains[i];
        float s = t.s[i];
        base[i] = t.acc[i] - g->k1 * sqrtf(fabsf(s)) * signf(s) - g->k2_per_s * s;
    }
    {
        const float dw[3][3] = {{veh->jx_kgm2, 0.0f, -veh->jx_kgm2 * t.sp},
                                {0.0f, veh->jy_kgm2 * t.cr, veh->jy_kgm2 * t.cp * t.sr},
                                {0.0f, -veh->jz_kgm2 * t.sr, veh->jz_kgm2 * t.cp * t.cr}};
        int j;
        for (i = 0; i < 3; ++i) {
            int asked = (axes & (1u << i)) != 0u;
            for (j = 0; j < 3; ++j) {
                m[i][j] = asked ? dw[i][j] : (i == j ? 1.0f : 0.0f);
            }
            b[i] = asked ? torque_frd_nm[i] : base[i] + channels[i]->varpi;
        }
    }
    if (!solve3(m, b, acc)) {
        return SMC_REFUSED_ENVELOPE;
    }
    for (i = 0; i < 3; ++i) {
        if (axes & (1u << i)) {
            float lim = gains[i]->integral_limit;
            channels[i]->varpi = clipf(acc[i] - base[i], -lim, lim);
        }
    }
    return SMC_OK;
}

void smc_mixer_forces(const smc_inner_t *ctrl, float thrust_n, const float torque_frd_nm[3],
                      float forces_n[4])
{
    /* Mixer.forces: T⁻¹ [τ1, τ], then [0, f_max] per rotor. */
    float f_max = ctrl->params.vehicle.rotor_force_max_n;
    float base = -0.25f * thrust_n;
    float r = torque_frd_nm[0] * ctrl->inv_4l2_per_m;
    float p = torque_frd_nm[1] * ctrl->inv_4l1_per_m;
    float y = torque_frd_nm[2] * ctrl->inv_4c_per_m;
    forces_n[0] = clipf(base + r + p - y, 0.0f, f_max);
    forces_n[1] = clipf(base - r + p + y, 0.0f, f_max);
    forces_n[2] = clipf(base - r - p - y, 0.0f, f_max);
    forces_n[3] = clipf(base + r - p + y, 0.0f, f_max);
}

smc_status_t smc_onboard_update(smc_inner_t *ctrl, const float euler_rad[3],
                                const float rates_frd_radps[3], const smc_attitude_ref_t *ref,
                                float thrust_n, float dt_s)
{
    /* OnboardController.update. */
    smc_status_t status;
    if (!(isfinite(thrust_n) && thrust_n <= 0.0f)) {
        return SMC_REFUSED_THRUST;
    }
    status = smc_attitude_update(ctrl, euler_rad, rates_frd_radps, ref, dt_s);
    if (status != SMC_OK) {
        return status;
    }
    smc_mixer_forces(ctrl, thrust_n, ctrl->torque_frd_nm, ctrl->forces_n);
    return SMC_OK;
}

smc_status_t smc_inner_update(smc_inner_t *ctrl, const smc_vehicle_state_t *state,
                              const smc_altitude_ref_t *altitude_ref,
                              const smc_attitude_ref_t *attitude_ref, float dt_s)
{
    /* PaperCascade.update_inner (without τ̂1's history, which is the outer loop's). */
    smc_status_t status = smc_altitude_update(ctrl, state, altitude_ref, dt_s);
    if (status != SMC_OK) {
        return status;
    }
    return smc_onboard_update(ctrl, state->euler_rad, state->rates_frd_radps, attitude_ref,
                              ctrl->thrust_n, dt_s);
}

void smc_euler_rates_from_body_rates(const float euler_rad[3], const float rates_frd_radps[3],
                                     float euler_rates_radps[3])
{
    /* frames.body_rates_to_euler_rates: W⁻¹ ω. */
    float cr = cosf(euler_rad[0]);
    float sr = sinf(euler_rad[0]);
    float cp = cosf(euler_rad[1]);
    float tp = sinf(euler_rad[1]) / cp;
    float p = rates_frd_radps[0];
    float q = rates_frd_radps[1];
    float r = rates_frd_radps[2];
    euler_rates_radps[0] = p + (sr * q + cr * r) * tp;
    euler_rates_radps[1] = cr * q - sr * r;
    euler_rates_radps[2] = (sr * q + cr * r) / cp;
}
