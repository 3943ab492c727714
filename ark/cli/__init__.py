"""The ``ark`` command: one verb per module in this package.

Each verb module defines ``add_arguments(parser)`` and ``run(args) -> int``. Exit codes follow the
project convention: 0 success, 1 the task failed (no path, a proof failed), 2 bad input.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from collections.abc import Sequence

__all__ = ["VERBS", "ArgumentParser", "main", "wrote"]

# verb -> (module, one-line help). Modules are imported only when their verb runs.
VERBS: dict[str, tuple[str, str]] = {
    "check": ("ark.cli.check", "validate a map (.ark world or ROS map_server .yaml)"),
    "show": ("ark.cli.show", "render a map (.ark or ROS .yaml) to a picture: -o out.png|out.svg"),
    "demo": ("ark.cli.demo", "the main job: render the bundled maps, run the York lab task with a replan (demo-out/)"),
    "plan": ("ark.cli.plan", "plan a certified route: MAP --from A --to B [--metric M] [--json] [--plot out.png]"),
    "prove": ("ark.cli.prove", "discharge the proof obligations in proofs/ (z3, model checking); --mutants"),
    "edit": ("ark.cli.edit", "edit a map in the browser: serves a local page on 127.0.0.1 (--port P)"),
    "sim": ("ark.cli.sim", "run a simulated scenario (JSON): --plot out.png, --trace out.csv"),
    "fuzz": ("ark.cli.fuzz", "fuzz the reactive layer with generated scenarios: --examples N --workers W"),
    "serve": ("ark.cli.serve", "serve the simulated reactive layer over TCP: --port P (--world MAP | --scenario F)"),
    "run": ("ark.cli.run", "execute a task with replanning: MAP --from A --to B [--connect HOST:PORT]"),
}


class ArgumentParser(argparse.ArgumentParser):
    """Every verb's parser: a value that starts with a minus sign and a digit (``-5``, ``-1.5,-2,90``,
    ``-.5e-3``) is a value, never an option, so ``--from -5,3`` works as typed (plain argparse accepts only a
    single negative number there). No ark option name starts with a digit, so nothing is lost."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        # argparse consults this pattern to tell a negative number from an option.
        self._negative_number_matcher = re.compile(r"^-\.?\d[\d.,eE+-]*$")


def _usage() -> str:
    width = max(len(v) for v in VERBS)
    lines = ["usage: ark VERB [options]   (ark VERB --help for a verb's options)", "", "verbs:"]
    lines += [f"  {verb.ljust(width)}  {help_text}" for verb, (_, help_text) in VERBS.items()]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``ark`` command line; returns the exit code.

    Only the chosen verb's module is imported, so ``ark check`` never pays for z3 or numba.
    """
    args_in = list(sys.argv[1:] if argv is None else argv)
    if not args_in or args_in[0] in ("-h", "--help"):
        print(_usage())
        return 0 if args_in else 2
    verb = args_in[0]
    if verb not in VERBS:
        print(f"ark: unknown verb {verb!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    module_name, help_text = VERBS[verb]
    module = importlib.import_module(module_name)
    parser = ArgumentParser(prog=f"ark {verb}", description=help_text)
    module.add_arguments(parser)
    try:
        args = parser.parse_args(args_in[1:])
    except SystemExit as exc:  # argparse exits 2 on bad usage, 0 on --help
        return int(exc.code or 0)
    try:
        code: int = module.run(args)
    except BrokenPipeError:
        # the reader went away (``ark plan ... | head``): not an error of ours, and no traceback
        _silence_stdout()
        return 0
    return code


def wrote(*paths: object, json_mode: bool = False) -> None:
    """Tell the user which files a verb wrote, ``wrote PATH`` one a line (on stderr when stdout carries JSON)."""
    for path in paths:
        print(f"wrote {path}", file=sys.stderr if json_mode else sys.stdout, flush=True)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot raise again."""
    import os

    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
