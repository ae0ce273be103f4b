"""Dying with the parent: `--exit-with-parent` makes the sim stop when the process that started it is gone.

The parent pid is read at start-up and compared with os.getppid() from the main loop (an orphan is
re-parented to init or a subreaper). PR_SET_PDEATHSIG is not used: it fires when the parent *thread* that
forked us exits, which a conductor starting the sim from a worker thread would trigger by accident.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field


@dataclass
class ParentWatch:
    """Whether the process that started us is still our parent."""

    enabled: bool
    parent: int = field(default_factory=os.getppid)

    def gone(self) -> bool:
        """True once the parent has died (only when enabled)."""
        return self.enabled and os.getppid() != self.parent
