"""The camera's parameters (PARAM-5)."""

from __future__ import annotations

import math
import tomllib

import pytest

from ark.errors import ParamError
from ark.params import DEFAULT_PATH, from_mapping, load


def _with(section: str, key: str, value: object) -> dict[str, object]:
    data = tomllib.loads(DEFAULT_PATH.read_text(encoding="utf-8"))
    data[section][key] = value
    return data


def test_param_5_camera_is_read_in_si_units() -> None:
    """PARAM-5: the [camera] table is read, degrees turned into radians (rates into rad/s)."""
    p = load()
    assert p.camera_height == 1.0 and p.camera_range == 8.0
    assert p.camera_pan_min == pytest.approx(math.radians(-170))
    assert p.camera_pan_max == pytest.approx(math.radians(170))
    assert p.camera_tilt_rate == pytest.approx(math.radians(45)) and p.camera_hfov == pytest.approx(math.radians(40))


@pytest.mark.parametrize(("key", "value", "named"), [
    ("pan_min_deg", 175.0, "camera.pan_min_deg"),
    ("pan_max_deg", 200.0, "camera.pan_min_deg"),
    ("tilt_max_deg", -40.0, "camera.tilt_min_deg"),
    ("tilt_min_deg", -95.0, "camera.tilt_min_deg"),
    ("hfov_deg", 180.0, "camera.hfov_deg"),
    ("range", 0.0, "camera.range"),
    ("pan_rate_deg", -1.0, "camera.pan_rate_deg"),
    ("mount_height", "x", "camera.mount_height"),
])
def test_param_5_bad_camera_values_are_refused(key: str, value: object, named: str) -> None:
    """PARAM-5: disordered or out-of-range stops, a wide field of view, and non-positive or non-numeric values are
    refused with a ParamError naming the key."""
    with pytest.raises(ParamError) as err:
        from_mapping(_with("camera", key, value))
    assert err.value.key == named


def test_param_5_missing_camera_is_named() -> None:
    """PARAM-5: a robot.toml without the camera's range is refused, naming it."""
    data = tomllib.loads(DEFAULT_PATH.read_text(encoding="utf-8"))
    del data["camera"]["range"]
    with pytest.raises(ParamError) as err:
        from_mapping(data)
    assert err.value.key == "camera.range"
