"""``python -m favbot_rl.cli``: the ``favbot-rl`` command line."""

import sys

from favbot_rl.cli import main

sys.exit(main())
