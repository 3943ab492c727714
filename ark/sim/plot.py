"""Pictures of a simulated run, as the paper's Figures 5 and 8.

The map (drawn by :func:`ark.world.render.draw_world`), the unmodelled obstacles and people's paths, the
sweep of every hinged door (dotted arc, the open panel solid), the planned path, the driven path,
the sonar hits that triggered avoid (dots) and escape (circles), and the contacts (crosses).
"""

from __future__ import annotations

import math
from pathlib import Path

from ark.sim.runner import SimResult
from ark.sim.trace import Row
from ark.sim.world import hinged_sweep
from ark.world.render import area, finish_legend, line, make_figure, points, save_figure

__all__ = ["hit_points", "plot_result"]


def hit_points(row: Row, bearings: tuple[float, ...], radius: float, threshold: float) -> list[tuple[float, float]]:
    """World positions of the echoes in ``row`` nearer than ``threshold`` (the hits a behaviour reacted to)."""
    out = []
    for r, b in zip(row.ranges, bearings, strict=True):
        if r < threshold:
            a = row.theta + b
            out.append((row.x + (radius + r) * math.cos(a), row.y + (radius + r) * math.sin(a)))
    return out


def plot_result(result: SimResult, out_path: str | Path, *, title: str | None = None) -> Path:
    """Draw ``result`` to a ``.png`` or ``.svg`` file; returns the path written."""
    p = result.params
    heading = title or f"{result.world.landscape}: {result.outcome} after {result.time:.1f} s"
    if result.proof != "proved":  # every output of an unproved run says so
        heading = f"UNPROVED PARAMETERS - {heading}"
    fig, ax = make_figure(result.world, title=heading)
    s = result.scenario
    for box in s.boxes:
        area(ax, "obstacle", box.corners())
    for rail in s.railings:
        line(ax, "obstacle", [rail.start[0], rail.end[0]], [rail.start[1], rail.end[1]])
    for person in s.people:
        line(ax, "person", [q[0] for q in person.path], [q[1] for q in person.path])
    doors = {d.name: d for d in result.world.doors}
    for schedule in s.doors:
        if schedule.kind == "hinged" and schedule.door in doors:
            # the panel's sweep: the quarter circle it turns through, and where it stands fully open
            (hx, hy), length, shut, sign = hinged_sweep(doors[schedule.door], schedule)
            arc = [shut + sign * (math.pi / 2) * k / 24 for k in range(25)]
            line(ax, "door-swing", [hx + length * math.cos(a) for a in arc], [hy + length * math.sin(a) for a in arc])
            line(ax, "door-panel", [hx, hx + length * math.cos(arc[-1])], [hy, hy + length * math.sin(arc[-1])])
    if result.planned:
        line(ax, "plan", [q[0] for q in result.planned], [q[1] for q in result.planned])
    rows = result.trace.rows
    line(ax, "driven", [r.x for r in rows], [r.y for r in rows])
    avoid: list[tuple[float, float]] = []
    escape: list[tuple[float, float]] = []
    for prev, row in zip([None, *rows[:-1]], rows, strict=True):
        # mark the hits at the cycle a behaviour took over, as the paper's figures do
        if row.winner in ("avoid", "escape") and (prev is None or prev.winner != row.winner):
            # avoid reacts to a corridor distance below avoid_distance: the front beam's range then is below
            # avoid_distance / cos(w/2)
            threshold = p.avoid_distance / math.cos(p.sonar_beam_width / 2) if row.winner == "avoid" \
                else p.escape_distance
            (avoid if row.winner == "avoid" else escape).extend(hit_points(row, p.sonar_bearings, p.radius, threshold))
    if avoid:
        points(ax, "hit-avoid", [q[0] for q in avoid], [q[1] for q in avoid])
    if escape:
        points(ax, "hit-escape", [q[0] for q in escape], [q[1] for q in escape])
    if result.contacts:
        points(ax, "contact", [c.pose.x for c in result.contacts], [c.pose.y for c in result.contacts])
    points(ax, "start", [result.start.x], [result.start.y])
    if len(result.goals) > 1:
        points(ax, "subgoal", [g.x for g in result.goals[:-1]], [g.y for g in result.goals[:-1]])
    if result.goals:
        points(ax, "goal", [result.goals[-1].x], [result.goals[-1].y])
    finish_legend(ax)
    return save_figure(fig, out_path)
