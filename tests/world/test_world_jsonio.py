"""``world_from_json`` validates shape, types and semantics, naming the JSON path (WORLD-12)."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from ark.errors import MapError
from ark.world.jsonio import world_from_json, world_to_json
from ark.world.parser import parse_world

GOOD = world_to_json(
    parse_world(
        """landscape l; width 0 to 10; height 0 to 10; begin
        name (1, 2) "Lab";
        obstacle w: wall; extent (0, 0) to (1, 0); end;
        obstacle c: cylinder; center (5, 5); radius 0.5; end;
        landmark m: dial; position (3, 3); end;
        region r: rough; polygon (0, 0), (1, 0), (1, 1); cost 2; end;
        door d; extent (2, 2) to (3, 2); state closed; end;
        end."""
    )
)


def _set(data: dict[str, Any], path: list[Any], value: Any) -> dict[str, Any]:
    out = copy.deepcopy(data)
    target: Any = out
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return out


@pytest.mark.parametrize(
    ("path", "value", "fragment"),
    [
        (["landscape"], 3, "landscape: expected a string"),
        (["bounds"], [[0, 1]], "bounds: expected [[xmin, xmax], [ymin, ymax]]"),
        (["bounds", 0, 1], True, "bounds[0][1]: expected a number"),
        (["bounds", 0, 1], float("nan"), "bounds[0][1]: expected a finite number"),
        (["places", 0, "x"], "1", "places[0].x: expected a number"),
        (["places", 0, "z"], 1, "places[0]: unknown key 'z'"),
        (["obstacles", 0, "kind"], "pillar", "obstacles[0].kind: expected 'wall' or 'cylinder'"),
        (["obstacles", 1, "radius"], KeyError, "obstacles[1]: missing key 'radius'"),
        (["landmarks", 0, "position"], [1, 2, 3], "landmarks[0].position: expected two numbers"),
        (["regions", 0, "polygon"], {}, "regions[0].polygon: expected a list"),
        (["doors", 0, "state"], "ajar", "doors[0].state: expected 'open', 'closed' or 'unknown'"),
        (["unit"], "foot", "unit: JSON worlds are in metres"),
        (["obstacles", 1, "radius"], -1, "c: radius must be positive"),
        (["doors", 0, "end"], [2, 2], "d: zero-length door"),
    ],
)
def test_world_12_bad_json_rejected(path: list[Any], value: Any, fragment: str) -> None:
    """WORLD-12: each malformed part of the JSON form is a MapError naming its JSON path."""
    with pytest.raises(MapError) as info:
        world_from_json(_set(GOOD, path, value), path="w.json")
    assert fragment in info.value.message
    assert info.value.path == "w.json"


def test_world_12_not_an_object_and_unchecked_reading() -> None:
    """WORLD-12: a non-object is rejected; ``check=False`` builds a world with problems for an editor to list."""
    with pytest.raises(MapError):
        world_from_json([1, 2])
    bad = _set(GOOD, ["obstacles", 1, "radius"], 0)
    assert world_from_json(bad, check=False).obstacles[1].radius == 0.0
    assert world_from_json(GOOD) == world_from_json(copy.deepcopy(GOOD))
