import sys

from swarmkit.cli import main

sys.exit(main())
