"""pytest plugin: the mock as a fixture, for your own project's tests (installed with this
package as the `pytest11` entry point `sitl_mock`, so pytest loads it by itself).

    import pytest

    def test_my_client_arms(sitl_mock):            # a PX4 mock, UDP + TCP + serial links
        my_client.connect(sitl_mock.tcp)           # tcp:127.0.0.1:PORT
        ...
        assert sitl_mock.autopilot.armed

    @pytest.mark.sitl_mock(autopilot="ardupilot", lockstep=True, seed=7, onboard="pid",
                           faults=["gust:2:1:0,5,0"], signing_key=KEY, links=("tcp",))
    def test_with_options(sitl_mock): ...

    def test_two_vehicles(sitl_mock_factory):
        a, b = sitl_mock_factory(sysid=1), sitl_mock_factory(sysid=2)

The options are `sitl_mock.api.start_mock`'s keywords (also given by indirect parametrization:
`@pytest.mark.parametrize("sitl_mock", [{"autopilot": "px4"}, …], indirect=True)`). The fixture
yields a `sitl_mock.api.RunningMock`: its client URLs (`udp`, `tcp`, `serial`, `mavsdk`), the
flight stack (`autopilot`) and `counters()`. Each mock binds 127.0.0.1 on ports the OS picks and
is stopped when the test ends; a mock that died of an exception fails the test there.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from sitl_mock.api import RunningMock


def pytest_configure(config: pytest.Config) -> None:
    """Register the marker."""
    config.addinivalue_line(
        "markers",
        "sitl_mock(**options): options of the sitl_mock fixture (sitl_mock.api.start_mock's "
        "keywords: autopilot, lockstep, seed, faults, signing_key, onboard, links, …)",
    )


@pytest.fixture
def sitl_mock_factory() -> Iterator[Callable[..., RunningMock]]:
    """Start mocks (`start_mock`'s keywords); every one is stopped when the test ends."""
    # Imported here: pytest loads this plugin in every session of a project that has it
    # installed, and most never need the mock.
    from sitl_mock.api import start_mock

    started: list[RunningMock] = []

    def start(autopilot: str = "px4", **options: Any) -> RunningMock:
        mock = start_mock(autopilot, **options)
        started.append(mock)
        return mock

    yield start
    errors = []
    for mock in reversed(started):
        try:
            mock.stop()
        except RuntimeError as exc:
            errors.append(exc)
    if errors:
        raise errors[0]


@pytest.fixture
def sitl_mock(
    request: pytest.FixtureRequest, sitl_mock_factory: Callable[..., RunningMock]
) -> RunningMock:
    """One mock, with the options of the test's `sitl_mock` marker (and of an indirect
    parameter, which wins)."""
    options: dict[str, Any] = {}
    marker = request.node.get_closest_marker("sitl_mock")
    if marker is not None:
        if marker.args:
            options["autopilot"] = marker.args[0]
        options.update(marker.kwargs)
    options.update(getattr(request, "param", None) or {})
    return sitl_mock_factory(**options)
