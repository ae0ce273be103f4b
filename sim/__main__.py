"""`python -m sim`: the simulated biped (same as `i3sa sim`)."""

import sys

from sim.main import main

sys.exit(main())
