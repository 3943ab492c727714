"""The end-to-end demo: the paper's Figures 3 and 8 task, executed with replanning, in under a minute.

On ``maps/york-lab.ark``: from RoboticsLab out through lab_door, up the ramp and along the hall to the office
"Jenkin", planned with the occupancy (clearance) metric. The simulation adds what the map does not know: a
railing jutting from the hall's north wall to just past the hall's middle, a person walking the west end of
the hall on a diagonal that crosses the robot's last leg, and ``hall_fire_door`` shut on the first route.
The robot edges past the railing's tip going west, waits at the fire door, the controller reports BLOCKED,
the supervisor walls the door off and replans the longer way through the common room and the north
corridor, passing the railing's tip again on the way back east (avoid steers it clear; whether escape also
acts there depends on centimetres of the wait pose, so the report counts it rather than promising it).

:func:`run_demo` writes ``figure.png`` (as the paper's Figure 8: the map, planned and replanned paths, the
actual path, the sonar hits that made avoid (dots) and escape (circles) act, the blockages), ``events.jsonl``
(the supervisor's event log), ``report.md`` and ``report.json`` (plan cost and certificate, proofs status,
replans, times) and prints a summary. It returns 0 when the task succeeded, else 1.
"""

from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path
from typing import Any

from ark.executor.task import TaskRun, run_in_process, summary
from ark.params import load
from ark.types import Pose

__all__ = ["DEMO_MAP", "demo_scenario", "draw_task", "proofs_status", "run_demo"]

DEMO_MAP = Path(__file__).resolve().parents[2] / "maps" / "york-lab.ark"
PROOF_REPORT = Path(__file__).resolve().parents[2] / "proofs" / "REPORT.md"


def demo_scenario(world: Any, start: Pose) -> Any:
    """The demo's simulated extras: the hall railing, the walking person, the shut fire door."""
    from ark.sim.scenario import DoorSchedule, Person, Railing, Scenario

    return Scenario(
        start=(start.x, start.y, math.degrees(start.theta)),
        world=world,
        railings=(Railing("hall_railing", (35.31, 21.4), (35.58, 20.74)),),
        people=(Person("walker", ((24.0, 21.0), (31.0, 19.9)), 0.5),),
        doors=(DoorSchedule("hall_fire_door", ((0.0, "closed"),)),),
        seed=1,
        duration=600.0,
    )


def proofs_status(path: Path = PROOF_REPORT) -> str:
    """The headline of the latest ``ark prove`` report, or a note that none is available."""
    if not path.exists():
        return "not available (run `ark prove`)"
    match = re.search(r"\*\*(\d+) of (\d+) obligations proved", path.read_text(encoding="utf-8"))
    if match is None:
        return f"unreadable ({path.name} has no summary line)"
    return f"{match.group(1)} of {match.group(2)} obligations proved ({path.parent.name}/{path.name})"


def draw_task(run: TaskRun, out: str | Path, *, title: str | None = None) -> Path:
    """Draw an in-process task as the paper's Figure 8 (map, planned and actual paths, sonar hits, blockages)."""
    from matplotlib.patches import Circle

    from ark.style import MARKS
    from ark.world.model import Wall
    from ark.world.render import finish_legend, line, make_figure, points, save_figure

    session = run.session
    result = run.result
    fig, ax = make_figure(session.world, title=title or f"{session.world.landscape}: {result.outcome.value}, "
                                                        f"{len(result.replans)} replan(s)")
    for rail in session.scenario.railings:
        line(ax, "obstacle", [rail.start[0], rail.end[0]], [rail.start[1], rail.end[1]])
    for person in session.scenario.people:
        xs, ys = zip(*person.path, strict=True)
        line(ax, "person", xs, ys)
    routes = [r for r in result.routes if r.ok]
    for i, route in enumerate(routes):
        line(ax, "plan" if i == 0 else "replan", [p.x for p in route.poses], [p.y for p in route.poses])
    blockage = MARKS["blockage"]
    for replan in result.replans:
        for item in replan.blockage.items:
            if isinstance(item, Wall):
                line(ax, blockage, [item.start[0], item.end[0]], [item.start[1], item.end[1]])
            else:
                ax.add_patch(Circle(item.center, max(item.radius, 0.08), facecolor=blockage.fill,
                                    edgecolor=blockage.color, zorder=blockage.z, label=blockage.label))
    if session.path:
        line(ax, "driven", [p[1] for p in session.path], [p[2] for p in session.path])
    if session.avoid_hits:
        xs, ys = zip(*session.avoid_hits, strict=True)
        points(ax, "hit-avoid", xs, ys)
    if session.escape_hits:
        xs, ys = zip(*session.escape_hits, strict=True)
        points(ax, "hit-escape", xs, ys)
    if routes and routes[0].poses:
        first = routes[0].poses
        points(ax, "start", [first[0].x], [first[0].y])
        points(ax, "goal", [first[-1].x], [first[-1].y])
    finish_legend(ax)
    return save_figure(fig, out)


