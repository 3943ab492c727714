"""ark's pytest plugin: it is declared as a pytest11 entry point, passes a good controller, and FAILS a bad one
with the shrunk scenario's file, which ``ark sim`` replays."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

from ark.sim.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]

BAD = '''
from ark import Command, Status


class FullAhead:
    """Ignores its sonars and drives straight on at top speed."""

    def __init__(self, params):
        self.speed = params.max_speed

    def setpos(self, pose):
        pass

    def setgoal(self, goals):
        pass

    def getstat(self):
        return Status.MOVING

    def step(self, percept):
        return Command(self.speed, 0.0)


def make(params):
    return FullAhead(params)
'''

TEST = '''
def test_controller(ark_fuzz):
    ark_fuzz()
'''


def _plugin_args() -> list[str]:
    """``-p ark.pytest_plugin`` unless the installed distribution already registers it (then -p would clash)."""
    names = {ep.value for ep in metadata.entry_points(group="pytest11")}
    return [] if "ark.pytest_plugin" in names else ["-p", "ark.pytest_plugin"]


def _pytest(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", *_plugin_args(), *args],
                          cwd=folder, capture_output=True, text=True, timeout=600, env=env)


def test_the_plugin_is_a_pytest11_entry_point() -> None:
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["entry-points"]["pytest11"] == {"ark": "ark.pytest_plugin"}


def test_the_plugin_fails_a_bad_controller_with_a_replayable_scenario(tmp_path: Path) -> None:
    """DOC-3: a controller that ignores its sonars fails the user's test, naming the replayable scenario."""
    (tmp_path / "bad_robot.py").write_text(BAD, encoding="utf-8")
    (tmp_path / "test_bad.py").write_text(TEST, encoding="utf-8")
    corpus = tmp_path / "corpus"
    done = _pytest(tmp_path, "--ark-fuzz", "4", "--ark-seed", "1", "--ark-controller", "bad_robot:make",
                   "--ark-corpus", str(corpus))
    out = done.stdout + done.stderr
    assert done.returncode == 1, out
    assert "1 failed" in out and "broke a property" in out and "sensed-contact" in out
    replays = re.findall(r"replay: ark sim (\S+)", out)
    assert replays, out
    for path in replays:
        assert Path(path).parent == corpus
        load_scenario(path)  # the file is a scenario ark sim can run


def test_the_plugin_needs_a_controller_and_can_be_switched_off(tmp_path: Path) -> None:
    """DOC-3: no controller is a failure with its reason; --ark-fuzz 0 skips."""
    (tmp_path / "test_bad.py").write_text(TEST, encoding="utf-8")
    missing = _pytest(tmp_path, "--ark-fuzz", "2")
    assert missing.returncode == 1 and "no controller" in missing.stdout
    off = _pytest(tmp_path, "--ark-fuzz", "0")
    assert off.returncode == 0 and "1 skipped" in off.stdout
