"""One visual language for every picture ark draws: maps, plans, simulated runs, tasks and the editor page.

Each kind of mark (a wall, a door in one state, a planned path, a sonar hit, the start...) has exactly one
:class:`Mark`: its legend text, colour, dash pattern, width, marker and drawing order. ``ark show``,
``ark plan --plot``, ``ark sim --plot``, ``ark run --plot`` and ``ark demo`` draw with these through
:mod:`ark.world.render`; the map editor's page gets them as a stylesheet (:func:`editor_css`), so a door
looks the same in the browser as in a PNG.

Rules the palette keeps (tested): no two line marks share a colour and dash pattern, so doors (open, closed,
unknown), blockages and paths (planned, replanned, driven) always read apart; text sits above every mark
(``Z_LABEL``) on a white halo, so sonar hits never hide a place name. This module imports no plotting
library.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

__all__ = ["HALO", "LINE_MARKS", "MARKS", "Z_LABEL", "Mark", "editor_css", "mark"]

Z_LABEL = 20.0  # labels above everything drawn
HALO = ("#ffffff", 2.6)  # (colour, width in points) of the outline that keeps text readable over marks


@dataclass(frozen=True, slots=True)
class Mark:
    """How one kind of thing is drawn and named in legends.

    ``dashes`` are on/off lengths in points (empty: solid); ``marker`` is a matplotlib marker for point
    marks (empty for lines and areas); ``face`` fills markers and areas (``None``: the colour; ``"none"``:
    hollow).
    """

    label: str
    color: str
    dashes: tuple[float, ...] = ()
    width: float = 1.5
    marker: str = ""
    size: float = 0.0
    face: str | None = None
    edge: str | None = None
    hatch: str = ""
    alpha: float = 1.0
    z: float = 3.0

    @property
    def linestyle(self) -> Literal["-"] | tuple[float, tuple[float, ...]]:
        """The dash pattern as matplotlib takes it."""
        return "-" if not self.dashes else (0.0, self.dashes)

    @property
    def linewidth(self) -> float:
        """Line width in points."""
        return self.width

    @property
    def fill(self) -> str:
        """The fill colour of a marker or area."""
        return self.color if self.face is None else self.face


MARKS: dict[str, Mark] = {
    # the map
    "wall": Mark("wall", "black", width=1.6, z=3),
    "cylinder": Mark("cylinder (pillar)", "black", width=0.8, marker="o", size=8, face="#8c8c8c", z=3),
    "door-open": Mark("door, open", "#009e73", (2.0, 2.0), width=2.2, z=4),
    "door-closed": Mark("door, closed", "#d55e00", width=4.0, z=4),
    "door-unknown": Mark("door, state unknown", "#e69f00", (1.0, 1.5), width=3.0, z=4),
    "region-ramp": Mark("ramp", "#7f6a00", face="#f4d03f", hatch="//", alpha=0.5, width=0.6, z=1),
    "region-rough": Mark("rough floor", "#555555", face="#a0a0a0", hatch="xx", alpha=0.5, width=0.6, z=1),
    "region-other": Mark("region", "#6c3483", face="#d7bde2", hatch="..", alpha=0.5, width=0.6, z=1),
    "landmark": Mark("landmark", "#8e44ad", marker="*", size=9, edge="black", width=0.4, z=6),
    "place": Mark("place", "#1f4e9e", marker="o", size=4, z=7),
    # what the world holds beyond the map (scenarios)
    "obstacle": Mark("unmodelled obstacle", "#8e6c3a", width=2.5, face="#8e6c3a", alpha=0.8, z=3.5),
    "person": Mark("person's walk", "#7f7f7f", (1.0, 2.0), width=1.2, z=3.5),
    "door-swing": Mark("hinged door's sweep", "#8c6d1f", (0.5, 1.5), width=1.2, z=4),
    "door-panel": Mark("hinged door, open panel", "#8c6d1f", width=2.2, z=4),
    # plans and runs
    "plan": Mark("planned path", "#0072b2", (5.0, 2.5), width=1.6, z=8),
    "replan": Mark("replanned path", "#cc79a7", (6.0, 2.0, 1.0, 2.0), width=1.8, z=8),
    "driven": Mark("driven path", "#1b2a6b", width=1.8, z=9),
    "blockage": Mark("blockage added by a replan", "#e7298a", width=5.0, face="#e7298a", alpha=0.85, z=5),
    "subgoal": Mark("subgoal (SETGOAL)", "#0072b2", marker="o", size=4, face="white", width=1.0, z=10),
    "start": Mark("start", "#1b2a6b", marker="s", size=8, edge="white", width=0.8, z=11),
    "goal": Mark("goal", "#e69f00", marker="*", size=13, edge="black", width=0.6, z=11),
    "hit-avoid": Mark("sonar hit (avoid acted)", "#6d6d6d", marker="o", size=2.5, z=4.5),
    "hit-escape": Mark("sonar hit (escape acted)", "#d55e00", marker="o", size=6.5, face="none", width=1.0, z=4.6),
    "contact": Mark("contact", "#d62728", marker="X", size=9, edge="black", width=0.5, z=12),
}

# the marks drawn as lines: each keeps its own (colour, dash pattern)
LINE_MARKS = ("wall", "door-open", "door-closed", "door-unknown", "person", "door-swing", "door-panel", "plan",
              "replan", "driven", "blockage", "obstacle")


def mark(name: str) -> Mark:
    """The mark called ``name`` (a key of :data:`MARKS`)."""
    return MARKS[name]


def _css_dashes(m: Mark) -> str:
    return f" stroke-dasharray: {' '.join(f'{2 * d:g}' for d in m.dashes)};" if m.dashes else ""


def editor_css() -> str:
    """The editor page's colours, as CSS rules generated from :data:`MARKS` (served as ``palette.css``)."""
    rules = [
        "/* generated from ark/style.py: the editor draws with the colours of every other ark picture */",
        f".wall {{ stroke: {MARKS['wall'].color}; }}",
        f".cylinder {{ fill: {MARKS['cylinder'].fill}; stroke: {MARKS['cylinder'].color}; }}",
    ]
    for state in ("open", "closed", "unknown"):
        m = MARKS[f"door-{state}"]
        rules.append(f".door.{state} {{ stroke: {m.color};{_css_dashes(m)} }}")
    for kind in ("ramp", "rough", "other"):
        m = MARKS[f"region-{kind}"]
        rules.append(f".region.{kind} {{ fill: {m.fill}; stroke: {m.color}; }}")
    rules += [
        f".label.region-label {{ fill: {MARKS['region-other'].color}; }}",
        f".landmark {{ fill: {MARKS['landmark'].color}; }}",
        f".label.landmark-label {{ fill: {MARKS['landmark'].color}; }}",
        f".place {{ fill: {MARKS['place'].color}; }}",
        f".label.place-label {{ fill: {MARKS['place'].color}; }}",
        f".plan-path {{ stroke: {MARKS['plan'].color};{_css_dashes(MARKS['plan'])} }}",
        f".plan-mark.start {{ fill: {MARKS['start'].color}; }}",
        f".plan-mark.goal {{ fill: {MARKS['goal'].color}; }}",
        f".label, .plan-label, .problem-label {{ stroke: {HALO[0]}; }}",
    ]
    return "\n".join(rules) + "\n"
