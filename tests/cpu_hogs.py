"""CPU hogs for tests under load: Python busy loops at the test's own priority, each bounded in time."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager

BUSY = "import time\nend = time.monotonic() + {limit}\nwhile time.monotonic() < end:\n    pass\n"


@contextmanager
def cpu_hogs(count: int = 2, limit_s: float = 900.0) -> Iterator[list[subprocess.Popen]]:
    """`count` processes that each keep a core busy for at most `limit_s` seconds (killed on exit)."""
    procs = [subprocess.Popen([sys.executable, "-c", BUSY.format(limit=limit_s)]) for _ in range(count)]
    try:
        yield procs
    finally:
        for proc in procs:
            proc.kill()
        for proc in procs:
            proc.wait(timeout=10)
