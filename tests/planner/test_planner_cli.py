"""``ark plan``: output, JSON document, exit codes, plot and grid export."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from planner_worlds import MAPS, ROS

from ark.cli import main
from ark.planner.certificate import Certificate, check, path_cost
from ark.planner.lattice import LatticeSpec

YORK = str(MAPS / "york-lab.ark")


def test_plan_15_json_document(capsys: pytest.CaptureFixture[str]) -> None:
    """PLAN-15: --json prints status, cost, poses in degrees, segments, a checked certificate and timings."""
    assert main(["plan", YORK, "--from", "RoboticsLab", "--to", "Jenkin", "--resolution", "0.1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "ok" and doc["reason"] == "ok"
    assert doc["certificate"]["checked"] is True and doc["certificate"]["labelled_states"] > 0
    assert doc["length_m"] > 10 and doc["cost"] >= doc["length_m"]
    assert all(len(p) == 3 for p in doc["poses"]) and doc["segments"]
    assert {"grid", "search", "check", "total"} <= set(doc["timings_ms"])


def test_plan_15_exit_codes(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """PLAN-15: exit 1 on no path, 2 on an unknown place, a bad map or bad numbers."""
    assert main(["plan", YORK, "--from", "RoboticsLab", "--to", "Jenkin", "--closed-door", "lab_door",
                 "--resolution", "0.1", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "no-path" and doc["reason"] == "unreachable" and doc["certificate"]["checked"]
    assert main(["plan", YORK, "--from", "Atlantis", "--to", "Jenkin"]) == 2
    assert "no place named 'Atlantis'" in capsys.readouterr().err
    bad = tmp_path / "bad.ark"
    bad.write_text("landscape x;\nunit meter;\nwidth 0 to ;\n")
    assert main(["plan", str(bad), "--from", "0,0", "--to", "1,1"]) == 2
    assert f"{bad}:3:" in capsys.readouterr().err
    assert main(["plan", YORK, "--from", "1,nan", "--to", "Jenkin"]) == 2
    assert main(["plan", YORK, "--from", "RoboticsLab", "--to", "Jenkin", "--resolution", "-1"]) == 2
    assert main(["plan", YORK, "--from", "0,0", "--to", "Jenkin", "--resolution", "0.1"]) == 2  # PLAN-11
    assert "start (0, 0) is outside the map" in capsys.readouterr().err


def test_plan_15_plot_and_export_recheck(tmp_path: Path) -> None:
    """PLAN-15: --plot writes a picture; --export-grid writes a lattice on which the plan's certificate re-checks."""
    png, npz = tmp_path / "plan.png", tmp_path / "grid.npz"
    ros = str(ROS / "depot" / "depot.yaml")
    assert main(["plan", ros, "--from", "2,2", "--to", "25,12", "--headings", "8", "--plot", str(png),
                 "--export-grid", str(npz)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = np.load(npz)
    assert data["free"].ndim == 3 and data["free"].shape[0] == int(data["headings"]) == 8
    assert data["vectors"].shape == (8, 2) and float(data["resolution"]) == pytest.approx(0.05)
    assert data["origin"] == pytest.approx([0.025, 0.025])
    lattice = LatticeSpec.from_free(data["free"], data["weight"], data["step_cost"], float(data["turn_cost"]),
                                    data["vectors"], data["swept"], data["swept_n"])
    total = path_cost(lattice, data["states"])  # the checker's own move rules on the exported lattice
    assert total is not None
    assert total > 20
    # and a goal claimed to be outside the exported grid is rejected once it lies inside
    inside = Certificate("endpoint", data["states"][:1], -1, -1, which="goal", cell=(0, 0))
    assert check(inside, lattice).ok == (not lattice.free[:, 0, 0].any())
