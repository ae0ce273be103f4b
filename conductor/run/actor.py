"""The runner's actor thread: the commands of `conductor.run.runner_commands`, run one at a time in the order
they were submitted, each answered through a `concurrent.futures.Future` (its result, or what it raised)."""

from __future__ import annotations

import queue
from collections.abc import Callable
from concurrent.futures import Future

from conductor.run.runner_commands import Command
from conductor.run.trial_machine import RunnerError
from db.errors import DatabaseUnavailable


class Actor:
    """Runs submitted commands against `target` on the thread that calls `run`; `refusal` says why none is taken."""

    def __init__(self, target, refusal: Callable[[], str | None],
                 on_database_failed: Callable[[DatabaseUnavailable], None]) -> None:
        self.target = target
        self.refusal = refusal
        self.on_database_failed = on_database_failed
        self._queue: queue.SimpleQueue = queue.SimpleQueue()

    def submit(self, command: Command) -> Future:
        """Queue `command`; a Future of its result (already failed when the runner takes no more commands)."""
        future: Future = Future()
        refused = self.refusal()
        if refused:
            future.set_exception(RunnerError(refused))
        else:
            self._queue.put((command, future))
        return future

    def finish(self) -> None:
        """Let `run` return once the commands queued so far have run."""
        self._queue.put(None)

    def run(self) -> None:
        """The actor thread: run each command, answer its Future; a failed database write also halts the runner."""
        while True:
            item = self._queue.get()
            if item is None:
                return
            command, future = item
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(command.run(self.target))
            except DatabaseUnavailable as exc:
                future.set_exception(exc)
                self.on_database_failed(exc)
            except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future
                future.set_exception(exc)
