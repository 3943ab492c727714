"""``ark fuzz --controller module:factory``: users fuzz their own controller from the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from sim_testkit import CHARGE

from ark.arbiter.controller import ReactiveController
from ark.cli import main
from ark.errors import InvalidArgument
from ark.params import RobotParams
from ark.sim.fuzz import load_factory

BUILT: list[RobotParams] = []
NOT_CALLABLE = 42


def careful(params: RobotParams) -> ReactiveController:
    """A user's controller: the shipped behaviours under the passive governor (counts how often it is built)."""
    BUILT.append(params)
    return ReactiveController(params, passive=True)


def reckless(params: RobotParams) -> ReactiveController:
    """A user's controller that charges under a governor believing the base brakes a hundred times harder."""
    return ReactiveController(params.replace(max_brake=100.0 * params.max_brake, governor_margin=1e-3,
                                             sonar_min_range=params.sonar_min_range / 100.0), behaviours=(CHARGE,))


def test_fuzz_runs_the_users_factory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-18: --controller MODULE:FACTORY builds every scenario's controller with the user's factory."""
    BUILT.clear()
    code = main(["fuzz", "--examples", "3", "--seed", "1", "--corpus", str(tmp_path), "--json",
                 "--controller", f"{__name__}:careful"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["failures"] == []
    assert len(BUILT) == doc["scenarios"] == 3


def test_fuzz_catches_a_bad_user_controller_over_workers(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-18: a reckless user controller fails the campaign (exit 1), in worker processes too, and its shrunk
    scenario is written to the corpus."""
    code = main(["fuzz", "--examples", "4", "--seed", "3", "--workers", "2", "--corpus", str(tmp_path), "--json",
                 "--controller", f"{__name__}:reckless"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 1 and doc["failures"] and doc["corpus"]
    assert all(Path(p).exists() for p in doc["corpus"])


@pytest.mark.parametrize(("spec", "reason"), [
    ("careful", "expected MODULE:FACTORY"),
    (":careful", "expected MODULE:FACTORY"),
    ("no_such_module_for_ark_fuzz:factory", "cannot import module"),
    (f"{__name__}:missing", "has no attribute"),
    (f"{__name__}:NOT_CALLABLE", "is not callable"),
])
def test_a_bad_controller_spec_is_a_clear_error(spec: str, reason: str, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """SIM-18: a spec that is malformed, names a missing module or attribute, or something not callable exits 2
    with the reason on stderr, before any scenario runs."""
    assert main(["fuzz", "--examples", "1", "--corpus", str(tmp_path), "--controller", spec]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ark fuzz: error: --controller:") and reason in err and "Traceback" not in err
    with pytest.raises(InvalidArgument, match=reason):
        load_factory(spec)


def test_load_factory_resolves_dotted_attributes() -> None:
    """SIM-18: the factory part may be a dotted path inside the module."""
    from ark.sim.scenario import Scenario

    assert load_factory("ark.sim.scenario:Scenario.with_") is Scenario.with_
    assert load_factory(f"{__name__}:careful") is careful


def test_the_ark_command_finds_a_factory_in_the_working_folder(tmp_path: Path) -> None:
    """SIM-18: the installed ``ark`` command imports the user's module from the folder it runs in."""
    ark = Path(sys.executable).with_name("ark")
    if not ark.exists():
        pytest.skip("the ark console script is not installed next to this interpreter")
    (tmp_path / "my_robot.py").write_text(
        "from ark.arbiter.controller import ReactiveController\n\n"
        "def factory(params):\n    return ReactiveController(params, passive=True)\n", encoding="utf-8")
    done = subprocess.run([str(ark), "fuzz", "--examples", "1", "--quiet", "--corpus", str(tmp_path / "c"),
                           "--controller", "my_robot:factory"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert "1 scenarios" in done.stdout
