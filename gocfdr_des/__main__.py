"""`python -m gocfdr_des`: the `gocfdr` command line."""

import sys

from gocfdr_des.cli import main

sys.exit(main())
