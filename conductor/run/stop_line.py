"""The robot's stop command, sent at once and retried until the robot confirms it.

A stop that the robot did not confirm is never reported as sent: each attempt's answer is passed on as a
`StopAttempt`, the first failure of a request says plainly that the robot may still be moving, and the request
keeps retrying every `retry_period` seconds until the robot confirms a stop (this one or a later one), the
operator acknowledges that the robot was stopped by other means, or the line is closed.

A stop call that started a walk (`CallResult.started_walk`, judged by `conductor.run.stop_reply`) is not
retried: every retry would start another. The line then distrusts its stop service for good: later requests
are reported failed without a call, saying why, until the session ends (the config must be fixed).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass

from conductor.run.walking import CallResult


@dataclass(frozen=True)
class StopAttempt:
    """One stop call and the robot's answer; `final` on its request's last report (a confirmation, or the end).

    `called` is False for the report that a request stopped retrying without a call of its own: the robot
    confirmed another stop call meanwhile (`success`), the operator acknowledged an e-stop, or the line closed.
    `starts_walks`: this call started a walk, or the line distrusts its service since one did (not called).
    """

    reason: str
    attempt: int
    success: bool
    message: str
    final: bool
    called: bool = True
    starts_walks: bool = False


def unconfirmed_message(answer: str, retry_period: float) -> str:
    """What the operator reads when the robot did not confirm a stop."""
    return (f"STOP NOT CONFIRMED: {answer}. The robot may still be moving: use its own emergency stop."
            f" Retrying every {retry_period:g} s until the robot answers.")


class StopLine:
    """Sends stop requests on their own threads; see the module docstring."""

    def __init__(self, send: Callable[[], CallResult], report: Callable[[StopAttempt], None],
                 retry_period: float = 1.0) -> None:
        self._send = send
        self._report = report
        self.retry_period = retry_period
        self._confirmed_at = float("-inf")
        self._acknowledged_at = float("-inf")
        self._closed = threading.Event()
        self._lock = threading.Lock()
        self._pending: list[Future] = []
        self._threads: list[threading.Thread] = []
        self._retrying = 0
        self._requested_at = float("-inf")
        self._distrusted: str | None = None  # why the stop service is not called any more
        self._distrusted_at = float("-inf")  # the last request it failed since

    def request(self, reason: str) -> Future:
        """Send stop now and keep retrying (module docstring); Future of the first attempt's `CallResult`."""
        future: Future = Future()
        thread = threading.Thread(target=self._run, args=(reason, future, time.monotonic()), name="stop-line",
                                  daemon=True)
        with self._lock:
            self._pending.append(future)
            self._threads = [t for t in self._threads if t.is_alive()] + [thread]
            self._retrying += 1
            self._requested_at = time.monotonic()
        thread.start()
        return future

    def acknowledge(self) -> None:
        """The operator has stopped the robot by other means: pending requests stop retrying."""
        self._acknowledged_at = time.monotonic()

    def distrust(self, why: str) -> None:
        """Call the stop service no more (it started a walk): every request from now on fails, saying `why`."""
        self._distrusted = why
        self._distrusted_at = time.monotonic()

    @property
    def distrusted(self) -> str | None:
        """Why the stop service is not called any more, None while it is."""
        return self._distrusted

    @property
    def unconfirmed(self) -> bool:
        """Whether a request is still on its way or retrying, and nothing settled it since the latest one (a
        confirmation, or the operator's acknowledgement of the e-stop, which ends the retries at their next turn);
        or a request failed on a distrusted stop service and the operator has not acknowledged the e-stop since."""
        with self._lock:
            if self._distrusted_at > self._acknowledged_at:
                return True
            return self._retrying > 0 and not self._settled_since(self._requested_at)

    def close(self, timeout: float) -> None:
        """Wait up to `timeout` s for the first answer of requests on their way, then end all retrying."""
        deadline = time.monotonic() + timeout
        with self._lock:
            pending, threads = list(self._pending), list(self._threads)
        for future in pending:
            try:
                future.result(timeout=max(0.0, deadline - time.monotonic()))
            except Exception:  # noqa: BLE001 - reported through `report`
                pass
        self._closed.set()
        for thread in threads:
            thread.join(timeout=max(0.0, deadline - time.monotonic()) + 0.1)

    def _ended(self, reason: str, attempt: int, started: float) -> StopAttempt:
        """The report of a request that stops retrying without a confirmation of its own: why it stops."""
        if self._confirmed_at >= started:
            return StopAttempt(reason, attempt, True, "the robot confirmed a later stop call", True, called=False)
        why = "the operator acknowledged the robot's emergency stop" if self._acknowledged_at >= started \
            else "the conductor closed before the robot answered"
        return StopAttempt(reason, attempt, False, f"retrying ended: {why}", True, called=False)

    def _settled_since(self, started: float) -> bool:
        return self._confirmed_at >= started or self._acknowledged_at >= started or self._closed.is_set()

    def _run(self, reason: str, future: Future, started: float) -> None:
        attempt = 0
        try:
            while True:
                attempt += 1
                if self._distrusted is not None:  # this or another request's call started a walk
                    self._distrusted_at = time.monotonic()
                    message = f"not sent: {self._distrusted}"
                    self._report(StopAttempt(reason, attempt, False, message, True, called=False,
                                             starts_walks=True))
                    if not future.done():
                        future.set_result(CallResult(False, message, answered=False, started_walk=True))
                    return
                try:
                    result = self._send()
                except Exception as exc:  # noqa: BLE001 - reported as an unconfirmed stop
                    result = CallResult(False, f"{type(exc).__name__}: {exc}")
                if result.success:
                    self._confirmed_at = time.monotonic()
                if result.started_walk:
                    self.distrust(result.message)
                final = result.success or result.started_walk
                self._report(StopAttempt(reason, attempt, result.success, result.message, final,
                                         starts_walks=result.started_walk))
                if attempt == 1 and not future.done():
                    future.set_result(result)
                if final:
                    return
                if self._settled_since(started) or self._closed.wait(self.retry_period) \
                        or self._settled_since(started):
                    self._report(self._ended(reason, attempt, started))
                    return
        finally:
            if not future.done():
                future.set_result(CallResult(False, "stop request ended"))
            with self._lock:
                self._pending = [f for f in self._pending if not f.done()]
                self._retrying -= 1
