"""Each proof obligation as its own test: the killers ``make mutate`` gives mutmut.

Not collected by the default suite (the file name does not start with ``test_``): there
``tests/proofs/test_proofs_obligations.py`` runs every obligation once. One test per obligation lets
mutmut run, for each mutant, only the obligations whose proofs call the mutated function.
"""

from __future__ import annotations

import pytest

from ark.verify import registry

OBLIGATIONS = registry.load_obligations()


@pytest.mark.parametrize("ob", OBLIGATIONS, ids=[ob.id for ob in OBLIGATIONS])
def test_obligation_is_proved(ob: object) -> None:
    """The obligation is proved on the tree under test (every spec ID it covers)."""
    out = ob.run()  # type: ignore[attr-defined]
    assert out.proved, [f"{p.name}: {p.detail}" for p in out.failures()]
