"""Each condition of the shipped checker is needed (PLAN-9): for every condition code, a certificate from a
real map is tampered so that this condition rejects it and, with only this condition switched off, the same
checker accepts it. Removing any condition from ``ark.planner.certificate`` therefore fails a test here."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

import ark
from ark.planner import search
from ark.planner.certificate import CONDITIONS, Certificate, check, path_cost
from ark.planner.lattice import LatticeSpec
from ark.world.parser import load_world

YORK = Path(__file__).resolve().parents[2] / "maps" / "york-lab.ark"


@pytest.fixture(scope="module")
def york() -> ark.World:
    return load_world(YORK)


@pytest.fixture(scope="module")
def optimal(york: ark.World) -> ark.PlanResult:
    result = ark.plan(york, "RoboticsLab", "Jenkin", resolution=0.2, headings=8)
    assert result.ok and result.checked
    return result


@pytest.fixture(scope="module")
def unreachable(york: ark.World) -> ark.PlanResult:
    result = ark.plan(york, "RoboticsLab", "Jenkin", resolution=0.2, headings=8,
                      closed_doors=[d.name for d in york.doors])
    assert result.reason == "unreachable" and result.checked
    return result


Tamper = Callable[[ark.PlanResult], Iterator[Certificate]]


def _parts(result: ark.PlanResult) -> tuple[Certificate, LatticeSpec, np.ndarray, np.ndarray, np.ndarray]:
    cert, lat = result.certificate, result.lattice
    assert lat is not None and cert.labelled is not None and cert.labels is not None and cert.pred is not None
    return cert, lat, cert.labelled.copy(), cert.labels.copy(), cert.pred.copy()


def _moves(lat: LatticeSpec, s: int) -> list[tuple[int, int]]:
    """(code, target) of the moves out of s (legal or not): 0 turn to k + 1, 1 turn to k - 1, 2 forward."""
    K, (H, W) = lat.headings, lat.shape
    k, cell = divmod(s, H * W)
    r, c = divmod(cell, W)
    dx, dy = (int(v) for v in lat.vectors[k])
    return [(0, ((k + 1) % K) * H * W + cell), (1, ((k - 1) % K) * H * W + cell),
            (2, (k * H + r + dy) * W + c + dx)]


def _cost(lat: LatticeSpec, a: int, b: int) -> float | None:
    return path_cost(lat, np.array([a, b]))


def _blocked_state(lat: LatticeSpec) -> int:
    return int(np.flatnonzero(~lat.is_free()[0].reshape(-1))[0])


def _off_path(cert: Certificate, states: np.ndarray) -> list[int]:
    on_path = set(np.asarray(cert.path).tolist())
    return [i for i, s in enumerate(states.tolist()) if s not in on_path]


def t1(result: ark.PlanResult) -> Iterator[Certificate]:
    """A blocked state, made a start and labelled 0."""
    cert, lat, states, labels, pred = _parts(result)
    s = _blocked_state(lat)
    yield dataclasses.replace(cert, starts=np.append(cert.starts, s), labelled=np.append(states, s),
                              labels=np.append(labels, 0.0), pred=np.append(pred, np.int8(-1)))


def t2(result: ark.PlanResult) -> Iterator[Certificate]:
    """An unlabelled free state near the goal, made a start (its bound is below d*)."""
    cert, lat, states, _, _ = _parts(result)
    labelled = set(states.tolist())
    for s in reversed(np.asarray(cert.path).tolist()):
        for _, t in _moves(lat, s):
            if t not in labelled and 0 <= t < lat.n_states and lat.is_free().reshape(-1)[t]:
                yield dataclasses.replace(cert, starts=np.append(cert.starts, t))


def _repointed(result: ark.PlanResult, want_labelled_source: bool) -> Iterator[Certificate]:
    cert, lat, states, _, pred = _parts(result)
    index = {s: i for i, s in enumerate(states.tolist())}
    K, hw = lat.headings, lat.shape[0] * lat.shape[1]
    for i in _off_path(cert, states)[::7]:
        t = int(states[i])
        k, cell = divmod(t, hw)
        if pred[i] < 0:
            continue
        sources = {0: ((k - 1) % K) * hw + cell, 1: ((k + 1) % K) * hw + cell}
        for code, src in sources.items():
            if code == pred[i]:
                continue
            legal = src in index and _cost(lat, src, t) is not None
            if legal == want_labelled_source:
                changed = pred.copy()
                changed[i] = code
                yield dataclasses.replace(cert, pred=changed)


def t3(result: ark.PlanResult) -> Iterator[Certificate]:
    """A predecessor claim naming a move whose source is not labelled."""
    yield from _repointed(result, want_labelled_source=False)


def t4(result: ark.PlanResult) -> Iterator[Certificate]:
    """A predecessor claim naming a labelled, legal source that is not tight."""
    yield from _repointed(result, want_labelled_source=True)


def t5(result: ark.PlanResult) -> Iterator[Certificate]:
    """An unlabelled free state whose every move leads into the labelled set, made a start labelled 0: its
    moves undercut the labels there (no label claims it as predecessor, so only the triangle inequality sees it)."""
    cert, lat, states, labels, pred = _parts(result)
    labelled = set(states.tolist())
    free = lat.is_free().reshape(-1)
    seen: set[int] = set()
    for s in states.tolist()[::3]:
        for _, z in _moves(lat, s):
            if z in labelled or z in seen or not 0 <= z < lat.n_states or not free[z]:
                continue
            seen.add(z)
            outs = [t for _, t in _moves(lat, z) if _cost(lat, z, t) is not None]
            if outs and all(t in labelled for t in outs):
                yield dataclasses.replace(cert, starts=np.append(cert.starts, z), labelled=np.append(states, z),
                                          labels=np.append(labels, 0.0), pred=np.append(pred, np.int8(-1)))


def t6(result: ark.PlanResult) -> Iterator[Certificate]:
    """No heuristic: the labelled set is too small to bound the moves leaving it."""
    assert result.certificate.heuristic is not None
    yield dataclasses.replace(result.certificate, heuristic=np.zeros_like(result.certificate.heuristic))


def t11(result: ark.PlanResult) -> Iterator[Certificate]:
    """A start state listed twice (one that no label claims as predecessor, so the count of claims holds)."""
    cert, lat, states, labels, pred = _parts(result)
    index = {s: i for i, s in enumerate(states.tolist())}
    for i in np.flatnonzero(pred < 0).tolist():
        claimed = any(t in index and pred[index[t]] == code for code, t in _moves(lat, int(states[i])))
        if not claimed:
            yield dataclasses.replace(cert, labelled=np.append(states, states[i]), labels=np.append(labels, labels[i]),
                                      pred=np.append(pred, pred[i]))


def t12(result: ark.PlanResult) -> Iterator[Certificate]:
    """A NaN in the heuristic, far from every labelled state."""
    h = result.certificate.heuristic.copy()  # type: ignore[union-attr]
    h.reshape(-1)[np.argmax(h)] = np.nan
    yield dataclasses.replace(result.certificate, heuristic=h)


def t13(result: ark.PlanResult) -> Iterator[Certificate]:
    """A heuristic slightly above 0 at the goal cell."""
    h = result.certificate.heuristic.copy()  # type: ignore[union-attr]
    h.reshape(-1)[result.certificate.goal_cell] = 1e-6
    yield dataclasses.replace(result.certificate, heuristic=h)


def t14(result: ark.PlanResult) -> Iterator[Certificate]:
    """A heuristic raised far above its neighbours at a cell the plan drives through (it could hide a cheaper
    route)."""
    h = result.certificate.heuristic.copy()  # type: ignore[union-attr]
    path = np.asarray(result.certificate.path)
    h.reshape(-1)[int(path[len(path) // 2]) % h.size] += 100.0
    yield dataclasses.replace(result.certificate, heuristic=h)


def t15(result: ark.PlanResult) -> Iterator[Certificate]:
    """The path with its first steps cut off, so it starts at a non-start state."""
    path = np.asarray(result.certificate.path)
    starts = set(result.certificate.starts.tolist())
    cut = next(i for i, s in enumerate(path.tolist()) if s not in starts)
    yield dataclasses.replace(result.certificate, path=path[cut:])


def t16(result: ark.PlanResult) -> Iterator[Certificate]:
    """The path with a step skipped (a jump that is not a move)."""
    path = np.asarray(result.certificate.path)
    for i in range(1, len(path) - 1):
        if _cost(result.lattice, int(path[i - 1]), int(path[i + 1])) is None:  # type: ignore[arg-type]
            yield dataclasses.replace(result.certificate, path=np.delete(path, i))


def t17(result: ark.PlanResult) -> Iterator[Certificate]:
    """The path with a there-and-back turn inserted: legal, but a step is not tight."""
    cert, lat, states, _, _ = _parts(result)
    labelled = set(states.tolist())
    path = np.asarray(cert.path)
    for i, s in enumerate(path.tolist()):
        for _, t in _moves(lat, s)[:2]:
            if t in labelled and _cost(lat, s, t) is not None:
                yield dataclasses.replace(cert, path=np.insert(path, i + 1, [t, s]))


def t18(result: ark.PlanResult) -> Iterator[Certificate]:
    """A claimed cost other than the least goal label."""
    yield dataclasses.replace(result.certificate, cost=result.certificate.cost + 0.5)


def t8(result: ark.PlanResult) -> Iterator[Certificate]:
    """A blocked state added to the reached set."""
    cert, lat = result.certificate, result.lattice
    assert lat is not None and cert.reached is not None
    yield dataclasses.replace(cert, reached=np.append(cert.reached, _blocked_state(lat)))


def t9(result: ark.PlanResult) -> Iterator[Certificate]:
    """A non-start state dropped from the reached set."""
    cert = result.certificate
    reached = np.asarray(cert.reached)
    starts = set(cert.starts.tolist())
    for i in range(len(reached) // 2, len(reached)):
        if int(reached[i]) not in starts:
            yield dataclasses.replace(cert, reached=np.delete(reached, i))
            return


def t10(result: ark.PlanResult) -> Iterator[Certificate]:
    """The goal's whole closed component added to the reached set (closed, but holding a goal state)."""
    cert, lat = result.certificate, result.lattice
    assert lat is not None
    hw = lat.shape[0] * lat.shape[1]
    free = lat.is_free().reshape(-1)
    free_goal = [k * hw + cert.goal_cell for k in range(lat.headings) if free[k * hw + cert.goal_cell]]
    start_cell = int(cert.starts[0]) % hw
    flood = search.shortest(lat, np.array(free_goal[:1]), start_cell)  # cannot reach the start: floods
    assert flood.goal < 0
    yield dataclasses.replace(cert, reached=np.concatenate([np.asarray(cert.reached), flood.states]))


