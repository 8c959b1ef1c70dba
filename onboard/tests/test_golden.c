/* SPDX-License-Identifier: MIT
 * Copyright (c) the smc_offboard authors. See onboard/LICENSE.
 *
 * The C core against the Python reference's golden vectors, and its C-only functions, without
 * Python. From the repository root:
 *
 *   cc -std=c99 -O2 -Ionboard/core onboard/core/smc_inner.c onboard/tests/test_golden.c \
 *      -lm -o /tmp/test_golden && /tmp/test_golden
 *
 * With no argument it reads onboard/tests/vectors/index.txt (found next to this source file);
 * give another directory holding an index.txt (e.g. one `smc-offboard golden --out DIR`
 * wrote) to check those vectors instead. Exit 0 when every check passes.
 *
 * A record passes when the thrust, the torque vector and the rotor-force vector each agree
 * within TOLERANCE relative, the denominator being the reference's largest component of the
 * vector in that record or the floor, whichever is larger (near zero a float32 error is
 * absolute; within a vector, a small component computed from large terms carries their
 * rounding), and the C side refuses exactly where the reference did.
 */
#include "smc_inner.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#define TOLERANCE 1e-4
#define TORQUE_FLOOR_NM 1e-2 /* 1e-3 of the paper quadrotor's roll authority, 2 f_max l */
#define FORCE_FLOOR_N 1e-2

/* The record layout of smc_offboard/golden.py (RECORD_LAYOUT). */
enum {
    R_OP = 0,
    R_DT = 1,
    R_STATE = 2,       /* 12: pos, vel, euler, rates */
    R_ZREF = 14,       /* 3 */
    R_AREF = 17,       /* 9 */
    R_THRUST_IN = 26,
    R_OK = 27,
    R_THRUST = 28,
    R_TORQUE = 29,     /* 3 */
    R_FORCES = 32,     /* 4 */
    R_SURFACES = 36,   /* 4 */
    RECORD_FLOATS = 40,
    PARAM_FLOATS = 47
};

enum { OP_RESET = 1, OP_INNER = 2, OP_ALTITUDE = 3, OP_ONBOARD = 4, OP_RESET_ATTITUDE = 5 };

static int failures = 0;

static void check(int condition, const char *what)
{
    if (!condition) {
        ++failures;
        printf("FAIL: %s\n", what);
    }
}

static int little_endian(void)
{
    const unsigned int one = 1u;
    return *(const unsigned char *)&one == 1u;
}

static void swap4(unsigned char *p, size_t n_words)
{
    size_t i;
    for (i = 0; i < n_words; ++i, p += 4) {
        unsigned char t = p[0];
        p[0] = p[3];
        p[3] = t;
        t = p[1];
        p[1] = p[2];
        p[2] = t;
    }
}

static void load_params(const float *v, smc_inner_params_t *p)
{
    smc_sta_gains_t *channels[4];
    int i;
    channels[0] = &p->z;
    channels[1] = &p->roll;
    channels[2] = &p->pitch;
    channels[3] = &p->yaw;
    p->vehicle.mass_kg = v[0];
    p->vehicle.jx_kgm2 = v[1];
    p->vehicle.jy_kgm2 = v[2];
    p->vehicle.jz_kgm2 = v[3];
    p->vehicle.l1_m = v[4];
    p->vehicle.l2_m = v[5];
    p->vehicle.yaw_moment_m = v[6];
    p->vehicle.rotor_force_max_n = v[7];
    p->vehicle.gravity_mps2 = v[8];
    p->limits.thrust_min_n = v[9];
    p->limits.envelope_tilt_rad = v[10];
    for (i = 0; i < 4; ++i) {
        const float *g = v + 11 + 9 * i;
        channels[i]->kp_per_s = g[0];
        channels[i]->k1 = g[1];
        channels[i]->k2_per_s = g[2];
        channels[i]->k3 = g[3];
        channels[i]->k4 = g[4];
        channels[i]->integral_form = (int)g[5];
        channels[i]->integral_limit = g[6];
        channels[i]->ki_per_s2 = g[7];
        channels[i]->surface_integral_limit = g[8];
    }
}

