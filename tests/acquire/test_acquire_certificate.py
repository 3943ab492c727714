"""The goal-set / uncertainty certificate checker: it accepts the planner's answers and rejects corruptions (ACQ-6)."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from acquire_worlds import room_behind_walls

import ark
from ark.params import load as load_params
from ark.planner.acquire import acquire_goals, plan_acquire
from ark.planner.goalset import move_lengths
from ark.planner.label_certificate import LabelCertificate, LabelProblem, check
from ark.planner.uncertainty import fix_states
from ark.world.visibility import Camera

CAMERA = Camera.from_params(load_params())


def _problem(answer: ark.PlanResult, goal: np.ndarray, fix: np.ndarray, starts: np.ndarray) -> LabelProblem:
    assert answer.lattice is not None
    return LabelProblem(answer.lattice, starts, goal, fix, move_lengths(answer.grid))


def _acquire(height: float, metric: str) -> tuple[LabelCertificate, LabelProblem]:
    answer = plan_acquire(room_behind_walls(height), (1.0, 3.0, 0.0), "dial", resolution=0.2, headings=8,
                          metric=metric)
    grid = answer.plan.grid
    goal = acquire_goals(grid, answer.landmark, CAMERA)
    fix = fix_states(grid) if metric == "uncertainty" else np.zeros(grid.free.shape, dtype=bool)
    cell = grid.cell_of(1.0, 3.0)
    assert cell is not None
    starts = np.array([(0 * grid.shape[0] + cell[0]) * grid.shape[1] + cell[1]])
    cert = answer.plan.certificate
    assert isinstance(cert, LabelCertificate)
    problem = _problem(answer.plan, goal, fix, starts)
    assert check(cert, problem).ok
    return cert, problem


def _lone(cert: LabelCertificate) -> int:
    """A label with a > 0 that is the only one at its state."""
    states, counts = np.unique(cert.state, return_counts=True)
    lone = set(states[counts == 1].tolist())
    return next(i for i in range(len(cert.a)) if cert.a[i] > 0 and int(cert.state[i]) in lone)


def _drop(cert: LabelCertificate, i: int) -> LabelCertificate:
    keep = np.arange(len(cert.a)) != i
    return dataclasses.replace(cert, a=cert.a[keep], x=cert.x[keep], state=cert.state[keep])


@pytest.mark.parametrize("metric", ["shortest", "uncertainty"])
def test_acq_6_corrupted_optimality_certificates_are_rejected(metric: str) -> None:
    """ACQ-6: dropping a needed label, lowering the claimed value, raising a label, breaking or shortening the path,
    or faking the first phase's bound each make the checker reject the certificate."""
    cert, problem = _acquire(1.2, metric)
    assert cert.kind == "optimal" and cert.path is not None and len(cert.path) > 3
    mutants = [
        dataclasses.replace(cert, value=cert.value * 0.9),
        dataclasses.replace(cert, path=cert.path[:-1]),
        dataclasses.replace(cert, path=np.delete(cert.path, len(cert.path) // 2)),
        dataclasses.replace(cert, a=cert.a + np.where(np.arange(len(cert.a)) == _lone(cert), 5.0, 0.0)),
        _drop(cert, _lone(cert)),
        dataclasses.replace(cert, state=np.where(np.arange(len(cert.a)) == 0, cert.state[0] + 1, cert.state)),
    ]
    if cert.first is not None:
        mutants.append(dataclasses.replace(cert, first=dataclasses.replace(cert.first, value=cert.first.value * 0.5)))
        mutants.append(dataclasses.replace(cert, limit=cert.limit * 1.5))
        mutants.append(dataclasses.replace(cert, first=_drop(cert.first, _lone(cert.first))))
    for i, bad in enumerate(mutants):
        assert not check(bad, problem).ok, i


def test_acq_6_corrupted_cannot_certificates_are_rejected() -> None:
    """ACQ-6: a "cannot" certificate with a label removed (no longer closed), with a label on an acquiring state, or
    claimed with a goal mask that holds a reachable state, is rejected."""
    cert, problem = _acquire(2.5, "shortest")
    assert cert.kind == "unreachable"
    assert not check(_drop(cert, len(cert.a) // 2), problem).ok
    goal_state = int(np.flatnonzero(problem.goal.reshape(-1))[0])
    planted = dataclasses.replace(cert, a=np.append(cert.a, 1.0), x=np.append(cert.x, 0.0),
                                  state=np.append(cert.state, goal_state))
    assert not check(planted, problem).ok
    reachable_goal = problem.goal.copy()
    reachable_goal.reshape(-1)[int(cert.state[-1])] = True
    assert not check(cert, dataclasses.replace(problem, goal=reachable_goal)).ok


def test_acq_6_checker_imports_no_search_code() -> None:
    """ACQ-6: the checker module imports neither the label search nor the place-goal search."""
    path = Path(__file__).resolve().parents[2] / "ark" / "planner" / "label_certificate.py"
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
    assert not names & {"ark.planner.labels", "ark.planner.search", "ark.planner.goalset", "ark.planner.api"}
