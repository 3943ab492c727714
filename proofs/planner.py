"""The planner's certificate checker (PLAN-CERT).

Three parts:

* the checker's *conditions* are sound, by bounded model checking in z3 over every weighted digraph of up
  to ``NODES`` nodes: labels that pass them (start label 0; every labelled state has a tight labelled
  predecessor with a smaller label; the triangle inequality on moves between labelled states; a move out of
  the labelled set costs at least ``d*`` with a consistent heuristic) admit no walk of up to ``STEPS``
  moves from the start to the goal cheaper than ``d*``; and a reached set that holds the start, is closed
  under moves and holds no goal admits no walk to the goal;
* the shipped :func:`ark.planner.certificate.check` on seeded random small lattices accepts the search's
  certificates and rejects tampered ones whose claim is false (a cheaper labelling, a reached set that is
  not closed while a path exists);
* conformance: every certificate the shipped checker accepts (genuine or tampered) meets the conditions the
  z3 part proves sound, evaluated with the checker's own move rule and heuristic bound, so the theorem is
  about the shipped checker and not only its re-typed model. That each of the checker's conditions is needed
  is shown per condition on the York map by ``tests/planner/test_planner_conditions.py``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import z3

from ark.verify.obligation import Obligation, Part, Query, from_check, from_queries

NODES = 5
STEPS = 5


def _walks(n: int, steps: int) -> list[tuple[int, list[list[Any]]]]:
    """For each length 1..steps, one-hot position variables of a walk from ``start`` to ``goal``."""
    out = []
    for length in range(1, steps + 1):
        at = [[z3.Bool(f"at_{length}_{i}_{j}") for j in range(n)] for i in range(length + 1)]
        out.append((length, at))
    return out


def _walk_constraints(at: list[list[Any]], n: int, edge: Any, start: int, goal: int) -> list[Any]:
    cons = [at[0][start], at[-1][goal]]
    for row in at:
        cons.append(z3.PbEq([(b, 1) for b in row], 1))
    for i in range(len(at) - 1):
        cons.append(z3.And(*[z3.Implies(z3.And(at[i][a], at[i + 1][b]), edge[a][b])
                             for a in range(n) for b in range(n)]))
    return cons


def _walk_cost(at: list[list[Any]], n: int, cost: Any) -> Any:
    return z3.Sum(*[z3.If(z3.And(at[i][a], at[i + 1][b]), cost[a][b], 0)
                    for i in range(len(at) - 1) for a in range(n) for b in range(n)])


def _label_queries() -> list[Query]:
    n, start, goal = NODES, 0, NODES - 1
    edge = [[z3.Bool(f"e_{a}_{b}") for b in range(n)] for a in range(n)]
    cost = [[z3.Real(f"c_{a}_{b}") for b in range(n)] for a in range(n)]
    lab = [z3.Bool(f"labelled_{v}") for v in range(n)]
    d = [z3.Real(f"d_{v}") for v in range(n)]
    h = [z3.Real(f"h_{v}") for v in range(n)]
    dstar = d[goal]
    cond = [lab[start], d[start] == 0, lab[goal], h[goal] == 0]
    for a in range(n):
        cond.append(h[a] >= 0)
        for b in range(n):
            cond += [cost[a][b] >= 0, z3.Implies(edge[a][b], h[a] <= cost[a][b] + h[b])]
            cond.append(z3.Implies(z3.And(lab[a], edge[a][b], lab[b]), d[b] <= d[a] + cost[a][b]))
            cond.append(z3.Implies(z3.And(lab[a], edge[a][b], z3.Not(lab[b])), d[a] + cost[a][b] + h[b] >= dstar))
    for v in range(n):
        if v != start:
            cond.append(z3.Implies(lab[v], z3.Or(*[z3.And(lab[u], edge[u][v], d[v] == d[u] + cost[u][v], d[u] < d[v])
                                                   for u in range(n) if u != v])))
    queries = []
    for length, at in _walks(n, STEPS):
        walk = _walk_constraints(at, n, edge, start, goal)
        queries.append(Query.valid(f"labels passing the conditions: no walk of {length} moves costs less than d*",
                                   [*cond, *walk], _walk_cost(at, n, cost) >= dstar))
    return queries


def _reached_queries() -> list[Query]:
    n, start, goal = NODES, 0, NODES - 1
    edge = [[z3.Bool(f"e_{a}_{b}") for b in range(n)] for a in range(n)]
    inside = [z3.Bool(f"R_{v}") for v in range(n)]
    cond = [inside[start], z3.Not(inside[goal])]
    cond += [z3.Implies(z3.And(inside[a], edge[a][b]), inside[b]) for a in range(n) for b in range(n)]
    queries = []
    for length, at in _walks(n, STEPS):
        walk = _walk_constraints(at, n, edge, start, goal)
        # the walk's existence contradicts the closed set: valid means "no such walk" (goal False)
        queries.append(Query.valid(f"a closed reached set without the goal: no walk of {length} moves reaches it",
                                   cond, z3.Not(z3.And(*walk))))
    return queries


def _lattice(rng: np.random.Generator, rows: int, cols: int, headings: int) -> Any:
    from ark.planner import lattice as lat

    vectors = lat.move_vectors(headings)
    swept, swept_n = lat.swept_offsets(headings)
    free_cells = rng.random((rows, cols)) > 0.3
    free = np.ascontiguousarray(np.broadcast_to(free_cells, (headings, rows, cols)).copy())
    weight = np.ones((rows, cols)) + rng.integers(0, 3, (rows, cols)).astype(np.float64)
    step_cost = np.hypot(vectors[:, 0], vectors[:, 1]).astype(np.float64)
    return lat.LatticeSpec.from_free(free, weight, step_cost, 0.5, vectors, swept, swept_n)


def _checker_parts() -> list[Part]:
    from ark.planner import certificate, search

    rng = np.random.default_rng(5)
    genuine_ok = tampered_rejected = found = unreachable = 0
    parts: list[Part] = []
    for trial in range(40):
        lat = _lattice(rng, 5, 6, 4)
        free_states = np.flatnonzero(lat.free.reshape(-1))
        hw = lat.shape[0] * lat.shape[1]
        starts = np.array([int(free_states[0])], dtype=np.int64)
        goal_cell = int(free_states[-1]) % hw
        out = search.shortest(lat, starts, goal_cell)
        if out.goal >= 0:
            found += 1
            path = out.path()
            extra = {"heuristic": out.heuristic} if hasattr(out, "heuristic") else {}
            cert = certificate.Certificate("optimal", starts, goal_cell, -1, float(out.label(out.goal)),
                                           out.dense_labels(), out.dense_pred(), path, **extra)
            if certificate.check(cert, lat):
                genuine_ok += 1
            else:
                parts.append(Part(f"trial {trial}: genuine optimal certificate", False, "rejected"))
            cheaper = certificate.Certificate("optimal", starts, goal_cell, -1, cert.cost * 0.5,
                                              out.dense_labels() * 0.5, out.dense_pred(), path, **extra)
            false_unreachable = np.zeros(lat.n_states, dtype=bool)
            false_unreachable[starts] = True
            lie = certificate.Certificate("unreachable", starts, goal_cell, -1, reached=false_unreachable)
            for name, bad in (("halved labels", cheaper), ("unreachable while a path exists", lie)):
                if certificate.check(bad, lat):
                    parts.append(Part(f"trial {trial}: {name}", False, "a false certificate was accepted"))
                else:
                    tampered_rejected += 1
        else:
            unreachable += 1
            cert = certificate.Certificate("unreachable", starts, goal_cell, -1, reached=out.settled.copy())
            if certificate.check(cert, lat):
                genuine_ok += 1
            else:
                parts.append(Part(f"trial {trial}: genuine unreachable certificate", False, "rejected"))
    parts.append(Part("vacuity: both answers occur", found > 0 and unreachable > 0,
                      f"{found} lattices with a path, {unreachable} without"))
    parts.append(Part("genuine certificates accepted, false ones rejected", not [p for p in parts if not p.ok],
                      f"{genuine_ok} accepted, {tampered_rejected} tampered rejected"))
    return parts


def _model_holds(cert: Any, lat: Any) -> str:
    """The conditions PLAN-CERT/labels proves sound, evaluated on one concrete (dense) certificate with the
    checker's own move rule (``_step``) and heading-aware bound (``_bound``); returns the first that fails, or ""."""
    from ark.planner import certificate as C

    free, swept, swept_n, weight, step_cost, turn, vectors = C._args(lat)
    K, (H, W) = lat.headings, lat.shape
    hw, n = H * W, lat.n_states
    goals = C._goal_states(lat, cert)
    bits = C._goal_mask(lat, goals)
    h2 = np.ascontiguousarray(cert.heuristic, dtype=np.float64)
    d = cert.labels
    h = np.empty(n)
    goal_cells = np.unique(goals % hw)
    goal_cell = int(goal_cells[0]) if len(goal_cells) == 1 else -1
    for cell in range(hw):
        out = np.empty(K)
        C._bound(free, swept, swept_n, weight, step_cost, turn, vectors, h2, bits, goal_cell, cell // W, cell % W,
                 out)
        h[np.arange(K) * hw + cell] = out
    dstar = min(d[g] for g in goals)
    tol = 1e-9 * max(1.0, dstar)
    edges = []
    for s in range(n):
        k, cell = divmod(s, hw)
        if not C._bit(free, k if free.shape[0] > 1 else 0, cell // W, cell % W):  # the checker's own bit reading
            continue
        for m in range(3):
            k2, r2, c2, cost = C._step(free, swept, swept_n, weight, step_cost, turn, vectors, k, cell // W,
                                       cell % W, m)
            if cost >= 0:
                edges.append((s, (k2 * H + r2) * W + c2, cost))
    if any(h[a] > c + h[b] + tol for a, b, c in edges) or any(h[g] != 0 for g in goals):
        return "heuristic not consistent"
    starts = set(cert.starts.tolist())
    for s in starts:
        if (np.isfinite(d[s]) and d[s] != 0) or (not np.isfinite(d[s]) and h[s] < dstar - tol):
            return "start"
    for a, b, c in edges:
        if np.isfinite(d[a]) and np.isfinite(d[b]) and d[b] > d[a] + c + tol:
            return "triangle"
        if np.isfinite(d[a]) and not np.isfinite(d[b]) and d[a] + c + h[b] < dstar - tol:
            return "frontier"
    for v in np.flatnonzero(np.isfinite(d)).tolist():
        if v not in starts and not any(b == v and np.isfinite(d[a]) and abs(d[a] + c - d[v]) <= tol and d[a] < d[v]
                                       for a, b, c in edges):
            return "predecessor"
    return ""


def _conformance_parts() -> list[Part]:
    """Every certificate the shipped checker accepts, among genuine and tampered ones on seeded random lattices,
    satisfies the conditions proved sound (so the z3 theorem covers the shipped checker)."""
    from dataclasses import replace

    from ark.planner import certificate, search

    rng = np.random.default_rng(11)
    accepted = rejected = 0
    parts: list[Part] = []
    for trial in range(12):
        lat = _lattice(rng, 4, 5, 4)
        free_states = np.flatnonzero(lat.is_free().reshape(-1))
        hw = lat.shape[0] * lat.shape[1]
        starts = np.array([int(free_states[0])], dtype=np.int64)
        goal_cell = int(free_states[-1]) % hw
        out = search.shortest(lat, starts, goal_cell)
        if out.goal < 0:
            continue
        labels = out.dense_labels()
        cert = certificate.Certificate("optimal", starts, goal_cell, -1, out.label(out.goal), labels,
                                       out.dense_pred(), out.path(), heuristic=out.heuristic)
        variants = [cert, replace(cert, heuristic=np.zeros_like(out.heuristic))]
        for s in np.flatnonzero(np.isfinite(labels)).tolist():
            lowered = labels.copy()
            lowered[s] *= 0.5
            variants.append(replace(cert, labels=lowered))
        for z in free_states.tolist():  # an unlabelled free state made a start with label 0
            if not np.isfinite(labels[z]):
                zero = labels.copy()
                zero[z] = 0.0
                variants.append(replace(cert, starts=np.append(starts, z), labels=zero))
        for v in variants:
            if certificate.check(v, lat).ok:
                accepted += 1
                broken = _model_holds(v, lat)
                if broken:
                    parts.append(Part(f"trial {trial}: accepted a certificate breaking {broken}", False, ""))
            else:
                rejected += 1
    parts.append(Part("vacuity: the checker both accepts and rejects", accepted > 0 and rejected > 0,
                      f"{accepted} accepted, {rejected} rejected"))
    parts.append(Part("every accepted certificate meets the proved conditions", not [p for p in parts if not p.ok],
                      f"{accepted} accepted certificates evaluated with the checker's own move and bound code"))
    return parts


def obligations() -> list[Obligation]:
    """PLAN-CERT."""
    return [
        from_queries("PLAN-CERT/labels", ["PLAN-9"],
                     f"labels passing the checker's conditions admit no cheaper path (every digraph of {NODES} nodes, "
                     f"walks of up to {STEPS} moves)", "non-negative move costs; consistent heuristic",
                     _label_queries),
        from_queries("PLAN-CERT/reached", ["PLAN-9"],
                     f"a closed reached set without the goal admits no path to it ({NODES} nodes, up to {STEPS} moves)",
                     "any digraph", _reached_queries),
        from_check("PLAN-CERT/conformance", ["PLAN-9"],
                   "every certificate the shipped checker accepts meets the conditions PLAN-CERT/labels proves sound, "
                   "evaluated with the checker's own move rule and heading-aware bound",
                   "seeded random 4x5 lattices, 4 headings; genuine, heuristic-free, label-lowered and extra-start "
                   "certificates", _conformance_parts, cost=20.0),  # compiles the planner's kernels when cold
        from_check("PLAN-CERT/checker", ["PLAN-9"],
                   "the shipped checker accepts the search's certificates and rejects false ones on 40 random lattices",
                   "5x6 grids, 4 headings, 30 % blocked, seeded", _checker_parts),
    ]
