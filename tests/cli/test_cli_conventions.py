"""The command line's habits: ``python -m ark``, ``wrote PATH`` for every file written, rates that explain
themselves, and a warning before the editor serves a map it cannot save."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ark.cli import main
from ark.cli.fuzz import CONTACT_MEANINGS, OUTCOME_MEANINGS

REPO = Path(__file__).resolve().parents[2]


def _wrote(out: str) -> set[str]:
    return {line.removeprefix("wrote ") for line in out.splitlines() if line.startswith("wrote ")}


def test_python_dash_m_ark_is_the_ark_command() -> None:
    done = subprocess.run([sys.executable, "-m", "ark", "--help"], capture_output=True, text=True, timeout=60,
                          cwd=REPO)
    assert done.returncode == 0, done.stderr
    assert "usage: ark VERB" in done.stdout and "  check " in done.stdout


def test_show_plan_sim_and_run_say_what_they_wrote(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    york = str(REPO / "maps" / "york-lab.ark")
    picture = tmp_path / "york.png"
    assert main(["show", york, "-o", str(picture)]) == 0
    assert _wrote(capsys.readouterr().out) == {str(picture)}

    plot, grid = tmp_path / "plan.png", tmp_path / "grid.npz"
    assert main(["plan", york, "--from", "RoboticsLab", "--to", "Jenkin", "--resolution", "0.1",
                 "--plot", str(plot), "--export-grid", str(grid)]) == 0
    assert _wrote(capsys.readouterr().out) == {str(plot), str(grid)}
    assert main(["plan", york, "--from", "RoboticsLab", "--to", "Jenkin", "--resolution", "0.1", "--json",
                 "--plot", str(plot)]) == 0
    captured = capsys.readouterr()
    assert _wrote(captured.err) == {str(plot)} and not _wrote(captured.out)  # stdout stays pure JSON

    sim_plot, trace = tmp_path / "sim.png", tmp_path / "sim.csv"
    main(["sim", str(REPO / "scenarios" / "york-lab-railing.json"), "--duration", "3", "--plot", str(sim_plot),
          "--trace", str(trace)])
    assert _wrote(capsys.readouterr().out) == {str(sim_plot), str(trace)}
    assert sim_plot.is_file() and trace.is_file()


def test_fuzz_explains_every_outcome_and_contact_class(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    main(["fuzz", "--examples", "4", "--quiet", "--corpus", str(tmp_path)])
    out = capsys.readouterr().out
    lines = out.splitlines()
    for name, meaning in {**OUTCOME_MEANINGS, **CONTACT_MEANINGS}.items():
        row = next((line for line in lines if line.split()[:1] == [name]), None)
        assert row is not None and row.endswith(meaning), (name, out)
    shares = [int(line.split()[2].rstrip("%")) for line in lines if line.split()[:1] in (["GOAL"], ["BLOCKED"],
                                                                                      ["timeout"])]
    assert 99 <= sum(shares) <= 101  # the three outcomes partition the runs (up to rounding)


def test_edit_warns_before_serving_into_a_missing_folder(tmp_path: Path) -> None:
    target = tmp_path / "no-such-folder" / "floor.ark"
    proc = subprocess.Popen([sys.executable, "-m", "ark", "edit", str(target), "--port", "0"], cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stderr is not None and proc.stdout is not None
        warning = proc.stderr.readline()
        served = proc.stdout.readline()
        assert "warning" in warning and str(target.parent) in warning and "does not exist" in warning
        assert "http://127.0.0.1:" in served
    finally:
        proc.terminate()
        proc.wait(10)
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()


def test_prove_reports_each_obligation_to_a_progress_callback(capsys: pytest.CaptureFixture[str]) -> None:
    import argparse

    from ark.cli import prove

    parser = argparse.ArgumentParser()
    prove.add_arguments(parser)
    args = parser.parse_args(["--only", "SAFE-3"])
    heard: list[tuple[int, int, str, str]] = []
    args.progress = lambda done, total, ob, out: heard.append((done, total, ob.id, out.result))
    assert prove.run(args) == 0
    capsys.readouterr()
    assert heard == [(1, 1, "SAFE-3/top-speed", "proved")]


def test_demo_announces_its_steps_and_each_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--maps-only", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert any(line.startswith("[1/1] validate and render the ") for line in lines)
    rendered = [line for line in lines if line.startswith("ok ")]
    assert rendered and all("; wrote " in line for line in rendered)
