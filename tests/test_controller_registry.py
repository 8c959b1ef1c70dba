"""The controller registry: a controller registered at run time flies in-process (`simulate`,
`simulate_batch`) and over the mock (`fly`, lockstep) without editing the package; the
built-ins satisfy the loop Protocols; a controller name no one registered is a clear error."""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

import numpy as np
import pytest

from smc_offboard import controllers
from smc_offboard.config import ConfigError, default_scenario_path, load
from smc_offboard.control.cascade import OffboardController, OnboardController
from smc_offboard.control.loops import InnerLoop, OuterLoop
from smc_offboard.control.pid_attitude import PidAttitudeController, PidAttitudeGains
from smc_offboard.control.pid_position import PidPositionController
from smc_offboard.control.se3 import Se3AttitudeController, Se3PositionController
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.control.thrust import normalized_thrust
from smc_offboard.controllers import ControllerGains, ControllerSpec
from smc_offboard.offboard.config import FlyConfig
from smc_offboard.offboard.report import ExitCode
from smc_offboard.params import param
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import ExitStatus, simulate, simulate_batch
from smc_offboard.trajectory import TrajectoryParams
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import Mask, Num, any_true, asin, atan2, clip, cos, isfinite, sin, sqrt


@dataclass(frozen=True)
class PdGains:
    """A plain PD position loop over PX4's attitude loop."""

    kp: float = param(4.0, "1/s^2", "position gain", lo=0.0)
    kd: float = param(3.5, "1/s", "velocity gain", lo=0.0)
    attitude: PidAttitudeGains = param(PidAttitudeGains(), "", "the inner loop's gains")


class PdPosition:
    """a* = a_ref + kp (p_ref − p) + kd (v_ref − v); the rotors' force along −(a* − g e3)."""

    def __init__(self, gains: PdGains, vehicle: VehicleParams) -> None:
        self.gains = gains
        self.mass, self.g = vehicle.mass_kg, vehicle.gravity_mps2
        self.thrust_max_n = vehicle.thrust_max_n
        self.setpoint = AttitudeReference((0.0, 0.0, 0.0))
        self._thrust_n: Num = -vehicle.weight_n
        self.steps = 0  # proof that it is this loop that flew

    @property
    def thrust_n(self) -> Num:
        return self._thrust_n

    @property
    def surfaces(self) -> tuple[float, float, float]:
        return (0.0, 0.0, 0.0)

    def thrust_norm(self, thrust_max_n: float | None = None) -> Num:
        return normalized_thrust(self._thrust_n, thrust_max_n or self.thrust_max_n)

    def update(self, state: VehicleState, ref: PositionReference, dt: float) -> Mask:
        ok = state.is_finite() & isfinite(dt)
        if not any_true(ok):
            return ok
        kp, kd = self.gains.kp, self.gains.kd
        acc = [
            ref.acc_ned[i]
            + kp * (ref.pos_ned[i] - state.pos_ned[i])
            + kd * (ref.vel_ned[i] - state.vel_ned[i])
            for i in range(3)
        ]
        fx, fy, fz = acc[0], acc[1], acc[2] - self.g
        norm = sqrt(fx * fx + fy * fy + fz * fz)
        bx, by, bz = -fx / norm, -fy / norm, -fz / norm
        cy, sy = cos(ref.yaw), sin(ref.yaw)
        hx, hy = cy * bx + sy * by, -sy * bx + cy * by
        self.setpoint = AttitudeReference((asin(clip(-hy, -1.0, 1.0)), atan2(hx, bz), ref.yaw))
        self._thrust_n = -clip(self.mass * norm, 0.0, self.thrust_max_n)
        self.steps += 1
        return ok

    def reset(self, state: VehicleState) -> None:
        self.setpoint = AttitudeReference(state.euler)
        self._thrust_n = -self.mass * self.g


BUILT: list[PdPosition] = []


def _outer(gains: PdGains, vehicle: VehicleParams) -> PdPosition:
    loop = PdPosition(gains, vehicle)
    BUILT.append(loop)
    return loop


@pytest.fixture
def pd():
    """The PD controller, registered for one test and unregistered after it, come what may."""
    BUILT.clear()
    spec = controllers.register(
        ControllerSpec(
            "pd",
            PdGains,
            _outer,
            lambda gains, vehicle: PidAttitudeController(gains.attitude, vehicle),
        )
    )
    try:
        yield spec
    finally:
        controllers.unregister("pd")
        BUILT.clear()


def _scenario(gains: PdGains | None = None, **changes) -> Scenario:
    base = load(Scenario, default_scenario_path())
    extra = {"gains": ControllerGains({"pd": gains})} if gains is not None else {}
    return dataclasses.replace(base, controller_type="pd", duration_s=12.0, **extra, **changes)


def test_registered_controller_flies_in_process(pd) -> None:
    stiff = simulate(_scenario())
    assert stiff.exit_status is ExitStatus.COMPLETED, stiff.reason
    # The paper square's first side (5 s hover, then 4 m in 10 s): it tracks within 5 cm.
    assert stiff.metrics.mean_position_error_m < 0.05
    assert BUILT and BUILT[-1].steps == 1200  # 12 s at the outer 100 Hz: this loop flew
    soft = simulate(_scenario(PdGains(kp=1.0, kd=2.0)))
    assert soft.exit_status is ExitStatus.COMPLETED, soft.reason
    # Its own gains, read from `gains: {pd: …}`, are what flew: softer tracks worse.
    assert soft.metrics.mean_position_error_m > 2.0 * stiff.metrics.mean_position_error_m


