"""The runner's stop calls, judged (issue 29 item 1): a stop whose reply reports a walk, or after which the status of
a robot stopped at rest turns to a walk, is a failed stop (`conductor.run.stop_reply`), never a confirmed one.

`StopCheck.call` is the stop line's one call (`conductor.run.stop_line`); `StopCheck.watch` sees every controller
status (link thread) and distrusts the stop service when a walk begins just after a stop confirmed at rest.
What a failed stop means for the session (its fault, its record) is the runner's `failed` callback.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from conductor.run.stop_reply import AT_REST, WALK_BEGUN, judge_stop, started_walk_message
from conductor.run.walking import CallResult, send_stop

STOP_SETTLE_S = 0.3
"""After a stop answered at rest, how long its call waits for a newer status (a robot announces a walk it begins
before it replies, but the status may reach the conductor a moment after the reply)."""
STOP_WATCH_S = 5.0
"""After that, how long a walk status from a robot stopped at rest still makes the stop a failed one."""


class StopCheck:
    """One stop call judged by its reply and the robot's status, and the watch after a stop confirmed at rest."""

    def __init__(self, config, timeouts, *, link: Callable[[], object], at_rest: Callable[[], bool],
                 distrust: Callable[[str], None], failed: Callable[[str, dict], None]) -> None:
        self.config = config
        self.timeouts = timeouts
        self.link = link  # the runner's link (set when it opens)
        self.at_rest = at_rest  # no walk of this conductor in flight
        self.distrust = distrust  # the stop line calls its service no more
        self.failed = failed  # a stop that started a walk: the runner's fault and record
        self._watch: tuple[float, str] | None = None  # (until, status before) of a stop confirmed at rest

    def forget(self) -> None:
        """A walk command goes out: a walk from here on is that command's, not a stop's."""
        self._watch = None

    def call(self) -> CallResult:
        """One stop call (stop thread), judged by its reply and, for a robot that should be at rest, by its status
        after the call (`conductor.run.stop_reply`)."""
        controller = self.config.controller
        link = self.link()
        before = link.controller_status if controller.status_topic and self.at_rest() else None
        sent_ns = time.time_ns()
        result = send_stop(link, controller, self.timeouts.stop)
        if not result.success or before not in AT_REST:
            return judge_stop(result, controller.stop_service)
        judged = judge_stop(result, controller.stop_service, before, self._walk_status_since(sent_ns, STOP_SETTLE_S))
        if judged.success:
            self._watch = (time.monotonic() + STOP_WATCH_S, before)
        return judged

    def _walk_status_since(self, since_ns: int, timeout: float) -> str | None:
        """A walk status (`planning`, `walking`) the controller reported after `since_ns` (system clock), waited
        for up to `timeout` s; None if none came."""
        link = self.link()
        deadline = time.monotonic() + timeout
        while True:
            status = link.controller_status
            if status in WALK_BEGUN and link.controller_status_ns >= since_ns:
                return status
            if time.monotonic() >= deadline:
                return None
            time.sleep(0.01)

    def watch(self, status: str) -> None:
        """A status after a stop confirmed at rest (link thread): a walk begun then makes that stop a failed one."""
        watch = self._watch
        if watch is None or status not in WALK_BEGUN:
            return
        self._watch = None
        until, before = watch
        if time.monotonic() > until:
            return
        message = started_walk_message(self.config.controller.stop_service,
                                       f"the robot was {before} and reported {status} after the stop confirmed it")
        self.distrust(message)
        self.failed(message, {"reason": "walk after the stop", "status": status, "before": before})
