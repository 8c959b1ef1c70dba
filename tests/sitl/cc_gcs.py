"""A ground station beside `fly` for ArduCopter's custom controller, as a user runs one (a
MAVProxy `rc 6 2000`): MAVLink system 255 (ArduCopter's GCS id, MAV_GCS_SYSID, formerly
SYSID_MYGCS: RC overrides from any other id are ignored, and `fly` is 245) on a second SITL
serial port. It sends RC_CHANNELS_OVERRIDE with channel 6 (RC6_OPTION 109, the custom
controller's switch) at 10 Hz — high once the vehicle is airborne, if asked, until it disarms —
and records the motor outputs (SERVO_OUTPUT_RAW, requested on its own link) and the
STATUSTEXTs. Chattering from the outputs is SPEC §7's: the largest peak-to-peak over the
rotors of the commanded rotor force minus its 0.5 s centred moving average, over the square.

Alone (after SITL is up, with `--serial1 udpclient:127.0.0.1:14551`, before `fly`):

    python tests/sitl/cc_gcs.py --connect udpin:127.0.0.1:14551 --on-height 1.0 \
        --out gcs.json [--fly-report fly.json]

runs until Ctrl-C (or the disarm after a flight) and writes the record; with the report `fly
--json` wrote, it prints the chattering over that flight's square.
"""

from __future__ import annotations

import argparse
import json
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pymavlink import mavutil

from smc_offboard.config import load
from smc_offboard.control.gains import ControllerParams
from smc_offboard.sim.metrics import chattering_p2p

GCS_SYSID, GCS_COMPID = 255, 190  # MAV_GCS_SYSID's default; MAV_COMP_ID_MISSIONPLANNER
SWITCH_CHANNEL = 6  # RC6_OPTION 109
OVERRIDE_HZ = 10.0
SERVO_HZ = 200.0  # SERVO_OUTPUT_RAW on this link
POSITION_HZ = 10.0
METRICS_START_S = 5.0  # as `fly`/`demo`: the square's first 5 s (its hover) are not counted
# ArduPilot SITL's default copter frame (SIM_Frame.cpp: 3 kg, hoverThrOut 0.39, 4 motors):
# one motor's full thrust m g / 4 / 0.39.
SITL_QUAD_ROTOR_MAX_N = 3.0 * 9.80665 / 4 / 0.39
MOTOR_PARAMS = ("MOT_PWM_MIN", "MOT_PWM_MAX", "MOT_SPIN_MIN", "MOT_SPIN_MAX", "MOT_THST_EXPO")


@dataclass
class GcsRecord:
    """What the ground station saw."""

    servo_us: list[tuple[int, int, int, int, int]] = field(default_factory=list)
    texts: list[tuple[float, str]] = field(default_factory=list)  # (local monotonic s, text)
    params: dict[str, float] = field(default_factory=dict)
    switched_on_ms: int | None = None  # the vehicle's time_boot_ms when channel 6 went high
    armed_ms: int | None = None
    disarmed_ms: int | None = None

    def as_dict(self) -> dict:
        """JSON-ready."""
        return dict(self.__dict__)