def test_registered_controller_flies_a_batch_member_for_member(pd) -> None:
    members = [_scenario(PdGains(kp=kp)) for kp in (4.0, 2.0)]
    batch = simulate_batch(members, duration_s=6.0)
    for scenario, result in zip(members, batch):
        alone = simulate(scenario, duration_s=6.0)
        assert result.exit_status is alone.exit_status is ExitStatus.COMPLETED
        assert result.metrics.as_dict() == alone.metrics.as_dict()
    assert batch[0].metrics.as_dict() != batch[1].metrics.as_dict()


def test_registered_controller_gains_load_from_yaml(pd, tmp_path) -> None:
    path = tmp_path / "pd.yaml"
    path.write_text(
        "controller_type: pd\ngains:\n  pd: {kp: 2.5, attitude: {attitude_p: [5.0, 5.0, 2.0]}}\n",
        encoding="utf-8",
    )
    scenario = load(Scenario, path)
    gains = pd.gains_of(scenario)
    assert (gains.kp, gains.kd, gains.attitude.attitude_p) == (2.5, 3.5, (5.0, 5.0, 2.0))
    path.write_text("gains:\n  pd: {kq: 1.0}\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"gains\.pd\.kq: unknown key"):
        load(Scenario, path)
    path.write_text("gains:\n  pid: {}\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"gains\.pid: not a registered controller"):
        load(Scenario, path)


def test_registered_controller_flies_over_the_mock(pd, flying) -> None:
    from flight_helpers import SHORT

    config = dataclasses.replace(SHORT, controller_type="pd")
    # Long enough for the errors' window (after the trajectory's first 5 s).
    hover = TrajectoryParams(kind="hover", hover_s=8.0).build()
    # The mock's onboard loop is the controller's own inner loop (`sitl-mock --onboard pd`).
    report, ap = flying(config=config, trajectory=hover, mock={"onboard": "pd"})
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert report.controller == "pd"
    assert BUILT and BUILT[-1].steps > 300  # its loop answered the mission's frames
    assert report.mean_position_error_m is not None and report.mean_position_error_m < 0.1
    assert report.switching_share is None  # no sliding-mode law to measure
    assert isinstance(ap.vehicle.onboard, PidAttitudeController)
    assert not ap.armed and ap.vehicle.landed


def test_registered_controller_is_a_choice_everywhere(pd) -> None:
    from smc_offboard.cli import build_parser

    args = build_parser().parse_args(["simulate", "--controller", "pd"])
    assert args.controller == "pd"
    assert "pd" in controllers.onboard_loops()
    assert dataclasses.replace(FlyConfig(), controller_type="pd").controller_type == "pd"


def test_registry_refuses_a_taken_or_reserved_name(pd) -> None:
    with pytest.raises(ValueError, match="already registered"):
        controllers.register(pd)
    with pytest.raises(ValueError, match="not one of"):
        controllers.register(dataclasses.replace(pd, name="autopilot"))


def test_unknown_controller_in_yaml_is_a_clear_error(tmp_path) -> None:
    path = tmp_path / "scenario.yaml"
    path.write_text("controller_type: pd\n", encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load(Scenario, path)
    names = ", ".join(controllers.controller_names())
    assert str(info.value) == f"{path}: controller_type: 'pd' is not one of {names}"
    fly = tmp_path / "fly.yaml"
    fly.write_text("controller_type: pd\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"controller_type: 'pd' is not one of .*autopilot"):
        load(FlyConfig, fly)


def test_builtin_loops_satisfy_the_protocols() -> None:
    vehicle = VehicleParams()
    for name, outer, inner in (
        ("smc", OffboardController, OnboardController),
        ("pid", PidPositionController, PidAttitudeController),
        ("se3", Se3PositionController, Se3AttitudeController),
    ):
        spec = controllers.controller(name)
        gains = spec.gains_type()
        assert isinstance(spec.outer(gains, vehicle), outer)
        assert isinstance(spec.outer(gains, vehicle), OuterLoop)
        assert isinstance(spec.inner(gains, vehicle), inner)
        assert isinstance(spec.inner(gains, vehicle), InnerLoop)
    assert controllers.controller_names()[:3] == ("smc", "pid", "se3")


def test_registered_controller_is_tuned_by_its_keys(pd, tmp_path, capsys) -> None:
    from smc_offboard.cli import main
    from smc_offboard.config import bundled_configs_dir

    tuning = tmp_path / "tune.yaml"
    tuning.write_text(
        f"campaign: {bundled_configs_dir() / 'campaigns' / 'tuning.yaml'}\ncontroller: pd\n"
        "members: [0]\nduration_s: 7\nparameters:\n  - {keys: [kp], range: [1.0, 6.0]}\n"
        "optimizer: {popsize: 2, maxiter: 1, seed: 4}\n",
        encoding="utf-8",
    )
    out = tmp_path / "pd.yaml"
    assert main(["tune", "--config", str(tuning), "--out", str(out), "--workers", "1"]) == 0
    gains = controllers.load_gains("pd", out)
    assert 1.0 <= gains.kp <= 6.0 and gains.kd == PdGains().kd
    # The candidates flew as one batch, each its own kp (an array over the batch).
    searched = {float(kp) for loop in BUILT for kp in np.atleast_1d(loop.gains.kp)}
    assert len(searched) >= 4 and gains.kp in searched
    assert all(1.0 <= kp <= 6.0 for kp in searched)
    # It flew: the best candidate's cost is its tracking, not the failure cost (10 m).
    cost = re.search(r"result: cost ([0-9.]+)", out.read_text(encoding="utf-8"))
    assert cost is not None and float(cost[1]) < 1.0
    capsys.readouterr()
