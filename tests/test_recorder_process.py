"""The recorder process over real DDS: it keeps every message through a long stall of its own, closes its bag when
the conductor that started it dies, and counts what a stream still owed when the close had to cut it."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from conductor.run.bag_writer import rosbags_qos
from conductor.run.recorder import RecordedTopic
from conductor.run.recorder_messages import Stall
from conductor.run.recorder_process import RecorderProcess
from tests.waiting import wait_until

pytestmark = [pytest.mark.ros]

WRENCH = "geometry_msgs/msg/WrenchStamped"
TOPIC = "/stall_ft"

PUBLISHER = textwrap.dedent("""
    import sys, time, rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    count, rate = int(sys.argv[1]), float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node("stall_publisher")
    pub = node.create_publisher(WrenchStamped, "{topic}", QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    while pub.get_subscription_count() == 0:
        time.sleep(0.05)
    print("matched", flush=True)
    sys.stdin.readline()  # go
    start = time.monotonic()
    for i in range(count):
        while time.monotonic() < start + i / rate:
            time.sleep(0.0002)
        msg = WrenchStamped()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(10**9 + int(i * 1e9 / rate), 10**9)
        pub.publish(msg)
    print("sent", flush=True)
    sys.stdin.readline()  # the recorder has caught up: leave
""").format(topic=TOPIC)


@pytest.mark.alone  # 4 kHz through DDS: a neighbour test's sims starve DDS's receive threads, not the intake it tests
def test_every_message_is_kept_through_an_intake_stall_longer_than_fast_dds_keeps_by_default(tmp_path: Path) -> None:
    count = 12_000  # 3 s at 4 kHz with the recorder's intake held: more than Fast DDS keeps per reader (5000) + the
    # publisher its history (1000, as the sim); the recorder's readers keep 20,000
    process = RecorderProcess([(TOPIC, WRENCH)], None, log_path=tmp_path / "recorder.log")
    process.start()
    publisher = subprocess.Popen([sys.executable, "-c", PUBLISHER, str(count), "4000"], stdin=subprocess.PIPE,
                                 stdout=subprocess.PIPE, text=True)
    try:
        recorder = process.new_trial(tmp_path / "bag", [RecordedTopic(TOPIC, WRENCH)], {"test": "stall"})
        recorder.open()
        assert publisher.stdout.readline().strip() == "matched"
        process.request(lambda i: Stall(i, 600.0))  # the intake starved; DDS keeps receiving
        publisher.stdin.write("go\n")
        publisher.stdin.flush()
        assert publisher.stdout.readline().strip() == "sent"
        process.request(lambda i: Stall(i, 0.0))
        try:
            wait_until(lambda: recorder.counts.get(TOPIC, 0) >= count, 60.0, "the backlog recorded", poll=0.2)
        except AssertionError as exc:
            raise AssertionError(f"{exc}: {recorder.counts.get(TOPIC, 0)} of {count} messages") from None
        summary = recorder.close()
        publisher.stdin.write("bye\n")
        publisher.stdin.flush()
    finally:
        publisher.kill()
        process.close()
    account = summary.loss.topics[TOPIC]
    assert summary.counts[TOPIC] == count and account["missing"] == 0 and account["expected"] == count, account


CONDUCTOR = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from conductor.run.recorder import RecordedTopic
    from conductor.run.recorder_process import RecorderProcess
    process = RecorderProcess([("{topic}", "{wrench}")], None)
    process.start()
    recorder = process.new_trial(Path(sys.argv[1]), [RecordedTopic("{topic}", "{wrench}")], {{"test": "death"}})
    recorder.open()
    print(process.pid, flush=True)
    time.sleep(600)
""").format(topic=TOPIC, wrench=WRENCH)


