"""Passive safety from every side: a person walking into the robot's flank finds it stopped."""

from __future__ import annotations

from pathlib import Path

from ark.sim.properties import check
from ark.sim.runner import simulate
from ark.sim.scenario import load_scenario

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "room-door-person.json"


def test_person_walking_into_the_robot_side_finds_it_stopped() -> None:
    """SAFE-2, SIM-10: the bundled door-and-person scenario (a person walking into the robot's side, which the
    corridor-only passive bound let happen while the robot moved): any contact with the person happens at rest."""
    result = simulate(load_scenario(SCENARIO))
    assert result.passive
    assert all(c.stopped for c in result.contacts if c.cls == "moving")
    assert check(result, ("sensed-contact", "moving-contact", "governor")) == []
