"""Fuzzing campaigns: in process, over a process pool, on a Dask cluster; shrunk failures replay from the corpus."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from sim_testkit import blind

from ark.cli import main
from ark.sim.fuzz import run_campaign, run_chunk, write_failure
from ark.sim.properties import check
from ark.sim.runner import simulate
from ark.sim.scenario import load_scenario


def test_campaign_in_process_and_with_two_workers(tmp_path: Path) -> None:
    """SIM-16: a campaign gives the same counts in process and over two worker processes."""
    one = run_campaign(4, workers=1, seed=5, corpus=tmp_path)
    two = run_campaign(4, workers=2, seed=5, corpus=tmp_path)
    assert one.scenarios == two.scenarios == 4
    assert one.sim_seconds == two.sim_seconds > 0
    assert one.contacts == two.contacts and one.outcomes == two.outcomes
    assert sum(one.outcomes.values()) == 4


def test_campaign_on_a_dask_cluster(tmp_path: Path) -> None:
    """SIM-16: --scheduler runs the campaign on a Dask distributed cluster (a local one here)."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        result = run_campaign(2, seed=5, scheduler=cluster.scheduler_address, corpus=tmp_path)
    local = run_campaign(2, seed=5, corpus=tmp_path)
    assert result.scenarios == 2 and result.sim_seconds == local.sim_seconds


def test_failures_are_shrunk_written_and_replayable(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-16: with a misled governor a chunk fails; the shrunk scenario lands in the corpus and replays."""
    chunk = run_chunk(11, 4, controller=blind)
    assert chunk.failure is not None
    assert any(c.startswith(("sensed-contact", "governor")) for c in chunk.failure["comment"])
    path = write_failure(chunk.failure, tmp_path)
    replay = load_scenario(path)
    assert not replay.boxes or len(replay.boxes) <= 1  # shrunk: little clutter left
    again = simulate(replay, controller=blind)
    assert check(again)  # still fails
    code = main(["sim", str(path), "--json"])
    assert code in (0, 1) and json.loads(capsys.readouterr().out)["trace_sha256"]


def test_campaign_fuzzes_a_user_controller_over_workers(tmp_path: Path) -> None:
    """SIM-16: a user's controller factory (module-level, so picklable) runs in the worker processes too."""
    result = run_campaign(4, workers=2, seed=3, corpus=tmp_path, controller=blind)
    assert result.failures and result.written
    assert all(Path(p).exists() for p in result.written)


def test_fuzz_cli_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-16: ``ark fuzz --json`` prints scenarios, simulated hours, contacts, BLOCKED rate, throughput."""
    code = main(["fuzz", "--examples", "3", "--seed", "2", "--corpus", str(tmp_path), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == (1 if doc["failures"] else 0)
    assert doc["scenarios"] == 3 and doc["simulated_hours"] > 0 and doc["throughput"] > 0
    assert set(doc["contacts"]) == {"sensed", "unsensed", "moving"}
    assert 0.0 <= doc["blocked_rate"] <= 1.0
    assert main(["fuzz", "--examples", "2", "--specular", "--corpus", str(tmp_path), "--quiet"]) in (0, 1)
    assert "scenarios" in capsys.readouterr().out
    assert main(["fuzz", "--examples", "0"]) == 2
    assert main(["fuzz", "--props", "nonsense"]) == 2
