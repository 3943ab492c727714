"""An explicit-state model checker for finite abstractions of the controller.

``explore(initial, successors)`` builds the reachable graph breadth-first from every initial state;
``successors(state)`` yields ``(label, next_state)`` pairs, the label naming the environment input or
the move taken. On the graph:

* :func:`deadlocks` finds reachable states with no successor (the controller has no next cycle);
* :func:`bounded_response` computes, for every reachable state, the largest number of steps any path
  can take before it reaches a ``target`` state, and fails when that is above ``bound`` or unbounded
  (a cycle that avoids the target, returned as a lasso).

Failures come back as a counterexample: the list of steps from an initial state, each ``label -> state``.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass, field
from typing import Generic, TypeVar

__all__ = ["Graph", "Response", "StateLimit", "bounded_response", "deadlocks", "explore", "path_to"]

S = TypeVar("S", bound=Hashable)


class StateLimit(RuntimeError):
    """The abstraction has more reachable states than the exploration limit."""


@dataclass
class Graph(Generic[S]):
    """The reachable part of a transition system: states, labelled edges, BFS parents for counterexamples."""

    initial: list[S]
    edges: dict[S, list[tuple[str, S]]]
    parent: dict[S, tuple[S, str] | None]
    seconds: float = 0.0
    transitions: int = field(default=0)

    @property
    def states(self) -> int:
        """Number of reachable states."""
        return len(self.edges)


def explore(initial: Iterable[S], successors: Callable[[S], Iterable[tuple[str, S]]], *,
            limit: int = 2_000_000) -> Graph[S]:
    """Explore every state reachable from ``initial`` (breadth-first, so counterexamples are shortest)."""
    start = time.perf_counter()
    inits = list(dict.fromkeys(initial))
    parent: dict[S, tuple[S, str] | None] = {s: None for s in inits}
    edges: dict[S, list[tuple[str, S]]] = {}
    queue: deque[S] = deque(inits)
    count = 0
    while queue:
        s = queue.popleft()
        out = list(successors(s))
        edges[s] = out
        count += len(out)
        for label, t in out:
            if t not in parent:
                if len(parent) >= limit:
                    raise StateLimit(f"more than {limit} reachable states")
                parent[t] = (s, label)
                queue.append(t)
    return Graph(inits, edges, parent, time.perf_counter() - start, count)


def path_to(graph: Graph[S], state: S, show: Callable[[S], str] = repr) -> list[str]:
    """The BFS path from an initial state to ``state``, one line per step."""
    steps: list[str] = []
    cur: S = state
    while True:
        link = graph.parent[cur]
        if link is None:
            steps.append(f"initial -> {show(cur)}")
            break
        prev, label = link
        steps.append(f"{label} -> {show(cur)}")
        cur = prev
    steps.reverse()
    return steps


def deadlocks(graph: Graph[S], *, allowed: Callable[[S], bool] = lambda s: False) -> list[S]:
    """Reachable states without a successor (except those ``allowed`` to be final)."""
    return [s for s, out in graph.edges.items() if not out and not allowed(s)]


@dataclass(frozen=True)
class Response(Generic[S]):
    """Result of :func:`bounded_response`: the worst case over all paths, and a counterexample if it fails."""

    ok: bool
    worst: int | None  # None when some path avoids the target forever
    counterexample: tuple[str, ...]


def bounded_response(graph: Graph[S], target: Callable[[S], bool], bound: int,
                     show: Callable[[S], str] = repr) -> Response[S]:
    """Does every path from every reachable state hit ``target`` within ``bound`` steps?

    Computed exactly: the longest target-free path (in edges) from each state, by an iterative DFS that
    detects a target-free cycle (then no bound exists) or a target-free dead end (also a failure).
    """
    rank: dict[S, int] = {}
    on_stack: set[S] = set()
    for root in graph.edges:
        if root in rank:
            continue
        stack: list[tuple[S, int]] = [(root, 0)]
        on_stack.add(root)
        while stack:
            s, i = stack[-1]
            if target(s):
                rank[s] = 0
                on_stack.discard(s)
                stack.pop()
                continue
            out = graph.edges[s]
            if not out:  # a dead end that is not a target: the response never comes
                return Response(False, None, (*path_to(graph, s, show), "(no successor: the target is never reached)"))
            if i < len(out):
                stack[-1] = (s, i + 1)
                t = out[i][1]
                if t in on_stack:
                    # The DFS stack from t to s, closed by the edge s -> t, is a target-free loop.
                    at = next(k for k, (u, _) in enumerate(stack) if u == t)
                    loop = [f"{graph.edges[v][j - 1][0]} -> {show(graph.edges[v][j - 1][1])}" for v, j in stack[at:]]
                    return Response(False, None, (*path_to(graph, t, show), "loop:", *loop))
                if t not in rank:
                    on_stack.add(t)
                    stack.append((t, 0))
                continue
            rank[s] = 1 + max(rank[t] for _, t in out)
            on_stack.discard(s)
            stack.pop()
    worst_state = max(rank, key=lambda s: rank[s]) if rank else None
    worst = rank[worst_state] if worst_state is not None else 0
    if worst > bound and worst_state is not None:
        # Follow a longest path from the worst state to show it.
        steps = list(path_to(graph, worst_state, show))
        cur = worst_state
        while not target(cur):
            label, nxt = max(graph.edges[cur], key=lambda e: rank[e[1]])
            steps.append(f"{label} -> {show(nxt)}")
            cur = nxt
        return Response(False, worst, (*steps, f"({worst} steps > bound {bound})"))
    return Response(True, worst, ())