def _report_md(doc: dict[str, Any]) -> str:
    first = doc["first_plan"]
    final = doc["final_plan"]
    lines = [
        "# ark demo: RoboticsLab -> Jenkin on york-lab.ark",
        "",
        f"- outcome: **{doc['outcome']}** ({doc['reason']})",
        f"- first plan ({doc['metric']} metric): {first['length_m']:.2f} m, cost {first['cost']:.3f}, "
        f"certificate `{first['certificate']['kind']}` "
        f"({'checked' if first['certificate']['checked'] else 'NOT checked'}, "
        f"{first['certificate']['labelled_states']} labelled states), planned in {first['plan_ms']:.0f} ms",
        f"- final plan: {final['reason']}, {final['length_m']:.2f} m, certificate `{final['certificate']['kind']}` "
        f"({'checked' if final['certificate']['checked'] else 'NOT checked'})",
        f"- replans: {doc['replans']} (bound on failures: {doc['replan_bound']}); "
        f"background plan used {doc['speculative_hits']} time(s); BLOCKED -> new plan "
        f"{', '.join(f'{v:.1f} ms' for v in doc['replan_latency_ms']) or '-'}",
    ]
    for b in doc["blockages"]:
        lines.append(f"  - t = {b['t']:.1f} s, {b['cause']}: blocked {b['door'] or b['kind']} "
                     f"({b['cells_removed']} cells; evidence: {len(b['evidence'])} unexplained echoes"
                     f"{'' if b['kind'] != 'stalls' else ', ' + str(b['stalls']) + ' stalls here'})")
    lines.append(f"- recoveries (stalls, no map change): {len(doc['recoveries'])}")
    if doc["time_ratio"] is not None:
        lines.append(f"- time to goal: {doc['robot_time_s']:.1f} s = {doc['time_ratio']:.2f} x the lower bound "
                     f"{doc['time_lower_bound_s']:.1f} s (first plan's length / max speed)")
    lines += [
        f"- proofs: {doc['proofs']}",
        f"- simulated: {doc['robot_time_s']:.1f} s robot time; contacts: {doc['contacts']}; "
        f"behaviours that acted (control cycles won): {doc['winners']}",
        f"- wall time: {doc['total_wall_s']:.2f} s (task {doc['wall_time_s']:.2f} s)",
        "",
        "Files: `figure.png` (as the paper's Figure 8), `events.jsonl` (the supervisor's event log), "
        "`report.json`.",
    ]
    return "\n".join(lines) + "\n"


def run_demo(out_dir: str | Path = "demo-out") -> int:
    """Run the demo task and write its outputs into ``out_dir``; returns 0 on SUCCESS, else 1."""
    from ark.world.parser import load_world

    t0 = time.monotonic()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    params = load()
    world = load_world(DEMO_MAP)
    lab, jenkin = world.place("RoboticsLab"), world.place("Jenkin")
    start = Pose(lab.x, lab.y, 0.0)
    run = run_in_process(world, start, Pose(jenkin.x, jenkin.y), params, scenario=demo_scenario(world, start),
                         metric="clearance", log_path=out / "events.jsonl")
    doc = summary(run)
    doc.update(
        metric="clearance",
        proofs=proofs_status(),
        contacts=run.session.contacts,
        winners=dict(sorted(run.session.winners.items())),
    )
    figure = draw_task(run, out / "figure.png", title="york_lab: RoboticsLab -> Jenkin, "
                       f"{run.result.outcome.value}, {len(run.result.replans)} replan(s)")
    doc["total_wall_s"] = round(time.monotonic() - t0, 3)
    (out / "report.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    (out / "report.md").write_text(_report_md(doc), encoding="utf-8")
    print(f"demo: {doc['outcome']} ({doc['reason']}); {doc['replans']} replan(s) "
          f"[{', '.join(b['door'] or b['kind'] for b in doc['blockages'])}], "
          f"{doc['robot_time_s']:.0f} s simulated in {doc['total_wall_s']:.1f} s; proofs: {doc['proofs']}")
    for path in (figure, out / "events.jsonl", out / "report.md", out / "report.json"):
        print(f"wrote {path}")
    return 0 if doc["outcome"] == "SUCCESS" else 1


if __name__ == "__main__":  # pragma: no cover - ``python -m ark.executor.demo [OUT_DIR]``
    import sys

    sys.exit(run_demo(sys.argv[1] if len(sys.argv) > 1 else "demo-out"))
