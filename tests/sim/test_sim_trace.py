"""The trace (CSV round trip, digest) and the plot's sonar hit points."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import pytest

import ark.params
from ark.sim.plot import hit_points, plot_result
from ark.sim.runner import simulate
from ark.sim.scenario import Box, Scenario
from ark.sim.trace import Row, Trace
from ark.style import MARKS
from ark.world.model import Wall, World

P = ark.params.load()
ROOM = World("room", (0.0, 6.0), (0.0, 4.0), obstacles=(
    Wall("s", (0.0, 0.0), (6.0, 0.0)), Wall("e", (6.0, 0.0), (6.0, 4.0)),
    Wall("n", (6.0, 4.0), (0.0, 4.0)), Wall("w", (0.0, 4.0), (0.0, 0.0))))


def test_trace_csv_round_trips_every_float() -> None:
    """SIM-15: the CSV gives back every float bit for bit, with the winner and clamp columns."""
    s = Scenario(start=(1.0, 2.0, 0.0), goals=((4.5, 2.2, None),), world=ROOM,
                 boxes=(Box("b", (3.0, 2.0), (0.3, 0.3)),), duration=5.0)
    trace = simulate(s).trace
    rows = list(csv.reader(io.StringIO(trace.to_csv())))
    assert rows[0] == trace.header()
    for text, row in zip(rows[1:], trace.rows, strict=True):
        assert [float(v) for v in text[:7]] == [row.t, row.x, row.y, row.theta, row.v, row.cmd_v, row.cmd_omega]
        assert text[7] == row.winner and text[8] == str(int(row.clamped))
        assert tuple(float(v) for v in text[10:]) == row.ranges
    assert {r.winner for r in trace.rows} <= {"escape", "avoid", "move", "none"}


def test_digest_changes_with_any_bit() -> None:
    """SIM-7: the digest sees a change in the last bit of one range."""
    row = Row(0.0, 1.0, 2.0, 0.5, 0.1, 0.2, 0.0, "move", False, 0.0, (1.0,) * 12)
    nudged = Row(0.0, 1.0, 2.0, 0.5, 0.1, 0.2, 0.0, "move", False, 0.0, (math.nextafter(1.0, 2.0),) + (1.0,) * 11)
    assert Trace([row]).digest() != Trace([nudged]).digest()
    assert Trace([row]).digest() == Trace([row]).digest()


def test_hit_points_are_the_echoes_in_world_coordinates() -> None:
    """SIM-15: a hit lies at the rim plus the range along the sensor's bearing, only for ranges below the threshold."""
    ranges = (0.5,) + (5.0,) * 11
    row = Row(0.0, 1.0, 2.0, math.pi / 2, 0.0, 0.0, 0.0, "avoid", False, 0.0, ranges)
    hits = hit_points(row, P.sonar_bearings, P.radius, P.avoid_distance)
    assert len(hits) == 1
    assert hits[0] == pytest.approx((1.0, 2.0 + P.radius + 0.5))


def test_plot_marks_behaviour_takeovers(tmp_path: Path) -> None:
    """SIM-15: a run where avoid takes over draws avoid hits; the file is written."""
    s = Scenario(start=(1.0, 2.0, 0.0), goals=((5.0, 2.0, None),), world=ROOM,
                 boxes=(Box("b", (3.0, 2.0), (0.3, 0.8)),), duration=8.0)
    result = simulate(s)
    assert any(r.winner == "avoid" for r in result.trace.rows)
    out = plot_result(result, tmp_path / "run.svg")
    text = out.read_text()
    assert all(MARKS[k].label in text for k in ("hit-avoid", "plan", "driven"))