static void load_record(const float *r, smc_vehicle_state_t *s, smc_altitude_ref_t *z,
                        smc_attitude_ref_t *a)
{
    int i;
    for (i = 0; i < 3; ++i) {
        s->pos_ned_m[i] = r[R_STATE + i];
        s->vel_ned_mps[i] = r[R_STATE + 3 + i];
        s->euler_rad[i] = r[R_STATE + 6 + i];
        s->rates_frd_radps[i] = r[R_STATE + 9 + i];
        a->euler_rad[i] = r[R_AREF + i];
        a->euler_rates_radps[i] = r[R_AREF + 3 + i];
        a->euler_accs_radps2[i] = r[R_AREF + 6 + i];
    }
    z->pos_down_m = r[R_ZREF];
    z->vel_down_mps = r[R_ZREF + 1];
    z->acc_down_mps2 = r[R_ZREF + 2];
}

/* max_i |c_i − r_i| / max(max_i |r_i|, floor) */
static double vector_error(const float *c, const float *r, int n, double floor)
{
    double num = 0.0, den = floor;
    int i;
    for (i = 0; i < n; ++i) {
        double d = fabs((double)c[i] - (double)r[i]);
        double m = fabs((double)r[i]);
        num = d > num ? d : num;
        den = m > den ? m : den;
    }
    return num / den;
}

typedef struct {
    long records;
    long refusals;
    long refusal_mismatches;
    double thrust, torque, forces;
    double min_surface; /* smallest nonzero |S| of the reference: how close sign(S) came */
} summary_t;

/* Replay one vector file; 0 on success. */
static int replay_file(const char *path, summary_t *sum)
{
    float params_buf[PARAM_FLOATS];
    float record[RECORD_FLOATS];
    unsigned char header[24];
    unsigned int fields[4];
    smc_inner_params_t params;
    smc_inner_t ctrl;
    long n, i;
    int j;
    FILE *f = fopen(path, "rb");
    memset(sum, 0, sizeof *sum);
    sum->min_surface = 1e30;
    if (f == NULL) {
        printf("FAIL: cannot open %s\n", path);
        return 1;
    }
    if (fread(header, 1, sizeof header, f) != sizeof header || memcmp(header, "SMCGOLD1", 8)) {
        printf("FAIL: %s is not a golden vector file\n", path);
        fclose(f);
        return 1;
    }
    memcpy(fields, header + 8, sizeof fields);
    if (!little_endian()) {
        swap4((unsigned char *)fields, 4);
    }
    if (fields[0] != 1u || fields[2] != RECORD_FLOATS || fields[3] != PARAM_FLOATS) {
        printf("FAIL: %s: format %u/%u/%u is not this test's\n", path, fields[0], fields[2],
               fields[3]);
        fclose(f);
        return 1;
    }
    n = (long)fields[1];
    if (fread(params_buf, sizeof(float), PARAM_FLOATS, f) != PARAM_FLOATS) {
        printf("FAIL: %s: truncated parameters\n", path);
        fclose(f);
        return 1;
    }
    if (!little_endian()) {
        swap4((unsigned char *)params_buf, PARAM_FLOATS);
    }
    load_params(params_buf, &params);
    if (smc_inner_init(&ctrl, &params) != SMC_OK) {
        printf("FAIL: %s: smc_inner_init refused the parameters\n", path);
        fclose(f);
        return 1;
    }
    for (i = 0; i < n; ++i) {
        smc_vehicle_state_t s;
        smc_altitude_ref_t z;
        smc_attitude_ref_t a;
        int status = SMC_OK, op, ref_ok;
        double e;
        if (fread(record, sizeof(float), RECORD_FLOATS, f) != RECORD_FLOATS) {
            printf("FAIL: %s: truncated at record %ld of %ld\n", path, i, n);
            fclose(f);
            return 1;
        }
        if (!little_endian()) {
            swap4((unsigned char *)record, RECORD_FLOATS);
        }
        load_record(record, &s, &z, &a);
        op = (int)record[R_OP];
        switch (op) {
        case OP_RESET:
            smc_inner_reset(&ctrl, &s);
            break;
        case OP_INNER:
            status = smc_inner_update(&ctrl, &s, &z, &a, record[R_DT]);
            break;
        case OP_ALTITUDE:
            status = smc_altitude_update(&ctrl, &s, &z, record[R_DT]);
            break;
        case OP_ONBOARD:
            status = smc_onboard_update(&ctrl, s.euler_rad, s.rates_frd_radps, &a,
                                        record[R_THRUST_IN], record[R_DT]);
            break;
        case OP_RESET_ATTITUDE:
            smc_attitude_reset(&ctrl);
            break;
        default:
            printf("FAIL: %s: record %ld: unknown operation %d\n", path, i, op);
            fclose(f);
            return 1;
        }
        ref_ok = record[R_OK] > 0.5f;
        sum->refusals += !ref_ok;
        if ((status == SMC_OK) != ref_ok) {
            if (sum->refusal_mismatches++ < 5) {
                printf("  %s record %ld: C status %d, reference %s\n", path, i, status,
                       ref_ok ? "accepted" : "refused");
            }
        }
        e = vector_error(&ctrl.thrust_n, record + R_THRUST, 1, FORCE_FLOOR_N);
        sum->thrust = e > sum->thrust ? e : sum->thrust;
        e = vector_error(ctrl.torque_frd_nm, record + R_TORQUE, 3, TORQUE_FLOOR_NM);
        sum->torque = e > sum->torque ? e : sum->torque;
        e = vector_error(ctrl.forces_n, record + R_FORCES, 4, FORCE_FLOOR_N);
        sum->forces = e > sum->forces ? e : sum->forces;
        for (j = 0; j < 4; ++j) {
            double m = fabs((double)record[R_SURFACES + j]);
            if (m > 0.0 && m < sum->min_surface) {
                sum->min_surface = m;
            }
        }
    }
    sum->records = n;
    fclose(f);
    return 0;
}

