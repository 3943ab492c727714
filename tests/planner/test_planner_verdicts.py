"""The checker's verdicts in full: every rejection names its condition, its message and its state exactly, and
each missing or misshapen part of a certificate is rejected on its own (not only when all are missing)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from planner_worlds import two_rooms

import ark
from ark.planner.certificate import CONDITIONS, Certificate, Verdict, check
from ark.planner.lattice import LatticeSpec

MISSING = Verdict(False, "labels, predecessors or path missing or of the wrong size")


def _fail(code: int, state: int = -1, prefix: str = "") -> Verdict:
    return Verdict(False, prefix + CONDITIONS[code], state, code)


@pytest.fixture(scope="module")
def optimal() -> ark.PlanResult:
    result = ark.plan(two_rooms(), "West", "East", resolution=0.1, headings=8)
    assert result.ok and result.checked and result.certificate.labelled is not None
    return result


@pytest.fixture(scope="module")
def unreachable() -> ark.PlanResult:
    result = ark.plan(two_rooms("closed"), "West", "East", resolution=0.1, headings=8)
    assert result.reason == "unreachable" and result.checked
    return result


def _verdict(result: ark.PlanResult, **changes: object) -> Verdict:
    assert result.lattice is not None
    return check(dataclasses.replace(result.certificate, **changes), result.lattice)  # type: ignore[arg-type]


def _parts(result: ark.PlanResult) -> tuple[Certificate, LatticeSpec, np.ndarray, np.ndarray, np.ndarray]:
    cert, lat = result.certificate, result.lattice
    assert lat is not None and cert.labelled is not None and cert.labels is not None and cert.pred is not None
    return cert, lat, cert.labelled, cert.labels, cert.pred


def test_plan_9_each_missing_or_misshapen_part_is_rejected_alone(optimal: ark.PlanResult) -> None:
    """PLAN-9: labels, predecessors or path missing, or of another size than the labelled states: rejected."""
    cert, lat, states, labels, pred = _parts(optimal)
    assert check(cert, lat) == Verdict(True)
    assert _verdict(optimal, labels=None) == MISSING
    assert _verdict(optimal, pred=None) == MISSING
    assert _verdict(optimal, path=None) == MISSING
    assert _verdict(optimal, labels=labels[:-1]) == MISSING
    assert _verdict(optimal, pred=pred[:-1]) == MISSING
    dense_labels = np.full(lat.n_states, np.inf)
    dense_labels[states] = labels
    dense_pred = np.full(lat.n_states, -1, dtype=np.int8)
    dense_pred[states] = pred
    assert _verdict(optimal, labelled=None, labels=dense_labels, pred=dense_pred) == Verdict(True)
    assert _verdict(optimal, labelled=None, labels=dense_labels[:-1], pred=dense_pred) == MISSING
    assert _verdict(optimal, labelled=None, labels=dense_labels, pred=dense_pred[:-1]) == MISSING
    assert _verdict(optimal, path=np.zeros(0, dtype=np.int64)) == Verdict(False, "the path is empty")


def test_plan_9_states_outside_the_lattice_are_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: a labelled state numbered n_states (one past the last) or negative fails condition 11."""
    _, lat, states, labels, pred = _parts(optimal)
    for bad in (lat.n_states, -1):
        assert _verdict(optimal, labelled=np.append(states, bad), labels=np.append(labels, 1.0),
                        pred=np.append(pred, np.int8(2))) == _fail(11)


