// SPDX-License-Identifier: MIT
// Copyright (c) the smc_offboard authors. Our own code, not ArduPilot's; see onboard/LICENSE.
// Licence: MIT alone. MIT is GPLv3-compatible, so this file may be compiled into ArduPilot; the
// firmware so built is then distributed under ArduPilot's GPLv3 as a whole, no dual licence needed.
//
// AC_CustomControl_SMC — an ArduCopter custom-controller backend (CC_TYPE = 3) that flies roll,
// pitch and yaw with the cascade sliding-mode controller's inner law (the super-twisting φ, θ, ψ
// channels and G_att⁻¹ of onboard/core/smc_inner.h, SPEC §4–5 of smc_offboard).
//
// Each loop (the main loop rate, after ArduCopter's own rate controller): the attitude target,
// its angular velocity (feed-forward) and the AHRS attitude and latest gyro, read as
// AC_CustomControl_PID reads them, go to smc_attitude_update; the torques (N m) become mixer
// inputs through CC3_RLL_NM, CC3_PIT_NM, CC3_YAW_NM (the torque of a mixer input of 1). Throttle
// stays ArduPilot's (the core's Z channel and mixer are not used: AP_Motors mixes).
//
// Bumpless: on switch-in (reset()), and for an axis newly set in CC_AXIS_MASK, the core starts
// from the torque the main controller was commanding (smc_attitude_reset_to_torque); axes outside
// CC_AXIS_MASK are held reset. On the ground (spool state shut down or ground idle), with invalid
// CC3_ parameters, or when the core refuses its input (non-finite, tilt beyond CC3_ENV_DEG), the
// main controller's output goes through for that loop and the next accepted one takes over again.
//
// Installation: onboard/README.md (files, the lines that register CC_TYPE 3, parameters).
#pragma once

#include "AC_CustomControl_config.h"

#ifndef AP_CUSTOMCONTROL_SMC_ENABLED
#define AP_CUSTOMCONTROL_SMC_ENABLED AP_CUSTOMCONTROL_BACKEND_DEFAULT_ENABLED
#endif

#if AP_CUSTOMCONTROL_SMC_ENABLED

#include <AP_Common/AP_Common.h>
#include <AP_Param/AP_Param.h>

#include "AC_CustomControl_Backend.h"
#include "smc_inner.h"

class AC_CustomControl_SMC : public AC_CustomControl_Backend {
public:
    AC_CustomControl_SMC(AC_CustomControl& frontend, AP_AHRS_View*& ahrs, AC_AttitudeControl*& att_control, AP_MotorsMulticopter*& motors, float dt);

    // roll, pitch and yaw mixer inputs for this loop, each in [-1, 1]
    Vector3f update() override;

    // the next update takes every axis over from the main controller's output
    void reset() override;

    // user settable parameters (CC3_*)
    static const struct AP_Param::GroupInfo var_info[];

protected:
    // one super-twisting channel: smc_sta_gains_t
    struct Axis {
        AP_Float kp;     // surface slope Kp, 1/s
        AP_Float k1;     // |S|^1/2 gain
        AP_Float k2;     // linear gain on S, 1/s
        AP_Float k3;     // switching gain of the integral
        AP_Float k4;     // leak (1/s) or Moreno-Osorio (1/s/s) gain
        AP_Int8 form;    // 0 leak, 1 Moreno-Osorio
        AP_Float ilim;   // |integral| limit, rad/s/s
        AP_Float ki;     // integral-surface gain, 1/s/s (0: S = de + Kp e)
        AP_Float silim;  // |Ki * integral of e| limit, rad/s
    };

    AP_Float _jx;         // kg m^2
    AP_Float _jy;
    AP_Float _jz;
    AP_Float _roll_nm;    // N m per unit roll mixer input
    AP_Float _pitch_nm;
    AP_Float _yaw_nm;
    AP_Float _envelope_deg;
    AP_Int8 _ff_enable;   // attitude-target rate feed-forward
    Axis _roll;
    Axis _pitch;
    Axis _yaw;

private:
    // CC3_ parameters into the core; false (and a message once) when they are invalid
    bool load_params();

    // the core's inputs: AHRS attitude and gyro, attitude target and its Euler rates
    void read_inputs(float euler_rad[3], float rates_frd_radps[3], smc_attitude_ref_t &ref) const;

    // CC_AXIS_MASK (the frontend's parameter) as SMC_AXIS_* bits
    uint8_t axis_mask();

    float _dt;
    smc_inner_t _smc;
    bool _initialised;      // smc_inner_init has succeeded
    bool _params_ok;        // the last load_params result (for edge-triggered messages)
    bool _refusing;         // the core refused its input last loop
    uint8_t _active_axes;   // axes the core flew last loop (a new one starts bumpless)
    AP_Param *_axis_mask_param;
    bool _axis_mask_looked_up;
};

#endif  // AP_CUSTOMCONTROL_SMC_ENABLED
