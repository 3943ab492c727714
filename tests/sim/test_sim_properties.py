"""Hypothesis properties over generated scenarios (few examples here; ``ark fuzz`` runs the campaigns)."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ark.errors import InvalidArgument
from ark.sim.properties import check
from ark.sim.runner import simulate
from ark.sim.scenario import Scenario, scenario_from_json, scenario_to_json
from ark.sim.strategies import people, scenarios, unmodelled_obstacles, worlds
from ark.world.model import World

FAST = settings(max_examples=6, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(scenarios(max_goals=1, max_duration=40.0))
def test_generated_scenarios_keep_every_property(s: Scenario) -> None:
    """SIM-9, SIM-10, SIM-11, SIM-12: no sensed contact, stopped at contact with people, commands within the
    governor's bound, GETSTAT settles within the bound (when the run lasts that long)."""
    result = simulate(s)
    assert check(result) == [], scenario_to_json(s)


@FAST
@given(scenarios(specular=True, moving=False, max_goals=1, max_duration=30.0))
def test_generated_scenarios_with_specular_loss_report_no_sensed_contact(s: Scenario) -> None:
    """SIM-8: with specular loss every contact is classed (never dropped), and none with a sensed obstacle."""
    assert s.specular_deg is not None
    result = simulate(s)
    assert sum(result.counts().values()) == len(result.contacts)
    assert check(result, ("sensed-contact",)) == []


@settings(max_examples=10, deadline=None)
@given(st.data())
def test_scenarios_round_trip_through_json(data: st.DataObject) -> None:
    """SIM-13: a generated scenario survives JSON and back unchanged (so a corpus file replays it)."""
    s = data.draw(scenarios())
    again = scenario_from_json(json.loads(json.dumps(scenario_to_json(s))))
    assert again == s


@settings(max_examples=10, deadline=None)
@given(st.data())
def test_strategies_stay_inside_the_world_and_below_the_person_speed(data: st.DataObject) -> None:
    """SIM-14: unmodelled obstacles and people lie inside the world; people walk no faster than V."""
    world = data.draw(worlds())
    boxes, railings = data.draw(unmodelled_obstacles(world))
    walkers = data.draw(people(world, max_people=2))
    (x0, x1), (y0, y1) = world.x_range, world.y_range
    for b in boxes:
        assert x0 < b.center[0] < x1 and y0 < b.center[1] < y1
    for r in railings:
        assert x0 < r.start[0] < x1 and y0 < r.start[1] < y1
    for w in walkers:
        assert 0 < w.speed <= 1.0
        assert all(x0 < x < x1 and y0 < y < y1 for x, y in w.path)


def test_strategy_bounds_are_validated_eagerly() -> None:
    """SIM-14: bad strategy bounds raise InvalidArgument at once, not at draw time."""
    with pytest.raises(InvalidArgument):
        worlds(min_size=5.0, max_size=2.0)
    with pytest.raises(InvalidArgument):
        scenarios(max_goals=0)
    world = World("w", (0.0, 4.0), (0.0, 4.0))
    with pytest.raises(InvalidArgument):
        people(world, max_speed=50.0)
