"""Pure-law tests (SPEC §4–5): zero case, signs, saturations, refusal, reset, convergence."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from smc_offboard.control import (
    AltitudeLaw,
    AttitudeLaw,
    AttitudeReference,
    ControllerParams,
    OffboardCascade,
    OffboardController,
    OnboardController,
    PaperCascade,
    PositionLaw,
    PositionReference,
    StaGains,
    SuperTwisting,
    ThrustDelay,
    VehicleState,
    hover_reference,
    reaching_gain,
    reaching_law,
    sign,
)
from smc_offboard.controllers import controller
from smc_offboard.vehicle import VehicleParams

VEHICLE = VehicleParams()
PARAMS = ControllerParams()
GAINS = PARAMS.gains
LIMITS = PARAMS.limits
HOVER_POS = (0.0, 0.0, -2.0)
ZERO = (0.0, 0.0, 0.0)


def level_state(pos=HOVER_POS, vel=ZERO, euler=ZERO, rates=ZERO) -> VehicleState:
    return VehicleState(tuple(pos), tuple(vel), tuple(euler), tuple(rates))


# --- all-zero case -------------------------------------------------------------------------


def test_all_zero_case_gives_hover_in_the_paper_split() -> None:
    # GIVEN the vehicle at rest on its reference WHEN both loops update
    # THEN hover thrust and no torque.
    cascade = PaperCascade(PARAMS, VEHICLE)
    state, ref = level_state(), hover_reference(HOVER_POS)
    assert cascade.update_outer(0.0, state, ref)
    assert cascade.update_inner(0.0, state, ref, 0.004)
    assert cascade.thrust_n == pytest.approx(-VEHICLE.mass_kg * VEHICLE.gravity_mps2, abs=1e-9)
    assert cascade.inner.attitude.torque_nm == (0.0, 0.0, 0.0)
    assert cascade.tilt_setpoint == (0.0, 0.0)
    for force in cascade.forces:
        assert force == pytest.approx(VEHICLE.weight_n / 4.0, abs=1e-9)


def test_all_zero_case_gives_hover_in_the_offboard_split() -> None:
    outer, inner = OffboardController(PARAMS, VEHICLE), OnboardController(PARAMS, VEHICLE)
    state, ref = level_state(), hover_reference(HOVER_POS)
    assert outer.update(state, ref, 0.01)
    assert outer.thrust_n == pytest.approx(-VEHICLE.weight_n, abs=1e-9)
    assert outer.setpoint.euler == (0.0, 0.0, 0.0)
    assert outer.thrust_norm() == pytest.approx(VEHICLE.weight_n / VEHICLE.thrust_max_n)
    assert inner.update(state.euler, state.rates_frd, outer.setpoint, outer.thrust_n, 0.004)
    assert inner.attitude.torque_nm == (0.0, 0.0, 0.0)


# --- sign conventions ----------------------------------------------------------------------


def _tilt_for(target_offset, yaw=0.0) -> tuple[float, float]:
    law = PositionLaw(GAINS, LIMITS, VEHICLE)
    state = level_state(euler=(0.0, 0.0, yaw))
    target = tuple(p + d for p, d in zip(HOVER_POS, target_offset))
    assert law.update(state, hover_reference(target, yaw), -VEHICLE.weight_n, 0.01)
    return law.roll_sp, law.pitch_sp


def test_target_north_gives_nose_down_pitch() -> None:
    roll, pitch = _tilt_for((1.0, 0.0, 0.0))
    assert pitch < 0.0
    assert roll == pytest.approx(0.0, abs=1e-12)


def test_target_east_gives_right_side_down_roll() -> None:
    roll, pitch = _tilt_for((0.0, 1.0, 0.0))
    assert roll > 0.0
    assert pitch == pytest.approx(0.0, abs=1e-12)


def test_target_north_while_facing_east_gives_left_roll() -> None:
    # Facing east, north is to the left: roll left (negative).
    roll, pitch = _tilt_for((1.0, 0.0, 0.0), yaw=math.pi / 2)
    assert roll < 0.0
    assert pitch == pytest.approx(0.0, abs=1e-9)


def test_target_above_gives_more_thrust_and_below_less() -> None:
    up, down = AltitudeLaw(GAINS.z, LIMITS, VEHICLE), AltitudeLaw(GAINS.z, LIMITS, VEHICLE)
    assert up.update(level_state(), hover_reference((0.0, 0.0, -3.0)), 0.004)
    assert down.update(level_state(), hover_reference((0.0, 0.0, -1.0)), 0.004)
    assert up.thrust_n < -VEHICLE.weight_n < down.thrust_n < 0.0


def test_tilted_vehicle_needs_more_thrust_to_hold_altitude() -> None:
    law = AltitudeLaw(GAINS.z, LIMITS, VEHICLE)
    assert law.update(level_state(euler=(0.3, 0.2, 0.0)), hover_reference(HOVER_POS), 0.004)
    expected = -VEHICLE.weight_n / (math.cos(0.3) * math.cos(0.2))
    assert law.thrust_n == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_attitude_error_gives_restoring_torque(axis: int) -> None:
    # GIVEN the vehicle rotated positively on one axis beyond its setpoint
    # THEN the torque on that axis is negative (restoring) and the others are small.
    law = AttitudeLaw(GAINS, LIMITS, VEHICLE)
    euler = [0.0, 0.0, 0.0]
    euler[axis] = 0.1
    assert law.update(tuple(euler), ZERO, AttitudeReference(ZERO), 0.004)
    torque = law.torque_nm
    assert torque[axis] < 0.0
    for other in {0, 1, 2} - {axis}:
        assert abs(torque[other]) < abs(torque[axis])


def test_yaw_error_is_wrapped() -> None:
    # 350° vs 10°: the short way round is −20°, so a positive torque.
    law = AttitudeLaw(GAINS, LIMITS, VEHICLE)
    assert law.update(
        (0.0, 0.0, math.radians(350)), ZERO, AttitudeReference((0.0, 0.0, math.radians(10))), 0.004
    )
    assert law.torque_nm[2] > 0.0
    assert law.surface[2] == pytest.approx(5.0 * math.radians(-20), abs=1e-9)


def test_attitude_law_torque_is_diag_j_times_w() -> None:
    # τ = G_att⁻¹ Θ̈_cmd with G_att⁻¹ = diag(J) W (SPEC §4): check against G_att built as printed
    # in SPEC §4 and inverted numerically.
    law = AttitudeLaw(GAINS, LIMITS, VEHICLE)
    roll, pitch = 0.3, -0.4
    assert law.update((roll, pitch, 0.2), (0.1, -0.2, 0.3), AttitudeReference(ZERO), 0.004)
    jx, jy, jz = VEHICLE.jx, VEHICLE.jy, VEHICLE.jz
    sr, cr, tp, cp = math.sin(roll), math.cos(roll), math.tan(pitch), math.cos(pitch)
    g_att = np.array(
        [
            [1 / jx, sr * tp / jy, cr * tp / jz],
            [0.0, cr / jy, -sr / jz],
            [0.0, sr / (cp * jy), cr / (cp * jz)],
        ]
    )
    acc = g_att @ np.array(law.torque_nm)
    # Reconstruct Θ̈_cmd from the surfaces: Θ̈_cmd = −Kp ė + v, and check G_att τ reproduces it.
    law2 = AttitudeLaw(GAINS, LIMITS, VEHICLE)
    roll_sta, pitch_sta, yaw_sta = (
        SuperTwisting(GAINS.roll),
        SuperTwisting(GAINS.pitch),
        SuperTwisting(GAINS.yaw),
    )
    assert law2.update((roll, pitch, 0.2), (0.1, -0.2, 0.3), AttitudeReference(ZERO), 0.004)
    from smc_offboard.frames import body_rates_to_euler_rates

    rates = body_rates_to_euler_rates(roll, pitch, (0.1, -0.2, 0.3))
    s = law2.surface
    expected = [
        -GAINS.roll.kp * rates[0] + roll_sta.update(s[0], 0.004),
        -GAINS.pitch.kp * rates[1] + pitch_sta.update(s[1], 0.004),
        -GAINS.yaw.kp * rates[2] + yaw_sta.update(s[2], 0.004),
    ]
    np.testing.assert_allclose(acc, expected, rtol=1e-12, atol=1e-12)


# --- saturations -----------------------------------------------------------------------------


def test_tilt_is_clipped_to_the_limit() -> None:
    roll, pitch = _tilt_for((500.0, 500.0, 0.0))
    assert abs(roll) == pytest.approx(LIMITS.tilt_max_rad, abs=1e-12)
    assert abs(pitch) == pytest.approx(LIMITS.tilt_max_rad, abs=1e-12)
    limits = dataclasses.replace(LIMITS, tilt_max_rad=0.1)
    law = PositionLaw(GAINS, limits, VEHICLE)
    assert law.update(level_state(), hover_reference((-50.0, 50.0, -2.0)), -VEHICLE.weight_n, 0.01)
    assert law.roll_sp == pytest.approx(0.1) and law.pitch_sp == pytest.approx(0.1)


def test_thrust_is_clipped_both_ways() -> None:
    up = AltitudeLaw(GAINS.z, LIMITS, VEHICLE)
    assert up.update(level_state(), hover_reference((0.0, 0.0, -500.0)), 0.004)
    assert up.thrust_n == pytest.approx(-VEHICLE.thrust_max_n)
    assert up.saturated
    down = AltitudeLaw(GAINS.z, LIMITS, VEHICLE)
    assert down.update(level_state(), hover_reference((0.0, 0.0, 500.0)), 0.004)
    assert down.thrust_n == pytest.approx(-LIMITS.thrust_min_n)
    assert down.saturated


def test_thrust_hat_below_floor_uses_weight() -> None:
    results = []
    for thrust_hat in (0.0, -0.5, 3.0, -VEHICLE.weight_n):
        law = PositionLaw(GAINS, LIMITS, VEHICLE)
        assert law.update(level_state(), hover_reference((1.0, 1.0, -2.0)), thrust_hat, 0.01)
        results.append((law.roll_sp, law.pitch_sp))
    assert all(r == results[-1] for r in results)


def test_thrust_hat_scales_the_tilt() -> None:
    # Twice the thrust needs about half the tilt for the same acceleration.
    small, large = PositionLaw(GAINS, LIMITS, VEHICLE), PositionLaw(GAINS, LIMITS, VEHICLE)
    ref = hover_reference((0.3, 0.0, -2.0))
    assert small.update(level_state(), ref, -VEHICLE.weight_n, 0.01)
    assert large.update(level_state(), ref, -2.0 * VEHICLE.weight_n, 0.01)
    assert large.pitch_sp == pytest.approx(small.pitch_sp / 2.0, rel=1e-3)


def test_sta_integral_is_clipped() -> None:
    gains = StaGains(1.0, 1.0, 1.0, 100.0, 0.0, integral_form="moreno_osorio", integral_limit=0.5)
    sta = SuperTwisting(gains)
    for _ in range(1000):
        sta.update(1.0, 0.01)
    assert sta.integral == pytest.approx(-0.5)
    sta.reset(10.0)
    assert sta.integral == pytest.approx(0.5)


def test_mixer_output_is_within_rotor_limits_for_extreme_torque() -> None:
    inner = OnboardController(PARAMS, VEHICLE)
    assert inner.update(
        (0.8, -0.7, 3.0), (5.0, -5.0, 5.0), AttitudeReference(ZERO), -VEHICLE.weight_n, 0.004
    )
    assert all(0.0 <= f <= VEHICLE.rotor_force_max_n for f in inner.forces)


# --- reaching laws ---------------------------------------------------------------------------


def test_reaching_gain_is_between_delta0_and_one() -> None:
    gains = GAINS.x
    values = [reaching_gain(s, gains) for s in np.linspace(-10, 10, 2001)]
    assert min(values) >= gains.delta0 - 1e-15 and max(values) <= 1.0
    assert reaching_gain(0.0, gains) == 1.0
    assert reaching_gain(100.0, gains) == pytest.approx(gains.delta0)
    # N(S) decreases with |S|: the switching gain K1/N grows far from the surface.
    assert reaching_gain(0.5, gains) > reaching_gain(1.0, gains) > reaching_gain(2.0, gains)


def test_reaching_law_is_odd_and_zero_at_zero() -> None:
    gains = GAINS.x
    assert reaching_law(0.0, gains) == 0.0
    for s in (1e-6, 0.1, 1.0, 3.0):
        assert reaching_law(s, gains) < 0.0
        assert reaching_law(-s, gains) == pytest.approx(-reaching_law(s, gains))
    # Far from the surface the switching term is K1/δ0.
    assert reaching_law(10.0, gains) == pytest.approx(-gains.k1 / gains.delta0 - gains.k2 * 10)


def test_sign_of_zero_is_zero() -> None:
    assert (sign(-2.0), sign(0.0), sign(3.0)) == (-1.0, 0.0, 1.0)


def test_sta_zero_surface_and_zero_integral_gives_zero() -> None:
    sta = SuperTwisting(GAINS.z)
    assert sta.update(0.0, 0.004) == 0.0
    assert sta.integral == 0.0


def _double_integrator(gains: StaGains, disturbance, duration=40.0, dt=0.004, e0=0.5, substeps=8):
    """ë = u + d(t), u = −Kp ė + v(S): the law at rate 1/dt, the plant integrated finer."""
    sta = SuperTwisting(gains)
    e, de, t = e0, 0.0, 0.0
    surfaces = []
    h = dt / substeps
    for _ in range(round(duration / dt)):
        s = de + gains.kp * e
        surfaces.append(s)
        u = -gains.kp * de + sta.update(s, dt)
        for _ in range(substeps):
            # Exact ZOH step of the double integrator for a disturbance held over h.
            acc = u + disturbance(t + 0.5 * h)
            e += de * h + 0.5 * acc * h * h
            de += acc * h
            t += h
    return np.array(surfaces), sta


@pytest.mark.parametrize("channel", ["z", "roll", "pitch", "yaw"])
def test_sta_reaches_and_stays_on_surface_with_bounded_lipschitz_disturbance(
    channel: str,
) -> None:
    # GIVEN Table II gains of one channel and d(t) = A sin(t) with K4 |d| + |ḋ| < K3
    # (inside the leaky integral's rejection bound) WHEN the closed loop runs THEN |S| < 1e-2
    # from some finite time on.
    gains = getattr(GAINS, channel)
    amplitude = 0.2 * gains.k3 / (gains.k4 + 1.0)
    assert gains.k4 * amplitude + amplitude < gains.k3
    surfaces, _ = _double_integrator(gains, lambda t: amplitude * math.sin(t), duration=40.0)
    outside = np.flatnonzero(np.abs(surfaces) >= 1e-2)
    reached_s = (outside[-1] + 1) * 0.004 if outside.size else 0.0
    # Reached within the first half, then inside the band for the whole second half (≥ 20 s).
    assert reached_s < 20.0, f"{channel}: still leaving |S| < 1e-2 at t = {reached_s:.2f} s"
    assert np.abs(surfaces[int(20.0 / 0.004) :]).max() < 1e-2


def test_moreno_osorio_variant_rejects_a_constant_disturbance_the_leak_cannot() -> None:
    # The leak bounds |ϖ| by K3/K4; a constant disturbance above that leaves S off zero,
    # whereas ϖ̇ = −K3 sign(S) − K4 S integrates it away (SPEC §5's configuration switch).
    d = 1.5
    leak = dataclasses.replace(GAINS.z, integral_form="leak")
    moreno = dataclasses.replace(GAINS.z, integral_form="moreno_osorio")
    s_leak, sta_leak = _double_integrator(leak, lambda t: d, duration=30.0)
    s_moreno, sta_moreno = _double_integrator(moreno, lambda t: d, duration=30.0)
    # Leak: ϖ settles at −K3/K4, the rest is held by K1 √S + K2 S = d − K3/K4.
    residual = d - leak.k3 / leak.k4
    root = (-leak.k1 + math.sqrt(leak.k1**2 + 4.0 * leak.k2 * residual)) / (2.0 * leak.k2)
    assert s_leak[-250:].mean() == pytest.approx(root**2, rel=1e-2)
    assert root**2 > 1e-2
    assert abs(s_moreno[-250:]).max() < 1e-2
    assert sta_moreno.integral == pytest.approx(-d, abs=0.05)
    assert abs(sta_leak.integral) <= leak.k3 / leak.k4 + 1e-9


# --- thrust delay ----------------------------------------------------------------------------


def test_thrust_delay_returns_the_command_of_l_seconds_ago() -> None:
    delay = ThrustDelay(0.006, -39.0)
    history = {}
    for k in range(20):
        t = k * 0.004
        expected_t = max(tt for tt in [*history, -1.0] if tt <= t - 0.006 + 1e-9)
        expected = history.get(expected_t, -39.0)
        assert delay.thrust_hat(t) == expected
        history[t] = -40.0 - k
        delay.push(t, -40.0 - k)


def test_thrust_delay_zero_gives_previous_command() -> None:
    delay = ThrustDelay(0.0, -39.0)
    assert delay.thrust_hat(0.0) == -39.0
    delay.push(0.0, -41.0)
    assert delay.thrust_hat(0.01) == -41.0


# --- invalid input ---------------------------------------------------------------------------

NAN = float("nan")


@pytest.mark.parametrize(
    "state",
    [
        level_state(pos=(NAN, 0.0, -2.0)),
        level_state(vel=(0.0, float("inf"), 0.0)),
        level_state(euler=(0.0, NAN, 0.0)),
        level_state(rates=(0.0, 0.0, NAN)),
    ],
)
def test_non_finite_state_is_refused_and_nothing_changes(state: VehicleState) -> None:
    cascade = PaperCascade(PARAMS, VEHICLE)
    good, ref = level_state(pos=(0.1, 0.1, -1.9)), hover_reference(HOVER_POS)
    assert cascade.update_outer(0.0, good, ref) and cascade.update_inner(0.0, good, ref, 0.004)
    before = (
        cascade.tilt_setpoint,
        cascade.forces,
        cascade.thrust_n,
        cascade.altitude.sta.integral,
        cascade.inner.attitude.roll_sta.integral,
    )
    assert not cascade.update_outer(0.01, state, ref)
    assert not cascade.update_inner(0.01, state, ref, 0.004)
    after = (
        cascade.tilt_setpoint,
        cascade.forces,
        cascade.thrust_n,
        cascade.altitude.sta.integral,
        cascade.inner.attitude.roll_sta.integral,
    )
    assert after == before
    offboard = OffboardController(PARAMS, VEHICLE)
    assert not offboard.update(state, ref, 0.01)


def test_non_finite_reference_and_thrust_hat_are_refused() -> None:
    law = PositionLaw(GAINS, LIMITS, VEHICLE)
    bad_ref = PositionReference((0.0, NAN, -2.0), ZERO, ZERO, 0.0, 0.0, 0.0)
    assert not law.update(level_state(), bad_ref, -VEHICLE.weight_n, 0.01)
    assert not law.update(level_state(), hover_reference(HOVER_POS), NAN, 0.01)
    attitude = AttitudeLaw(GAINS, LIMITS, VEHICLE)
    assert not attitude.update(ZERO, ZERO, AttitudeReference((0.0, NAN, 0.0)), 0.004)
    inner = OnboardController(PARAMS, VEHICLE)
    assert not inner.update(ZERO, ZERO, AttitudeReference(ZERO), NAN, 0.004)
    assert not inner.update(ZERO, ZERO, AttitudeReference(ZERO), 5.0, 0.004)


@pytest.mark.parametrize("euler", [(1.4, 0.0, 0.0), (0.0, -1.4, 0.0), (0.0, math.pi / 2, 0.0)])
def test_out_of_envelope_attitude_is_refused(euler) -> None:
    attitude = AttitudeLaw(GAINS, LIMITS, VEHICLE)
    assert not attitude.update(euler, ZERO, AttitudeReference(ZERO), 0.004)
    altitude = AltitudeLaw(GAINS.z, LIMITS, VEHICLE)
    assert not altitude.update(level_state(euler=euler), hover_reference(HOVER_POS), 0.004)
    assert altitude.sta.integral == 0.0


def test_negative_dt_is_refused() -> None:
    assert not AltitudeLaw(GAINS.z, LIMITS, VEHICLE).update(
        level_state(), hover_reference(HOVER_POS), -0.004
    )
    assert not AttitudeLaw(GAINS, LIMITS, VEHICLE).update(
        ZERO, ZERO, AttitudeReference(ZERO), -0.004
    )


# --- reset -----------------------------------------------------------------------------------


@pytest.mark.parametrize("cls", [PaperCascade, OffboardCascade])
def test_reset_is_bumpless(cls) -> None:
    # GIVEN a controller whose integrals have wound up away from the current state
    cascade = (
        controller("smc").cascade(PARAMS, VEHICLE, "offboard", 0.01)
        if cls is OffboardCascade
        else cls(PARAMS, VEHICLE)
    )
    far = hover_reference((3.0, -2.0, -4.0), 1.0)
    hovering = level_state(euler=(0.05, -0.04, 0.3))
    for k in range(500):
        assert cascade.update_outer(k * 0.004, hovering, far)
        assert cascade.update_inner(k * 0.004, hovering, far, 0.004)
    # WHEN it is reset at the measured state, with the reference at that state
    cascade.reset(hovering)
    here = hover_reference(hovering.pos_ned, hovering.euler[2])
    # THEN the integrals are clear, and the first commands hold the vehicle where it is:
    # hover thrust for its tilt, attitude setpoint = the measured tilt, no torque demand
    # beyond what the measured tilt's error to that setpoint gives (zero).
    hover_thrust = -VEHICLE.weight_n / (math.cos(0.05) * math.cos(-0.04))
    assert cascade.thrust_n == pytest.approx(hover_thrust, abs=1e-9)
    assert cascade.tilt_setpoint == pytest.approx((0.05, -0.04))
    assert cascade.update_inner(2.0, hovering, here, 0.004)
    assert cascade.thrust_n == pytest.approx(hover_thrust, abs=1e-9)
    torque = cascade.inner.attitude.torque_nm
    assert max(abs(t) for t in torque) < 1e-9
