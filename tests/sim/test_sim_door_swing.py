"""Issue scenario: a hinged door that swings open towards the approaching robot ends in GOAL (BEH-5)."""

from __future__ import annotations

from pathlib import Path

from ark.sim.runner import simulate
from ark.sim.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "hall-door-swing.json"


def test_a_door_swinging_open_towards_the_robot_ends_in_goal() -> None:
    """BEH-5: escape backs off the swinging panel and, the doorway open by then, lets go without turning away;
    door hold and door transit take the robot through, with no contact."""
    result = simulate(load_scenario(SCENARIO))
    assert result.outcome == "GOAL", (result.outcome, result.time)
    assert result.counts() == {"sensed": 0, "unsensed": 0, "moving": 0}
