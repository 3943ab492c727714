"""Robot parameters, read from ``spec/robot.toml`` (the single source of every physical constant).

``load()`` returns a frozen :class:`RobotParams`; every field is a float in SI units, and
:meth:`RobotParams.exact` gives the same value as an exact :class:`fractions.Fraction` for proofs.
Problems raise :class:`ark.errors.ParamError` naming the offending key.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields
from fractions import Fraction
from pathlib import Path
from typing import Any

from ark.errors import ParamError

__all__ = ["DEFAULT_PATH", "RobotParams", "from_mapping", "load", "sensing_berth"]

DEFAULT_PATH = Path(__file__).resolve().parent / "robot.toml"

# (section, key, field name) for every numeric parameter; all must be present and finite.
_NUMERIC: tuple[tuple[str, str], ...] = (
    ("base", "diameter"),
    ("base", "height"),
    ("sonar", "count"),
    ("sonar", "first_bearing_deg"),
    ("sonar", "min_range"),
    ("sonar", "max_range"),
    ("sonar", "beam_width_deg"),
    ("sonar", "accuracy"),
    ("timing", "reaction_latency"),
    ("timing", "control_period"),
    ("timing", "sensing_age"),
    ("timing", "actuation_delay"),
    ("motion", "max_speed"),
    ("motion", "max_reverse_speed"),
    ("motion", "max_accel"),
    ("motion", "max_brake"),
    ("motion", "max_turn_rate"),
    ("motion", "max_turn_accel"),
    ("behaviour", "escape_distance"),
    ("behaviour", "avoid_distance"),
    ("behaviour", "backup_distance"),
    ("behaviour", "rear_clearance"),
    ("behaviour", "front_half_angle_deg"),
    ("behaviour", "forward_half_angle_deg"),
    ("behaviour", "goal_tolerance"),
    ("behaviour", "heading_tolerance_deg"),
    ("behaviour", "blocked_window"),
    ("behaviour", "progress_epsilon"),
    ("behaviour", "max_escapes"),
    ("safety", "governor_margin"),
    ("safety", "person_speed"),
    ("camera", "mount_height"),
    ("camera", "pan_min_deg"),
    ("camera", "pan_max_deg"),
    ("camera", "tilt_min_deg"),
    ("camera", "tilt_max_deg"),
    ("camera", "pan_rate_deg"),
    ("camera", "tilt_rate_deg"),
    ("camera", "range"),
    ("camera", "hfov_deg"),
    ("camera", "vfov_deg"),
)
# Parameters that may be zero (angles); every other numeric parameter must be strictly positive.
_MAY_BE_ZERO = frozenset({"sonar.first_bearing_deg", "timing.actuation_delay"})
# Parameters of either sign (the camera's pan and tilt stops, measured from straight ahead and the horizontal).
_SIGNED = frozenset({"camera.pan_min_deg", "camera.pan_max_deg", "camera.tilt_min_deg", "camera.tilt_max_deg"})


@dataclass(frozen=True)
class RobotParams:
    """The robot's validated parameters (SI units; angles in radians unless the name ends in ``_deg``)."""

    name: str
    diameter: float
    height: float
    sonar_count: int
    sonar_bearings: tuple[float, ...]
    sonar_min_range: float
    sonar_max_range: float
    sonar_beam_width: float
    sonar_accuracy: float
    reaction_latency: float
    control_period: float
    sensing_age: float
    actuation_delay: float
    max_speed: float
    max_reverse_speed: float
    max_accel: float
    max_brake: float
    max_turn_rate: float
    max_turn_accel: float
    escape_distance: float
    avoid_distance: float
    backup_distance: float
    rear_clearance: float
    front_half_angle: float
    forward_half_angle: float
    goal_tolerance: float
    heading_tolerance: float
    blocked_window: float
    progress_epsilon: float
    max_escapes: int
    governor_margin: float
    person_speed: float
    camera_height: float
    camera_pan_min: float
    camera_pan_max: float
    camera_tilt_min: float
    camera_tilt_max: float
    camera_pan_rate: float
    camera_tilt_rate: float
    camera_range: float
    camera_hfov: float
    camera_vfov: float
    source: str = "<defaults>"
    _exact: dict[str, Fraction] = field(default_factory=dict, repr=False, compare=False)

    @property
    def radius(self) -> float:
        """Half the base diameter."""
        return self.diameter / 2.0

    def exact(self, key: str) -> Fraction:
        """The parameter ``section.key`` of ``robot.toml`` as an exact rational (e.g. ``timing.reaction_latency``)."""
        try:
            return self._exact[key]
        except KeyError:
            raise ParamError(key, "no such numeric parameter") from None

    def replace(self, **changes: Any) -> RobotParams:
        """A copy with some fields changed, validated again (a test or a user's variant robot)."""
        values = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "_exact"}
        values.update(changes)
        exact = dict(self._exact)
        for fname, value in changes.items():
            for key, target in _FIELD_OF.items():
                if target == fname and isinstance(value, int | float) and math.isfinite(value):
                    exact[key] = _to_fraction(key, value)
        values["_exact"] = exact
        result = RobotParams(**values)
        _check_consistency(result)
        return result


