"""`SHARED_DATA`: where the real REEM-C recordings (eb_hum_bench) are, for the tests and the benchmarks.

`$I3SA_SHARED_DIR` when set, else `shared/` beside the checkout or, for a git worktree, two levels up. Importing
it has no side effects (unlike conftest, which also picks the ROS 2 domain).
"""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SHARED_DIRS = [Path(os.environ["I3SA_SHARED_DIR"])] if os.environ.get("I3SA_SHARED_DIR") else \
    [REPO.parent / "shared", REPO.parent.parent / "shared"]
SHARED_DATA = next((d / "data" / "eb_hum_bench" for d in SHARED_DIRS if (d / "data" / "eb_hum_bench").is_dir()),
                   SHARED_DIRS[0] / "data" / "eb_hum_bench")