static int run_vectors(const char *dir)
{
    char index_path[1100], line[256], path[1300];
    int files = 0;
    FILE *index;
    snprintf(index_path, sizeof index_path, "%s/index.txt", dir);
    index = fopen(index_path, "r");
    if (index == NULL) {
        printf("FAIL: cannot open %s\n", index_path);
        return ++failures;
    }
    printf("%-20s %7s %9s %10s %10s %10s %10s\n", "vectors", "records", "refusals",
           "thrust", "torque", "forces", "min |S|");
    while (fgets(line, sizeof line, index) != NULL) {
        summary_t sum;
        size_t len = strcspn(line, "\r\n");
        clock_t start;
        line[len] = '\0';
        if (len == 0) {
            continue;
        }
        snprintf(path, sizeof path, "%s/%s", dir, line);
        start = clock();
        if (replay_file(path, &sum) != 0) {
            ++failures;
            continue;
        }
        ++files;
        printf("%-20s %7ld %9ld %10.2e %10.2e %10.2e %10.1e  (%.0f ms)\n", line, sum.records,
               sum.refusals, sum.thrust, sum.torque, sum.forces, sum.min_surface,
               1000.0 * (double)(clock() - start) / CLOCKS_PER_SEC);
        check(sum.refusal_mismatches == 0, "refusals identical to the reference");
        check(sum.thrust <= TOLERANCE, "thrust within tolerance");
        check(sum.torque <= TOLERANCE, "torques within tolerance");
        check(sum.forces <= TOLERANCE, "rotor forces within tolerance");
        check(sum.records > 0, "vectors hold records");
    }
    fclose(index);
    check(files > 0, "index.txt lists vector files");
    return failures;
}

/* ---- C-only functions (no Python reference): properties -------------------------------- */

