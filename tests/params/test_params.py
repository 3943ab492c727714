"""Robot parameters: loading, validation, exact values (PARAM-1..4)."""

from __future__ import annotations

import json
import math
import re
import tomllib
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

import ark.params
from ark.errors import ParamError

REPO = Path(__file__).resolve().parents[2]
SPEC_TOML = REPO / "spec" / "robot.toml"


def _data() -> dict[str, Any]:
    return tomllib.loads(SPEC_TOML.read_text())


def test_bundled_parameters_are_the_papers_robot() -> None:
    """PARAM-1: the defaults come from spec/robot.toml and describe the paper's B12."""
    p = ark.params.load()
    assert Path(p.source).resolve() == SPEC_TOML.resolve()
    assert p.diameter == 0.27 and p.radius == pytest.approx(0.135)
    assert p.height == 0.38
    assert p.sonar_count == 12
    assert (p.sonar_min_range, p.sonar_max_range) == (0.15, 10.7)
    assert math.degrees(p.sonar_beam_width) == pytest.approx(30.0)
    assert p.sonar_accuracy == 0.01
    assert p.exact("timing.reaction_latency") == Fraction(1, 15)
    assert p.reaction_latency == 1 / 15


def test_packaged_copy_is_the_spec_file() -> None:
    """PARAM-1: the package reads the very file in spec/ (a link, not a second copy)."""
    assert ark.params.DEFAULT_PATH.resolve() == SPEC_TOML.resolve()


def test_no_physical_constant_is_written_twice_in_the_library() -> None:
    """PARAM-1: the robot's distinctive constants appear in no module of ark/ besides params."""
    pattern = re.compile(r"(?<![\d.])(0\.27|0\.135|10\.7|1\s*/\s*15)(?![\d])")
    offenders = []
    for path in (REPO / "ark").rglob("*.py"):
        if path.name == "params.py":
            continue
        for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("#", 1)[0]
            if pattern.search(code) and '"""' not in line:
                offenders.append(f"{path.relative_to(REPO)}:{lineno}: {line.strip()}")
    assert not offenders, "physical constants outside robot.toml:\n" + "\n".join(offenders)


def test_bearings_are_evenly_spaced_counter_clockwise() -> None:
    """PARAM-4: 12 bearings, 30 degrees apart, sensor 0 straight ahead."""
    p = ark.params.load()
    assert p.sonar_bearings[0] == 0.0
    for i, b in enumerate(p.sonar_bearings):
        expected = math.remainder(2 * math.pi * i / 12, 2 * math.pi)
        assert math.isclose(math.remainder(b - expected, 2 * math.pi), 0.0, abs_tol=1e-12)
    assert all(-math.pi < b <= math.pi for b in p.sonar_bearings)


def _write(tmp_path: Path, data: dict[str, Any]) -> Path:
    lines = []
    for section, table in data.items():
        lines.append(f"[{section}]")
        for key, value in table.items():
            lines.append(f"{key} = {json.dumps(value)}")
    path = tmp_path / "robot.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize(
    ("section", "key", "value"),
    [
        ("motion", "max_speed", -0.4),
        ("motion", "max_brake", 0),
        ("base", "diameter", "wide"),
        ("sonar", "count", 12.5),
        ("timing", "reaction_latency", "1/0"),
        ("safety", "person_speed", True),
    ],
)
def test_bad_values_name_their_key(tmp_path: Path, section: str, key: str, value: object) -> None:
    """PARAM-2: a non-positive, non-numeric or fractional-count value is refused, naming section.key."""
    data = _data()
    data[section][key] = value
    with pytest.raises(ParamError) as info:
        ark.params.load(_write(tmp_path, data))
    assert info.value.key == f"{section}.{key}"


def test_missing_key_is_named(tmp_path: Path) -> None:
    """PARAM-2: a missing key is named."""
    data = _data()
    del data["behaviour"]["goal_tolerance"]
    with pytest.raises(ParamError) as info:
        ark.params.load(_write(tmp_path, data))
    assert info.value.key == "behaviour.goal_tolerance"
    assert "missing" in str(info.value)


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({("behaviour", "escape_distance"): 0.7}, "behaviour.escape_distance"),
        ({("behaviour", "escape_distance"): 0.1}, "behaviour.escape_distance"),
        ({("behaviour", "avoid_distance"): 11.0}, "behaviour.avoid_distance"),
        ({("sonar", "min_range"): 11.0}, "sonar.min_range"),
        ({("timing", "control_period"): 0.1}, "timing.control_period"),
        ({("timing", "control_period"): "1/15"}, "timing.control_period"),  # TIME-1: period = tau leaves no age
        ({("timing", "sensing_age"): "1/20"}, "timing.control_period"),
        ({("timing", "actuation_delay"): "1/100"}, "timing.control_period"),
        ({("motion", "max_reverse_speed"): 0.5}, "motion.max_reverse_speed"),
    ],
)
def test_inconsistent_values_are_refused(tmp_path: Path, changes: dict[tuple[str, str], float], key: str) -> None:
    """PARAM-3: escape < avoid < sonar max range and the other orderings are enforced, naming the key."""
    data = _data()
    for (section, name), value in changes.items():
        data[section][name] = value
    with pytest.raises(ParamError) as info:
        ark.params.load(_write(tmp_path, data))
    assert info.value.key == key


def test_unreadable_and_malformed_files(tmp_path: Path) -> None:
    """PARAM-2: a missing file or invalid TOML is a ParamError, not a traceback."""
    with pytest.raises(ParamError, match="cannot read"):
        ark.params.load(tmp_path / "absent.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[motion\nmax_speed = 1\n")
    with pytest.raises(ParamError, match="not valid TOML"):
        ark.params.load(bad)


def test_replace_revalidates_and_keeps_exact_values() -> None:
    """PARAM-3: a variant robot made with replace() is validated like a loaded one."""
    p = ark.params.load()
    faster = p.replace(max_speed=0.3)
    assert faster.max_speed == 0.3 and faster.exact("motion.max_speed") == Fraction(3, 10)
    with pytest.raises(ParamError):
        p.replace(escape_distance=0.9)
