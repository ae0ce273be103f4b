"""Every message complete and true, and a screen that says how far behind the robot it is.

Pure parts (an exception in words, robot stamps as times, the lag line, the live reading, the log lines) are
tested on their own; the rest through the app with the real runner, adapter and store, the robot being the
in-process stand-in of `tests/fake_link.py`: one whose outcome record is slow, one whose start the runner
records as failed, and one whose clock slips far behind the wall clock while the conductor takes its samples
late.
"""

from __future__ import annotations

import logging
import re
import struct
import threading
import time
from pathlib import Path

import pytest
from test_session import short_config
from test_tui_faults import to_trial
from tui_helpers import app_on_fake_robot, said_by, screen_text, wait_for

from analysis.outcomes import Outcome
from conductor.run import session_events as ev
from conductor.run.protocol import Level
from conductor.run.session import RunnerError
from conductor.run.session_log import log_line
from conductor.run.walking import CallResult
from conductor.tui.app import I3saApp
from conductor.tui.screens.modals import FaultModal, OutcomeModal, ResetModal
from conductor.tui.services.display_lag import behind_s, lag_text, status_late
from conductor.tui.services.robot_text import readable, relative_time
from conductor.tui.services.session_adapter import live_reading
from db.store import Store
from i3sa_errors import I3saError, describe
from tests.fake_link import FakeLink

S = 1_000_000_000


def test_an_exception_in_words_is_never_empty():
    assert describe(TimeoutError()) == "TimeoutError"
    assert describe(RunnerError("cannot enter an outcome: the runner is ready")) == \
        "cannot enter an outcome: the runner is ready"
    assert describe(I3saError()) == "I3saError"
    try:
        try:
            raise OSError(28, "No space left on device")
        except OSError as exc:
            raise RuntimeError() from exc
    except RuntimeError as exc:
        assert describe(exc) == "RuntimeError (from OSError: [Errno 28] No space left on device)"


def test_robot_stamps_are_times_from_the_trials_first_stamp_and_never_negative():
    zero = 1797397147100640914
    assert relative_time(zero + 3_420_000_000, zero) == "+3.42 s"
    assert relative_time(zero - 4_980_000_000, zero) == "4.98 s before the trial's first sample"
    assert relative_time(zero - 1_000_000, zero) == "+0.00 s"
    assert readable("stopping at stamp 1797397150520640914: at rest", None).startswith("stopping at robot clock ")
    assert "-" not in readable("stopping at stamp 1797397150520640914 (re-planned from stamp 1797397149100640914)",
                               1797397149500640914).replace("re-planned", "")


def test_the_lag_line_says_how_far_behind_and_how_much_is_the_intakes():
    now = 100 * S
    assert behind_s(0.2, now - S // 2, now) == pytest.approx(0.7)
    assert lag_text(0.7, 0.2) is None
    assert lag_text(12.4, 0.3) == "display 12 s behind the robot"
    assert lag_text(12.4, 11.0) == "display 12 s behind the robot (intake 11 s)"
    assert lag_text(2.44, 2.0) == "display 2.4 s behind the robot (intake 2.0 s)"


def test_a_status_older_than_a_touch_down_that_contradicts_it_is_late():
    assert status_late("planning", 10 * S, 16 * S)
    assert not status_late("walking", 10 * S, 16 * S), "a walking robot touches down"
    assert not status_late("planning", 17 * S, 16 * S), "said after the touch-down"
    assert not status_late("planning", 10 * S, None), "no touch-down yet"
    intake = ev.IntakeTimes(first_stamp_ns=500 * S, stamp_ns=512 * S + S // 2, lag_s=3.0,
                            status_received_ns=10 * S, touchdown_received_ns=16 * S, taken_ns=16 * S + S // 5)
    reading = live_reading(ev.Live(1, 45.0, 6, 24, 1.0, 0.02, "planning", (0.5, 1.0), intake))
    assert reading.trial_s == pytest.approx(12.5), "the robot's clock from the trial's first stamp"
    assert reading.time_s == pytest.approx(12.5)
    assert reading.status_late_s == pytest.approx(6.2)
    assert reading.intake_lag_s == 3.0
    plain = live_reading(ev.Live(1, 4.5, 0, 24, 1.0, None, "walking"))
    assert (plain.trial_s, plain.time_s, plain.status_late_s) == (None, 4.5, None)


def test_log_lines_end_in_what_happened_never_in_an_empty_reason():
    info = ev.TrialInfo(7, Level(1, 0.25, 0.2146, 19, 1.0), 2, 5, Path("trial"))
    level, text = log_line(ev.OutcomeRecorded(info, Outcome.SUCCESS, "", "", 1, 3, False))
    assert (level, text) == (logging.INFO, "trial 5 (25 %, attempt 2) recorded as success")
    level, text = log_line(ev.Fault("command_failed", "refused", 7, stop_sent=True))
    assert level == logging.ERROR and text.endswith(": refused")
    assert log_line(ev.Live(7, 1.0, 0, 19, 0.0, None, None)) is None


# the app


@pytest.fixture
def store(data_dir):
    s = Store.open()
    yield s
    s.close()


def app_on(store: Store, tmp_path: Path, make_link) -> tuple[I3saApp, list]:
    return app_on_fake_robot(store, short_config(tmp_path), make_link)


def complete(messages: list[str]) -> list[str]:
    """The messages that end in a colon (an empty reason after it)."""
    return [m for m in messages if m.rstrip().endswith(":")]


class SlowOutcomeLink(FakeLink):
    """Publishing the trial's outcome event (the runner records it while closing the bag) waits for `release`."""

    def __init__(self, config) -> None:
        super().__init__(config, ["success", "success"])
        self.release = threading.Event()
        self.held = threading.Event()

    def publish_event(self, text: str) -> None:
        if '"kind": "outcome"' in text and not self.release.is_set():
            self.held.set()
            self.release.wait(60)
        super().publish_event(text)


async def test_a_slow_outcome_record_says_what_it_waits_for_and_is_announced_by_nothing_but_the_reset(
        store, tmp_path):
    app, links = app_on(store, tmp_path, SlowOutcomeLink)
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        said = said_by(app)
        await to_trial(pilot, app)
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal) and app.screen.prefilled, 20, "outcome")
        await pilot.press("s", "enter")
        await wait_for(pilot, links[0].held.is_set, 10, "the outcome being recorded")
        await wait_for(pilot, lambda: "Recording outcome… (closing the bag)" in screen_text(app), 10,
                       "the wait on screen")
        links[0].release.set()
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), 20, "the reset dialog")
    assert not [m for m in said if "not recorded" in m or "recorded as" in m], said
    assert not complete(said), said


