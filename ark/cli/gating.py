"""The options every verb that drives a robot shares: ``--robot FILE``, ``--unproved`` (and ``--guard``).

:func:`resolve` loads the parameters and passes them through the proof gate
(:func:`ark.verify.gate.require`): a robot.toml the proofs do not hold for is refused with exit 2 naming
the obligation that fails, unless ``--unproved``; then the run goes on, and says UNPROVED.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ark.errors import ArkError

__all__ = ["add_arguments", "resolve"]


def add_arguments(parser: argparse.ArgumentParser, *, guard: bool = False) -> None:
    """Add ``--robot``, ``--unproved`` and, with ``guard``, ``--guard``."""
    parser.add_argument("--robot", metavar="FILE", help="robot parameters (a robot.toml; default: the bundled one)")
    parser.add_argument("--unproved", action="store_true",
                        help="run even when the proofs do not hold for the parameters (every output says UNPROVED)")
    if guard:
        parser.add_argument("--guard", action="store_true",
                            help="apply the proved governor to every command of --controller (ark.guard)")


def resolve(args: argparse.Namespace, verb: str) -> tuple[Any, Any] | int:
    """``(params, verdict)``, or the exit code 2 after printing why the parameters are refused."""
    from ark.params import load
    from ark.verify import gate

    try:
        params = load(args.robot)
        verdict = gate.require(params, unproved=args.unproved)
    except ArkError as exc:
        print(f"ark {verb}: error: {args.robot or 'robot.toml'}: {exc}", file=sys.stderr)
        return 2
    if not verdict.proved:
        print(f"ark {verb}: {gate.UNPROVED}: {verdict.reason}", file=sys.stderr)
    return params, verdict
