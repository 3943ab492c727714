"""Door transit and door hold built inside each test (not once at import): their side sonars, initial states,
errors and the reach of the hold, checked on the behaviours as the factories make them."""

from __future__ import annotations

import math

import pytest

from ark.behaviours.common import Inputs, derive
from ark.doors.transit import DoorMode, DoorState, _side_index, door_hold, door_transit
from ark.errors import InvalidArgument
from ark.params import load
from ark.verify.ops import FLOAT
from ark.world.model import Door

P = load()
D = derive(P, FLOAT)
DOOR = Door("d", (4.0, 1.0), (4.0, 2.0), "open")  # 1 m wide, on the line x = 4, midpoint (4, 1.5)


def _inputs(x: float, y: float, *, front: float = 10.0, left: float = 10.0, right: float = 10.0,
            stamp: float = 1.0) -> Inputs[float, bool]:
    ranges = [P.sonar_max_range] * P.sonar_count
    ranges[0] = front
    ranges[3], ranges[9] = left, right  # bearings +90 and -90 degrees
    return Inputs(tuple(ranges), x, y, 0.0, stamp, 2.0, 0.0, 0.0, 0.0, True, False)


def test_side_sonars_are_the_ones_nearest_plus_and_minus_90_degrees() -> None:
    """The centring term reads the sonars at +90 (left) and -90 degrees (right)."""
    assert P.sonar_bearings[3] == pytest.approx(math.pi / 2) and P.sonar_bearings[9] == pytest.approx(-math.pi / 2)
    assert _side_index(P.sonar_bearings, math.pi / 2) == 3 and _side_index(P.sonar_bearings, -math.pi / 2) == 9


def test_centring_reads_the_side_sonars() -> None:
    """EXEC-10: between the jambs, more room on the left turns left, more on the right turns right."""
    transit = door_transit([DOOR], P)
    state = transit.init(D, FLOAT)
    _, left = transit.step(state, _inputs(4.0, 1.4, left=0.45, right=0.25), D, FLOAT)
    _, right = transit.step(state, _inputs(4.0, 1.6, left=0.25, right=0.45), D, FLOAT)
    assert left.active and right.active and left.omega > 0 > right.omega


@pytest.mark.parametrize("factory", [door_transit, door_hold])
def test_factories_start_idle_since_0_and_refuse_no_doors(factory: object) -> None:
    """Both start IDLE since 0; without a door the robot fits through they refuse, naming themselves."""
    behaviour = factory([DOOR], P)  # type: ignore[operator]
    assert behaviour.init(D, FLOAT) == DoorState(DoorMode.IDLE, 0.0)
    name = factory.__name__  # type: ignore[attr-defined]
    with pytest.raises(InvalidArgument, match=rf"^{name} needs at least one door the robot fits through$"):
        factory([], P)  # type: ignore[operator]


def test_mode_stamps_record_when_a_mode_was_entered() -> None:
    """``since`` stays while the mode stays (IDLE from the start: 0) and is the stamp at which a mode began."""
    hold = door_hold([DOOR], P)
    state = hold.init(D, FLOAT)
    idle, _ = hold.step(state, _inputs(0.5, 1.5, stamp=3.0), D, FLOAT)
    assert idle == DoorState(DoorMode.IDLE, 0.0)
    waiting, _ = hold.step(idle, _inputs(4.0 - 1.2, 1.5, front=P.avoid_distance / 2, stamp=4.0), D, FLOAT)
    assert waiting == DoorState(DoorMode.WAITING, 4.0)


def test_door_hold_reaches_a_panel_width_plus_radius_margin_and_avoid_distance() -> None:
    """EXEC-22: the hold is active up to width + radius + governor_margin + avoid_distance from the door line."""
    hold = door_hold([DOOR], P)
    state = hold.init(D, FLOAT)
    reach = 1.0 + P.radius + P.governor_margin + P.avoid_distance
    near = P.avoid_distance / 2

    def active(distance: float) -> bool:
        return bool(hold.step(state, _inputs(4.0 - distance, 1.5, front=near), D, FLOAT)[1].active)

    assert active(reach - 0.005) and not active(reach + 0.005)