def test_plan_9_rejections_name_condition_and_state(optimal: ark.PlanResult) -> None:
    """PLAN-9: the verdict of a tampered certificate is exactly the failing condition, its text and state."""
    cert, lat, _, _, _ = _parts(optimal)
    assert _verdict(optimal, cost=cert.cost + 0.5) == _fail(18)
    assert _verdict(optimal, heuristic=np.zeros((2, 2))) == _fail(12)
    path = np.asarray(cert.path)
    jumped = np.delete(path, 1)
    assert _verdict(optimal, path=jumped) == _fail(16, int(jumped[1]))
    h = np.asarray(cert.heuristic).copy()
    h.reshape(-1)[int(path[len(path) // 2]) % h.size] += 100.0
    verdict = _verdict(optimal, heuristic=h)
    assert verdict.condition == 14 and verdict.message == CONDITIONS[14] and 0 <= verdict.state < lat.n_states


def test_plan_9_no_path_verdicts(unreachable: ark.PlanResult) -> None:
    """PLAN-9: a no-path certificate without a reached set, or missing a start, is rejected by name."""
    cert = unreachable.certificate
    assert _verdict(unreachable, reached=None) == Verdict(False, "the reached set is missing")
    assert _verdict(unreachable, reached=np.zeros(0, dtype=np.int64)) == _fail(20, int(cert.starts[0]))


def test_plan_9_bottleneck_lower_bound_failures_say_so() -> None:
    """PLAN-9: a claimed bottleneck above the true one fails the lower-bound half, and the verdict says which."""
    result = ark.plan(two_rooms(), "West", "East", resolution=0.1, headings=8, metric="uncertainty-bound")
    assert result.ok and result.lattice is not None and result.lattice.bottleneck is not None
    values = np.unique(result.lattice.bottleneck)
    verdict = _verdict(result, bottleneck=float(values[values > result.bottleneck][0]))
    prefix = "bottleneck lower bound: "
    assert not verdict.ok and verdict.message == prefix + CONDITIONS[verdict.condition]
    assert _verdict(result, below=None) == Verdict(False, prefix + "the reached set is missing")


def test_plan_9_path_ending_at_an_unlabelled_goal_is_rejected(optimal: ark.PlanResult) -> None:
    """PLAN-9: the path's goal state dropped from the labels, or labelled inf: condition 17 at that state."""
    cert, _, states, labels, pred = _parts(optimal)
    goal = int(np.asarray(cert.path)[-1])
    keep = states != goal
    assert _verdict(optimal, labelled=states[keep], labels=labels[keep], pred=pred[keep]) == _fail(17, goal)
    assert _verdict(optimal, labels=np.where(states == goal, np.inf, labels)) == _fail(17, goal)


def test_plan_9_costs_are_compared_with_a_relative_tolerance(optimal: ark.PlanResult) -> None:
    """PLAN-9: a claimed cost off by half the tolerance (1e-9 x max(1, d*)) is accepted, by twice it rejected;
    on a plan shorter than 2 m as on a long one."""
    short = ark.plan(two_rooms(), (1.0, 1.0, 0.0), (2.5, 1.0, 0.0), resolution=0.1, headings=8)
    assert short.ok and 1.0 < short.certificate.cost < 2.0 < optimal.certificate.cost
    for result in (optimal, short):
        dstar = result.certificate.cost
        assert _verdict(result, cost=dstar + 0.5e-9 * dstar).ok
        assert _verdict(result, cost=dstar + 2e-9 * dstar) == _fail(18)
    # d* in (1, 2): 1.5 x 1e-9 x d* exceeds 1e-9 x max(1, d*) but not 2e-9
    assert _verdict(short, cost=short.certificate.cost * (1 + 1.5e-9)) == _fail(18)


def test_plan_9_tightness_is_checked_past_an_illegal_step_when_16_is_off(optimal: ark.PlanResult) -> None:
    """PLAN-9: with condition 16 switched off, an illegal jump is skipped and a later slack step still fails 17,
    at the state the slack step enters."""
    cert, lat, states, _, _ = _parts(optimal)
    labelled = set(states.tolist())
    path = np.asarray(cert.path)
    for i in range(len(path) - 2, 1, -1):
        s = int(path[i])
        slack = [t for _, t in _moves_turning(lat, s) if t in labelled]
        if slack:
            break
    else:
        pytest.fail("no labelled turn off the path")
    detour = np.insert(path, i + 1, [slack[0], s])
    assert _verdict(optimal, path=detour) == _fail(17, slack[0])
    jumped = np.delete(detour, 1)
    assert _verdict(optimal, path=jumped) == _fail(16, int(jumped[1]))
    assert check(dataclasses.replace(cert, path=jumped), lat, without=frozenset({16})) == _fail(17, slack[0])


def test_plan_9_a_missing_heuristic_is_zero(optimal: ark.PlanResult) -> None:
    """PLAN-9: no heuristic means h2 = 0 everywhere: the verdict is the one for an all-zero heuristic."""
    cert = optimal.certificate
    assert cert.heuristic is not None
    zero = _verdict(optimal, heuristic=np.zeros_like(cert.heuristic))
    assert not zero.ok and _verdict(optimal, heuristic=None) == zero


def test_plan_9_label_kernel_failures_name_the_state(optimal: ark.PlanResult) -> None:
    """PLAN-9: a blocked state labelled as a start fails condition 1 at that very state."""
    cert, lat, states, labels, pred = _parts(optimal)
    s = int(np.flatnonzero(~lat.is_free()[0].reshape(-1))[0])
    assert _verdict(optimal, starts=np.append(cert.starts, s), labelled=np.append(states, s),
                    labels=np.append(labels, 0.0), pred=np.append(pred, np.int8(-1))) == _fail(1, s)


def _moves_turning(lat: LatticeSpec, s: int) -> list[tuple[int, int]]:
    """(code, target) of the two turns out of s."""
    K, (H, W) = lat.headings, lat.shape
    k, cell = divmod(s, H * W)
    return [(0, ((k + 1) % K) * H * W + cell), (1, ((k - 1) % K) * H * W + cell)]