async def test_an_outcome_that_is_not_recorded_says_why_and_is_asked_for_again(store, tmp_path):
    app, _links = app_on(store, tmp_path, lambda config: FakeLink(config, ["success"]))
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        said = said_by(app)
        await to_trial(pilot, app)
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal) and app.screen.prefilled, 20, "outcome")
        first = app.screen

        def times_out(*_args) -> None:
            raise TimeoutError()

        app.session.enter_outcome = times_out
        await pilot.press("s", "enter")
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal) and app.screen is not first, 20,
                       "the outcome asked for again")
        assert "not recorded: TimeoutError" in str(app.screen.query_one("#detected").render())
    assert "outcome not recorded: TimeoutError" in said and not complete(said), said


async def test_an_outcome_the_runner_records_itself_is_announced_once_with_its_reason(store, tmp_path):
    app, _links = app_on(store, tmp_path, lambda config: FakeLink(config, ["refuse"]))
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        said = said_by(app)
        await to_trial(pilot, app)
        await wait_for(pilot, lambda: isinstance(app.screen, FaultModal), 20, "the failed command's fault")
        await pilot.press("enter")
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal) or app.screen is app.trial_screen
                       and app.trial_screen.phase == "ready", 20, "the reset dialog, or the next trial")
    recorded = [m for m in said if "recorded as" in m]
    assert recorded == ["trial recorded as aborted by the runner: walk command failed: refused: bad walking "
                        "parameters"], said
    assert not complete(said), said


def stamped(raw: bytes, stamp_ns: int) -> bytes:
    """`raw` (little-endian CDR starting with a std_msgs/Header) with its header stamp set."""
    return raw[:4] + struct.pack("<iI", stamp_ns // S, stamp_ns % S) + raw[12:]


class SlippingLink(FakeLink):
    """A robot whose clock started `BEHIND_S` behind the wall clock and runs at half its speed; the conductor
    takes every sample `LAG_S` after its receipt. Its stop answer names the robot's stamp, as the sim's does."""

    BEHIND_S = 160.0
    SPEED = 0.5
    LAG_S = 2.5

    def __init__(self, config) -> None:
        super().__init__(config, ["long"])
        self.t0 = time.time_ns()
        self.first_stamp: int | None = None  # the first stamp the runner's monitor was handed
        self.stop_stamp: int | None = None

    def robot_ns(self) -> int:
        return self.t0 - int(self.BEHIND_S * S) + int((time.time_ns() - self.t0) * self.SPEED)

    def _publish(self) -> None:
        while not self.closed.is_set():
            stamp = self.robot_ns()
            for name, data in self.payload.items():
                t = time.time_ns()
                self.last[name] = t
                for sink in list(self.sinks):
                    if self.first_stamp is None and getattr(sink, "__name__", "").endswith("on_message"):
                        self.first_stamp = stamp
                    sink(name, t - int(self.LAG_S * S), stamped(data, stamp))
            time.sleep(1.0 / self.rate)

    def call_trigger(self, service: str, timeout: float) -> CallResult:
        result = super().call_trigger(service, timeout)
        if service.endswith("/stop"):
            self.stop_stamp = self.robot_ns()
            return CallResult(True, f"stopping at stamp {self.stop_stamp}: the step under way is finished, then at"
                                    " rest")
        return result


async def test_times_come_from_the_trials_first_robot_stamp_while_the_clock_slips_and_the_header_says_the_lag(
        store, tmp_path):
    app, links = app_on(store, tmp_path, SlippingLink)
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        said = said_by(app)
        await to_trial(pilot, app)
        await wait_for(pilot, lambda: app.trial_screen.phase == "recording", 20, "the walk")
        await wait_for(pilot, lambda: "behind the robot" in screen_text(app).splitlines()[0], 20, "the lag banner")
        header = screen_text(app).splitlines()[0]
        assert re.search(r"display \d+\.\d s behind the robot \(intake \d+\.\d s\)", header), header
        await pilot.press("ctrl+s")
        await wait_for(pilot, lambda: any(m.startswith("robot confirmed") for m in said), 20, "the stop's answer")
        link = links[0]
        expected = f"stopping at +{(link.stop_stamp - link.first_stamp) / S:.2f} s"
        answer = next(m for m in said if m.startswith("robot confirmed"))
        assert expected in answer, (answer, expected)
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), 20, "the outcome dialog")
        await wait_for(pilot, lambda: app.trial_screen.lag is None, 5, "no lag banner once the trial ended")
    assert not complete(said), said