def t20(result: ark.PlanResult) -> Iterator[Certificate]:
    """An empty reached set: trivially closed and goal-free, but without the start."""
    yield dataclasses.replace(result.certificate, reached=np.zeros(0, dtype=np.int64))


OPTIMAL: dict[int, Tamper] = {1: t1, 2: t2, 3: t3, 4: t4, 5: t5, 6: t6, 11: t11, 12: t12, 13: t13, 14: t14,
                              15: t15, 16: t16, 17: t17, 18: t18}
UNREACHABLE: dict[int, Tamper] = {8: t8, 9: t9, 10: t10, 20: t20}


def test_plan_9_every_condition_has_its_tampering() -> None:
    """PLAN-9: the tamperings below cover every condition the checker has."""
    assert set(OPTIMAL) | set(UNREACHABLE) == set(CONDITIONS)


def _isolates(code: int, tampered: Iterator[Certificate], lat: LatticeSpec) -> bool:
    for cert in tampered:
        verdict = check(cert, lat)
        if verdict.condition == code and check(cert, lat, without=frozenset({code})).ok:
            return True
    return False


@pytest.mark.parametrize("code", sorted(OPTIMAL))
def test_plan_9_condition_is_needed_optimal(code: int, optimal: ark.PlanResult) -> None:
    """PLAN-9: a tampered optimal certificate that this condition alone rejects."""
    assert optimal.lattice is not None and check(optimal.certificate, optimal.lattice).ok
    assert _isolates(code, OPTIMAL[code](optimal), optimal.lattice), CONDITIONS[code]


@pytest.mark.parametrize("code", sorted(UNREACHABLE))
def test_plan_9_condition_is_needed_unreachable(code: int, unreachable: ark.PlanResult) -> None:
    """PLAN-9: a tampered no-path certificate that this condition alone rejects."""
    assert unreachable.lattice is not None and check(unreachable.certificate, unreachable.lattice).ok
    assert _isolates(code, UNREACHABLE[code](unreachable), unreachable.lattice), CONDITIONS[code]