static void paper_params(smc_inner_params_t *p)
{
    const smc_sta_gains_t z = {1.0f, 2.0f, 2.0f, 2.0f, 2.0f, SMC_INTEGRAL_LEAK, 50.0f, 0.0f, 3.0f};
    const smc_sta_gains_t roll = {5.0f, 1.5f, 7.5f, 7.5f, 7.5f, SMC_INTEGRAL_MORENO_OSORIO,
                                  50.0f, 10.0f, 3.0f};
    const smc_sta_gains_t yaw = {5.0f, 1.0f, 5.0f, 5.0f, 5.0f, SMC_INTEGRAL_LEAK, 50.0f, 0.0f,
                                 3.0f};
    const smc_vehicle_t v = {4.0f, 0.111132f, 0.13282f, 0.249039f, 0.2f, 0.2f, 1.0f, 19.62f,
                             9.81f};
    p->vehicle = v;
    p->limits.thrust_min_n = 2.0f;
    p->limits.envelope_tilt_rad = 1.3089969f;
    p->z = z;
    p->roll = roll;
    p->pitch = roll;
    p->yaw = yaw;
}

static void test_params_validation(void)
{
    smc_inner_params_t p;
    smc_inner_t c;
    paper_params(&p);
    check(smc_inner_init(&c, &p) == SMC_OK, "init accepts the paper parameters");
    p.vehicle.jx_kgm2 = 0.0f;
    check(smc_inner_set_params(&c, &p) == SMC_ERR_PARAMS, "set_params refuses J = 0");
    check(c.params.vehicle.jx_kgm2 > 0.1f, "a refused set_params keeps the old parameters");
    paper_params(&p);
    p.roll.k3 = -1.0f;
    check(smc_inner_set_params(&c, &p) == SMC_ERR_PARAMS, "set_params refuses a negative gain");
    paper_params(&p);
    p.yaw.integral_form = 7;
    check(smc_inner_set_params(&c, &p) == SMC_ERR_PARAMS, "set_params refuses an unknown form");
    paper_params(&p);
    p.limits.envelope_tilt_rad = 1.6f;
    check(smc_inner_set_params(&c, &p) == SMC_ERR_PARAMS, "set_params refuses envelope ≥ π/2");
    paper_params(&p);
    p.z.k1 = NAN;
    check(smc_inner_init(&c, &p) == SMC_ERR_PARAMS, "init refuses a NaN gain");
}

static void test_reset_to_torque(void)
{
    /* Switching in from another controller: for every set of axes handed over, the first
     * update gives those axes the other controller's torque, from any prior memory. */
    smc_inner_params_t p;
    smc_inner_t c;
    const float euler[3] = {0.1f, -0.05f, 2.0f};
    const float rates[3] = {0.2f, -0.1f, 0.05f};
    const float held[3] = {0.05f, -0.08f, 0.02f};
    smc_attitude_ref_t ref = {{0.12f, -0.02f, 2.1f}, {0.0f, 0.0f, 0.1f}, {0.0f, 0.0f, 0.0f}};
    unsigned axes;
    int i, k;
    paper_params(&p);
    for (axes = 1u; axes <= 7u; ++axes) {
        float other[3];
        smc_inner_init(&c, &p);
        for (k = 0; k < 30; ++k) { /* some memory in every channel */
            smc_attitude_update(&c, euler, rates, &ref, 0.004f);
        }
        other[0] = c.roll.varpi;
        other[1] = c.pitch.varpi;
        other[2] = c.yaw.varpi;
        check(smc_attitude_reset_to_torque(&c, euler, rates, &ref, held, axes) == SMC_OK,
              "reset_to_torque accepts valid input");
        check(((axes & SMC_AXIS_ROLL) || fabsf(c.roll.varpi - other[0]) <= 0.0f) &&
                  ((axes & SMC_AXIS_PITCH) || fabsf(c.pitch.varpi - other[1]) <= 0.0f) &&
                  ((axes & SMC_AXIS_YAW) || fabsf(c.yaw.varpi - other[2]) <= 0.0f),
              "reset_to_torque leaves the axes not asked for alone");
        check(smc_attitude_update(&c, euler, rates, &ref, 0.004f) == SMC_OK, "update after it");
        for (i = 0; i < 3; ++i) {
            if (axes & (1u << i)) {
                check(fabsf(c.torque_frd_nm[i] - held[i]) <= 1e-5f,
                      "the first update after reset_to_torque gives the held torque");
            }
        }
    }
    /* A torque beyond ϖ's limit is approached, not reached: ϖ stays within its limit. */
    {
        const float huge[3] = {1e4f, 0.0f, 0.0f};
        smc_attitude_reset_to_torque(&c, euler, rates, &ref, huge, SMC_AXIS_ROLL);
        check(fabsf(c.roll.varpi) <= p.roll.integral_limit, "ϖ stays within its limit");
    }
    {
        const float bad[3] = {NAN, 0.0f, 0.0f};
        c.roll.varpi = 1.0f;
        check(smc_attitude_reset_to_torque(&c, euler, rates, &ref, bad, 7u) ==
                  SMC_REFUSED_NONFINITE,
              "reset_to_torque refuses a NaN torque");
        check(fabsf(c.roll.varpi) <= 0.0f && c.roll.seed_surface_integral == 1,
              "a refused reset_to_torque still resets");
    }
}

