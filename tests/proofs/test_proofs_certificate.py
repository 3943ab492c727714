"""PLAN-9 (the certificate checker, PLAN-CERT): a certificate the shipped checker accepts never claims less
than the true least cost, checked by Hypothesis against an independent Dijkstra on the explicit lattice."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from ark.planner import certificate, lattice, search


def _spec(free_cells: np.ndarray, weight: np.ndarray, headings: int) -> lattice.LatticeSpec:
    vectors = lattice.move_vectors(headings)
    swept, swept_n = lattice.swept_offsets(headings)
    free = np.ascontiguousarray(np.broadcast_to(free_cells, (headings, *free_cells.shape)).copy())
    step = np.hypot(vectors[:, 0], vectors[:, 1]).astype(np.float64)
    return lattice.LatticeSpec.from_free(free, weight, step, 0.5, vectors, swept, swept_n)


def _oracle(lat: lattice.LatticeSpec, start: int, goal_cell: int) -> float:
    """Least cost from ``start`` to any heading at ``goal_cell``, by scipy on the explicitly built lattice graph."""
    k_n, rows, cols = lat.free.shape
    n = lat.n_states
    src, dst, cost = [], [], []
    for k in range(k_n):
        for r in range(rows):
            for c in range(cols):
                if not lat.free[k, r, c]:
                    continue
                s = lattice.state_index(k, r, c, (rows, cols))
                for k2 in ((k + 1) % k_n, (k - 1) % k_n):
                    if lat.free[k2, r, c]:
                        src.append(s), dst.append(lattice.state_index(k2, r, c, (rows, cols))), cost.append(0.5)
                dx, dy = (int(v) for v in lat.vectors[k])
                cells = [(c + int(ox), r + int(oy)) for ox, oy in lat.swept[k, : lat.swept_n[k]]]
                if all(0 <= cc < cols and 0 <= rr < rows and lat.free[k, rr, cc] for cc, rr in cells):
                    r2, c2 = r + dy, c + dx
                    src.append(s), dst.append(lattice.state_index(k, r2, c2, (rows, cols)))
                    cost.append(float(lat.step_cost[k]) * (lat.weight[r, c] + lat.weight[r2, c2]) / 2)
    # a tiny offset keeps zero-cost edges from vanishing in the sparse matrix (no zero costs here anyway)
    graph = csr_matrix((np.array(cost) + 0.0, (src, dst)), shape=(n, n))
    dist = dijkstra(graph, directed=True, indices=start)
    hw = rows * cols
    return float(min(dist[k * hw + goal_cell] for k in range(k_n)))


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_plan_cert_accepted_certificates_match_the_oracle(data: st.DataObject) -> None:
    """PLAN-9: accepted labels admit no cheaper path; accepted "unreachable" means no path; tampering is caught."""
    rows, cols = data.draw(st.integers(3, 5)), data.draw(st.integers(3, 5))
    blocked = np.array(data.draw(st.lists(st.booleans(), min_size=rows * cols, max_size=rows * cols)))
    free_cells = ~blocked.reshape(rows, cols) | (np.arange(rows * cols).reshape(rows, cols) == 0)
    weight = np.array(data.draw(st.lists(st.sampled_from([1.0, 1.5, 3.0]), min_size=rows * cols,
                                         max_size=rows * cols))).reshape(rows, cols)
    lat = _spec(free_cells, weight, 4)
    starts = np.array([0], dtype=np.int64)  # heading 0 at cell (0, 0), always free
    goal_cell = data.draw(st.integers(0, rows * cols - 1))
    truth = _oracle(lat, 0, goal_cell)
    out = search.shortest(lat, starts, goal_cell)
    if out.goal < 0:
        cert = certificate.Certificate("unreachable", starts, goal_cell, -1, reached=out.settled.copy())
        assert certificate.check(cert, lat).ok == bool(np.isinf(truth))
        return
    labels = out.dense_labels()
    factor = data.draw(st.sampled_from([1.0, 0.5, 0.9]))
    labels[np.isfinite(labels)] *= factor
    extra = {"heuristic": out.heuristic} if hasattr(out, "heuristic") else {}
    cert = certificate.Certificate("optimal", starts, goal_cell, -1, float(labels[out.goal]), labels, out.dense_pred(),
                                   out.path(), **extra)
    verdict = certificate.check(cert, lat)
    if verdict.ok:
        assert abs(cert.cost - truth) <= 1e-9 * max(1.0, truth), (cert.cost, truth)
    if factor == 1.0:
        assert verdict.ok, verdict  # the search's own certificate is accepted
        assert abs(cert.cost - truth) <= 1e-9 * max(1.0, truth)
    elif float(out.label(out.goal)) > 0:
        assert not verdict.ok  # a cheaper claim than the truth is never accepted
