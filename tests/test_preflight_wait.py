"""An unattended run's wait on a failed pre-flight: bounded for what may come right, none for what will not.

The wait's rules on a clock of the test's own; then the autopilot on a stand-in link (no ROS), which ends the
run with the line the rules give and leaves the robot's stop to the runner's close.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from conductor.run import preflight
from conductor.run.autopilot import Autopilot
from conductor.run.preflight_problem import Problem, ProblemKind
from conductor.run.preflight_wait import PreflightWait, Verdict
from conductor.run.session import SessionRunner
from conductor.run.session_events import PreflightReport, StopSent
from tests.fake_link import FakeLink
from tests.test_session import short_config

SILENT = Problem(ProblemKind.SILENT_TOPIC, "/joint_states is silent")
NO_STOP = Problem(ProblemKind.MISSING_SERVICE, "the stop service /walking_controller/stop is not available")
DISK = Problem(ProblemKind.DISK_SPACE, "need 58.0 MB free for trial 1 at 0.20 (2 × the expected bag of 29.0 MB), "
                                      "29.4 MB free on /data")
GHOST = Problem(ProblemKind.SECOND_ROBOT, "/joint_states has 2 publishers (/a, /b): more than one robot answers")
OK = PreflightReport(True, ())


def failed(*issues: Problem) -> PreflightReport:
    return PreflightReport(False, tuple(p.text for p in issues), issues=issues)


def judge_until(wait: PreflightWait, report: PreflightReport, until: float, step: float = 0.2):
    """Judge `report` every `step` s from 0 to `until` (or the end): [(time, decision)] of those that say
    something or end."""
    said = []
    for k in range(round(until / step) + 1):
        decision = wait.judge(report, round(k * step, 6))
        if decision.say or decision.verdict is not Verdict.WAIT:
            said.append((round(k * step, 1), decision))
        if decision.verdict is Verdict.END:
            break
    return said


def test_a_robot_not_up_yet_is_waited_for_its_time_saying_every_10_s_what_is_missing() -> None:
    said = judge_until(PreflightWait(wait_s=25.0), failed(SILENT, NO_STOP), until=30.0)
    assert [t for t, _ in said] == [1.0, 10.0, 20.0, 25.0]
    assert [d.verdict for _, d in said] == [Verdict.WAIT] * 3 + [Verdict.END]
    assert said[0][1].say == ("waiting for the robot (1 s of 25 s): /joint_states is silent; the stop service"
                              " /walking_controller/stop is not available")
    assert said[1][1].say.startswith("waiting for the robot (10 s of 25 s): /joint_states is silent")
    assert said[-1][1].say == ("gave up after waiting 25 s for the robot: /joint_states is silent; the stop service"
                               " /walking_controller/stop is not available")


def test_what_waiting_will_not_fix_ends_the_wait_once_it_held_a_rate_window() -> None:
    said = judge_until(PreflightWait(wait_s=120.0), failed(SILENT, DISK), until=5.0)
    [(t, decision)] = said
    assert t == 1.0 and decision.verdict is Verdict.END
    assert decision.say == f"cannot start a trial: {DISK.text} (will not resolve by waiting)"


def test_a_problem_gone_by_the_next_check_does_not_end_the_run_and_a_pass_starts_a_new_wait() -> None:
    wait = PreflightWait(wait_s=3.0)
    assert wait.judge(failed(DISK), 0.0).verdict is Verdict.WAIT  # one inflated estimate
    assert wait.judge(failed(SILENT), 0.5).verdict is Verdict.WAIT
    assert wait.judge(failed(DISK), 0.7).verdict is Verdict.WAIT  # held from 0.7 now, not from 0.0
    assert wait.judge(failed(DISK), 1.5).verdict is Verdict.WAIT
    assert wait.judge(OK, 2.0).verdict is Verdict.WAIT  # a pass after a failure holds its settling time first
    assert wait.judge(OK, 3.4).verdict is Verdict.WAIT
    assert wait.judge(OK, 3.5).verdict is Verdict.START
    assert wait.judge(failed(SILENT), 100.0).verdict is Verdict.WAIT
    assert wait.judge(failed(SILENT), 102.9).verdict is Verdict.WAIT
    assert wait.judge(failed(SILENT), 103.0).verdict is Verdict.END


def test_a_pass_right_after_a_failure_must_hold_while_the_new_topics_rates_fill_their_window() -> None:
    wait = PreflightWait(wait_s=10.0)
    assert wait.judge(OK, 0.0).verdict is Verdict.START  # streaming all along: no settling
    assert wait.judge(failed(SILENT), 5.0).verdict is Verdict.WAIT
    assert wait.judge(OK, 5.2).verdict is Verdict.WAIT  # rates of 0.2 s of messages over a 1 s window
    assert wait.judge(failed(DISK), 6.0).verdict is Verdict.WAIT  # the whole rate says the disk is too small
    assert wait.judge(failed(DISK), 7.0).verdict is Verdict.END
    flapping = PreflightWait(wait_s=10.0)
    for t, report in [(0.0, failed(SILENT)), (0.2, OK), (1.0, failed(SILENT)), (1.2, OK), (2.6, OK)]:
        assert flapping.judge(report, t).verdict is Verdict.WAIT, t
    assert flapping.judge(OK, 2.7).verdict is Verdict.START


def test_a_second_robot_gets_the_grace_of_a_ghost_then_ends_the_run() -> None:
    said = judge_until(PreflightWait(wait_s=5.0), failed(GHOST), until=40.0)
    assert [(t, d.verdict) for t, d in said] == [(0.0, Verdict.WAIT), (30.0, Verdict.END)]
    assert said[0][1].say.startswith("refusing to start a trial in 30 s unless it goes (a robot killed a moment ago")
    assert said[1][1].say == f"cannot start a trial: {GHOST.text} (will not resolve by waiting, seen for 30 s)"
    with_disk = judge_until(PreflightWait(wait_s=5.0), failed(GHOST, DISK), until=40.0)
    assert [(t, d.verdict) for t, d in with_disk] == [(1.0, Verdict.END)]


def test_the_autopilot_ends_on_a_robot_that_never_comes_up_and_closing_sends_the_stop(
        tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success"])
    link.silent = True  # nothing published, no service offered
    runner = SessionRunner(loaded, "op", link=link)
    lines: list[str] = []
    seen: list = []
    runner.subscribe(seen.append)
    pilot = Autopilot(runner, out=lines.append, wait_s=1.5)
    runner.open()
    try:
        assert not pilot.run() and pilot.gave_up
    finally:
        runner.close()
    ends = [line for line in lines if line.startswith("gave up after waiting 1.5 s for the robot: ")]
    assert len(ends) == 1, lines
    for spec in loaded.config.topics.all():
        assert (f"{spec.name} is silent" in ends[0]) is spec.required, ends[0]
    assert [e.reason for e in seen if isinstance(e, StopSent)][:1] == ["conductor closed"]
    assert any(line.startswith("stop NOT confirmed (conductor closed") for line in lines), lines


def test_the_autopilot_ends_at_once_on_a_disk_too_small_for_the_first_bag(
        tmp_path: Path, data_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(preflight, "free_bytes", lambda _path: 5_000_000)
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success"], rate=1000.0)
    runner = SessionRunner(loaded, "op", link=link)
    lines: list[str] = []
    pilot = Autopilot(runner, out=lines.append, wait_s=600.0)
    runner.open()
    try:
        assert not pilot.run() and pilot.gave_up
        assert runner.current.trial_number == 1 and not runner.current.bag_path.exists()
    finally:
        runner.close()
    [end] = [line for line in lines if line.startswith("cannot start a trial: ")]
    assert end.startswith("cannot start a trial: need ") and "MB free for trial 1 at 0.20 (2 × the expected bag" in end
    assert end.endswith(f"5.0 MB free on {runner.data_dir} (will not resolve by waiting)")
    assert "start" not in link.calls and "stop" in link.calls
    assert any(line.startswith("stop confirmed by the robot (conductor closed)") for line in lines), lines
