"""The mock from Python: start it in a thread of this process on free loopback ports, connect
anything to the URLs it gives, read its state, stop it cleanly. The pytest plugin
(`sitl_mock.pytest_plugin`) and the examples are built on this.

    from sitl_mock.api import start_mock

    with start_mock("px4", lockstep=True, seed=3) as mock:
        print(mock.udp, mock.tcp, mock.serial)   # udpout:127.0.0.1:…, tcp:127.0.0.1:…, /dev/pts/…
        ...                                       # fly it with anything that speaks MAVLink
        print(mock.autopilot.armed, mock.counters()["lockstep_frames"])

Every link binds 127.0.0.1 on a port the OS picks (port 0), so tests in parallel never collide.
The links, and the URL a client uses for each:

- `udp`: the mock listens (`udpin:127.0.0.1:0`); a client sends to it (`udpout:127.0.0.1:PORT`)
  and must talk first (our client and MAVProxy send heartbeats; a pymavlink script sends one).
  With `udp_client_port=P` the mock sends to 127.0.0.1:P instead, as PX4 SITL sends to 14540,
  and the client listens there (`udpin:127.0.0.1:P`).
- `tcp`: the mock listens for one client at a time, as ArduPilot SITL's 5760
  (`tcp:127.0.0.1:PORT`; MAVSDK: `tcpout://127.0.0.1:PORT`).
- `serial`: a pseudo-terminal pair; the client opens its slave end as it would a flight
  controller's serial port (`/dev/pts/N`; add `,BAUD` for our client and pymavlink, which a pty
  ignores).
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sitl_mock.faults import Fault, FaultPlan, parse_fault
from sitl_mock.flavours import FLAVOURS
from sitl_mock.server import MockOptions, MockServer
from smc_offboard.config import load

LINK_KINDS = ("udp", "tcp", "serial")
STOP_TIMEOUT_S = 10.0


class MockError(RuntimeError):
    """The mock could not start, died, or would not stop."""


@dataclass
class RunningMock:
    """A mock running in a thread, and where to reach it (`urls`: link kind → client URL)."""

    server: MockServer
    thread: threading.Thread
    urls: dict[str, str]
    _error: list[BaseException] = field(default_factory=list)

    @property
    def udp(self) -> str:
        """The UDP link's client URL (pymavlink / our `--connect` form)."""
        return self._url("udp")

    @property
    def tcp(self) -> str:
        """The TCP link's client URL, `tcp:127.0.0.1:PORT`."""
        return self._url("tcp")

    @property
    def serial(self) -> str:
        """The serial device (a pty's slave end) to open, e.g. /dev/pts/3."""
        return self._url("serial")

    @property
    def mavsdk(self) -> str:
        """A MAVSDK connection string: `tcpout://` to the TCP link (MAVSDK connects and the
        mock starts talking), else `udpin://` when the mock sends to `udp_client_port`."""
        if "tcp" in self.urls:
            return "tcpout://" + self.tcp.removeprefix("tcp:")
        if self.udp.startswith("udpin:"):
            return "udpin://" + self.udp.removeprefix("udpin:")
        raise MockError(
            "MAVSDK needs the tcp link, or udp with udp_client_port (it does not talk first)"
        )

    @property
    def autopilot(self):
        """The flight stack (`sitl_mock.autopilot.Autopilot`): mode, armed, events, counters."""
        return self.server.autopilot

    @property
    def alive(self) -> bool:
        """The mock's thread is running."""
        return self.thread.is_alive()

    def counters(self) -> dict[str, int | float]:
        """Every counter: the flight stack's, the links' (signing verdicts too), the server's."""
        return self.server.all_counters()

    def _url(self, kind: str) -> str:
        try:
            return self.urls[kind]
        except KeyError:
            raise MockError(
                f"this mock has no {kind} link (links: {', '.join(self.urls) or 'none'}); "
                f"start it with links=({', '.join(repr(k) for k in LINK_KINDS)})"
            ) from None

    def stop(self, timeout_s: float = STOP_TIMEOUT_S) -> None:
        """Stop the mock and wait for its thread (idempotent). Raises `MockError` if it died
        of an unexpected exception or does not stop within `timeout_s`."""
        self.server.stop()
        self.thread.join(timeout_s)
        if self.thread.is_alive():
            raise MockError(f"the mock did not stop within {timeout_s:g} s")
        if self._error:
            error = self._error[0]
            raise MockError(f"the mock died: {error!r}") from error

    def __enter__(self) -> RunningMock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def _fault_plan(faults: str | Path | FaultPlan | Iterable[Fault | str] | None) -> FaultPlan:
    """A fault mix: a YAML file (as `sitl-mock --faults`), a `FaultPlan`, or timed faults as
    `Fault`s or `KIND[:START[:DURATION[:VALUES]]]` strings."""
    if faults is None:
        return FaultPlan()
    if isinstance(faults, FaultPlan):
        return faults
    if isinstance(faults, (str, Path)):
        return load(FaultPlan, Path(faults))
    return FaultPlan(faults=tuple(f if isinstance(f, Fault) else parse_fault(f) for f in faults))


