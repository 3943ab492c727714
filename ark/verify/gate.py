"""The run-time gate: a robot runs only with parameters the proofs hold for, or visibly UNPROVED.

Before anything drives (``ark sim``, ``ark run``, ``ark fuzz``, ``ark serve``, and every
:class:`~ark.executor.loop.ReactiveLoop`), :func:`require` checks the parameters against the proof
obligations. The answer is a *proof certificate*, cached on disk and keyed by two hashes:

* the parameters: every numeric value of ``robot.toml`` as an exact fraction (:func:`params_hash`);
* the proved code: the source files the obligations are about, ``proofs/*.py`` included (:func:`code_hash`).

A certificate is found again only when both match, so editing a proved file or changing a parameter
proves again. A refusal because z3 gave up (unknown, a timeout) refuses the run but is not cached.
Proving (:func:`prove_params`) runs the robot-dependent obligations (every obligation
but the planner's, whose theorems do not mention the robot) for the given parameters, parameter-limit
obligations first, and stops at the first failure: refusing needs one failed theorem, and the failure
is what the certificate records ("SAFE-3/top-speed fails at motion.max_speed = 1.5 m/s").

The cache lives in ``.ark-cache/`` of a source checkout (gitignored), else in the user's cache
directory; ``ARK_CACHE_DIR`` overrides both. Only this module's proving path imports z3.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import tempfile
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from ark.errors import ArkError
from ark.params import RobotParams
from ark.params import load as load_params

__all__ = ["UNPROVED", "Certificate", "Failure", "UnprovedParams", "Verdict", "cache_dir", "check", "code_hash",
           "params_hash", "prove_params", "record_bundled", "require"]

UNPROVED = "UNPROVED"
"""The mark every output of a run with unproved parameters carries."""

_SOURCE_ROOT = Path(__file__).resolve().parents[2]
# What the obligations are about: the transitions (door transit and door hold included), the governor, the proof
# library, the parameters, the drive model (ark/plant.py) and the simulator's robot that runs it, and the proofs.
_PROVED_CODE = ("ark/arbiter", "ark/behaviours", "ark/doors", "ark/verify", "ark/params.py", "ark/types.py",
                "ark/plant.py", "ark/sim/robot.py", "proofs")
# Obligation ID prefixes tried first: the parameter limits (timing, top speed), then the safety proofs.
_FIRST = ("TIME-", "SAFE-3", "SAFE-1", "SAFE-2", "SAFE-4", "SAFE-5", "SAFE-")
_UNITS = {"timing": "s", "max_speed": "m/s", "max_reverse_speed": "m/s", "person_speed": "m/s", "max_accel": "m/s^2",
          "max_brake": "m/s^2", "max_turn_rate": "rad/s", "max_turn_accel": "rad/s^2"}


class UnprovedParams(ArkError, ValueError):
    """The proofs do not hold for these parameters; ``verdict.reason`` names the failing obligation."""

    def __init__(self, verdict: Verdict) -> None:
        self.verdict = verdict
        super().__init__(f"parameters refused: {verdict.reason} (use --unproved to run anyway, marked UNPROVED)")


@dataclass(frozen=True)
class Failure:
    """The first obligation that failed for the parameters, and why."""

    obligation: str
    spec_ids: tuple[str, ...]
    part: str
    detail: str


@dataclass(frozen=True)
class Certificate:
    """What proving the parameters gave, for one (parameters, code) pair."""

    params_hash: str
    code_hash: str
    proved: bool
    obligations: tuple[str, ...]  # the obligations run, in order (all of them when proved)
    failure: Failure | None
    changed: tuple[str, ...]  # "key = value unit" for each parameter that differs from the bundled robot
    seconds: float

    def to_json(self) -> str:
        """The certificate as JSON (the cache file's contents)."""
        return json.dumps(asdict(self), indent=1, sort_keys=True)

    @staticmethod
    def from_json(text: str) -> Certificate:
        """Read a certificate written by :meth:`to_json`; raises ``ValueError`` when it is malformed."""
        data = json.loads(text)
        fail = data["failure"]
        return Certificate(str(data["params_hash"]), str(data["code_hash"]), bool(data["proved"]),
                           tuple(data["obligations"]),
                           None if fail is None else Failure(fail["obligation"], tuple(fail["spec_ids"]),
                                                             fail["part"], fail["detail"]),
                           tuple(data["changed"]), float(data["seconds"]))


@dataclass(frozen=True)
class Verdict:
    """The gate's answer for one set of parameters."""

    proved: bool
    certificate: Certificate
    cached: bool
    path: Path | None  # where the certificate is kept (None when it could not be written)

    @property
    def label(self) -> str:
        """``proved`` or ``UNPROVED``: what every output of the run says."""
        return "proved" if self.proved else UNPROVED

    @property
    def reason(self) -> str:
        """Empty when proved; else which obligation fails, and at which parameters."""
        fail = self.certificate.failure
        if self.proved or fail is None:
            return ""
        where = ", ".join(self.certificate.changed) or "the bundled parameters"
        verb = "is undecided (z3 gave up; not cached, so the next run tries again)" if _undecided(fail) else "fails"
        return f"{fail.obligation} {verb} at {where}: {fail.part}: {fail.detail}"

    def as_dict(self) -> dict[str, Any]:
        """For ``--json`` outputs and event logs."""
        cert = self.certificate
        return {"proof": self.label, "reason": self.reason, "params_hash": cert.params_hash[:16],
                "code_hash": cert.code_hash[:16], "cached": self.cached}


# sections no obligation reads (the camera serves landmark acquisition, which the planner certifies per plan)
_UNGATED_SECTIONS = ("camera.",)


def params_hash(p: RobotParams) -> str:
    """SHA-256 over every numeric parameter the proofs read, as an exact fraction (the name, the file path and
    the sections in ``_UNGATED_SECTIONS`` do not count)."""
    keys = sorted(k for k in p._exact if not k.startswith(_UNGATED_SECTIONS))
    text = ";".join(f"{k}={p.exact(k)}" for k in keys)
    return hashlib.sha256(text.encode()).hexdigest()


def proved_sources(root: Path = _SOURCE_ROOT) -> list[Path]:
    """The source files the gated obligations are about (see ``_PROVED_CODE``), sorted."""
    files: list[Path] = []
    for rel in _PROVED_CODE:
        target = root / rel
        if target.is_dir():
            files += sorted(target.glob("*.py"))
        elif target.is_file():
            files.append(target)
    return sorted(files)


def code_hash(root: Path = _SOURCE_ROOT) -> str:
    """SHA-256 over the proved source files' paths and contents."""
    h = hashlib.sha256()
    for path in proved_sources(root):
        h.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def cache_dir() -> Path:
    """``$ARK_CACHE_DIR``, else ``.ark-cache/`` of a source checkout, else the user's cache directory."""
    env = os.environ.get("ARK_CACHE_DIR")
    if env:
        return Path(env)
    if (_SOURCE_ROOT / "proofs").is_dir() and os.access(_SOURCE_ROOT, os.W_OK):
        return _SOURCE_ROOT / ".ark-cache"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "ark"


def _changed(p: RobotParams) -> tuple[str, ...]:
    """The parameters that differ from the bundled robot's, as ``key = value unit``."""
    bundled = load_params()
    out = []
    for key in sorted(p._exact):
        value = p.exact(key)
        if key in bundled._exact and bundled.exact(key) == value:
            continue
        section, name = key.split(".", 1)
        unit = _UNITS.get(name, _UNITS.get(section, "m" if section in ("behaviour", "base", "sonar") else ""))
        unit = "" if name.endswith(("_deg", "count", "max_escapes")) or name == "accuracy" else unit
        decimal = f"{float(value):g}"
        shown = decimal if Fraction(decimal) == value else f"{value} ({float(value):.4g})"
        out.append(f"{key} = {shown}{' ' + unit if unit else ''}")
    return tuple(out)


def _order(ob_id: str) -> int:
    return next((i for i, prefix in enumerate(_FIRST) if ob_id.startswith(prefix)), len(_FIRST))


def prove_params(p: RobotParams, *, jobs: int = 1) -> Certificate:
    """Prove the robot-dependent obligations for ``p`` (through :func:`ark.verify.api.prove_all`, the one path every
    proof run takes); stops at the first failure.

    This is the one place the gate asks the proofs: everything else reads the certificate it returns. With
    ``jobs = 1`` (the default: a run may call this from a threaded server, where forking workers is unsafe) the
    obligations run one at a time and the first failure ends the run; with more, a priority group of
    :data:`_FIRST` at a time runs in that many worker processes, and the first failure in order ends it after its
    group.
    """
    from ark.verify import api, registry

    start = time.perf_counter()
    ch = code_hash()  # before proving: the certificate is about the code that was proved
    obligations = [ob for ob in registry.load_obligations() if _gated(ob.spec_ids)]
    obligations.sort(key=lambda ob: _order(ob.id))  # stable: definition order within a group
    if jobs <= 1:
        batches = [[ob] for ob in obligations]
    else:
        batches = [list(group) for _, group in itertools.groupby(obligations, key=lambda ob: _order(ob.id))]
    run: list[str] = []
    failure: Failure | None = None
    for batch in batches:
        outcomes = api.prove_all(p, only=[ob.id for ob in batch], jobs=jobs)
        run += [ob.id for ob in batch]
        bad = next((ob for ob in batch if not outcomes[ob.id].proved), None)
        if bad is not None:
            first = outcomes[bad.id].failures()[0]
            failure = Failure(bad.id, tuple(bad.spec_ids), first.name, first.detail[:300])
            break
    return Certificate(params_hash(p), ch, failure is None, tuple(run), failure, _changed(p),
                       round(time.perf_counter() - start, 3))


def _gated(spec_ids: Sequence[str]) -> bool:
    """Whether an obligation depends on the robot (the planner's theorems do not)."""
    return not all(s.startswith("PLAN") for s in spec_ids)


def record_bundled(results: Sequence[tuple[Any, Any]], ch: str, seconds: float) -> Path | None:
    """After a whole ``ark prove`` of the bundled robot, cache its certificate when every gated obligation proved.

    ``results`` are ``(obligation, outcome)`` pairs and ``ch`` the :func:`code_hash` taken before they ran;
    ``ark sim`` and the rest then find the certificate instead of proving again. Returns the file written.
    """
    gated = [(ob, out) for ob, out in results if _gated(ob.spec_ids)]
    if not gated or not all(out.proved for _, out in gated) or ch != code_hash():
        return None
    p = load_params()
    cert = Certificate(params_hash(p), ch, True, tuple(ob.id for ob, _ in gated), None, (), round(seconds, 3))
    return _write(_cache_path(cert.params_hash, ch), cert)


def _cache_path(ph: str, ch: str) -> Path:
    return cache_dir() / f"proof-{ph[:20]}-{ch[:20]}.json"


def _read(path: Path, ph: str, ch: str) -> Certificate | None:
    try:
        cert = Certificate.from_json(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, KeyError, TypeError):
        return None  # absent or damaged: prove again
    return cert if (cert.params_hash, cert.code_hash) == (ph, ch) else None


def _write(path: Path, cert: Certificate) -> Path | None:
    """Write atomically (two runs may prove at once); None when the cache is not writable."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".proof-", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(cert.to_json() + "\n")
        os.replace(tmp, path)
    except OSError:
        return None
    return path


def check(p: RobotParams | None = None) -> Verdict:
    """The certificate for ``p`` (default: the bundled robot): from the cache, else proved now and cached."""
    params = p if p is not None else load_params()
    ph, ch = params_hash(params), code_hash()
    path = _cache_path(ph, ch)
    cert = _read(path, ph, ch)
    if cert is not None:
        return Verdict(cert.proved, cert, True, path)
    cert = prove_params(params)
    if cert.failure is not None and _undecided(cert.failure):
        return Verdict(False, cert, False, None)  # refused now, but not remembered: a loaded machine may decide it
    return Verdict(cert.proved, cert, False, _write(path, cert))


def _undecided(fail: Failure) -> bool:
    """A failure that is z3 giving up (unknown, timeout), not a counterexample or a vacuous hypothesis."""
    return "unknown" in fail.detail or "timeout" in fail.detail


def require(p: RobotParams | None = None, *, unproved: bool = False) -> Verdict:
    """:func:`check`, raising :class:`UnprovedParams` when the proofs fail unless ``unproved`` is set."""
    verdict = check(p)
    if not verdict.proved and not unproved:
        raise UnprovedParams(verdict)
    return verdict
