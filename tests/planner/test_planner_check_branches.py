"""The checker's own branches before its kernels, each verdict compared whole: endpoint certificates (outside
the grid, in collision, the allowed headings, the named start states), starts and goals out of range, an
unknown kind and a bottleneck certificate on a lattice without a field. The lattice is small and not square
(3 rows, 5 columns, 4 headings), so that rows and columns cannot be swapped unnoticed."""

from __future__ import annotations

import numpy as np
import pytest

from ark.planner.certificate import Certificate, Verdict, check
from ark.planner.lattice import LatticeSpec, move_vectors, state_index, swept_offsets

ROWS, COLS, K = 3, 5, 4
SHAPE = (ROWS, COLS)
OUTSIDE = Verdict(True, "the endpoint lies outside the grid")
BLOCKED = Verdict(True, "every allowed state of the endpoint is in collision")
HAS_FREE = Verdict(False, "the endpoint has a free state")
ELSEWHERE = Verdict(False, "a start state lies elsewhere than the named cell")
START_FREE = Verdict(False, "a start state is free")
NO_START = Verdict(False, "no start state, or one out of range")
NO_GOAL = Verdict(False, "no goal state, or one out of range")


def _lattice(free: np.ndarray, bottleneck: np.ndarray | None = None) -> LatticeSpec:
    swept, swept_n = swept_offsets(K)
    vectors = move_vectors(K)
    return LatticeSpec.from_free(free, np.ones(SHAPE), np.ones(K), 0.5, vectors, swept, swept_n, bottleneck)


def _free(*blocked: tuple[int, int, int]) -> np.ndarray:
    """Everything free but the (k, row, col) states named."""
    free = np.ones((K, *SHAPE), dtype=bool)
    for k, r, c in blocked:
        free[k, r, c] = False
    return free


def _endpoint(which: str, cell: tuple[int, int], starts: list[int] | None = None, goal_k: int = -1) -> Certificate:
    return Certificate("endpoint", np.array(starts or [], dtype=np.int64), -1, goal_k, which=which, cell=cell)


@pytest.mark.parametrize("cell", [(-1, 0), (ROWS, 0), (0, -1), (0, COLS), (ROWS, COLS)])
def test_an_endpoint_off_the_grid_is_outside(cell: tuple[int, int]) -> None:
    """A goal endpoint one step beyond any edge is certified outside, even with everything free."""
    assert check(_endpoint("goal", cell), _lattice(_free())) == OUTSIDE


@pytest.mark.parametrize("cell", [(0, 0), (ROWS - 1, COLS - 1), (0, COLS - 1), (ROWS - 1, 0), (1, 3)])
def test_an_endpoint_on_the_grid_is_judged_by_its_states(cell: tuple[int, int]) -> None:
    """On the grid (its edges included) an endpoint is in collision only if every allowed state is blocked."""
    r, c = cell
    all_blocked = _lattice(_free(*[(k, r, c) for k in range(K)]))
    assert check(_endpoint("goal", cell), all_blocked) == BLOCKED
    assert check(_endpoint("goal", cell), _lattice(_free())) == HAS_FREE


def test_a_goal_endpoint_with_a_heading_needs_only_that_heading_blocked() -> None:
    """goal_k >= 0 allows that heading only: blocked there suffices; with goal_k -1 every heading counts."""
    lat = _lattice(_free((0, 1, 3)))
    assert check(_endpoint("goal", (1, 3), goal_k=0), lat) == BLOCKED
    assert check(_endpoint("goal", (1, 3), goal_k=1), lat) == HAS_FREE
    assert check(_endpoint("goal", (1, 3)), lat) == HAS_FREE
    lat2 = _lattice(_free((2, 1, 3)))
    assert check(_endpoint("goal", (1, 3), goal_k=2), lat2) == BLOCKED
    assert check(_endpoint("goal", (1, 3), goal_k=0), lat2) == HAS_FREE
    last = _lattice(_free((K - 1, 1, 3)))  # only the last heading blocked: any heading (-1) is still free
    assert check(_endpoint("goal", (1, 3)), last) == HAS_FREE


def test_a_start_endpoint_ignores_the_goal_heading() -> None:
    """A start endpoint is judged by its start states even when the certificate names a goal heading."""
    r, c = 2, 3
    lat = _lattice(_free((0, r, c)))
    assert check(_endpoint("start", (r, c), [state_index(1, r, c - 1, SHAPE)], goal_k=0), lat) == ELSEWHERE
    assert check(_endpoint("start", (r, c), [state_index(1, r, c, SHAPE)], goal_k=0), lat) == START_FREE


def test_a_start_endpoint_is_judged_by_its_own_start_states() -> None:
    """A start endpoint: each named start state must lie at the cell and be blocked; other headings may be free."""
    r, c = 2, 3
    here = [state_index(k, r, c, SHAPE) for k in (1, 3)]
    lat = _lattice(_free((1, r, c), (3, r, c)))
    assert check(_endpoint("start", (r, c), here), lat) == BLOCKED
    assert check(_endpoint("start", (r, c), [*here, state_index(0, r, c, SHAPE)]), lat) == START_FREE
    assert check(_endpoint("start", (r, c), [state_index(1, r, c - 1, SHAPE)]), lat) == ELSEWHERE
    assert check(_endpoint("start", (r, c), [state_index(1, r - 1, c, SHAPE)]), lat) == ELSEWHERE
    assert check(_endpoint("start", (r, c), [state_index(1, c - 1, r, SHAPE)]), lat) == ELSEWHERE  # swapped
    assert check(_endpoint("start", (r, c), []), lat) == BLOCKED


