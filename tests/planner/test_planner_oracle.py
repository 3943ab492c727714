"""Oracle tests: on random small lattices, each metric's optimum equals scipy.sparse.csgraph's on the explicit graph."""

from __future__ import annotations

import math

import numpy as np
import planner_oracle as oracle
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ark
from ark.planner.certificate import Certificate, check
from ark.planner.lattice import LatticeSpec, move_vectors, swept_offsets
from ark.planner.search import shortest, uncertainty
from ark.world.model import Cylinder, Wall, World

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def problems(draw: st.DrawFn) -> tuple[LatticeSpec, np.ndarray, int, int]:
    K = draw(st.sampled_from([4, 8, 16]))
    H = draw(st.integers(2, 6))
    W = draw(st.integers(2, 6))
    density = draw(st.sampled_from([0.6, 0.8, 0.95]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    same_for_all = draw(st.booleans())  # a circular footprint frees a cell for every heading alike
    if same_for_all:
        free = np.repeat((rng.random((H, W)) < density)[None], K, axis=0)
    else:
        free = rng.random((K, H, W)) < density
    integer_costs = draw(st.booleans())  # the steps metric, and exact ties
    if integer_costs:
        weight, step, turn = np.ones((H, W)), np.ones(K), 1.0
    else:
        weight = 1.0 + 2.0 * rng.random((H, W))
        vecs = move_vectors(K)
        step = np.hypot(vecs[:, 0], vecs[:, 1]) * 0.05
        turn = float(draw(st.sampled_from([0.01, 0.05, 0.3])))
    u = np.round(rng.random((H, W)) * 4) / 2  # few distinct values: bottleneck ties
    swept, swept_n = swept_offsets(K)
    start_cell = draw(st.integers(0, H * W - 1))
    any_start = draw(st.booleans())
    heads = range(K) if any_start else [draw(st.integers(0, K - 1))]
    starts = np.array([k * H * W + start_cell for k in heads if free[k].reshape(-1)[start_cell]], dtype=np.int64)
    if len(starts) == 0:
        starts = np.array([k * H * W + start_cell for k in heads][:1], dtype=np.int64)
        free.reshape(-1)[starts] = True
    lattice = LatticeSpec.from_free(np.ascontiguousarray(free), weight, step, turn, move_vectors(K), swept, swept_n, u)
    goal_cell = draw(st.integers(0, H * W - 1))
    goal_k = draw(st.integers(-1, K - 1))
    return lattice, starts, goal_cell, goal_k


def _certificate(lat: LatticeSpec, starts: np.ndarray, goal_cell: int, goal_k: int, out, limit=None, below=None):  # type: ignore[no-untyped-def]
    if out.goal < 0:
        return Certificate("unreachable", starts, goal_cell, goal_k, reached=out.settled)
    return Certificate(
        "optimal", starts, goal_cell, goal_k, cost=out.label(out.goal), labels=out.labels, pred=out.pred,
        labelled=out.states, path=out.path(), bottleneck=limit, below=below, heuristic=out.heuristic,
    )


@SETTINGS
@given(problems())
def test_plan_4_additive_cost_equals_csgraph_oracle(problem: tuple[LatticeSpec, np.ndarray, int, int]) -> None:
    """PLAN-4 PLAN-7 PLAN-8: least cost equals scipy dijkstra on the explicit lattice; certificates check."""
    lat, starts, goal_cell, goal_k = problem
    out = shortest(lat, starts, goal_cell, goal_k)
    expected = oracle.best_cost(lat.is_free(), lat.weight, lat.step_cost, lat.turn_cost, starts, goal_cell, goal_k)
    got = float(out.label(out.goal)) if out.goal >= 0 else math.inf
    assert got == expected or math.isclose(got, expected, rel_tol=1e-9)
    cert = _certificate(lat, starts, goal_cell, goal_k, out)
    verdict = check(cert, lat)
    assert verdict.ok, verdict
    if out.goal >= 0:
        path = out.path()
        assert path[0] in starts
        edges = {(a, b) for a, b, _ in oracle.edges(lat.is_free(), lat.weight, lat.step_cost, lat.turn_cost)}
        assert all((a, b) in edges for a, b in zip(path[:-1].tolist(), path[1:].tolist(), strict=True))


@SETTINGS
@given(problems())
def test_plan_5_bottleneck_equals_threshold_oracle(problem: tuple[LatticeSpec, np.ndarray, int, int]) -> None:
    """PLAN-5 PLAN-8: the uncertainty metric's bottleneck is the least feasible threshold; ties go to the cheapest."""
    lat, starts, goal_cell, goal_k = problem
    assert lat.bottleneck is not None
    out, limit, below = uncertainty(lat, starts, goal_cell, goal_k)
    expected = oracle.best_bottleneck(lat.is_free(), lat.bottleneck, starts, goal_cell, goal_k)
    if out.goal < 0:
        assert expected == math.inf
        return
    assert limit == expected
    sub = lat.free & (lat.bottleneck <= expected)[None]
    cheapest = oracle.best_cost(sub, lat.weight, lat.step_cost, lat.turn_cost, starts, goal_cell, goal_k)
    assert math.isclose(float(out.label(out.goal)), cheapest, rel_tol=1e-9)
    verdict = check(_certificate(lat, starts, goal_cell, goal_k, out, limit, below), lat)
    assert verdict.ok, verdict


@SETTINGS
@given(problems())
def test_plan_8_unreachable_goals_are_certified(problem: tuple[LatticeSpec, np.ndarray, int, int]) -> None:
    """PLAN-8: when the oracle finds no path, the search says so and its closed reached set checks."""
    lat, starts, goal_cell, goal_k = problem
    out = shortest(lat, starts, goal_cell, goal_k)
    reach = oracle.reachable(lat.is_free(), starts)
    goals = set(oracle.goal_states(lat.free.shape, goal_cell, goal_k))
    assert (out.goal < 0) == (not reach & goals)
    if out.goal < 0:
        assert set(np.nonzero(out.settled)[0].tolist()) == reach
        assert check(_certificate(lat, starts, goal_cell, goal_k, out), lat).ok


def test_plan_3_swept_cells_match_sampling() -> None:
    """PLAN-3: the swept-cell tables equal a dense sampling of each move's segment; diagonals touch both sides."""
    for K in (4, 8, 16):
        offsets, counts = swept_offsets(K)
        for k, (dx, dy) in enumerate(move_vectors(K).tolist()):
            got = {tuple(v) for v in offsets[k, : counts[k]].tolist()}
            assert got == oracle.sampled_swept(dx, dy), (K, dx, dy)
    offsets, counts = swept_offsets(16)
    vectors = move_vectors(16).tolist()
    table = {tuple(v): {tuple(o) for o in offsets[k, : counts[k]].tolist()} for k, v in enumerate(vectors)}
    assert table[(1, 1)] == {(1, 0), (0, 1), (1, 1)}
    assert table[(2, 1)] == {(1, 0), (1, 1), (2, 1)}
    assert table[(1, 0)] == {(1, 0)}


def test_plan_3_heading_vectors_are_the_issued_ones() -> None:
    """PLAN-3: K=4 axis steps, K=8 adds diagonals, K=16 adds the eight knight moves; counter-clockwise order."""
    assert [tuple(v) for v in move_vectors(4).tolist()] == oracle.VECTORS[4]
    assert [tuple(v) for v in move_vectors(8).tolist()] == oracle.VECTORS[8]
    assert [tuple(v) for v in move_vectors(16).tolist()] == oracle.VECTORS[16]


@st.composite
def small_worlds(draw: st.DrawFn) -> tuple[World, tuple[float, float], tuple[float, float]]:
    """Random 2 m x 1.5 m worlds with a few walls and pillars, and two random points."""
    coord = st.floats(0.05, 1.95)
    items: list[Wall | Cylinder] = []
    for i in range(draw(st.integers(0, 3))):
        items.append(Wall(f"w{i}", (draw(coord), draw(coord) * 0.75), (draw(coord), draw(coord) * 0.75)))
    for i in range(draw(st.integers(0, 2))):
        items.append(Cylinder(f"c{i}", (draw(coord), draw(coord) * 0.75), draw(st.floats(0.05, 0.3))))
    world = World("random", (0.0, 2.0), (0.0, 1.5), obstacles=tuple(items))
    return world, (draw(coord), draw(coord) * 0.75), (draw(coord), draw(coord) * 0.75)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_worlds(), st.sampled_from(["steps", "shortest", "clearance"]), st.sampled_from([4, 8, 16]))
def test_plan_8_pipeline_cost_equals_oracle_on_random_worlds(
    case: tuple[World, tuple[float, float], tuple[float, float]], metric: str, headings: int
) -> None:
    """PLAN-8: through ark.plan (rasterise, resolve endpoints, search, check), the answer matches csgraph."""
    world, a, b = case
    result = ark.plan(world, a, b, metric=metric, resolution=0.1, headings=headings, footprint=0.12)
    assert result.checked, result.reason
    if result.reason not in ("ok", "unreachable"):
        return
    lat = result.lattice
    assert lat is not None
    cert = result.certificate
    free = lat.is_free()
    expected = oracle.best_cost(free, lat.weight, lat.step_cost, lat.turn_cost, cert.starts, cert.goal_cell, -1)
    if result.ok:
        assert math.isclose(result.cost, expected, rel_tol=1e-9, abs_tol=1e-12)
    else:
        assert expected == math.inf
