"""The certificate checker accepts the planner's certificates and rejects every corrupted one."""

from __future__ import annotations

import ast
import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from planner_worlds import two_rooms

import ark
from ark.planner.certificate import Certificate, check
from ark.planner.lattice import pack_mask, state_parts


def _dense(result: ark.PlanResult) -> ark.PlanResult:
    """The result with its certificate spread over every state (``inf`` / False where unlabelled), the form
    the checker also accepts, so a test can corrupt any state by index."""
    cert, n = result.certificate, result.grid.n_states
    changes: dict[str, object] = {}
    if cert.labelled is not None and cert.labels is not None and cert.pred is not None:
        labels, pred = np.full(n, np.inf), np.full(n, -1, dtype=np.int8)
        labels[cert.labelled], pred[cert.labelled] = cert.labels, cert.pred
        changes.update(labelled=None, labels=labels, pred=pred)
    if cert.reached is not None:
        reached = np.zeros(n, dtype=bool)
        reached[np.asarray(cert.reached)] = True
        changes["reached"] = reached
    dense = dataclasses.replace(cert, **changes)  # type: ignore[arg-type]
    assert result.lattice is not None and check(dense, result.lattice).ok
    return dataclasses.replace(result, certificate=dense)


@pytest.fixture(scope="module")
def optimal() -> ark.PlanResult:
    result = ark.plan(two_rooms(), "West", "East", resolution=0.1, headings=8)
    assert result.ok and result.checked
    return _dense(result)


@pytest.fixture(scope="module")
def unreachable() -> ark.PlanResult:
    result = ark.plan(two_rooms("closed"), "West", "East", resolution=0.1, headings=8)
    assert result.reason == "unreachable" and result.checked
    return _dense(result)


def _recheck(result: ark.PlanResult, **changes: object) -> bool:
    assert result.lattice is not None
    return check(dataclasses.replace(result.certificate, **changes), result.lattice).ok


def test_plan_9_lowered_label_is_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: lowering one label (on the path, or anywhere labelled) breaks tightness or the triangle inequality."""
    cert = optimal.certificate
    assert cert.labels is not None
    for s in (int(cert.path[len(cert.path) // 2]), int(np.flatnonzero(np.isfinite(cert.labels))[-1])):  # type: ignore[index]
        labels = cert.labels.copy()
        labels[s] -= 0.01
        assert not _recheck(optimal, labels=labels)


def test_plan_9_dropped_label_or_predecessor_is_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: dropping a labelled state (its successors lose their predecessor) or a predecessor move is caught."""
    cert = optimal.certificate
    assert cert.labels is not None and cert.pred is not None and cert.path is not None
    labels = cert.labels.copy()
    labels[int(cert.path[3])] = np.inf
    assert not _recheck(optimal, labels=labels)
    pred = cert.pred.copy()
    s = int(cert.path[5])
    pred[s] = (pred[s] + 1) % 3  # claim it was reached by another move
    assert not _recheck(optimal, pred=pred)


def test_plan_9_dropped_edge_is_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: the certificate does not check against a lattice missing one of the path's edges."""
    lat = optimal.lattice
    assert lat is not None and optimal.certificate.path is not None
    k, r, c = state_parts(int(optimal.certificate.path[6]), lat.shape)
    free = lat.is_free().copy()
    free[k, r, c] = False
    assert not check(optimal.certificate, dataclasses.replace(lat, free_bits=pack_mask(free))).ok


def test_plan_9_path_through_occupied_cell_is_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: a path rerouted through an occupied cell fails the legality check."""
    cert = optimal.certificate
    lat = optimal.lattice
    assert cert.path is not None and lat is not None
    blocked = np.flatnonzero(~lat.free.reshape(-1))
    path = cert.path.copy()
    path[len(path) // 2] = blocked[len(blocked) // 2]
    assert not _recheck(optimal, path=path)


def test_plan_9_wrong_cost_or_truncated_path_is_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: claiming another cost, or a path that stops short of the goal, is rejected."""
    cert = optimal.certificate
    assert cert.path is not None
    assert not _recheck(optimal, cost=cert.cost - 0.05)
    assert not _recheck(optimal, path=cert.path[:-2])
    assert not _recheck(optimal, path=cert.path[1:])


