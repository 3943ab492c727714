"""ark's pytest plugin: check your own controller against ark's safety properties in your CI.

Installed with ark (the ``pytest11`` entry point ``ark``), so any test can ask for the :func:`ark_fuzz`
fixture. It runs Hypothesis-generated scenarios (:func:`ark.sim.strategies.scenarios`: rooms, walls, doors
and their schedules, unmodelled boxes and railings, walking people) through the simulator with the
controller your factory builds, checks every run against :mod:`ark.sim.properties`, shrinks the first
failure of each chunk and fails the test with the shrunk scenario's file, ready for ``ark sim FILE``::

    # test_my_robot.py
    def test_my_controller_is_safe(ark_fuzz):
        ark_fuzz("my_robot:make_controller")     # or ark_fuzz(make_controller), or --ark-controller

Options: ``--ark-fuzz N`` scenarios per call (default 20; 0 skips the fuzz tests), ``--ark-seed S`` (default
0: the same scenarios every run), ``--ark-controller MODULE:FACTORY`` (the factory a call without one
uses), ``--ark-corpus DIR`` (where shrunk failures go; default ``ark-corpus/`` under the rootdir).
A factory is called with the robot's :class:`~ark.params.RobotParams` and returns the controller under test
(``setpos``, ``setgoal``, ``getstat``, ``step``: see :class:`ark.executor.loop.Controller`).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from ark.errors import ArkError

__all__ = ["ArkFuzz", "ark_fuzz", "pytest_addoption"]

DEFAULT_EXAMPLES = 20


def pytest_addoption(parser: pytest.Parser) -> None:
    """The plugin's command-line options (group ``ark``)."""
    group = parser.getgroup("ark", "ark: fuzz your controller with ark's scenarios and safety properties")
    group.addoption("--ark-fuzz", type=int, default=DEFAULT_EXAMPLES, metavar="N",
                    help=f"scenarios per ark_fuzz call (default {DEFAULT_EXAMPLES}; 0 skips the fuzz tests)")
    group.addoption("--ark-seed", type=int, default=0, metavar="S",
                    help="campaign seed (default 0: the same scenarios on every run)")
    group.addoption("--ark-controller", metavar="MODULE:FACTORY", default=None,
                    help="the controller factory ark_fuzz uses when a test passes none")
    group.addoption("--ark-corpus", metavar="DIR", default=None,
                    help="folder for shrunk failing scenarios (default: ark-corpus/ under the rootdir)")


class ArkFuzz:
    """The ``ark_fuzz`` fixture's value: call it with a controller factory to fuzz it; failures fail the test."""

    def __init__(self, config: pytest.Config) -> None:
        self.examples: int = config.getoption("--ark-fuzz")
        self.seed: int = config.getoption("--ark-seed")
        self.default: str | None = config.getoption("--ark-controller")
        corpus = config.getoption("--ark-corpus")
        self.corpus = Path(corpus) if corpus else config.rootpath / "ark-corpus"

    def __call__(self, factory: str | Callable[[Any], Any] | None = None, *, examples: int | None = None,
                 props: tuple[str, ...] | None = None, seed: int | None = None, specular: bool = False) -> Any:
        """Fuzz ``factory`` (a callable or ``"module:factory"``; default ``--ark-controller``).

        ``props`` are names from :data:`ark.sim.properties.PROPERTIES` (default: sensed-contact,
        moving-contact, governor). Returns the :class:`ark.sim.fuzz.CampaignResult` when every run keeps
        every property; otherwise fails the test, naming each shrunk scenario file to replay.
        """
        from ark.sim.fuzz import DEFAULT_PROPS, load_factory, run_campaign

        n = self.examples if examples is None else examples
        if n <= 0:
            pytest.skip("ark fuzzing is off (--ark-fuzz 0)")
        spec = factory if factory is not None else self.default
        if spec is None:
            pytest.fail("ark_fuzz: no controller: pass a factory, or run pytest with --ark-controller MODULE:FACTORY",
                        pytrace=False)
        try:
            if isinstance(spec, str):
                if os.getcwd() not in sys.path:
                    sys.path.insert(0, os.getcwd())  # find the user's module as `python -m pytest` would
                built = load_factory(spec)
            else:
                built = spec
            result = run_campaign(n, seed=self.seed if seed is None else seed,
                                  props=DEFAULT_PROPS if props is None else props, corpus=self.corpus,
                                  controller=built, specular=specular)
        except ArkError as exc:
            pytest.fail(f"ark_fuzz: {exc}", pytrace=False)
        if result.failures:
            lines = [f"ark_fuzz: {len(result.failures)} of {result.scenarios} scenarios broke a property "
                     f"(each shrunk; replay with ark sim):"]
            for failure, path in zip(result.failures, result.written, strict=True):
                lines += [f"  - {'; '.join(failure['comment'])}", f"    replay: ark sim {path}"]
            pytest.fail("\n".join(lines), pytrace=False)
        return result


@pytest.fixture
def ark_fuzz(request: pytest.FixtureRequest) -> ArkFuzz:
    """Fuzz a controller factory with ark's scenario strategies and properties (see :class:`ArkFuzz`)."""
    return ArkFuzz(request.config)
