"""Negative numbers as option values, for every verb: ``--from -5,3`` works as typed (PLAN-16)."""

from __future__ import annotations

import argparse
import importlib

import pytest

from ark.cli import VERBS, ArgumentParser, main


def _parser(verb: str) -> ArgumentParser:
    parser = ArgumentParser(prog=f"ark {verb}")
    importlib.import_module(VERBS[verb][0]).add_arguments(parser)
    return parser


def _value_options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if a.option_strings and a.nargs is None and a.choices is None
            and not isinstance(a, (argparse._StoreTrueAction, argparse._HelpAction))]


def _required(parser: argparse.ArgumentParser, skip: argparse.Action) -> list[str]:
    """Arguments that make the command line complete: positionals and required options other than ``skip``."""
    argv: list[str] = []
    for a in parser._actions:
        if a is skip:
            continue
        if not a.option_strings and a.nargs in (None, 1):
            argv.append("x")
        elif a.option_strings and a.required:
            argv += [a.option_strings[-1], "1"]
    for group in parser._mutually_exclusive_groups:
        if group.required and not any(a is skip for a in group._group_actions):
            argv += [group._group_actions[0].option_strings[-1], "x"]
    return argv


CASES = [(verb, action.option_strings[-1]) for verb in VERBS for action in _value_options(_parser(verb))]


def test_every_verb_has_value_options_under_test() -> None:
    """PLAN-16: the cases below cover the value options of every verb."""
    verbs = {verb for verb, _ in CASES}
    assert {"plan", "run", "serve", "sim", "fuzz"} <= verbs and len(CASES) > 20


@pytest.mark.parametrize(("verb", "option"), CASES)
def test_negative_values_parse_as_typed(verb: str, option: str) -> None:
    """PLAN-16: a negative number (or list of them) after an option is its value, as typed."""
    parser = _parser(verb)
    action = parser._option_string_actions[option]
    is_number = action.type in (int, float)
    text = ("-3" if action.type is int else "-1.5e-3") if is_number else "-1.5,-2,90"
    args = parser.parse_args([*_required(parser, action), option, text])
    value = getattr(args, action.dest)
    expected = action.type(text) if callable(action.type) else text
    assert (value[-1] if isinstance(value, list) else value) == expected


def test_plan_accepts_negative_coordinates_end_to_end(capsys: pytest.CaptureFixture[str]) -> None:
    """PLAN-16: ``ark plan MAP --from -1.8,-0.5 --to -0.5,-1.8,90`` plans on a map with a negative origin."""
    code = main(["plan", "maps/ros/turtlebot3_world/map.yaml", "--from", "-1.8,-0.5", "--to", "-0.5,-1.8,90",
                 "--resolution", "0.1", "--headings", "8"])
    out = capsys.readouterr()
    assert "expected one argument" not in out.err
    assert code == 0 and "plan from -1.8,-0.5 to -0.5,-1.8,90" in out.out