def test_plan_9_inflated_heuristic_is_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: a heuristic that overestimates (and so could hide a cheaper route) fails the consistency check."""
    h = optimal.certificate.heuristic
    assert h is not None and np.isfinite(h).any()
    raised = h.copy()
    path = optimal.certificate.path
    assert path is not None
    _, r, c = state_parts(int(path[len(path) // 2]), optimal.grid.shape)  # a cell the plan drives through
    raised[r, c] += 1.0
    assert not _recheck(optimal, heuristic=raised)
    nonzero_goal = h.copy()
    nonzero_goal.reshape(-1)[optimal.certificate.goal_cell] = 0.5
    assert not _recheck(optimal, heuristic=nonzero_goal)
    # without the heuristic the labelled set is too small to prove anything: the frontier condition fails
    assert not _recheck(optimal, heuristic=np.zeros_like(h))


def test_plan_9_reached_set_corruptions_are_rejected(unreachable: ark.PlanResult) -> None:
    """PLAN-9: an unreachable certificate must be closed, hold the start and exclude every goal state."""
    cert = unreachable.certificate
    lat = unreachable.lattice
    assert cert.reached is not None and lat is not None
    inner = np.flatnonzero(cert.reached)
    reached = cert.reached.copy()
    reached[inner[len(inner) // 2]] = False  # no longer closed (or no longer holds the start)
    assert not _recheck(unreachable, reached=reached)
    reached = cert.reached.copy()
    reached[cert.starts] = False
    assert not _recheck(unreachable, reached=reached)
    reached = cert.reached.copy()
    reached[cert.goal_cell] = True  # a goal state (heading 0) in the set
    assert not _recheck(unreachable, reached=reached)
    # the same reached set says nothing once the door opens
    opened = ark.plan(two_rooms("open"), "West", "East", resolution=0.1, headings=8)
    assert opened.lattice is not None
    assert not check(cert, opened.lattice).ok


def test_plan_9_bottleneck_certificate_checks_both_halves() -> None:
    """PLAN-9: for the uncertainty metric, a lower or higher claimed bottleneck is rejected."""
    result = ark.plan(two_rooms(), "West", "East", resolution=0.1, headings=8, metric="uncertainty-bound")
    assert result.ok and result.checked and result.bottleneck is not None
    u = result.lattice.bottleneck  # type: ignore[union-attr]
    assert u is not None
    values = np.unique(u)
    lower = values[values < result.bottleneck]
    higher = values[values > result.bottleneck]
    assert len(lower) and len(higher)
    assert not _recheck(result, bottleneck=float(lower[-1]))
    assert not _recheck(result, bottleneck=float(higher[0]))


def test_plan_9_endpoint_certificates() -> None:
    """PLAN-9: a goal in collision is certified by its blocked states; the checker rejects it at a free cell."""
    result = ark.plan(two_rooms(), "West", "Pillar", resolution=0.1, headings=8)
    assert result.reason == "goal-in-collision" and result.checked
    other = ark.plan(two_rooms(), "West", "East", resolution=0.1, headings=8)
    r, c = other.grid.cell_of(7.0, 3.0)  # type: ignore[misc]
    assert not _recheck(result, cell=(r, c), goal_cell=r * other.grid.shape[1] + c)


def test_plan_10_certificate_module_does_not_import_search() -> None:
    """PLAN-10: certificate.py imports nothing from the search, statically and at run time."""
    source = Path(ark.planner.certificate.__file__).read_text()
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    assert not any("search" in n or n in ("ark.planner.api", "ark.planner") for n in names), names
    code = "import sys, ark.planner.certificate; print('ark.planner.search' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_plan_9_certificate_kind_is_recorded(optimal: ark.PlanResult, unreachable: ark.PlanResult) -> None:
    """PLAN-9: ok plans carry label certificates, no-path results closed reached sets."""
    assert isinstance(optimal.certificate, Certificate)
    assert optimal.certificate.kind == "optimal" and unreachable.certificate.kind == "unreachable"
    assert optimal.certificate.labelled_states > len(optimal.poses)


def test_plan_9_a_faulty_search_never_yields_an_ok_plan(monkeypatch: pytest.MonkeyPatch) -> None:
    """PLAN-9: if the search returned a wrong answer, plan() reports the rejected certificate instead of a plan."""
    from ark.planner import api, search

    def broken(lattice, starts, goal_cell, goal_k=-1):  # type: ignore[no-untyped-def]
        out = search.shortest(lattice, starts, goal_cell, goal_k)
        out.labels[np.isfinite(out.labels) & (out.labels > 0)] *= 0.9  # claims every state is 10 % cheaper
        return out

    monkeypatch.setattr(api, "shortest", broken)
    result = ark.plan(two_rooms(), "West", "East", resolution=0.1, headings=8)
    assert not result.ok and result.reason.startswith("certificate-rejected") and not result.checked
    assert result.poses == ()