def test_the_recorder_closes_its_bag_when_the_conductor_dies(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    conductor = subprocess.Popen([sys.executable, "-c", CONDUCTOR, str(bag)], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
    line = conductor.stdout.readline()
    assert line.strip().isdigit(), conductor.stderr.read() if conductor.poll() is not None else line
    recorder_pid = int(line)
    conductor.kill()
    conductor.wait()
    wait_until(lambda: (bag / "metadata.yaml").is_file(), 30.0, "the bag closed by the orphaned recorder")
    wait_until(lambda: not Path(f"/proc/{recorder_pid}").exists() or _zombie(recorder_pid), 30.0,
               "the recorder process gone")


def _zombie(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


STREAMER = textwrap.dedent("""
    import sys, time, rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    rate = float(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("late_publisher")
    pub = node.create_publisher(WrenchStamped, "{topic}", QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    while pub.get_subscription_count() == 0:
        time.sleep(0.05)
    print("matched", flush=True)
    start, i = time.monotonic(), 0
    while True:  # until killed: a robot streams on
        while time.monotonic() < start + i / rate:
            time.sleep(0.0005)
        msg = WrenchStamped()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(10**9 + int(i * 1e9 / rate), 10**9)
        pub.publish(msg)
        i += 1
""").format(topic=TOPIC)


def test_a_stream_cut_at_close_while_still_behind_is_counted_missing_never_all_recorded(tmp_path: Path) -> None:
    """The close asks for what the robot sent up to 4 s from now: after the recorder's catch-up (2 s) the stream
    is still 2 s behind it, as late data under load is; what it owed is counted, not cut off unsaid."""
    from conductor.run.recorder_messages import CloseBag
    from conductor.run.recorder_service import CATCH_UP_S

    process = RecorderProcess([(TOPIC, WRENCH), ("/never_ft", WRENCH)], None, log_path=tmp_path / "recorder.log")
    process.start()
    publisher = subprocess.Popen([sys.executable, "-c", STREAMER, "200"], stdout=subprocess.PIPE, text=True)
    try:
        assert publisher.stdout.readline().strip() == "matched"
        on_time = process.new_trial(tmp_path / "on_time", [RecordedTopic(TOPIC, WRENCH)], {})
        on_time.open()
        wait_until(lambda: on_time.counts.get(TOPIC, 0) >= 100, 30.0, "half a second recorded", poll=0.05)
        whole = on_time.close()
        late = process.new_trial(tmp_path / "late", [RecordedTopic(TOPIC, WRENCH)], {})
        late.open()
        wait_until(lambda: late.counts.get(TOPIC, 0) >= 100, 30.0, "half a second recorded", poll=0.05)
        ahead_s = 4.0
        cut = process.request(lambda i: CloseBag(i, {}, time.time_ns() + int(ahead_s * 1e9)), 30.0)
    finally:
        publisher.kill()
        process.close()
    assert "cut_at_end" not in whole.loss.topics[TOPIC] and whole.loss.missing == 0
    assert whole.loss.describe().startswith("all ")
    account = cut.loss.topics[TOPIC]
    owed_s = ahead_s - CATCH_UP_S
    assert account["cut_at_end_s"] == pytest.approx(owed_s, abs=0.5), account
    assert account["cut_at_end"] == pytest.approx(owed_s * 200, rel=0.3), account
    assert account["missing"] >= account["cut_at_end"] and account["expected"] == account["recorded"] + account["missing"]
    assert cut.loss.describe().startswith(f"messages lost: {TOPIC} "), cut.loss.describe()
    assert "/never_ft" not in cut.loss.topics or not cut.loss.topics["/never_ft"].get("cut_at_end")


OFFERED = rosbags_qos("KEEP_LAST", 1000, "RELIABLE", "VOLATILE", 0, 0, "AUTOMATIC", 0, False)
"""The QoS the conductor saw offered: a topic given with it is one the conductor sees published."""


def test_a_bag_opens_once_the_recorder_receives_what_the_conductor_sees_published(tmp_path: Path) -> None:
    """The recorder's own discovery can lag the conductor's: the bag waits (bounded) until its reader has matched
    the publisher the conductor saw, and says which it never matched, instead of silently starting without it."""
    from conductor.run.recorder_service import MATCH_WAIT_S

    streamer = subprocess.Popen([sys.executable, "-c", STREAMER, "200"], stdout=subprocess.PIPE, text=True)
    process = RecorderProcess([(TOPIC, WRENCH), ("/nobody_ft", WRENCH)], None, log_path=tmp_path / "recorder.log")
    try:
        process.start()
        recorder = process.new_trial(tmp_path / "bag", [RecordedTopic(TOPIC, WRENCH, (OFFERED,)),
                                                        RecordedTopic("/nobody_ft", WRENCH, (OFFERED,))], {})
        began = time.monotonic()
        recorder.open()
        waited = time.monotonic() - began
        assert streamer.stdout.readline().strip() == "matched", "the streamer sees the recorder's reader"
        summary = recorder.close()
    finally:
        streamer.kill()
        process.close()
    assert waited >= MATCH_WAIT_S, f"the bag opened after {waited:.2f} s without /nobody_ft's publisher"
    log = (tmp_path / "recorder.log").read_text()
    assert "not yet receiving /nobody_ft, which the conductor sees published" in log, log
    assert TOPIC not in log.split("not yet receiving", 1)[1].splitlines()[0], log
    assert summary.counts.get(TOPIC, 0) > 0, summary.counts
