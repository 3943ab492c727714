"""Planning at scale: the lattice limit comes from the memory available (PLAN-18); the search takes any set
of goal states with a heuristic that stays consistent for it, and its certificate checks (PLAN-8, PLAN-9)."""

from __future__ import annotations

import numpy as np
import pytest
from planner_worlds import two_rooms

import ark
from ark.planner import api, search
from ark.planner.certificate import Certificate, check
from ark.planner.grid import Grid
from ark.planner.metrics import build_lattice


def test_plan_18_limit_is_sized_from_available_memory(monkeypatch: pytest.MonkeyPatch) -> None:
    """PLAN-18: no fixed cap; a lattice whose worst case needs more bytes than are available is refused, the
    message naming both figures; an explicit max_states still applies."""
    world = two_rooms()
    need = api.bytes_needed(80 * 40, 8)  # 8 m x 4 m at 0.1 m
    monkeypatch.setattr(api, "memory_available", lambda: need - 1)
    with pytest.raises(ark.InvalidArgument, match=rf"{need} bytes but {need - 1} are available"):
        ark.plan(world, "West", "East", resolution=0.1, headings=8)
    monkeypatch.setattr(api, "memory_available", lambda: need)
    assert ark.plan(world, "West", "East", resolution=0.1, headings=8).ok
    with pytest.raises(ark.InvalidArgument, match="is more than 1000"):
        ark.plan(world, "West", "East", resolution=0.1, headings=8, max_states=1000)
    assert api.memory_available() > 0


def test_plan_18_memory_grows_with_the_states_touched() -> None:
    """PLAN-18: the search's tables hold the touched states only: a straight plan labels a sliver of the lattice."""
    grid = Grid.from_world(two_rooms(), resolution=0.05, headings=16)
    result = ark.plan(grid, (0.5, 0.5), (3.5, 0.5))
    assert result.ok and result.checked
    assert result.certificate.labelled_states < grid.n_states / 100


def test_plan_8_goal_sets_search_and_certify() -> None:
    """PLAN-8 PLAN-9: a goal that is any of several states (cells and headings) costs the least of the single
    goals; the heuristic stays consistent for the set and the certificate over the set checks."""
    grid = Grid.from_world(two_rooms(), resolution=0.1, headings=8)
    lat = build_lattice(grid, "shortest")
    H, W = grid.shape
    start = grid.cell_of(0.5, 0.5)
    assert start is not None
    starts = np.array([k * H * W + start[0] * W + start[1] for k in range(8)], dtype=np.int64)
    rng = np.random.default_rng(4)
    free = np.flatnonzero(grid.free.reshape(-1))
    for _ in range(3):
        goals = np.sort(rng.choice(free, size=5, replace=False)).astype(np.int64)
        singles = [search.shortest(lat, starts, int(g) % (H * W), int(g) // (H * W)) for g in goals]
        best = min(o.label(o.goal) for o in singles if o.goal >= 0)
        out = search.shortest(lat, starts, -1, goals=goals)
        assert out.goal in set(goals.tolist()) and out.label(out.goal) == pytest.approx(best, rel=1e-12)
        cert = Certificate("optimal", starts, -1, -1, out.label(out.goal), out.labels, out.pred, out.path(),
                           heuristic=out.heuristic, labelled=out.states, goals=goals)
        assert check(cert, lat).ok
        assert not check(Certificate("optimal", starts, -1, -1, out.label(out.goal) * 0.9, out.labels * 0.9,
                                     out.pred, out.path(), heuristic=out.heuristic, labelled=out.states,
                                     goals=goals), lat).ok
