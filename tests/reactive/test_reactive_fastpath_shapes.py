"""The traced fast path is kept only when one step maps the behaviour states to states of the same shape:
same tuple or named-tuple type, same dataclass type, and None where None was, leaf by leaf."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import pytest

from ark.arbiter.arbiter import DEFAULT_BEHAVIOURS
from ark.arbiter.controller import compile_arbitrate
from ark.behaviours.common import Behaviour, derive, idle_proposal
from ark.params import load
from ark.verify.ops import FLOAT

D = derive(load(), FLOAT)


@dataclass(frozen=True)
class Box:
    x: Any


@dataclass(frozen=True)
class Other:
    x: Any


class Pair(NamedTuple):
    x: Any


def _compiled(before: Any, after: Any) -> bool:
    """Whether the fast path is kept for the default behaviours plus one whose state goes before -> after."""
    extra = Behaviour("changing", lambda d, ops: before, lambda state, inputs, d, ops: (after, idle_proposal(ops)))
    behaviours = (*DEFAULT_BEHAVIOURS, extra)
    states = tuple(b.init(D, FLOAT) for b in behaviours)
    return compile_arbitrate(behaviours, states, D, False) is not None


@pytest.mark.parametrize(("before", "after"), [(Box(0.0), Box(1.0)), (Pair(0.0), Pair(2.0)), ((0.0,), (3.0,)),
                                               (Box(None), Box(None)), (Pair(Box(0.0)), Pair(Box(1.0))),
                                               (Box((0.0, Pair(1.0))), Box((2.0, Pair(3.0))))])
def test_same_shape_keeps_the_fast_path(before: Any, after: Any) -> None:
    """A step that keeps every type and every None is traced."""
    assert _compiled(before, after)


@pytest.mark.parametrize(("before", "after"), [(Pair(None), Pair(0.0)), ((0.0,), Pair(0.0)), (Box(None), Box(0.0)),
                                               (Box(0.0), Other(0.0)), (Pair(Box(None)), Pair(Box(0.0))),
                                               ((None,), (0.0,))])
def test_a_changed_shape_falls_back_to_the_interpreted_path(before: Any, after: Any) -> None:
    """A step that turns None into a number, a tuple into a named tuple or one dataclass into another is not."""
    assert not _compiled(before, after)
