"""Round trips: text -> World -> text and World -> JSON -> World (WORLD-11, WORLD-12)."""

from __future__ import annotations

import json

from hypothesis import given, settings
from world_strategies import worlds

from ark.world.jsonio import world_from_json, world_to_json
from ark.world.model import World
from ark.world.parser import parse_world
from ark.world.printer import print_world
from ark.world.validate import problems


@settings(max_examples=150, deadline=None)
@given(worlds())
def test_strategy_worlds_are_valid(w: World) -> None:
    """The strategy draws only worlds without problems, so the round trips below test valid input."""
    assert problems(w) == []


@settings(max_examples=150, deadline=None)
@given(worlds())
def test_world_11_parse_print_round_trip(w: World) -> None:
    """WORLD-11: parse_world(print_world(w)) == w for every valid world, and printing is canonical."""
    text = print_world(w)
    back = parse_world(text)
    assert back == w
    assert print_world(back) == text


@settings(max_examples=150, deadline=None)
@given(worlds())
def test_world_12_json_round_trip(w: World) -> None:
    """WORLD-12: world_from_json(world_to_json(w)) == w, also through json text."""
    data = world_to_json(w)
    assert world_from_json(json.loads(json.dumps(data))) == w
    assert world_from_json(data) == w


def test_world_11_printer_writes_unit_meter_and_door_state() -> None:
    """WORLD-11: the printer always writes ``unit meter;`` and every door's state, even when defaulted."""
    w = parse_world(
        "landscape l; unit foot; width 0 to 10; height 0 to 10; begin door d; extent (1, 1) to (2, 1); end; end."
    )
    text = print_world(w)
    assert "unit meter;" in text
    assert "state unknown;" in text
    assert parse_world(text) == w
    assert w.doors[0].start == (0.3048, 0.3048)


def test_world_12_json_shape() -> None:
    """WORLD-12: the JSON shape of ``ark check --json``, lengths in metres."""
    w = parse_world(
        """landscape l; width 0 to 10; height -1 to 10; elevation 0 to 2; begin
        name (1, 2) "Lab";
        obstacle w: wall; extent (0, 0) to (1, 0); end;
        obstacle c: cylinder; center (5, 5); radius 0.5; elevation 0 to 1; end;
        landmark m: dial; position (3, 3); end;
        region r: rough; polygon (0, 0), (1, 0), (1, 1); cost 2; end;
        door d; extent (2, 2) to (3, 2); state closed; end;
        end."""
    )
    assert world_to_json(w) == {
        "landscape": "l",
        "unit": "meter",
        "bounds": [[0.0, 10.0], [-1.0, 10.0]],
        "elevation": [0.0, 2.0],
        "places": [{"name": "Lab", "x": 1.0, "y": 2.0}],
        "obstacles": [
            {"name": "w", "kind": "wall", "start": [0.0, 0.0], "end": [1.0, 0.0], "elevation": None},
            {"name": "c", "kind": "cylinder", "center": [5.0, 5.0], "radius": 0.5, "elevation": [0.0, 1.0]},
        ],
        "landmarks": [{"name": "m", "kind": "dial", "position": [3.0, 3.0], "elevation": None}],
        "regions": [{"name": "r", "kind": "rough", "polygon": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], "cost": 2.0}],
        "doors": [{"name": "d", "start": [2.0, 2.0], "end": [3.0, 2.0], "state": "closed"}],
    }