static void test_reset_axis(void)
{
    smc_inner_params_t p;
    smc_inner_t c;
    const float euler[3] = {0.3f, -0.2f, 0.5f};
    const float rates[3] = {1.0f, -0.5f, 0.3f};
    smc_attitude_ref_t ref = {{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}};
    float pitch_varpi;
    int k;
    paper_params(&p);
    smc_inner_init(&c, &p);
    for (k = 0; k < 50; ++k) {
        smc_attitude_update(&c, euler, rates, &ref, 0.004f);
    }
    pitch_varpi = c.pitch.varpi;
    smc_attitude_reset_axis(&c, 0);
    check(fabsf(c.roll.varpi) <= 0.0f && c.roll.seed_surface_integral == 1 &&
              fabsf(c.torque_frd_nm[0]) <= 0.0f,
          "reset_axis(0) clears roll's memory and torque");
    check(fabsf(c.pitch.varpi - pitch_varpi) <= 0.0f && fabsf(pitch_varpi) > 0.0f,
          "reset_axis(0) leaves pitch alone");
    smc_attitude_reset_axis(&c, 3); /* ignored */
    check(fabsf(c.yaw.varpi) > 0.0f, "reset_axis ignores an unknown axis");
}

static void test_euler_rates(void)
{
    /* W⁻¹ at φ = 0, θ = 0.5: φ̇ = p + r tan θ, θ̇ = q, ψ̇ = r / cos θ (SPEC §1). */
    const float euler[3] = {0.0f, 0.5f, 1.0f};
    const float rates[3] = {0.1f, 0.2f, 0.3f};
    float out[3];
    smc_euler_rates_from_body_rates(euler, rates, out);
    check(fabsf(out[0] - (0.1f + 0.3f * tanf(0.5f))) < 1e-6f, "φ̇ = p + r tan θ at φ = 0");
    check(fabsf(out[1] - 0.2f) < 1e-6f, "θ̇ = q at φ = 0");
    check(fabsf(out[2] - 0.3f / cosf(0.5f)) < 1e-6f, "ψ̇ = r / cos θ at φ = 0");
}

int main(int argc, char **argv)
{
    char dir[1024];
    clock_t start = clock();
    if (argc > 1) {
        snprintf(dir, sizeof dir, "%s", argv[1]);
    } else {
        /* The vectors next to this source file, wherever it was compiled from. */
        const char *src = __FILE__;
        const char *slash = strrchr(src, '/');
        if (slash == NULL) {
            snprintf(dir, sizeof dir, "vectors");
        } else {
            snprintf(dir, sizeof dir, "%.*s/vectors", (int)(slash - src), src);
        }
    }
    run_vectors(dir);
    test_params_validation();
    test_reset_to_torque();
    test_reset_axis();
    test_euler_rates();
    printf("%s: %d failure(s), %.0f ms\n", failures ? "FAILED" : "OK", failures,
           1000.0 * (double)(clock() - start) / CLOCKS_PER_SEC);
    return failures ? 1 : 0;
}
