"""Test-suite settings shared by every folder.

Hypothesis runs derandomized and without its example database: ``make test`` then draws the same examples on
every machine and every run, so a landing gate neither passes nor fails by luck. Exploration with fresh
randomness is what the campaigns are for (``ark fuzz``, ``make campaign``); set ``ARK_HYPOTHESIS=random`` to
run the suite that way.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ark-deterministic", derandomize=True, database=None)
settings.register_profile("ark-random")
settings.load_profile("ark-random" if os.environ.get("ARK_HYPOTHESIS") == "random" else "ark-deterministic")
