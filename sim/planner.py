"""Planning off the command path: slow jobs (generating a walk, re-planning a stop) in forked processes.

A command answers at once and submits the slow part. The job runs in a child forked from the sim (so it
needs no pickling of the model and does not hold the sim's GIL: the streamer and the command services keep
running on the other core); its result comes back pickled through a pipe and is handed to
`done(token, result, error)` on a waiting thread. `cancel()` kills the jobs in flight: nothing of theirs is
delivered and they stop costing CPU.
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import signal
import queue
import threading
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

Done = Callable[[int, Any, str | None], None]
PR_SET_PDEATHSIG = 1
# Planning yields to streaming and to the command services when the CPU is short, without starving.
PLAN_NICE = 4
_FORK = mp.get_context("fork")


def _die_with_parent() -> None:
    """Ask the kernel to kill this child when the thread that forked it (the waiting thread) ends."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _child(work: Callable[[], Any], conn: Connection) -> None:
    """The forked job: run `work()`, send ("ok", result) or ("error", reason)."""
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.nice(PLAN_NICE)
    try:
        reply = ("ok", work())
    except Exception as exc:  # noqa: BLE001 - the reason travels back to the sim, which logs it
        reply = ("error", f"{type(exc).__name__}: {exc}")
    try:
        conn.send(reply)
    except (BrokenPipeError, OSError):
        pass
    finally:
        conn.close()


class Planner:
    """Runs planning jobs in forked children; `cancel()` kills every job in flight."""

    def __init__(self, name: str = "sim-planner") -> None:
        self._lock = threading.Lock()
        self.token = 0
        self._running: dict[int, Any] = {}
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        threading.Thread(target=self._serve, name=name, daemon=True).start()

    def submit(self, work: Callable[[], Any], done: Done) -> int:
        """Queue `work()` for a forked child; `done(token, result, error)` is called unless it is cancelled.

        Only a queue put on the caller's thread (a command callback): no thread start, no fork there.
        """
        with self._lock:
            self.token += 1
            token = self.token
        self._jobs.put((token, work, done))
        return token

    def _serve(self) -> None:
        while True:
            token, work, done = self._jobs.get()
            if self.current(token):
                self._wait(token, work, done)

    def _wait(self, token: int, work: Callable[[], Any], done: Done) -> None:
        receive, send = _FORK.Pipe(duplex=False)
        proc = _FORK.Process(target=_child, args=(work, send), daemon=True)
        if not self.current(token):
            return
        proc.start()  # outside the lock: a slow fork must not hold up cancel() (and the command holding the sim)
        with self._lock:
            stale = token != self.token
            self._running[token] = proc
        if stale:
            proc.kill()
        send.close()
        try:
            kind, payload = receive.recv()
        except (EOFError, OSError):
            kind, payload = "error", f"the planning process ended with status {proc.exitcode}"
        finally:
            receive.close()
            proc.join(timeout=1.0)
            with self._lock:
                self._running.pop(token, None)
        if self.current(token):
            done(token, payload if kind == "ok" else None, None if kind == "ok" else payload)

    def cancel(self) -> None:
        """Make every job in flight stale and kill its process."""
        with self._lock:
            self.token += 1
            procs = list(self._running.values())
        for proc in procs:
            if proc.is_alive():
                proc.kill()

    def current(self, token: int) -> bool:
        """Whether `token` is the newest job (not cancelled, not superseded)."""
        with self._lock:
            return token == self.token
