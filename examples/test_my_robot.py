"""Checking a user's own controller with ark's pytest plugin (run: ``pytest examples --ark-fuzz 20``)."""

from __future__ import annotations

from typing import Any


def test_gentle_controller_keeps_arks_safety_properties(ark_fuzz: Any) -> None:
    # every generated scenario: no contact with anything sensed in time, no contact while moving near people
    # or moving doors, every command within the governor's bound; a failure names the shrunk scenario file
    result = ark_fuzz("examples.my_robot:make_controller")  # examples/ is a package (examples.straight_line too)
    assert result.scenarios > 0
