"""`ark prove`: table, JSON, --only, exit codes, and the REPORT.md staleness check."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ark.cli import main
from ark.verify import report


def test_only_and_json(capsys: pytest.CaptureFixture[str]) -> None:
    """--only selects by obligation or spec ID; --json gives every part; exit 0 when proved."""
    assert main(["prove", "--only", "SAFE-3", "--only", "ARB-3/dominance", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {o["id"] for o in doc["obligations"]} == {"SAFE-3/top-speed", "ARB-3/dominance"}
    assert doc["ok"] and all(o["result"] == "proved" and o["parts"] for o in doc["obligations"])


def test_table(capsys: pytest.CaptureFixture[str]) -> None:
    """The table lists ID, statement, result and seconds."""
    assert main(["prove", "--only", "SAFE-1/bound"]) == 0
    out = capsys.readouterr().out
    assert "SAFE-1/bound" in out and "proved" in out and "1/1 obligations proved" in out


def test_unknown_id_is_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    """An --only ID that names nothing exits 2 with a clear message."""
    assert main(["prove", "--only", "NO-SUCH"]) == 2
    assert "no obligation or spec ID NO-SUCH" in capsys.readouterr().err


def test_failed_proof_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    """A seeded fault makes `ark prove` exit 1 and print the counterexample."""
    from ark.verify import mutants

    m = next(m for m in mutants.catalogue() if m.id == "governor-disabled")
    with m.patch():
        assert main(["prove", "--only", "ARB-3"]) == 1
    assert "counterexample" in capsys.readouterr().out


def test_check_report_detects_stale(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    """--check-report fails on a stale report and leaves it untouched; a plain run writes nothing; --write-report
    rewrites it (timings to the untracked file), after which --check-report passes."""
    from ark.verify import registry

    subset = [ob for ob in registry.load_obligations() if ob.id in ("SAFE-1/bound", "ARB-1/priority")]
    monkeypatch.setattr(registry, "load_obligations", lambda: subset)  # the check is the same for any set
    stale = tmp_path / "REPORT.md"
    stale.write_text("| OLD/1 | X-1 | gone | proved |\n", encoding="utf-8")
    monkeypatch.setattr(report, "REPORT_PATH", stale)
    monkeypatch.setattr(report, "TIMINGS_PATH", tmp_path / "timings.json")
    assert main(["prove", "--check-report", "--no-trace"]) == 1
    assert "stale" in capsys.readouterr().err
    assert "OLD/1" in stale.read_text(encoding="utf-8")
    assert main(["prove", "--no-trace"]) == 0
    assert "OLD/1" in stale.read_text(encoding="utf-8") and not (tmp_path / "timings.json").exists()
    assert main(["prove", "--no-trace", "--write-report"]) == 0
    assert (tmp_path / "timings.json").exists()
    first = stale.read_text(encoding="utf-8")
    assert main(["prove", "--no-trace", "--check-report"]) == 0
    assert main(["prove", "--no-trace", "--write-report"]) == 0
    assert stale.read_text(encoding="utf-8") == first  # re-proving an unchanged tree changes nothing tracked
    rows = report.parse_rows(stale.read_text(encoding="utf-8"))
    assert "OLD/1" not in {r.id for r in rows} and "SAFE-1/bound" in {r.id for r in rows}


def test_mutants_verb(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """--mutants prints each mutant's fate and the mutation score; a surviving mutant makes it exit 1."""
    from ark.verify import mutants

    full = mutants.catalogue()
    some = [m for m in full if m.id in ("governor-disabled", "passive-V-dropped")]
    monkeypatch.setattr(mutants, "catalogue", lambda: some)
    assert main(["prove", "--mutants", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["score"] == 100.0 and doc["total"] == 2
    harmless = mutants.Mutant("harmless", "changes nothing", some[0].patch, ("SAFE-3/top-speed",))
    monkeypatch.setattr(mutants, "catalogue", lambda: [harmless])
    assert main(["prove", "--mutants"]) == 1
    assert "SURVIVED" in capsys.readouterr().out
