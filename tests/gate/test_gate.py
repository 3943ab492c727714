"""The run-time proof gate: cached certificates, refused parameters, UNPROVED runs (GATE-1 .. GATE-3)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ark.cli import main
from ark.params import DEFAULT_PATH, load
from ark.verify import gate

CORNERS = [(0, 0), (6, 0), (6, 4), (0, 4)]
ROOM = {"landscape": "room", "bounds": [[0, 6], [0, 4]],
        "obstacles": [{"name": f"w{i}", "kind": "wall", "start": CORNERS[i], "end": CORNERS[(i + 1) % 4]}
                      for i in range(4)]}


def _variant(tmp_path: Path, name: str, old: str, new: str) -> Path:
    text = DEFAULT_PATH.read_text(encoding="utf-8")
    assert old in text
    target = tmp_path / name
    target.write_text(text.replace(old, new, 1), encoding="utf-8")
    return target


@pytest.fixture()
def fast_robot(tmp_path: Path) -> Path:
    return _variant(tmp_path, "fast.toml", "max_speed = 0.4 ", "max_speed = 1.5 ")


@pytest.fixture()
def slow_robot(tmp_path: Path) -> Path:
    return _variant(tmp_path, "slow.toml", 'reaction_latency = "1/15"', 'reaction_latency = "1/3"')


def test_bundled_robot_is_proved_and_cached() -> None:
    """GATE-1: the bundled robot passes, and a second check is a cache hit keyed by both hashes."""
    first = gate.check()
    assert first.proved, first.reason
    again = gate.check()
    assert again.cached and again.proved
    assert again.certificate.params_hash == gate.params_hash(load())
    assert again.certificate.code_hash == gate.code_hash()


def test_cache_key_changes_with_the_parameters_and_the_code(tmp_path: Path) -> None:
    """GATE-1: any parameter change, or any change to a proved file, gives another key."""
    p = load()
    assert gate.params_hash(p) != gate.params_hash(p.replace(max_speed=0.39))
    (tmp_path / "ark" / "arbiter").mkdir(parents=True)
    (tmp_path / "proofs").mkdir()
    src = tmp_path / "ark" / "arbiter" / "governor.py"
    src.write_text("x = 1\n")
    before = gate.code_hash(tmp_path)
    src.write_text("x = 2\n")
    assert gate.code_hash(tmp_path) != before


def test_a_damaged_certificate_is_proved_again(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                fast_robot: Path) -> None:
    """GATE-1: a cache file that does not parse, or names other hashes, is not trusted."""
    monkeypatch.setenv("ARK_CACHE_DIR", str(tmp_path / "cache"))
    p = load(fast_robot)
    v = gate.check(p)
    assert not v.cached and v.path is not None
    v.path.write_text("{not json")
    assert not gate.check(p).cached
    assert gate.check(p).cached


@pytest.mark.parametrize(("robot", "named"), [("fast_robot", "motion.max_speed = 1.5 m/s"),
                                              ("slow_robot", "timing.reaction_latency = 1/3")])
def test_unproved_parameters_are_refused_with_exit_2(robot: str, named: str, request: pytest.FixtureRequest,
                                                     tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """GATE-2: a 1.5 m/s robot and a 1/3 s latency are refused by sim and fuzz, naming SAFE-3 and the value."""
    path = request.getfixturevalue(robot)
    scenario = tmp_path / "s.json"
    scenario.write_text(json.dumps({"world": ROOM, "start": [1, 2, 0], "goals": [[2, 2]], "duration": 5}))
    assert main(["sim", str(scenario), "--robot", str(path)]) == 2
    err = capsys.readouterr().err
    assert "SAFE-3" in err and named in err and "--unproved" in err
    assert main(["fuzz", "--examples", "1", "--quiet", "--robot", str(path)]) == 2
    assert "SAFE-3" in capsys.readouterr().err
    with pytest.raises(gate.UnprovedParams, match="SAFE-3"):
        gate.require(load(path))


def test_unproved_run_says_so_in_every_output(fast_robot: Path, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """GATE-3: with --unproved the run goes on, and its text, JSON, trace and plot say UNPROVED."""
    scenario = tmp_path / "s.json"
    scenario.write_text(json.dumps({"world": ROOM, "start": [1, 2, 0], "goals": [[2, 2]], "duration": 8}))
    trace, plot = tmp_path / "t.csv", tmp_path / "p.svg"
    main(["sim", str(scenario), "--robot", str(fast_robot), "--unproved", "--trace", str(trace), "--plot", str(plot)])
    out = capsys.readouterr()
    assert "UNPROVED" in out.out and "UNPROVED" in out.err
    assert trace.read_text().startswith("# UNPROVED: SAFE-3")
    assert "UNPROVED" in plot.read_text()
    main(["sim", str(scenario), "--robot", str(fast_robot), "--unproved", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert data["proof"] == "UNPROVED" and "SAFE-3" in data["reason"]
    main(["sim", str(scenario), "--json"])
    assert json.loads(capsys.readouterr().out)["proof"] == "proved"


def test_bad_robot_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """GATE-2: a robot.toml that does not load is bad input, exit 2, no traceback."""
    bad = tmp_path / "bad.toml"
    bad.write_text("[motion\n")
    assert main(["fuzz", "--examples", "1", "--robot", str(bad)]) == 2
    assert "not valid TOML" in capsys.readouterr().err


def test_run_and_serve_are_gated(fast_robot: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """GATE-2, GATE-3: ``ark run`` and ``ark serve`` refuse the fast robot; ``ark run --unproved`` logs UNPROVED."""
    import importlib.util

    from ark.world.printer import print_world

    spec = importlib.util.spec_from_file_location("executor_worlds",
                                                  Path(__file__).parents[1] / "executor" / "executor_worlds.py")
    assert spec is not None and spec.loader is not None
    worlds = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(worlds)
    map_file = tmp_path / "two-doors.ark"
    map_file.write_text(print_world(worlds.two_door_world()), encoding="utf-8")
    assert main(["run", str(map_file), "--from", "Start", "--to", "Goal", "--robot", str(fast_robot)]) == 2
    assert "SAFE-3" in capsys.readouterr().err
    assert main(["serve", "--world", str(map_file), "--port", "0", "--robot", str(fast_robot)]) == 2
    assert "SAFE-3" in capsys.readouterr().err
    log = tmp_path / "events.jsonl"
    main(["run", str(map_file), "--from", "Start", "--to", "Goal", "--robot", str(fast_robot), "--unproved",
          "--json", "--log", str(log)])
    report = json.loads(capsys.readouterr().out)
    assert report["proof"] == "UNPROVED"
    first = json.loads(log.read_text().splitlines()[0])
    assert first["kind"] == "proof" and first["proof"] == "UNPROVED" and "SAFE-3" in first["reason"]


def test_a_whole_ark_prove_seeds_the_gate(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """GATE-1: after ``ark prove`` proved every gated obligation, the bundled robot is a cache hit."""
    from ark.verify import registry
    from ark.verify.obligation import Outcome, Part

    monkeypatch.setenv("ARK_CACHE_DIR", str(tmp_path))
    obligations = registry.load_obligations()
    proved, failed = Outcome((Part("q", True, "valid"),), 0.0), Outcome((Part("q", False, "counterexample"),), 0.0)
    assert gate.record_bundled([(ob, failed) for ob in obligations], gate.code_hash(), 1.0) is None
    assert gate.record_bundled([(ob, proved) for ob in obligations], "stale", 1.0) is None
    assert gate.record_bundled([(ob, proved) for ob in obligations], gate.code_hash(), 1.0) is not None
    v = gate.check()
    assert v.cached and v.proved and "GUARD-1/dominance" in v.certificate.obligations
    assert not any(o.startswith("PLAN") for o in v.certificate.obligations)


@pytest.mark.parametrize("jobs", [1, 2])
def test_prove_params_goes_through_prove_all_and_stops_at_the_first_failure(
        jobs: int, fast_robot: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """GATE-1, GATE-2: the gate proves through ``ark.verify.api.prove_all`` (timing first, then the top speed) and the
    first failed obligation ends the run and is what the certificate names."""
    from ark.verify import api

    asked: list[list[str]] = []
    original = api.prove_all

    def recording(params: object, *, only: list[str], jobs: int) -> dict[str, object]:
        asked.append(list(only))
        return original(params, only=only, jobs=jobs)  # type: ignore[arg-type]

    monkeypatch.setattr(api, "prove_all", recording)
    cert = gate.prove_params(load(fast_robot), jobs=jobs)
    assert not cert.proved and cert.failure is not None and cert.failure.obligation == "SAFE-3/top-speed"
    assert [ids[0].split("-")[0] for ids in asked] == ["TIME", "SAFE"] and asked[-1] == ["SAFE-3/top-speed"]
    assert cert.obligations == tuple(i for ids in asked for i in ids)
    assert "motion.max_speed = 1.5 m/s" in cert.changed
