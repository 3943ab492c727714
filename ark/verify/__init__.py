"""Library code the proofs use: the arithmetic interface and its interpretations, and the proof engine.

- ``ops`` (the interface, float interpretation), ``z3_ops`` (z3 real terms): one definition, two
  interpretations of every transition;
- ``rounding``: binary64 constants exactly (``BinaryOps``) and the floating-point error model (``RoundingOps``);
- ``solver``: one fresh solver per query, timeouts, logic selection, ``unknown`` reported as such;
- ``obligation``: the ``Obligation`` type (ID, spec IDs, statement, assumptions, queries with vacuity checks);
- ``symbolic``: shared builders (symbolic percepts, behaviour inputs, the robot's derived constants);
- ``modelcheck`` (explicit-state exploration, deadlocks, bounded response) and ``abstraction`` (the finite
  abstraction of the controller, generated from the shipped transitions);
- ``registry`` (finds ``proofs/*.py``), ``report`` (``proofs/REPORT.md``), ``trace`` (spec traceability),
  ``mutants`` (the seeded-fault runner).

Only this package (and ``proofs/``) imports z3.
"""
