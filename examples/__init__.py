"""Example controllers of your own, for ``ark fuzz --controller examples.MODULE:factory``."""
