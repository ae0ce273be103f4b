"""Planning off the command path: one job at a time on a worker thread, cancellable by a newer token.

A command answers at once and submits the slow part (generating a walk, re-planning a stop); the result is
handed to `done(token, result, error)` on the worker thread, and the caller drops it when the token is stale.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

Done = Callable[[int, Any, Exception | None], None]


class Planner:
    """Runs planning jobs on worker threads; `cancel()` makes every job in flight stale."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.token = 0

    def submit(self, work: Callable[[], Any], done: Done, name: str = "sim-planner") -> int:
        """Start `work()` on a worker thread; returns the job's token."""
        with self._lock:
            self.token += 1
            token = self.token

        def run() -> None:
            try:
                result = work()
            except Exception as exc:  # noqa: BLE001 - handed to `done`, which logs the reason
                done(token, None, exc)
                return
            done(token, result, None)

        threading.Thread(target=run, name=name, daemon=True).start()
        return token

    def cancel(self) -> None:
        """Make every job in flight stale (their results will be dropped)."""
        with self._lock:
            self.token += 1

    def current(self, token: int) -> bool:
        """Whether `token` is the newest job (not cancelled, not superseded)."""
        with self._lock:
            return token == self.token