def _unreachable(starts: list[int], goal_cell: int = 7, goal_k: int = -1,
                 goals: list[int] | None = None) -> Certificate:
    reached = np.zeros(K * ROWS * COLS, dtype=bool)
    return Certificate("unreachable", np.array(starts, dtype=np.int64), goal_cell, goal_k, reached=reached,
                       goals=None if goals is None else np.array(goals, dtype=np.int64))


def test_starts_must_exist_and_lie_in_the_lattice() -> None:
    """No start, a negative one or one at n (one past the last state) is refused before anything else."""
    lat = _lattice(_free())
    n = lat.n_states
    assert check(_unreachable([]), lat) == NO_START
    assert check(_unreachable([-1]), lat) == NO_START
    assert check(_unreachable([0, n]), lat) == NO_START
    assert check(_unreachable([n - 1]), lat) != NO_START


def test_goals_must_exist_and_lie_in_the_lattice() -> None:
    """Goal states given outright: none, a negative one or one at n are refused; the last state is accepted."""
    lat = _lattice(_free())
    n = lat.n_states
    assert check(_unreachable([0], goals=[]), lat) == NO_GOAL
    assert check(_unreachable([0], goals=[-1, 3]), lat) == NO_GOAL
    assert check(_unreachable([0], goals=[3, n]), lat) == NO_GOAL
    assert check(_unreachable([0], goals=[n - 1]), lat) != NO_GOAL
    assert check(_unreachable([0], goal_cell=ROWS * COLS - 1), lat) != NO_GOAL
    assert check(_unreachable([0], goal_cell=ROWS * COLS), lat) == NO_GOAL  # every heading's state beyond n


def test_an_unknown_kind_and_a_bottleneck_without_a_field_are_refused() -> None:
    """The kind must be one of the three; a bottleneck certificate needs the lattice's field."""
    lat = _lattice(_free())
    odd = Certificate("guess", np.array([0], dtype=np.int64), 7, -1)
    assert check(odd, lat) == Verdict(False, "unknown certificate kind 'guess'")
    bottleneck = Certificate("optimal", np.array([0], dtype=np.int64), 7, -1, bottleneck=1.0)
    assert check(bottleneck, lat) == Verdict(False, "a bottleneck certificate needs a lattice with a bottleneck field")


def _optimal(lat: LatticeSpec, start: int, goal_cell: int) -> Certificate:
    from ark.planner import search

    out = search.shortest(lat, np.array([start], dtype=np.int64), goal_cell)
    assert out.goal >= 0
    return Certificate("optimal", np.array([start], dtype=np.int64), goal_cell, -1, float(out.label(out.goal)),
                       out.dense_labels(), out.dense_pred(), out.path(), heuristic=out.heuristic.copy())


def test_an_inconsistent_heuristic_at_state_0_is_named() -> None:
    """The first inconsistent state may be state 0 (heading 0 at row 0, column 0): it is rejected and named."""
    lat = _lattice(_free())
    goal = ROWS * COLS - 1
    cert = _optimal(lat, state_index(0, 1, 0, SHAPE), goal)
    assert check(cert, lat) == Verdict(True)
    assert cert.heuristic is not None
    raised = cert.heuristic.copy()
    raised[0, 0] += 100.0  # far above a forward move from (0, 0) plus the bound beyond it
    got = check(Certificate("optimal", cert.starts, goal, -1, cert.cost, cert.labels, cert.pred, cert.path,
                            heuristic=raised), lat)
    assert (got.ok, got.condition, got.state) == (False, 14, 0)


def test_a_tall_lattice_plan_to_its_last_cell_checks() -> None:
    """On a lattice with more rows than columns, a plan to the last cell (the goal mask's last bit) checks."""
    tall = (6, 3)
    swept, swept_n = swept_offsets(K)
    lat = LatticeSpec.from_free(np.ones((K, *tall), dtype=bool), np.ones(tall), np.ones(K), 0.5, move_vectors(K),
                                swept, swept_n)
    cert = _optimal(lat, 0, tall[0] * tall[1] - 1)
    assert check(cert, lat) == Verdict(True)


def test_a_bottleneck_plan_from_one_start_state_checks() -> None:
    """A bottleneck certificate with a single start state (a start pose with its heading) checks."""
    from planner_worlds import two_rooms

    import ark

    result = ark.plan(two_rooms(), (1.0, 1.0, 0.0), "East", resolution=0.1, headings=8, metric="uncertainty-bound")
    assert result.ok and result.lattice is not None and result.certificate.bottleneck is not None
    assert len(result.certificate.starts) == 1
    assert check(result.certificate, result.lattice) == Verdict(True)


def test_a_plan_to_goals_in_two_cells_checks() -> None:
    """Goal states in two cells (as an acquisition goal set has): the search's certificate checks, with the
    turn count left out of the bound (it is defined for one goal cell)."""
    from ark.planner import search

    lat = _lattice(_free())
    goals = np.array([state_index(k, r, COLS - 1, SHAPE) for r in (0, ROWS - 1) for k in range(K)], dtype=np.int64)
    start = np.array([state_index(2, 1, 0, SHAPE)], dtype=np.int64)  # facing away from both goals
    out = search.shortest(lat, start, -1, goals=goals)
    assert out.goal >= 0
    cert = Certificate("optimal", start, -1, -1, float(out.label(out.goal)), out.dense_labels(), out.dense_pred(),
                       out.path(), heuristic=out.heuristic.copy(), goals=goals)
    assert check(cert, lat) == Verdict(True)
