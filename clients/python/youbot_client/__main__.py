"""python3 -m youbot_client: the youbot command line (see cli.py)."""

import sys

from .cli import main

sys.exit(main())
