"""The whole-task counterexamples kept in ``corpus/`` stay fixed: each is judged again through the executor.

Each file is a shrunk failure of ``ark fuzz --tasks`` (its ``comment`` says how it failed then): a robot held
still before a 0.8 m doorway by its jambs, a goal 0.4 m from a wall that avoid turned the robot away from, a
wall ahead taken for a shut door, a goal 0.4 m from two walls that avoid and goal first turned the robot to and
fro before (a flank echo kept goal first off until the goal was within reach), boxes beyond a doorway that
failed before the door evidence and crossings of EXEC-27 and EXEC-11, and walls or boxes that avoid turned the
robot round from, to the side away from its goal (BEH-6). They must now succeed, with no phantom blockage and no
sensed contact.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from ark.executor.tasks import judge
from ark.sim.scenario import load_scenario

CORPUS = Path(__file__).resolve().parents[2] / "corpus"
TASKS = sorted(CORPUS.glob("task-*.json"))


def test_the_corpus_holds_task_counterexamples() -> None:
    """The regression set is not empty (a missing folder would pass every case below vacuously)."""
    assert len(TASKS) >= 12


@pytest.mark.parametrize("path", TASKS, ids=lambda p: p.stem)
def test_a_kept_counterexample_now_succeeds(path: Path) -> None:
    """EXEC-4, EXEC-22, BEH-11: the task reaches its goal, with no phantom blockage and no sensed contact."""
    judgement, _ = judge(load_scenario(path))
    assert judgement.outcome == "SUCCESS", (judgement.reason, judgement.notes)
    assert judgement.phantoms == 0 and judgement.contacts["sensed"] == 0
