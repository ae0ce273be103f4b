"""The trial monitor on synthetic walks: touch-downs counted, completion, falls and link loss each found once."""

from __future__ import annotations

from conductor.run.monitor import ALIVE_S, LONE_SILENCE_S, TrialMonitor, link_lost_message
from robot_config.schema import FallDetectionSpec

FALL = FallDetectionSpec(tilt_threshold_deg=45, rest_time=0.5)


def walk(monitor: TrialMonitor, steps: int, step_time: float = 0.4, dt: float = 0.01, tail: float = 1.0):
    """Feed a walk of alternating swings (one foot unloaded in each step's first half), then standing."""
    events = []
    t = 0.0
    while t < steps * step_time + tail:
        k, phase = divmod(t / step_time, 1.0)
        left = right = 300.0
        if k < steps and phase < 0.5:
            if int(k) % 2 == 0:
                right = 0.0
            else:
                left = 0.0
        events += monitor.wrench("left", t, left)
        events += monitor.wrench("right", t, right)
        events += monitor.imu(t, 1.0, 0.05)
        t += dt
    return events


def test_counts_touch_downs_and_completes_at_rest_without_status() -> None:
    monitor = TrialMonitor(6, FALL, {}, use_status=False)
    events = walk(monitor, 6)
    assert [e.kind for e in events].count("touch_down") == 6
    done = [e for e in events if e.kind == "completed"]
    assert len(done) == 1 and done[0].detail["by"] == "rest"
    # last touch-down at 5 * 0.4 + 0.2 = 2.2 s; rest 0.5 s later
    assert abs(done[0].t - 2.7) < 0.02
    assert monitor.finished is done[0]


def test_no_completion_before_the_expected_touch_downs() -> None:
    monitor = TrialMonitor(8, FALL, {}, use_status=False)
    events = walk(monitor, 6, tail=3.0)
    assert not [e for e in events if e.kind == "completed"]
    assert monitor.touchdowns == 6


def test_status_done_counts_only_after_the_walk_began() -> None:
    monitor = TrialMonitor(6, FALL, {})
    assert monitor.controller_status(0.0, "done") == []  # a stale `done` of the trial before
    assert monitor.controller_status(0.1, "walking") == []
    [event] = monitor.controller_status(3.0, "done")
    assert event.kind == "completed" and event.detail["by"] == "status"
    assert monitor.controller_status(3.1, "fallen") == []


def test_done_after_planning_ends_the_walk_when_a_lagging_conductor_never_saw_walking() -> None:
    monitor = TrialMonitor(6, FALL, {})
    assert monitor.controller_status(0.0, "planning") == []
    [event] = monitor.controller_status(9.0, "done")  # the latched status went planning -> walking -> done unseen
    assert event.kind == "completed"


def test_done_taken_before_the_walks_samples_ends_the_walk_when_they_arrive() -> None:
    monitor = TrialMonitor(2, FALL, {})
    assert monitor.controller_status(0.0, "done") == []
    events = walk(monitor, 2)
    assert [e.kind for e in events if e.terminal] == ["completed"]


def test_done_after_touch_downs_ends_the_walk_even_without_any_earlier_status() -> None:
    monitor = TrialMonitor(2, FALL, {})
    walk(monitor, 2)
    [event] = monitor.controller_status(5.0, "done")
    assert event.kind == "completed" and event.detail["touchdowns"] == 2


def test_fall_from_tilt_and_from_status() -> None:
    monitor = TrialMonitor(6, FALL, {})
    assert monitor.imu(0.0, 44.9, 0.5) == []
    [event] = monitor.imu(0.1, 45.1, 2.0)
    assert event.kind == "fall" and event.detail["by"] == "tilt"
    other = TrialMonitor(6, FALL, {})
    [event] = other.controller_status(1.0, "fallen")
    assert event.kind == "fall" and event.detail["by"] == "status"


def test_link_loss_after_max_silence_of_a_watched_topic() -> None:
    monitor = TrialMonitor(6, FALL, {"/a": 0.5, "/b": 0.2})
    assert monitor.check_link(10.0, {"/a": 0.4, "/b": 0.1}, watched_s=1.0) == []
    [event] = monitor.check_link(10.25, {"/a": 0.45, "/b": 0.25}, watched_s=1.25)
    assert event.kind == "link_lost" and event.detail["topic"] == "/b" and event.detail["silent_s"] == 0.25
    assert "arriving" not in event.detail
    assert "every other required topic" in link_lost_message(event.detail)
    assert monitor.check_link(10.3, {"/a": 0.9, "/b": 0.3}, watched_s=1.3) == []  # reported once


def test_one_topic_silent_while_the_others_arrive_is_lost_only_after_the_lone_silence() -> None:
    monitor = TrialMonitor(6, FALL, {"/imu": 0.5, "/joints": 0.5, "/ft": 0.5})
    assert monitor.check_link(10.0, {"/imu": 1.2, "/joints": 0.01, "/ft": 0.3}, watched_s=5.0) == []
    assert monitor.check_link(11.0, {"/imu": LONE_SILENCE_S, "/joints": 0.01, "/ft": 0.3}, watched_s=6.0) == []
    [event] = monitor.check_link(11.1, {"/imu": LONE_SILENCE_S + 0.1, "/joints": 0.02, "/ft": 0.3}, watched_s=6.1)
    assert event.detail == {"topic": "/imu", "silent_s": round(LONE_SILENCE_S + 0.1, 3), "arriving": "/joints"}
    assert "though /joints kept arriving" in link_lost_message(event.detail)


def test_a_topic_slower_than_alive_does_not_excuse_another_silence() -> None:
    monitor = TrialMonitor(6, FALL, {"/imu": 0.5, "/joints": 0.5})
    [event] = monitor.check_link(10.0, {"/imu": 0.6, "/joints": ALIVE_S + 0.05}, watched_s=5.0)
    assert event.kind == "link_lost" and event.detail["topic"] == "/imu"


def test_a_topic_never_heard_is_silent_for_the_whole_watch() -> None:
    fresh = TrialMonitor(6, FALL, {"/a": 0.5})
    assert fresh.check_link(10.4, {}, watched_s=0.4) == []
    assert fresh.check_link(10.6, {}, watched_s=0.6)[0].kind == "link_lost"


def test_silence_before_the_watch_began_does_not_count() -> None:
    monitor = TrialMonitor(6, FALL, {"/a": 0.5})
    assert monitor.check_link(10.4, {"/a": 2.0}, watched_s=0.4) == []
    assert monitor.check_link(10.6, {"/a": 2.2}, watched_s=0.6)[0].detail["topic"] == "/a"


def test_idle_after_planning_without_walking_is_a_failed_plan() -> None:
    monitor = TrialMonitor(6, FALL, {})
    assert monitor.controller_status(0.0, "idle") == []  # the status before the start command
    assert monitor.controller_status(0.1, "planning") == []
    [failed] = monitor.controller_status(0.9, "idle")
    assert failed.kind == "plan_failed" and failed.terminal
    walked = TrialMonitor(6, FALL, {})
    for t, status in enumerate(("planning", "walking", "idle")):
        assert walked.controller_status(float(t), status) == []
    assert walked.finished is None
