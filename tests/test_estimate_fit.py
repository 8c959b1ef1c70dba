"""`smc-offboard fit-estimate`: the settling error fitted back from logs (smc_offboard.sim.
estimate_fit), and the dataflash rows it reads (smc_offboard.dataflash)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from smc_offboard.cli import main
from smc_offboard.dataflash import GUIDED_NOGPS, DataflashError, record_of, rows_of
from smc_offboard.sim.estimate_fit import EstimateRecord, explained, fit_settling, model_vector
from smc_offboard.sim.scenario import NoiseParams
from smc_offboard.sim.sensors import settling_error
from smc_offboard.trajectory import paper_square

TRUE = dataclasses.replace(
    NoiseParams(position_m=0.0, velocity_mps=0.0, angle_rad=0.0, rate_radps=0.0),
    velocity_offset_frd_mps=(-0.02, 0.025),
    offset_tau_s=2.5,
    offset_from_acceleration_s=(0.02, -0.015),
    offset_from_velocity_per_s=(0.0, -0.012),
    position_lag_s=0.02,
    drift_tau_s=1.0,
)


def _flight(noise: NoiseParams, dt: float = 0.002, every: int = 50) -> EstimateRecord:
    """The paper square with `noise`'s settling error, stepped at `dt`, logged every `every`
    steps (10 Hz, as XKF1); 3 s on the ground first."""
    square = paper_square()
    t = np.arange(-3.0, square.duration_s, dt)
    ref = square.sample(np.maximum(t, 0.0))
    vel = np.where(t[:, None] >= 0.0, ref.vel_ned[:, :2], 0.0)
    error = settling_error(noise)
    assert error is not None
    rows = np.array(
        [
            error.add([0.0] * 12, k * dt, yaw, (vx, vy, 0.0))
            for k, (yaw, (vx, vy)) in enumerate(zip(ref.yaw, vel))
        ]
    )
    pick = slice(0, None, every)
    return EstimateRecord(
        t_s=t[pick],
        yaw_rad=ref.yaw[pick],
        vel_ned=vel[pick],
        pos_error_m=rows[pick][:, 0:2],
        vel_error_mps=rows[pick][:, 3:5],
        heading_error_rad=np.full(len(t[pick]), 0.01),
        mission_s=square.duration_s,
    )


def test_the_fit_recovers_the_settling_error_that_made_the_errors() -> None:
    fit = fit_settling([_flight(TRUE)])
    assert fit.velocity_offset_frd_mps == pytest.approx(TRUE.velocity_offset_frd_mps, rel=0.05)
    assert fit.offset_tau_s == pytest.approx(TRUE.offset_tau_s, rel=0.05)
    assert fit.offset_from_acceleration_s == pytest.approx(TRUE.offset_from_acceleration_s, rel=0.1)
    assert fit.offset_from_velocity_per_s[1] == pytest.approx(-0.012, rel=0.1)
    assert fit.position_lag_s == pytest.approx(TRUE.position_lag_s, rel=0.1)
    assert fit.drift_tau_s == pytest.approx(TRUE.drift_tau_s, rel=0.05)
    assert fit.explained > 0.99
    assert fit.heading_offset_rad == pytest.approx(0.01)


def test_a_heading_fixed_offset_alone_is_not_a_motion_term() -> None:
    """Without the motion's push the fit finds none (the terms are not traded for each other)."""
    still = dataclasses.replace(
        TRUE,
        offset_from_acceleration_s=(0.0, 0.0),
        offset_from_velocity_per_s=(0.0, 0.0),
        position_lag_s=0.0,
    )
    fit = fit_settling([_flight(still)])
    assert fit.velocity_offset_frd_mps == pytest.approx(still.velocity_offset_frd_mps, rel=0.05)
    assert np.abs(fit.offset_from_acceleration_s).max() < 2e-3
    assert abs(fit.offset_from_velocity_per_s[1]) < 1e-3
    assert abs(fit.position_lag_s) < 2e-3


def _message(kind: str, t_s: float, **fields: float) -> SimpleNamespace:
    return SimpleNamespace(get_type=lambda: kind, TimeUS=round(t_s * 1e6), **fields)


def _log(modes: list[tuple[float, int]]) -> list[SimpleNamespace]:
    out = [_message("MODE", t, Mode=mode) for t, mode in modes]
    for k in range(900):
        t = 5.0 + 0.1 * k
        out += [
            _message(
                "XKF1", t, C=0, PN=0.01 * t + 0.002, PE=0.0, VN=0.01 + 0.001, VE=0.0, Yaw=359.0
            ),
            _message("XKF1", t, C=1, PN=9.0, PE=9.0, VN=9.0, VE=9.0, Yaw=0.0),
            _message("SIM2", t, PN=0.01 * t, PE=0.0, VN=0.01, VE=0.0),
            _message("SIM", t, Yaw=1.0),
        ]
    return out


def test_a_log_becomes_the_missions_errors_from_core_zero() -> None:
    record = record_of(rows_of(_log([(5.0, 0), (10.0, GUIDED_NOGPS), (70.0, 9)])), "x.BIN")
    assert record.mission_s == pytest.approx(60.0)
    assert record.t_s[0] == pytest.approx(-3.0)
    assert record.t_s[-1] == pytest.approx(60.0)
    assert record.pos_error_m[:, 0] == pytest.approx(0.002)
    assert record.vel_error_mps[:, 0] == pytest.approx(0.001)
    assert record.heading_error_rad == pytest.approx(math.radians(-2.0))  # 359° against 1°


def test_a_log_without_what_the_fit_needs_is_refused_by_name() -> None:
    with pytest.raises(DataflashError, match="never entered GUIDED_NOGPS"):
        record_of(rows_of(_log([(5.0, 0)])), "x.BIN")
    rows = rows_of(_log([(10.0, GUIDED_NOGPS)]))
    rows["SIM2"] = rows["SIM2"][:0]
    with pytest.raises(DataflashError, match=r"x\.BIN: no SIM2"):
        record_of(rows, "x.BIN")


def test_fit_estimate_names_a_bad_log_and_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    junk = tmp_path / "junk.BIN"
    junk.write_bytes(bytes(range(256)) * 8)
    assert main(["fit-estimate", str(junk)]) == 2
    err = capsys.readouterr().err
    assert f"{junk}: no MODE messages" in err and "unreadable bytes" in err
    assert main(["fit-estimate", str(tmp_path / "missing.BIN")]) == 2


def test_a_scenarios_keys_explain_the_errors_they_made_and_not_others() -> None:
    """`fit-estimate --against`: the model that made the errors explains them; the bundled
    ArduCopter scenario's, another model's, explains less; the along-velocity push is refused."""
    record = _flight(TRUE)
    share, left = explained(record, model_vector(TRUE))
    assert share > 0.999 and max(left) < 5e-4  # the 10 Hz log against 500 Hz steps
    other = dataclasses.replace(TRUE, velocity_offset_frd_mps=(0.02, -0.025))
    assert explained(record, model_vector(other))[0] < 0.5
    with pytest.raises(ValueError, match="along the velocity"):
        model_vector(dataclasses.replace(TRUE, offset_from_velocity_per_s=(0.01, 0.0)))
