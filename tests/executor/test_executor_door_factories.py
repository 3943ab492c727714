"""Door transit and door hold built inside each test (not once at import): their side sonars, initial states,
errors and the reach of the hold, checked on the behaviours as the factories make them."""

from __future__ import annotations

import math

import pytest

from ark.behaviours.common import Inputs, derive
from ark.doors.geometry import DoorGeometry, door_frame, door_geometry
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
    # on any ring: the least angle to the target, wrapped once round the circle
    assert _side_index((math.pi / 2 - 0.3, math.pi / 2 + 0.6), math.pi / 2) == 0
    assert _side_index((0.95 * math.pi, 0.1 * math.pi), -math.pi / 2) == 0


def test_centring_reads_the_side_sonars() -> None:
    """EXEC-10: between the jambs, more room on the left turns left, more on the right turns right."""
    transit = door_transit([DOOR], P)
    state = transit.init(D, FLOAT)
    _, left = transit.step(state, _inputs(4.0, 1.4, left=0.45, right=0.25), D, FLOAT)
    _, right = transit.step(state, _inputs(4.0, 1.6, left=0.25, right=0.45), D, FLOAT)
    assert left.active and right.active and left.omega > 0 > right.omega


def _flanked(x: float, y: float, *, left: float, right: float) -> Inputs[float, bool]:
    """Jambs at +-60 degrees within avoid's flank threshold (a threat, so door hold acts), the +-30 and front
    sonars clear (the corridor ahead is not filled), and ``left`` / ``right`` at +-90 degrees."""
    ranges = list(_inputs(x, y, left=left, right=right).ranges)
    ranges[2] = ranges[10] = 0.2  # sonars at +60 and -60 degrees
    return Inputs(tuple(ranges), x, y, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, True, False)


def test_door_hold_passing_centres_on_the_sonars_at_plus_and_minus_90_degrees() -> None:
    """EXEC-22: door hold's passing motion is door transit's: more room on the left (+90 degrees) turns left,
    on the right (-90 degrees) right, whatever the +-60 degree sonars read (equal here, and nearer than both)."""
    hold = door_hold([DOOR], P)
    state = hold.init(D, FLOAT)
    modes = []
    for left, right in ((0.45, 0.25), (0.25, 0.45)):
        new, proposal = hold.step(state, _flanked(4.0, 1.5, left=left, right=right), D, FLOAT)
        assert proposal.active and proposal.v > 0
        modes.append((new.mode, math.copysign(1.0, proposal.omega)))
        expected = P.max_turn_rate * (left - right) / P.avoid_distance
        assert proposal.omega == pytest.approx(expected, abs=1e-12)
    assert modes == [(DoorMode.PASSING, 1.0), (DoorMode.PASSING, -1.0)]


def test_door_hold_inactive_on_a_crossing_proposes_a_stop() -> None:
    """Inactive (on a door's crossing but no threat), door hold proposes speed 0 and turn 0, like every idle
    behaviour: the trace records every proposal, not only the winner's."""
    hold = door_hold([DOOR], P)
    _, proposal = hold.step(hold.init(D, FLOAT), _inputs(4.0, 1.5), D, FLOAT)
    assert (proposal.active, proposal.v, proposal.omega) == (False, 0.0, 0.0)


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