class CustomControlGcs:
    """The ground station, in a thread: `with CustomControlGcs(url, on_height_m=1.0) as gcs:`
    around the flight; `on_height_m=None` leaves channel 6 low throughout (the main controller
    flies), with the same traffic."""

    def __init__(self, url: str, on_height_m: float | None = 1.0, servo_hz: float = SERVO_HZ):
        self.url, self.on_height_m, self.servo_hz = url, on_height_m, servo_hz
        self.record = GcsRecord()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._error: BaseException | None = None
        self._link = None

    def __enter__(self) -> CustomControlGcs:
        self._link = mavutil.mavlink_connection(
            self.url, source_system=GCS_SYSID, source_component=GCS_COMPID
        )
        self._thread = threading.Thread(target=self._run, name="cc-gcs", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def stop(self) -> None:
        """End the thread and close the link; re-raises what failed in it."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(10.0)
        if self._link is not None:
            self._link.close()
            self._link = None
        if self._error is not None:
            raise RuntimeError(f"ground station failed: {self._error!r}") from self._error

    def wait_disarmed(self, timeout_s: float) -> bool:
        """After a flight: until the ground station has seen the disarm."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not self._stop.is_set():
            if self.record.disarmed_ms is not None:
                return True
            time.sleep(0.1)
        return self.record.disarmed_ms is not None

    def texts(self) -> list[str]:
        """The STATUSTEXTs so far."""
        return [text for _, text in self.record.texts]

    # the thread

    def _run(self) -> None:
        try:
            self._loop()
        except BaseException as exc:  # reported by stop()
            self._error = exc

    def _loop(self) -> None:
        link, rec = self._link, self.record
        vehicle = None
        while vehicle is None and not self._stop.is_set():
            msg = link.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
            if msg is not None and msg.type != mavutil.mavlink.MAV_TYPE_GCS:
                vehicle = msg.get_srcSystem()
        if vehicle is None:
            return
        link.target_system, link.target_component = vehicle, 1
        for msg_id, hz in (
            (mavutil.mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW, self.servo_hz),
            (mavutil.mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED, POSITION_HZ),
        ):
            link.mav.command_long_send(
                vehicle,
                1,
                mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL,
                0,
                msg_id,
                1e6 / hz,
                0,
                0,
                0,
                0,
                0,
            )
        for name in MOTOR_PARAMS:
            link.mav.param_request_read_send(vehicle, 1, name.encode(), -1)
        armed = False
        ground_z = None
        switch_high = False
        last_ms = 0
        next_override = next_heartbeat = 0.0
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_heartbeat:
                link.mav.heartbeat_send(
                    mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0
                )
                next_heartbeat = now + 1.0
            if now >= next_override:
                channels = [65535] * 18  # UINT16_MAX: leave the channel alone
                channels[SWITCH_CHANNEL - 1] = 2000 if switch_high else 1000
                link.mav.rc_channels_override_send(vehicle, 1, *channels)
                next_override = now + 1.0 / OVERRIDE_HZ
            msg = link.recv_match(blocking=True, timeout=0.01)
            if msg is None or msg.get_srcSystem() != vehicle:
                continue
            kind = msg.get_type()
            if kind == "SERVO_OUTPUT_RAW":
                rec.servo_us.append(
                    (msg.time_usec, msg.servo1_raw, msg.servo2_raw, msg.servo3_raw, msg.servo4_raw)
                )
            elif kind == "LOCAL_POSITION_NED":
                last_ms = msg.time_boot_ms
                if armed and ground_z is None:
                    ground_z = msg.z
                if (
                    not switch_high
                    and armed
                    and self.on_height_m is not None
                    and ground_z is not None
                    and ground_z - msg.z >= self.on_height_m
                ):
                    switch_high = True
                    rec.switched_on_ms = msg.time_boot_ms
                    next_override = 0.0
            elif kind == "HEARTBEAT" and msg.type != mavutil.mavlink.MAV_TYPE_GCS:
                is_armed = bool(msg.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
                if is_armed and not armed:
                    rec.armed_ms = last_ms
                if armed and not is_armed:
                    rec.disarmed_ms = last_ms
                    switch_high = False
                    next_override = 0.0
                armed = is_armed
            elif kind == "STATUSTEXT":
                rec.texts.append((now, msg.text))
            elif kind == "PARAM_VALUE" and msg.param_id in MOTOR_PARAMS:
                rec.params[msg.param_id] = float(msg.param_value)


def cc3_params(gains_file: str | Path) -> dict[str, float]:
    """The backend's CC3_ gains for the φ, θ, ψ channels of a gains YAML (configs/gains/)."""
    params = load(ControllerParams, gains_file)
    out: dict[str, float] = {}
    for prefix, gains in (("RLL", params.gains.roll), ("PIT", params.gains.pitch),
                          ("YAW", params.gains.yaw)):  # fmt: skip
        out |= {
            f"CC3_{prefix}_KP": gains.kp,
            f"CC3_{prefix}_K1": gains.k1,
            f"CC3_{prefix}_K2": gains.k2,
            f"CC3_{prefix}_K3": gains.k3,
            f"CC3_{prefix}_K4": gains.k4,
            f"CC3_{prefix}_FORM": 0.0 if gains.integral_form == "leak" else 1.0,
            f"CC3_{prefix}_ILIM": gains.integral_limit,
            f"CC3_{prefix}_KI": gains.ki,
            f"CC3_{prefix}_SILIM": gains.surface_integral_limit,
        }
    return out


def rotor_forces_n(
    servo_us: np.ndarray, params: dict[str, float], rotor_max_n: float = SITL_QUAD_ROTOR_MAX_N
) -> np.ndarray:
    """The rotor forces the PWM outputs command (N): AP_Motors' actuator mapping undone (PWM
    range, spin min/max, the thrust curve MOT_THST_EXPO), times a motor's full thrust.
    ArduPilot's voltage and air-density compensation is left out (SITL's battery is full)."""
    pwm_min = params.get("MOT_PWM_MIN") or 1000.0
    pwm_max = params.get("MOT_PWM_MAX") or 2000.0
    spin_min = params.get("MOT_SPIN_MIN", 0.15)
    spin_max = params.get("MOT_SPIN_MAX", 0.95)
    expo = params.get("MOT_THST_EXPO", 0.65)
    actuator = (servo_us - pwm_min) / (pwm_max - pwm_min)
    command = np.clip((actuator - spin_min) / (spin_max - spin_min), 0.0, 1.0)
    return rotor_max_n * ((1.0 - expo) * command + expo * command**2)


def chattering(record: GcsRecord, trajectory_window_ms: tuple[int, int] | None) -> dict:
    """SPEC §7 chattering over the square of a flight (`fly`'s report gives the trajectory's
    window, in the vehicle's time_boot_ms; the square is that window less its 5 s hovers at
    either end, as `demo` measures it), from SERVO_OUTPUT_RAW: in N (SITL's default quad), as a
    fraction of a motor's full thrust, and in PWM µs; with the sample rate that was had."""
    out: dict = {
        "chattering_p2p_n": None,
        "chattering_p2p_thrust": None,
        "chattering_p2p_pwm_us": None,
        "servo_hz": None,
    }
    if not record.servo_us or trajectory_window_ms is None:
        return out
    data = np.asarray(record.servo_us, dtype=float)
    t_s = data[:, 0] / 1e6
    order = np.argsort(t_s, kind="stable")
    t_s, pwm = t_s[order], data[order, 1:5]
    keep = np.concatenate([[True], np.diff(t_s) > 0])  # duplicates (two links' copies) dropped
    t_s, pwm = t_s[keep], pwm[keep]
    lo, hi = (ms / 1000.0 for ms in trajectory_window_ms)
    inside = (t_s >= lo) & (t_s <= hi)
    if inside.sum() < 10:
        return out
    t_s, pwm = t_s[inside], pwm[inside]
    window = (lo + METRICS_START_S, hi - METRICS_START_S)
    forces = rotor_forces_n(pwm, record.params)
    out["chattering_p2p_n"] = chattering_p2p(t_s, forces, window, 0.5)
    out["chattering_p2p_thrust"] = out["chattering_p2p_n"] / SITL_QUAD_ROTOR_MAX_N
    out["chattering_p2p_pwm_us"] = chattering_p2p(t_s, pwm, window, 0.5)
    out["servo_hz"] = (len(t_s) - 1) / (t_s[-1] - t_s[0])
    gaps = np.diff(t_s)
    out["servo_longest_gap_ms"] = float(gaps.max() * 1e3)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--connect", required=True, help="e.g. udpin:127.0.0.1:14551")
    parser.add_argument(
        "--on-height",
        type=float,
        default=None,
        help="switch the custom controller on at this height (m); default off",
    )
    parser.add_argument("--out", type=Path, required=True, help="the record, JSON")
    parser.add_argument("--fly-report", type=Path, help="`fly --json` report: print chattering")
    args = parser.parse_args()
    gcs = CustomControlGcs(args.connect, args.on_height)
    with gcs:
        try:
            while gcs.record.armed_ms is None or gcs.record.disarmed_ms is None:
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
    args.out.write_text(json.dumps(gcs.record.as_dict()) + "\n")
    if args.fly_report is not None:
        deadline = time.monotonic() + 30.0  # `fly` writes its report after the disarm
        while not args.fly_report.exists() and time.monotonic() < deadline:
            time.sleep(0.5)
        report = json.loads(args.fly_report.read_text())
        window = report.get("trajectory_window_ms")
        print(json.dumps(chattering(gcs.record, tuple(window) if window else None), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
