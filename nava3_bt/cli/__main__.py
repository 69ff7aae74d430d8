"""`python -m nava3_bt.cli`: the same as the `nava3` command."""

import sys

from nava3_bt.cli import main

sys.exit(main())
