"""The robot seam sits below both sides: ``ark.robot`` imports neither the simulator nor the executor, and the
simulator's world, robot and sensors do not import the executor (only the runner drives them with its loop)."""

from __future__ import annotations

import ast
from pathlib import Path

ARK = Path(__file__).resolve().parents[1] / "ark"


def _ark_imports(path: Path) -> set[str]:
    """Every ``ark.*`` module a file imports, at top level or inside a function."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("ark")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0 and node.module.startswith("ark"):
            found.add(node.module)
    return found


def test_robot_seam_imports_only_plain_types() -> None:
    assert _ark_imports(ARK / "robot.py") == {"ark.types"}


def test_simulator_does_not_import_the_executor() -> None:
    offenders = {
        path.name: sorted(m for m in _ark_imports(path) if m.startswith("ark.executor"))
        for path in sorted((ARK / "sim").glob("*.py"))
        if path.name != "runner.py"  # the runner drives the simulated robot with the executor's reactive loop
    }
    assert {name: mods for name, mods in offenders.items() if mods} == {}


def test_the_seam_is_where_both_sides_import_it() -> None:
    assert "ark.robot" in _ark_imports(ARK / "sim" / "robot.py")
    assert "ark.robot" in _ark_imports(ARK / "executor" / "loop.py")
    assert not (ARK / "executor" / "robot.py").exists()