def _key(key: bytes | str | None) -> bytes | None:
    if key is None or isinstance(key, bytes):
        return key
    try:
        return bytes.fromhex(key)
    except ValueError:
        raise MockError("signing_key: 32 bytes, or 64 hex digits") from None


def start_mock(
    autopilot: str = "px4",
    *,
    lockstep: bool = False,
    seed: int | None = None,
    faults: str | Path | FaultPlan | Iterable[Fault | str] | None = None,
    signing_key: bytes | str | None = None,
    signing_allow_unsigned: bool = False,
    onboard: str = "smc",
    links: Sequence[str] = LINK_KINDS,
    udp_client_port: int | None = None,
    speed: float = 1.0,
    estimator_ready_s: float = 2.0,
    config: str | Path | None = None,
    gains: str | Path | None = None,
    truth_log: str | Path | None = None,
    **options: Any,
) -> RunningMock:
    """Start a mock in a daemon thread; stop it with `stop()` or a `with` block.

    `autopilot` px4 or ardupilot; `lockstep` (SPEC-deterministic pacing by the client's
    setpoints, as `sitl-mock --lockstep`); `seed` the scenario's noise seed (and the link
    draws'); `faults` a fault mix (`_fault_plan`); `signing_key` MAVLink 2 signing (32 bytes or
    64 hex digits); `onboard` the attitude loop (smc or pid); `links` any of udp, tcp, serial;
    `config`/`gains` a scenario and a gains YAML; any other `MockOptions` field by name.
    """
    if autopilot not in FLAVOURS:
        raise MockError(f"autopilot must be one of {', '.join(FLAVOURS)}, got {autopilot!r}")
    unknown = [kind for kind in links if kind not in LINK_KINDS]
    if unknown or not links:
        raise MockError(f"links: any of {', '.join(LINK_KINDS)} (got {list(links)})")
    urls = {
        "udp": "udpin:127.0.0.1:0"
        if udp_client_port is None
        else f"udpout:127.0.0.1:{int(udp_client_port)}",
        "tcp": "tcpin:127.0.0.1:0",
        "serial": "pty",
    }
    kinds = list(dict.fromkeys(links))
    plan = _fault_plan(faults)
    try:
        mock_options = MockOptions(
            autopilot=autopilot,
            out=urls[kinds[0]],
            serve=tuple(urls[kind] for kind in kinds[1:]),
            lockstep=lockstep,
            seed=seed,
            onboard=onboard,
            speed=speed,
            estimator_ready_s=estimator_ready_s,
            config=Path(config) if config is not None else None,
            gains=Path(gains) if gains is not None else None,
            truth_log=Path(truth_log) if truth_log is not None else None,
            faults=plan.faults,
            fault_repeat_s=plan.repeat_s,
            uplink=plan.uplink,
            downlink=plan.downlink,
            link_seed=plan.seed if seed is None else seed,
            signing_key=_key(signing_key),
            signing_allow_unsigned=signing_allow_unsigned,
            **options,
        )
        server = MockServer(mock_options)
    except TypeError as exc:
        raise MockError(f"bad mock option: {exc}") from None
    except (OSError, ValueError) as exc:
        raise MockError(f"the mock cannot start: {exc}") from exc
    client_urls = {kind: link.client_url for kind, link in zip(kinds, server.links)}
    errors: list[BaseException] = []

    def run() -> None:
        try:
            server.run_until_trap()
        except BaseException as exc:  # kept for stop() to raise in the caller's thread
            errors.append(exc)
            with contextlib.suppress(Exception):
                server.close()

    thread = threading.Thread(target=run, name=f"sitl-mock-{autopilot}", daemon=True)
    thread.start()
    return RunningMock(server, thread, client_urls, errors)
