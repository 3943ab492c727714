"""Behaviours as pure transitions over :class:`ark.verify.ops.Ops`: escape, avoid, move (and door transit)."""