def _reference(state: DoorState[float], inputs: Inputs[float, bool], geometry: tuple[DoorGeometry, ...]
               ) -> tuple[DoorState[float], tuple[bool, float, float]]:
    """Door transit's step as the module docstring states it, on floats, door by door (first zone wins)."""
    zone = None
    for g in geometry:
        along, normal = door_frame(g, inputs.x, inputs.y, FLOAT)
        # a zone counts only for a goal no nearer than the door's line (one that may lie beyond the door)
        if abs(along) <= g.half_width and normal <= g.zone_depth and inputs.goal_dx ** 2 + inputs.goal_dy ** 2 >= \
                normal ** 2:
            zone = (g, normal)
            break
    goal_far = inputs.goal_dx ** 2 + inputs.goal_dy ** 2 > P.goal_tolerance ** 2
    if zone is None or not inputs.has_goal or not goal_far:
        mode = DoorMode.IDLE
    else:
        g, normal = zone
        front = min(inputs.ranges[i] for i in D.front)
        echo = normal / math.cos(P.front_half_angle) - P.radius + P.governor_margin
        closed = front < g.wait_distance and front <= echo and abs(inputs.goal_bearing) <= math.pi / 4
        mode = DoorMode.WAITING if closed else DoorMode.PASSING
    since = state.since if mode == state.mode else inputs.stamp
    if mode != DoorMode.PASSING:
        return DoorState(mode, since), (mode != DoorMode.IDLE, 0.0, 0.0)
    g, _ = zone  # type: ignore[misc]
    v = g.speed * max(0.0, 1.0 - abs(inputs.goal_bearing) / (2 * P.heading_tolerance))
    left, right = inputs.ranges[3], inputs.ranges[9]
    centring = P.max_turn_rate * (left - right) / P.avoid_distance if max(left, right) < g.width / 2 else 0.0
    steer = P.max_turn_rate * inputs.goal_bearing / (math.pi / 4) + centring
    omega = max(-P.max_turn_rate, min(P.max_turn_rate, steer))
    return DoorState(mode, since), (True, v, omega)


def test_door_transit_follows_its_stated_rules_exactly() -> None:
    """EXEC-10: on random states and inputs around two doors (zones, echo bound, wait distance, aim, centring,
    clamps, mode stamps) the behaviour equals the rules of its module docstring."""
    import random
    doors = [DOOR, Door("e", (6.0, 0.5), (7.2, 0.5), "open")]  # a second, wider door on the line y = 0.5
    transit = door_transit(doors, P)
    geometry = door_geometry(doors, P)
    rng = random.Random(11)
    modes = {DoorMode.IDLE: 0, DoorMode.PASSING: 0, DoorMode.WAITING: 0}
    for _ in range(2000):
        state = DoorState(float(rng.choice(list(DoorMode))), rng.uniform(0.0, 5.0))
        g = rng.choice(geometry)
        along = rng.uniform(-g.half_width - 0.1, g.half_width + 0.1)
        normal = rng.uniform(-g.zone_depth - 0.1, g.zone_depth + 0.1)
        x, y = g.mx + along * g.ux - normal * g.uy, g.my + along * g.uy + normal * g.ux
        echo = abs(normal) / math.cos(P.front_half_angle) - P.radius + P.governor_margin
        ranges = [rng.choice([P.sonar_max_range, rng.uniform(0.1, 1.5)]) for _ in range(P.sonar_count)]
        front = rng.choice([P.sonar_max_range, echo + rng.uniform(-0.03, 0.03), rng.uniform(0.1, 1.5),
                            g.wait_distance + rng.uniform(-0.03, 0.03), min(echo, g.wait_distance) - 0.01])
        for i in D.front:
            ranges[i] = front + rng.choice([0.0, 0.0, 0.5])
        bearing = rng.uniform(-3.0, 3.0) if rng.random() < 0.5 else rng.uniform(-0.5, 0.5)
        dist = 0.05 if rng.random() < 0.2 else rng.uniform(0.0, 3.0)
        inputs = Inputs(tuple(ranges), x, y, 0.0, rng.uniform(5.0, 9.0), dist * math.cos(bearing),
                        dist * math.sin(bearing), bearing, 0.0, rng.random() < 0.9, False)
        new, proposal = transit.step(state, inputs, D, FLOAT)
        want_state, (active, v, omega) = _reference(state, inputs, geometry)
        assert (float(new.mode), float(new.since)) == (float(want_state.mode), float(want_state.since))
        assert bool(proposal.active) is active
        assert proposal.v == pytest.approx(v, abs=1e-12) and proposal.omega == pytest.approx(omega, abs=1e-12)
        modes[DoorMode(int(new.mode))] += 1
    assert min(modes.values()) > 100, modes
