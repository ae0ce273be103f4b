"""Planning off the command path: slow jobs (generating a walk, re-planning a stop) in a worker process.

A command answers at once and submits the slow part. The worker is forked once, when the planner is made
(before the sim streams), and keeps the model it was forked with: a job is a module-level function and its
plain arguments, sent over a pipe (their arrays through a memory file, `sim.handoff`) and run as
`fn(*context, *args)`; its result comes back the same way and is handed to `done(token, result, error)` on
the planner's waiting thread. The worker runs beside the sim (it does not hold the sim's GIL), and no fork
happens while the sim streams: a fork of a large running process costs it a pause (page-table copies and
copy-on-write faults) that a robot must not show. `cancel()` makes the jobs in flight stale: their results are
dropped when they arrive.
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import queue
import signal
import threading
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

from sim import handoff

Done = Callable[[int, Any, str | None], None]
PR_SET_PDEATHSIG = 1
# Planning yields to streaming and to the command services when the CPU is short, without starving.
PLAN_NICE = 4
_FORK = mp.get_context("fork")


def _die_with_parent() -> None:
    """Ask the kernel to kill this worker when the thread that forked it (the sim's main thread) ends."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _worker(context: tuple, conn: Connection) -> None:
    """The worker loop: run each (fn, args) as fn(*context, *args), send ("ok", result) or ("error", reason)."""
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the process group's SIGINT is for the sim itself
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the sim's handler, inherited by the fork: end here
    os.nice(PLAN_NICE)
    while True:
        try:
            fn, args = handoff.recv(conn)
        except (EOFError, OSError):
            return
        try:
            reply = ("ok", fn(*context, *args))
        except Exception as exc:  # noqa: BLE001 - the reason travels back to the sim, which logs it
            reply = ("error", f"{type(exc).__name__}: {exc}")
        try:
            handoff.send(conn, reply)
        except (BrokenPipeError, OSError):
            return


class Planner:
    """Runs planning jobs in one forked worker, in order; `cancel()` drops the results of jobs in flight."""

    def __init__(self, context: tuple, name: str = "sim-planner") -> None:
        self._context = context
        self._lock = threading.Lock()
        self.token = 0
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._conn, self._proc = self._fork()
        threading.Thread(target=self._serve, name=name, daemon=True).start()

    def _fork(self) -> tuple[Connection, Any]:
        """A fresh worker holding the context, and the pipe to it."""
        ours, theirs = _FORK.Pipe(duplex=True)
        proc = _FORK.Process(target=_worker, args=(self._context, theirs), daemon=True)
        proc.start()
        theirs.close()
        return ours, proc

    def submit(self, fn: Callable[..., Any], args: tuple, done: Done) -> int:
        """Queue `fn(*context, *args)` for the worker; `done(token, result, error)` unless it is cancelled.

        Only a queue put on the caller's thread (a command callback): no pickling, no waiting there.
        """
        with self._lock:
            self.token += 1
            token = self.token
        self._jobs.put((token, fn, args, done))
        return token

    def _serve(self) -> None:
        while True:
            token, fn, args, done = self._jobs.get()
            if not self.current(token):
                continue
            try:
                handoff.send(self._conn, (fn, args))
                kind, payload = handoff.recv(self._conn)
            except (EOFError, OSError) as exc:
                kind, payload = "error", f"the planning process ended ({type(exc).__name__}); started anew"
                self._conn.close()
                self._conn, self._proc = self._fork()
            if self.current(token):
                done(token, payload if kind == "ok" else None, None if kind == "ok" else payload)

    def cancel(self) -> None:
        """Make every job in flight stale: nothing of theirs is delivered."""
        with self._lock:
            self.token += 1

    def current(self, token: int) -> bool:
        """Whether `token` is the newest job (not cancelled, not superseded)."""
        with self._lock:
            return token == self.token
