"""Whole verdicts of the shipped checker on small certificates, each pinning a detail the condition tests leave
free: the tolerance's floor for a goal cost below 1, the state named when a path step is not tight, the bound
used when the goals lie in two cells, and a bottleneck plan whose bottleneck is its start cell. The lattice is
the non-square one of ``test_planner_check_branches.py`` (3 rows, 5 columns, 4 headings), everything free."""

from __future__ import annotations

import dataclasses

import numpy as np

from ark.planner import search
from ark.planner.certificate import CONDITIONS, Certificate, Verdict, check
from ark.planner.lattice import LatticeSpec, move_vectors, state_index, swept_offsets

ROWS, COLS, K = 3, 5, 4
SHAPE = (ROWS, COLS)
EAST, WEST = 0, 2  # headings of move_vectors(4): +col, -col


def _lattice(bottleneck: np.ndarray | None = None) -> LatticeSpec:
    """Every state free, unit weights and step costs, turns cost 0.5."""
    swept, swept_n = swept_offsets(K)
    return LatticeSpec.from_free(np.ones((K, *SHAPE), dtype=bool), np.ones(SHAPE), np.ones(K), 0.5, move_vectors(K),
                                 swept, swept_n, bottleneck)


def _optimal(lat: LatticeSpec, start: int, goal_cell: int = -1, goals: np.ndarray | None = None) -> Certificate:
    """The search's certificate (dense labels) for one start state."""
    starts = np.array([start], dtype=np.int64)
    out = search.shortest(lat, starts, goal_cell, goals=goals)
    assert out.goal >= 0
    return Certificate("optimal", starts, goal_cell, -1, float(out.label(out.goal)), out.dense_labels(),
                       out.dense_pred(), out.path(), heuristic=out.heuristic.copy(), goals=goals)


def _fail(code: int, state: int = -1) -> Verdict:
    return Verdict(False, CONDITIONS[code], state, code)


def test_a_cost_off_by_more_than_the_tolerance_floor_is_refused() -> None:
    """The tolerance is 1e-9 * max(1, d*): for d* = 1 (one forward move) a stated cost 1.5e-9 off is refused by
    condition 18, one 0.5e-9 off is accepted."""
    lat = _lattice()
    cert = _optimal(lat, state_index(EAST, 1, 3, SHAPE), 1 * COLS + 4)
    assert cert.cost == 1.0 and check(cert, lat) == Verdict(True)
    assert check(dataclasses.replace(cert, cost=1.0 + 0.5e-9), lat) == Verdict(True)
    assert check(dataclasses.replace(cert, cost=1.0 + 1.5e-9), lat) == _fail(18)
    assert check(dataclasses.replace(cert, cost=1.0 - 1.5e-9), lat) == _fail(18)


def test_a_path_step_that_is_not_tight_names_the_state_it_reaches() -> None:
    """On a three-state path, a label that breaks the first step names the second state, one that breaks the
    second step names the third (never the state the step leaves)."""
    lat = _lattice()
    cert = _optimal(lat, state_index(WEST, 0, 3, SHAPE), 0 * COLS + 1)
    assert cert.path is not None and cert.labels is not None and len(cert.path) == 3
    assert check(cert, lat) == Verdict(True)
    _, middle, last = (int(s) for s in cert.path)
    for state in (middle, last):
        labels = cert.labels.copy()
        labels[state] += 0.25
        assert check(dataclasses.replace(cert, labels=labels), lat) == _fail(17, state)


def _two_cell_goals() -> np.ndarray:
    """Every heading at cells (0, 1) (cell number 1, the lower) and (2, 4)."""
    return np.array([state_index(k, r, c, SHAPE) for r, c in ((0, 1), (2, 4)) for k in range(K)], dtype=np.int64)


def test_a_start_near_the_other_goal_cell_is_not_hidden_by_turns_toward_one_cell() -> None:
    """Goals in two cells: the bound leaves the turn count out. A false certificate: the plan from (0, 3) facing
    west to (0, 1) costs 2, and it names a second, unlabelled start at (2, 3) facing east, one forward move
    (cost 1) from the goal cell (2, 4). Without turns its bound is 1 < 2, so condition 2 refuses it; a bound
    that counted the turns toward (0, 1) alone (the lowest goal cell, or cell 1) would add two turns, reach 2
    and accept it."""
    lat = _lattice()
    goals = _two_cell_goals()
    cert = _optimal(lat, state_index(WEST, 0, 3, SHAPE), goals=goals)
    assert cert.cost == 2.0 and check(cert, lat) == Verdict(True)
    near = state_index(EAST, 2, 3, SHAPE)
    assert cert.labels is not None and cert.labels[near] == np.inf
    # the per-cell heuristic: the exact distance to the nearer goal cell (consistent, 0 on both goal cells)
    h2 = np.array([[min(abs(r - gr) + abs(c - gc) for gr, gc in ((0, 1), (2, 4))) for c in range(COLS)]
                   for r in range(ROWS)], dtype=np.float64)
    exact = dataclasses.replace(cert, heuristic=h2)
    assert check(exact, lat) == Verdict(True)
    for false in (cert, exact):
        assert check(dataclasses.replace(false, starts=np.append(false.starts, near)), lat) == _fail(2, near)


def test_a_bottleneck_plan_whose_bottleneck_is_its_start_cell_checks() -> None:
    """The start cell holds the largest field value (1; every other cell 0), so B* = 1 and no state lies below
    it: the lower-bound half is empty and is not checked (every path reaches B* at its start), and the
    certificate checks."""
    u = np.zeros(SHAPE)
    u[1, 2] = 1.0
    lat = _lattice(u)
    starts = np.array([state_index(EAST, 1, 2, SHAPE)], dtype=np.int64)
    goal_cell = 1 * COLS + 4
    out, limit, below = search.uncertainty(lat, starts, goal_cell)
    assert out.goal >= 0 and limit == 1.0 and below is not None and len(below) == 0
    cert = Certificate("optimal", starts, goal_cell, -1, float(out.label(out.goal)), out.labels, out.pred, out.path(),
                       bottleneck=limit, below=below, heuristic=out.heuristic, labelled=out.states)
    assert cert.cost == 2.0
    assert check(cert, lat) == Verdict(True)
