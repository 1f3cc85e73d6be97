import sys

from gocfdr_des.cli import main

sys.exit(main())
