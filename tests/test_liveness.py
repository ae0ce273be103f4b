"""The silence clock and the gap classifier: a starved conductor is not a silent robot, a silent robot is."""

from __future__ import annotations

import struct

from conductor.run.liveness import (
    CREDIT_CAP_S,
    RECOVERY_S,
    SilenceClock,
    StallLog,
    classify_gap,
    header_stamp_ns,
    link_loss_cause,
    summarize_gaps,
)


def test_silence_grows_at_wall_rate_while_the_conductor_watches() -> None:
    clock = SilenceClock(["/a", "/b"])
    clock.cycle(0.0, ["/a", "/b"])
    for k in range(1, 11):
        clock.cycle(0.05 * k, ["/b"])
    silence = clock.silence()
    assert abs(silence["/a"] - 0.5) < 1e-9
    assert silence["/b"] == 0.0


def test_a_slow_cycle_adds_at_most_its_credit() -> None:
    clock = SilenceClock(["/a"])
    clock.cycle(0.0, ["/a"])
    clock.cycle(0.2, [])  # a slow cycle, not yet a stall
    assert clock.silence()["/a"] == CREDIT_CAP_S


def test_after_a_stall_no_topic_is_silent_until_the_recovery_ends() -> None:
    clock = SilenceClock(["/a", "/b"])
    clock.cycle(0.0, ["/a", "/b"])
    clock.cycle(2.0, [])  # the conductor did not run for 2 s; nothing was queued either
    assert clock.silence() == {"/a": 0.0, "/b": 0.0} and clock.longest_cycle_s == 2.0
    t = 2.0
    clock.cycle(2.05, ["/a", "/b"])  # what the socket kept arrives in a burst, then /a waits for its repair
    while t < 2.0 + RECOVERY_S - 0.1:
        t += 0.05
        clock.cycle(t, ["/b"])
    assert clock.silence()["/a"] == 0.0
    clock.cycle(2.0 + RECOVERY_S + 0.05, [])  # the recovery is over: /a really is silent now
    clock.cycle(2.0 + RECOVERY_S + 0.10, [])
    assert clock.silence()["/a"] > 0.0
    clock.cycle(2.0 + RECOVERY_S + 0.15, ["/a"])
    assert clock.silence()["/a"] == 0.0


def test_a_topic_never_heard_counts_from_the_first_cycle() -> None:
    clock = SilenceClock(["/a"])
    clock.cycle(1.0, [])
    clock.cycle(1.05, [])
    assert abs(clock.silence()["/a"] - 0.05) < 1e-9 and not clock.heard("/a")


def test_a_late_burst_sent_on_time_is_the_conductors_lag() -> None:
    gap = classify_gap("/a", receive_gap_s=0.6, source_gap_s=0.002, stamp_gap_s=0.008)
    assert gap.is_conductor_lag


def test_a_gap_in_what_the_robot_sent_is_the_robots() -> None:
    gap = classify_gap("/a", receive_gap_s=0.6, source_gap_s=0.58, stamp_gap_s=0.001)
    assert not gap.is_conductor_lag and gap.kind == "robot_gap"
    assert classify_gap("/a", 0.6, None, None).kind == "robot_gap"  # no evidence: the cautious reading
    assert classify_gap("/a", 0.6, None, 0.004).is_conductor_lag  # header stamps decide without source stamps


def test_header_stamp_of_raw_cdr() -> None:
    from conductor.run.bag_writer import typestore

    store = typestore()
    cls = store.types["geometry_msgs/msg/PointStamped"]
    header = store.types["std_msgs/msg/Header"](stamp=store.types["builtin_interfaces/msg/Time"](sec=12, nanosec=345),
                                                  frame_id="world")
    point = store.types["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=3.0)
    raw = bytes(store.serialize_cdr(cls(header=header, point=point), "geometry_msgs/msg/PointStamped"))
    assert header_stamp_ns(raw) == 12_000_000_345
    assert header_stamp_ns(b"\x00\x01") is None
    big = b"\x00\x00\x00\x00" + struct.pack(">iI", 3, 7)
    assert header_stamp_ns(big) == 3_000_000_007


def test_one_burst_over_every_topic_is_one_line_per_kind() -> None:
    gaps = [classify_gap("/a", 0.6, 0.01, 0.01), classify_gap("/b", 0.5, 0.02, 0.02),
            classify_gap("/c", 0.6, 0.55, 0.01)]
    lag, pause = summarize_gaps(gaps)
    assert lag.kind == "conductor_lag" and len(lag.gaps) == 2
    assert "2 topics arrived up to 0.60 s late" in lag.describe() and "slowed the conductor's monitor" in lag.describe()
    assert "nothing was lost" not in lag.describe()
    assert pause.kind == "robot_gap" and "/c for up to 0.55 s" in pause.describe()
    assert set(lag.payload()["topics"]) == {"/a", "/b"}


def test_the_burst_after_a_link_loss_says_whether_the_loss_was_real() -> None:
    late = summarize_gaps([classify_gap("/a", 0.7, 0.01, 0.01), classify_gap("/b", 0.6, 0.02, 0.02)])
    cause, message = link_loss_cause(late)
    assert cause == "conductor_lag" and "this machine's delay, not the robot's" in message
    assert "stays aborted" in message and "run it again" in message
    paused = summarize_gaps([classify_gap("/a", 2.1, 0.01, 0.01), classify_gap("/b", 2.1, 2.05, 2.05)])
    cause, message = link_loss_cause(paused)
    assert cause == "robot_gap" and "/b for up to 2.05 s" in message and "the link loss was real" in message


S = 1_000_000_000


def test_the_heartbeat_log_says_how_long_the_conductor_was_held_up_in_a_span() -> None:
    log = StallLog()
    for t in range(0, 100):  # ticking every 20 ms for 2 s
        log.tick(t * S // 50)
    log.tick(5 * S)  # nothing for 3 s: stopped or starved
    assert abs(log.held_up_s(1 * S, 5 * S) - (5 - 99 / 50)) < 1e-9
    assert log.held_up_s(0, S) == 0.0
    assert abs(log.held_up_s(0, 8 * S) - (5 - 99 / 50 + 3)) < 1e-9  # the stall still under way since 5 s, too


def test_a_gap_in_what_the_robot_sent_while_the_conductor_was_held_up_is_the_conductors_stall() -> None:
    """A conductor stopped for 3 s loses what the robot's history no longer keeps: the source stamps show a gap,
    yet the robot did not pause (issue 29: 'the robot paused sending' was said, untrue)."""
    stall = classify_gap("/joint_states", 3.2, 2.1, 2.1, held_up_s=3.0)
    assert stall.kind == "conductor_stall" and stall.is_conductor_lag
    [summary] = summarize_gaps([stall])
    text = summary.describe()
    assert text.startswith("the conductor itself was held up for 3.00 s (this machine, not the robot)")
    assert "paused" not in text and "nothing was lost" not in text
    assert summary.payload()["topics"]["/joint_states"]["held_up_s"] == 3.0
    assert classify_gap("/joint_states", 3.2, 2.1, 2.1, held_up_s=0.3).kind == "robot_gap"
    cause, message = link_loss_cause([summary])
    assert cause == "conductor_stall" and "this machine's delay, not the robot's" in message
