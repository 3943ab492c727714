"""Pictures of a simulated run, as the paper's Figures 5 and 8.

The map (drawn by :func:`ark.world.render.draw_world`), the unmodelled obstacles and people's paths, the
sweep of every hinged door (dotted arc, the open panel solid), the planned path (dashed), the actual path,
the sonar hits that triggered avoid (dots) and escape (circles), and the contacts (crosses).
"""

from __future__ import annotations

import math
from pathlib import Path

from matplotlib.patches import Polygon

from ark.sim.runner import SimResult
from ark.sim.trace import Row
from ark.sim.world import hinged_sweep
from ark.world.render import make_figure, save_figure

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
        ax.add_patch(Polygon(box.corners(), closed=True, facecolor="#8e6c3a", edgecolor="black", alpha=0.7))
    for rail in s.railings:
        ax.plot([rail.start[0], rail.end[0]], [rail.start[1], rail.end[1]], color="#8e6c3a", linewidth=2.5)
    for person in s.people:
        ax.plot([q[0] for q in person.path], [q[1] for q in person.path], color="#7d3c98", linestyle=":",
                linewidth=1.2)
    doors = {d.name: d for d in result.world.doors}
    for schedule in s.doors:
        if schedule.kind == "hinged" and schedule.door in doors:
            # the panel's sweep: the quarter circle it turns through, and where it stands fully open
            (hx, hy), length, shut, sign = hinged_sweep(doors[schedule.door], schedule)
            arc = [shut + sign * (math.pi / 2) * k / 24 for k in range(25)]
            ax.plot([hx + length * math.cos(a) for a in arc], [hy + length * math.sin(a) for a in arc],
                    color="#d68910", linestyle=":", linewidth=1.0)
            ax.plot([hx, hx + length * math.cos(arc[-1])], [hy, hy + length * math.sin(arc[-1])], color="#d68910",
                    linewidth=1.5, label="door swing" if schedule is s.doors[0] else None)
    if result.planned:
        ax.plot([q[0] for q in result.planned], [q[1] for q in result.planned], color="#2874a6", linestyle="--",
                linewidth=1.0, label="planned")
    rows = result.trace.rows
    ax.plot([r.x for r in rows], [r.y for r in rows], color="#c0392b", linewidth=1.4, label="actual")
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
        ax.plot([q[0] for q in avoid], [q[1] for q in avoid], "o", color="black", markersize=2.5, label="avoid hits")
    if escape:
        ax.plot([q[0] for q in escape], [q[1] for q in escape], "o", markerfacecolor="none", color="black",
                markersize=6, label="escape hits")
    if result.contacts:
        ax.plot([c.pose.x for c in result.contacts], [c.pose.y for c in result.contacts], "x", color="red",
                markersize=9, label="contacts")
    ax.plot([result.start.x], [result.start.y], "s", color="#2874a6", markersize=5)
    for g in result.goals:
        ax.plot([g.x], [g.y], "*", color="#2874a6", markersize=8)
    ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=7, frameon=False)
    return save_figure(fig, out_path)