def _field_name(section: str, key: str) -> str:
    if section == "camera":
        return "camera_" + ("height" if key == "mount_height" else key.removesuffix("_deg"))
    if section == "sonar" and key != "count":
        name = "sonar_" + key
    elif section == "sonar":
        name = "sonar_count"
    else:
        name = key
    name = name.replace("beam_width_deg", "beam_width")
    for angle in ("front_half_angle", "forward_half_angle", "heading_tolerance"):
        if name == angle + "_deg":
            name = angle
    return name


_FIELD_OF = {f"{s}.{k}": _field_name(s, k) for s, k in _NUMERIC}


def _to_fraction(key: str, value: object) -> Fraction:
    if isinstance(value, bool):
        raise ParamError(key, f"expected a number, got {value!r}")
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise ParamError(key, f"expected a finite number, got {value!r}")
        return Fraction(str(value)) if isinstance(value, float) else Fraction(value)
    if isinstance(value, str):
        try:
            return Fraction(value.strip())
        except (ValueError, ZeroDivisionError):
            raise ParamError(key, f"expected a number or a fraction like \"1/15\", got {value!r}") from None
    raise ParamError(key, f"expected a number, got {type(value).__name__}")


def _from_mapping(data: dict[str, Any], source: str) -> RobotParams:
    exact: dict[str, Fraction] = {}
    for section, key in _NUMERIC:
        dotted = f"{section}.{key}"
        table = data.get(section)
        if not isinstance(table, dict):
            raise ParamError(section, "missing section")
        if key not in table:
            raise ParamError(dotted, "missing")
        value = _to_fraction(dotted, table[key])
        if dotted in _SIGNED:
            pass
        elif dotted in _MAY_BE_ZERO:
            if value < 0:
                raise ParamError(dotted, f"must be >= 0, got {value}")
        elif value <= 0:
            raise ParamError(dotted, f"must be positive, got {float(value):g}")
        exact[dotted] = value
    for dotted in ("sonar.count", "behaviour.max_escapes"):
        if exact[dotted].denominator != 1:
            raise ParamError(dotted, "must be a whole number")
    base = data.get("base", {})
    name = base.get("name", "robot")
    if not isinstance(name, str):
        raise ParamError("base.name", "expected a string")
    values: dict[str, Any] = {_FIELD_OF[k]: float(v) for k, v in exact.items()}
    values["sonar_count"] = int(exact["sonar.count"])
    values["max_escapes"] = int(exact["behaviour.max_escapes"])
    for deg_key in ("sonar_beam_width", "front_half_angle", "forward_half_angle", "heading_tolerance",
                    *(_FIELD_OF[k] for k in exact if k.startswith("camera.") and k.endswith("_deg"))):
        values[deg_key] = math.radians(values[deg_key])
    first = math.radians(values.pop("sonar_first_bearing_deg"))
    n = values["sonar_count"]
    values["sonar_bearings"] = tuple(_wrap(first + 2.0 * math.pi * i / n) for i in range(n))
    params = RobotParams(name=name, source=source, _exact=exact, **values)
    _check_consistency(params)
    return params


