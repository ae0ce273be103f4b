"""The unattended operator of `i3sa run --headless --auto`: accepts each detected outcome, confirms each reset.

Before every trial it waits for the robot to be ready, as `conductor.run.preflight_wait` decides: up to `wait_s`
for what may still come right (a robot starting or restarting), not for what waiting will not fix (too little
disk, a wrong topic type, a second robot or conductor: there is no operator to override), and gives up with one
line saying why. It retries a reset the robot refused, gives up after `max_aborted` aborted trials in a row (a
robot that keeps refusing to walk), prints one line per trial and, at the end, the score and the trials per
level; faults, stop commands, warnings, waits and refusals go to `warn`, and why it gives up to `fail` (the
command line logs them, timestamped, on stderr: the reason for exit status 1 as an error, shown even with -q).
"""

from __future__ import annotations

import threading
import time
from collections import Counter
from collections.abc import Callable

from analysis.ratios import ratio_text
from conductor.run.preflight_wait import WAIT_S, PreflightWait, Verdict
from conductor.run.protocol import Outcome
from conductor.run.session import Phase, RunnerError, SessionRunner
from conductor.run.session_events import Fault, LinkWarning, OutcomeRecorded, SessionEvent, SessionOpened, StopSent

Print = Callable[[str], None]


def trial_line(event: OutcomeRecorded, detected: Outcome | None) -> str:
    """One line per trial: level, attempt, trial number, outcome (and what was detected), messages missing from
    the bag (by the robot's header stamps) when any are, the bag (and, for one whose directory was lost while it
    recorded, where what it recorded is kept, or that nothing was)."""
    t = event.trial
    seen = f" (detected {detected.value})" if detected and detected is not event.outcome else ""
    reason = f" - {event.reason}" if event.reason else ""
    lost = f"; {event.recording.describe()}" if event.recording is not None and event.recording.missing else ""
    bag = f"[{t.bag_path}: {event.bag_kept}]" if event.bag_kept else f"[{t.bag_path}]"
    return (f"trial {t.trial_id}: level {t.level.index} ({t.level.percent} %) attempt {t.attempt} "
            f"#{t.trial_number}: {event.outcome.value}{seen}{reason}{lost}  {bag}")


def stop_line(event: StopSent) -> str:
    """One line per stop call: confirmed by the robot, or plainly not."""
    attempt = f", attempt {event.attempt}" if event.attempt > 1 else ""
    if event.success:
        return f"stop confirmed by the robot ({event.reason}{attempt}): {event.message}"
    more = "" if event.final else "; retrying"
    return f"stop NOT confirmed ({event.reason}{attempt}): {event.message}{more}"


class Autopilot:
    """Drives a `SessionRunner` to the end of the protocol without an operator."""

    def __init__(self, runner: SessionRunner, out: Print = print, stop: threading.Event | None = None,
                 poll: float = 0.05, max_aborted: int = 3, warn: Print | None = None,
                 wait_s: float = WAIT_S, fail: Print | None = None) -> None:
        self.runner = runner
        self.waiting = PreflightWait(wait_s)
        self.warn = warn or out
        self.fail = fail or self.warn
        self.max_aborted = max_aborted
        self.aborted_in_a_row = 0
        self.gave_up = False
        self.out = out
        self.stop = stop or threading.Event()
        self.poll = poll
        self._last_refusal = ""
        runner.subscribe(self._on_event)

    def _on_event(self, event: SessionEvent) -> None:
        if isinstance(event, OutcomeRecorded):
            self.out(trial_line(event, self.runner.detected))
            self.aborted_in_a_row = self.aborted_in_a_row + 1 if event.outcome is Outcome.ABORTED else 0
            if self.aborted_in_a_row >= self.max_aborted:
                self.fail(f"giving up: {self.aborted_in_a_row} trials in a row were aborted")
                self.gave_up = True
                self.stop.set()
        elif isinstance(event, Fault) and event.fault != "reset_failed":
            self.warn(f"fault {event.fault}: {event.message}")
        elif isinstance(event, StopSent):
            self.warn(stop_line(event))
        elif isinstance(event, LinkWarning):
            self.warn(f"warning {event.warning}: {event.message}")
        elif isinstance(event, SessionOpened):
            self.out(f"session {event.session_id} robot {event.robot} operator {event.operator}"
                     f"{' (resumed)' if event.resumed else ''}; recovered bags: {len(event.recovered)}")

    def run(self) -> bool:
        """Run trials until the protocol concludes (True), `stop` is set or the run gives up (False)."""
        runner = self.runner
        while not self.stop.is_set():
            phase = runner.phase
            if phase is Phase.CONCLUDED:
                return True
            try:
                if phase is Phase.READY:
                    decision = self.waiting.judge(runner.preflight(), time.monotonic())
                    if decision.verdict is Verdict.END:  # nobody can override here; closing stops the robot
                        self.fail(decision.say)
                        self.gave_up = True
                        return False
                    if decision.say:
                        self.warn(decision.say)
                    if decision.verdict is Verdict.WAIT:
                        self.stop.wait(0.2)
                        continue
                    self._wait(runner.start_trial())
                elif phase is Phase.RECORDING:
                    self.stop.wait(self.poll)
                elif phase is Phase.ENDED:
                    self._wait(runner.enter_outcome(runner.detected or Outcome.ABORTED,
                                                    reason="accepted by --auto"))
                elif phase is Phase.AWAITING_RESET:
                    self._wait(runner.confirm_reset())
                else:
                    return False
            except RunnerError as exc:
                if runner.phase is not phase:
                    continue  # the runner moved on by itself meanwhile (a link loss records its own outcome)
                message = f"cannot go on yet: {exc}"
                if message != self._last_refusal:
                    self.warn(message)
                    self._last_refusal = message
                self.stop.wait(0.5)
                continue
            self._last_refusal = ""
        return False

    def _wait(self, future) -> object:
        while not self.stop.is_set():
            try:
                return future.result(timeout=0.2)
            except TimeoutError:
                continue
        return None


def summary_lines(runner: SessionRunner) -> list[str]:
    """The final summary: score and the outcomes per level."""
    score = runner.score()
    highest = ratio_text(score.highest_ratio) if score.highest_ratio is not None else "none"
    lines = [f"session {runner.session_id}: {'concluded' if score.concluded else 'not concluded'}"
             f"{' (' + score.reason + ')' if score.reason else ''}",
             f"score: highest ratio completed {highest}; ended at ratio {ratio_text(score.ended_ratio)} "
             f"attempt {score.ended_attempt} with {score.successes_at_end} successes"]
    per_level: dict[float, Counter] = {}
    for trial in runner.store.trials(runner.session_id):
        per_level.setdefault(trial.ratio, Counter())[trial.outcome or trial.state] += 1
    for ratio, counts in sorted(per_level.items()):
        lines.append(f"  ratio {ratio_text(ratio)}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return lines
