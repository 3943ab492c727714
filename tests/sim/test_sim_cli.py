"""``ark sim``: scenario files, positioned errors, exit codes, traces and plots."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from ark.cli import main
from ark.errors import ScenarioError
from ark.sim.scenario import load_scenario, scenario_from_json

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
CORNERS = [[0, 0], [6, 0], [6, 4], [0, 4]]
ROOM = {"landscape": "room", "bounds": [[0, 6], [0, 4]],
        "obstacles": [{"name": f"w{i}", "kind": "wall", "start": CORNERS[i], "end": CORNERS[(i + 1) % 4]}
                      for i in range(4)]}


def test_bundled_scenarios_load() -> None:
    """SIM-13: every bundled scenario file is valid."""
    files = sorted(SCENARIOS.glob("*.json"))
    assert len(files) >= 3
    for f in files:
        s = load_scenario(f)
        assert s.resolve_world().obstacles


def test_sim_reaches_goal_writes_trace_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-13, SIM-15: ``ark sim`` prints the outcome, writes the trace CSV and the plot, exits 0 at GOAL."""
    scenario = tmp_path / "s.json"
    scenario.write_text(json.dumps({"world": ROOM, "start": [1, 2, 0], "goals": [[4, 2]], "duration": 30}))
    trace, plot = tmp_path / "t.csv", tmp_path / "p.png"
    code = main(["sim", str(scenario), "--trace", str(trace), "--plot", str(plot)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert out.startswith("GOAL after ")
    rows = list(csv.reader(trace.open()))
    assert rows[0][:4] == ["t", "x", "y", "theta"] and len(rows[0]) == 10 + 12
    assert float(rows[-1][1]) == pytest.approx(4.0, abs=0.2)
    assert plot.stat().st_size > 10_000


def test_sim_json_reports_contacts_and_exits_1_on_a_contact(capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-8, SIM-13: the specular-loss example ends with an unsensed contact, reported in the JSON; exit 1."""
    code = main(["sim", str(SCENARIOS / "room-crate-specular.json"), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 1
    assert doc["contacts"] == {"sensed": 0, "unsensed": 1, "moving": 0}
    assert doc["contact_list"][0]["obstacle"] == "crate"
    assert len(doc["trace_sha256"]) == 64


@pytest.mark.parametrize(("data", "field"), [
    ({"start": [1, 1], "goals": [[2, 2]]}, "map"),
    ({"world": ROOM, "goals": [[2, 2]]}, "start"),
    ({"world": ROOM, "start": [1, 1]}, "goals"),
    ({"world": ROOM, "start": [1, 1], "goals": [[2, "x"]]}, "goals[0][1]"),
    ({"world": ROOM, "start": [1, 1], "goals": [[2, 2]], "people": [{"path": [[1, 1]], "speed": -1}]},
     "people[0].speed"),
    ({"world": ROOM, "start": [1, 1], "goals": [[2, 2]], "doors": [{"door": "d", "events": [[1, "ajar"]]}]},
     "doors[0].events[0]"),
    ({"world": ROOM, "start": [1, 1], "goals": [[2, 2]], "sped": 3}, "sped"),
])
def test_bad_scenarios_name_the_field(data: dict[str, object], field: str) -> None:
    """SIM-13: a malformed scenario raises ScenarioError naming the field at fault."""
    with pytest.raises(ScenarioError) as info:
        scenario_from_json(data, "bad.json")
    assert info.value.field == field
    assert str(info.value).startswith(f"bad.json: {field}: ")


def test_sim_bad_input_exits_2_with_a_message(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-13: unreadable JSON, unknown places and too-fast people exit 2 with a one-line error."""
    broken = tmp_path / "broken.json"
    broken.write_text('{"world": ')
    assert main(["sim", str(broken)]) == 2
    assert "invalid JSON" in capsys.readouterr().err
    place = tmp_path / "place.json"
    place.write_text(json.dumps({"world": ROOM, "start": "Nowhere", "goals": [[2, 2]]}))
    assert main(["sim", str(place)]) == 2
    assert "start" in capsys.readouterr().err
    fast = tmp_path / "fast.json"
    fast.write_text(json.dumps({"world": ROOM, "start": [1, 1], "goals": [[2, 2]],
                                "people": [{"path": [[3, 1], [3, 3]], "speed": 5}]}))
    assert main(["sim", str(fast)]) == 2
    assert "person_speed" in capsys.readouterr().err


def test_sim_errors_name_the_file_and_field(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-13: an inline world's error names the JSON path inside it; a bad map file gets line and column."""
    inline = tmp_path / "inline.json"
    inline.write_text(json.dumps({"world": {"landscape": "x", "bounds": [[0, 5], [0, 5]], "obstacles": [
        {"name": "w", "kind": "wall", "start": [1], "end": [2, 2]}]}, "start": [1, 1], "goals": [[2, 2]]}))
    assert main(["sim", str(inline)]) == 2
    assert capsys.readouterr().err.strip() == f"{inline}: error: world.obstacles[0].start: expected two numbers"
    (tmp_path / "bad.ark").write_text("landscape x;\nunit meter;\nwidth 0 to 5;\nheight 0 to 5;\nbegin\n"
                                      "  obstacle w: wall; extent (1, 1) to (2; end;\nend.\n")
    mapped = tmp_path / "mapped.json"
    mapped.write_text(json.dumps({"map": "bad.ark", "start": [1, 1], "goals": [[2, 2]]}))
    assert main(["sim", str(mapped)]) == 2
    assert capsys.readouterr().err.startswith(f"{tmp_path / 'bad.ark'}:6:")
