"""The ``ark`` command: one verb per module in this package.

Each verb module defines ``add_arguments(parser)`` and ``run(args) -> int``. Exit codes follow the
project convention: 0 success, 1 the task failed (no path, a proof failed), 2 bad input.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

__all__ = ["VERBS", "main"]

# verb -> (module, one-line help). Modules are imported only when their verb runs.
VERBS: dict[str, tuple[str, str]] = {
    "check": ("ark.cli.check", "validate a map (.ark world or ROS map_server .yaml)"),
}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ark", description="Certified navigation for mobile robots.")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    sub.required = True
    for verb, (module_name, help_text) in VERBS.items():
        p = sub.add_parser(verb, help=help_text, description=help_text)
        module = importlib.import_module(module_name)
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``ark`` command line; returns the exit code."""
    args = _parser().parse_args(argv)
    code: int = args._module.run(args)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
