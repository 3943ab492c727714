"""``python -m ark``: the ``ark`` command."""

from __future__ import annotations

import sys

from ark.cli import main

sys.exit(main())