def _wrap(angle: float) -> float:
    """Wrap an angle into (-pi, pi]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def _check_consistency(p: RobotParams) -> None:
    def need(ok: bool, key: str, message: str) -> None:
        if not ok:
            raise ParamError(key, message)

    need(p.sonar_min_range < p.sonar_max_range, "sonar.min_range", "must be below sonar.max_range")
    need(p.sonar_min_range < p.escape_distance, "behaviour.escape_distance",
         "must exceed sonar.min_range (an obstacle closer than the minimum range is never seen)")
    need(p.escape_distance < p.avoid_distance, "behaviour.escape_distance", "must be below behaviour.avoid_distance")
    need(p.avoid_distance < p.sonar_max_range, "behaviour.avoid_distance", "must be below sonar.max_range")
    chain = sum(p.exact(f"timing.{k}") for k in ("sensing_age", "control_period", "actuation_delay"))
    need(chain <= p.exact("timing.reaction_latency"), "timing.control_period",
         "plus timing.sensing_age and timing.actuation_delay must not exceed timing.reaction_latency")
    need(p.sonar_count >= 3, "sonar.count", "must be at least 3 to surround the robot")
    need(p.sonar_beam_width < math.pi, "sonar.beam_width_deg", "must be below 180 degrees")
    need(p.front_half_angle <= p.forward_half_angle, "behaviour.front_half_angle_deg",
         "must not exceed behaviour.forward_half_angle_deg")
    need(p.max_reverse_speed <= p.max_speed, "motion.max_reverse_speed", "must not exceed motion.max_speed")
    need(p.sonar_accuracy < 1, "sonar.accuracy", "must be a fraction below 1 (0.01 is 1 %)")
    need(p.forward_half_angle <= math.pi, "behaviour.forward_half_angle_deg", "must be at most 180 degrees")
    need(-math.pi <= p.camera_pan_min < p.camera_pan_max <= math.pi, "camera.pan_min_deg",
         "must be below camera.pan_max_deg, both within -180..180 degrees")
    need(-math.pi / 2 <= p.camera_tilt_min < p.camera_tilt_max <= math.pi / 2, "camera.tilt_min_deg",
         "must be below camera.tilt_max_deg, both within -90..90 degrees")
    need(p.camera_hfov < math.pi and p.camera_vfov < math.pi, "camera.hfov_deg",
         "camera fields of view must be below 180 degrees")
    need(p.backup_distance + p.rear_clearance < p.sonar_max_range, "behaviour.backup_distance",
         "plus behaviour.rear_clearance must be below sonar.max_range")


def load(path: str | Path | None = None) -> RobotParams:
    """Read and validate the robot parameters (default: the bundled ``spec/robot.toml``).

    Raises :class:`ark.errors.ParamError` naming the key at fault, or ``file`` when the file cannot
    be read or is not TOML.
    """
    target = Path(path) if path is not None else DEFAULT_PATH
    try:
        text = target.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParamError("file", f"cannot read {target}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ParamError("file", f"{target} is not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParamError("file", f"{target} is not valid TOML: {exc}") from None
    return _from_mapping(data, str(target))


def from_mapping(data: dict[str, Any], source: str = "<mapping>") -> RobotParams:
    """Validate parameters given as a nested mapping shaped like ``robot.toml``."""
    return _from_mapping(data, source)


def sensing_berth(params: RobotParams) -> float:
    """The margin beyond the footprint that the reactive layer needs to move at all (m): the sonar's minimum range.

    A surface nearer the rim than that is in a sonar's blanking range, where the governor allows no motion.
    """
    return params.sonar_min_range
