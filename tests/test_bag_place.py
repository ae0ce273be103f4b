"""A bag whose directory vanishes or becomes unwritable while it records (issue 29 item 4): the trial ends with a
fault naming the path, the database row says so, and what was recorded is kept where it can be.

Real parts: real bag files written by `TrialRecorder`, and for the whole trial `i3sa sim` in a process of its
own, the runner's ROS link, its recorder process and its SQLite database.
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import time
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader
from test_run_headless import SPEED, sim_config

from conductor.run.bag_writer import typestore
from conductor.run.protocol import Outcome
from conductor.run.recorder import RecordedTopic, TrialRecorder, WriteFailure
from conductor.run.session import Phase, SessionRunner
from conductor.run.session_events import Fault, OutcomeRecorded
from conductor.run.sim_process import SimProcess
from db.store import Store
from testkit.sim_process import private_domain
from tests.fake_link import sample_bytes
from tests.waiting import wait_until

WRENCH = "geometry_msgs/msg/WrenchStamped"


def stamped(raw: bytes, i: int) -> bytes:
    """`raw` (a WrenchStamped) with header stamp i ms."""
    out = bytearray(raw)
    struct.pack_into("<iI", out, 4, 1 + i // 1000, (i % 1000) * 1_000_000)
    return bytes(out)


def recording(tmp_path: Path, failures: list[WriteFailure]) -> tuple[TrialRecorder, int]:
    """An open recorder of one wrench topic holding 200 messages (1 kHz stamps); the next message's index."""
    recorder = TrialRecorder(tmp_path / "sessions" / "s" / "0.20" / "1", [RecordedTopic("/ft", WRENCH)],
                             {"session": "s"}, on_error=failures.append)
    recorder.open()
    raw = sample_bytes(WRENCH)
    for i in range(200):
        recorder.put("/ft", time.time_ns(), stamped(raw, i))
    assert recorder.flush()
    return recorder, 200


def feed_until(recorder: TrialRecorder, failures: list, start: int) -> None:
    """Go on recording until the recorder fails (it notices at its next flush)."""
    raw, i = sample_bytes(WRENCH), start

    def failed() -> bool:
        nonlocal i
        recorder.put("/ft", time.time_ns(), stamped(raw, i))
        i += 1
        return bool(failures)

    wait_until(failed, 10.0, "the recorder's failure", poll=0.005)


def messages(bag: Path) -> dict[str, int]:
    with AnyReader([bag], default_typestore=typestore()) as reader:
        out: dict[str, int] = {}
        for conn, _t, _raw in reader.messages():
            out[conn.topic] = out.get(conn.topic, 0) + 1
        return out


def custom_data(bag: Path) -> dict:
    return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]["custom_data"]


def test_a_deleted_bag_directory_stops_the_recording_and_the_bag_is_written_again(tmp_path: Path) -> None:
    failures: list[WriteFailure] = []
    recorder, n = recording(tmp_path, failures)
    shutil.rmtree(tmp_path / "sessions")  # the whole session's folder, as a careless cleanup would
    feed_until(recorder, failures, n)
    [failure] = failures
    assert failure.cause == f"the bag directory {recorder.path} vanished while recording (deleted or moved)"
    summary = recorder.close(final={"outcome": "aborted", "reason": "recording failed"})
    assert summary.error == failure.cause and summary.path == recorder.path
    assert summary.kept == f"the {failure.recorded_s:.1f} s recorded are kept in {recorder.path} (made again)"
    assert messages(recorder.path)["/ft"] >= n  # what was flushed before, and what came until it was noticed
    data = custom_data(recorder.path)
    assert data["recording_failed"] == failure.cause and data["outcome"] == "aborted"
    assert summary.loss.topics["/ft"]["recorded"] == messages(recorder.path)["/ft"]


def test_a_deleted_bag_file_or_a_replaced_directory_is_noticed_and_kept_beside_the_stranger(tmp_path: Path) -> None:
    failures: list[WriteFailure] = []
    recorder, n = recording(tmp_path, failures)
    [mcap] = recorder.path.glob("*.mcap")
    mcap.unlink()
    feed_until(recorder, failures, n)
    assert failures[0].cause == f"the bag's MCAP file in {recorder.path} was deleted while recording"
    summary = recorder.close()
    assert summary.kept.endswith(f"kept in {recorder.path} (its file written again)")
    assert messages(recorder.path)["/ft"] >= n

    failures.clear()
    other = TrialRecorder(tmp_path / "other", [RecordedTopic("/ft", WRENCH)], {}, on_error=failures.append)
    other.open()
    assert other.flush()
    shutil.rmtree(other.path)
    other.path.mkdir()  # someone else's directory took the path
    (other.path / "theirs.txt").write_text("not a bag")
    feed_until(other, failures, 0)
    assert failures[0].cause == f"the bag directory {other.path} was replaced by another while recording"
    summary = other.close()
    rescued = other.path.with_name("other.rescued")
    assert summary.path == rescued and summary.kept.endswith(f"kept in {rescued} beside it (another directory"
                                                             " took its path)")
    assert (other.path / "theirs.txt").read_text() == "not a bag" and (rescued / "metadata.yaml").is_file()


def test_a_bag_directory_that_became_read_only_is_noticed_and_its_bag_closed_in_place(tmp_path: Path) -> None:
    """A read-only bind mount over the bag directory (root only): the open file can still be written, its
    metadata.yaml could not be."""
    if os.geteuid() != 0:
        pytest.skip("a read-only bind mount needs root (CI runs as root)")
    failures: list[WriteFailure] = []
    recorder, n = recording(tmp_path, failures)
    bag = recorder.path
    bound = subprocess.run(["mount", "--bind", str(bag), str(bag)], capture_output=True, text=True)
    if bound.returncode != 0:
        pytest.skip(f"cannot bind-mount here: {bound.stderr.strip()}")
    try:
        subprocess.run(["mount", "-o", "remount,bind,ro", str(bag)], check=True, capture_output=True)
        feed_until(recorder, failures, n)
        assert failures[0].cause == f"the bag directory {bag} became unwritable (read-only) while recording"
        summary = recorder.close()
    finally:
        subprocess.run(["umount", "-l", str(bag)], check=False)
    assert "stay in" in summary.kept and "without its metadata.yaml" in summary.kept, summary.kept
    assert "rebuilt from it at the next start" in summary.kept
    [mcap] = bag.glob("*.mcap")
    assert mcap.stat().st_size > 0 and not (bag / "metadata.yaml").exists()


@pytest.mark.ros
@pytest.mark.slow
def test_a_bag_directory_deleted_mid_trial_ends_the_trial_with_a_named_fault_and_the_row_says_so(
        tmp_path: Path, data_dir: Path, ros_env: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    domain = private_domain()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    loaded = sim_config(tmp_path, distance=4.0, max_ratio=0.20)  # 24 steps at 5x: about 5 s of walking
    events: list = []
    with SimProcess(loaded.path, SPEED, env={**ros_env, "ROS_DOMAIN_ID": str(domain)},
                    log_path=tmp_path / "sim.log") as sim:
        assert sim.wait_ready(60) is None, sim.lines()
        runner = SessionRunner(loaded, "op")
        runner.subscribe(events.append)
        runner.open()
        try:
            wait_until(lambda: runner.preflight().ok, 60, "the pre-flight passing", poll=0.2)
            started = runner.start_trial().result(60)
            bag = started.trial.bag_path
            wait_until(lambda: any(bag.glob("*.mcap")) and next(bag.glob("*.mcap")).stat().st_size > 20_000, 60,
                       "the bag's first chunks on disk", poll=0.05)
            assert runner.phase is Phase.RECORDING
            shutil.rmtree(bag)
            [fault] = wait_until(lambda: [e for e in events if isinstance(e, Fault) and e.fault == "recorder"], 30,
                                 "the recorder fault")
            [recorded] = wait_until(lambda: [e for e in events if isinstance(e, OutcomeRecorded)], 60,
                                    "the trial recorded by the runner")
        finally:
            runner.close()
    assert fault.stop_sent and fault.message.startswith(f"the bag directory {bag} vanished while recording")
    assert recorded.outcome is Outcome.ABORTED and recorded.bag_kept.startswith("the ")
    assert recorded.bag_kept.endswith(f"s recorded are kept in {bag} (made again)")
    store = Store.open()
    try:
        trial = store.trials(runner.session_id)[0]  # (a robot that had not moved yet gets its next trial set up)
        kinds = {e.kind: e for e in store.events(runner.session_id)}
    finally:
        store.close()
    assert trial.id == recorded.trial.trial_id and trial.outcome == "aborted"
    assert trial.bag_path == str(bag) and trial.notes == f"bag: {recorded.bag_kept}"
    assert "recording_failed" in kinds and f"the bag directory {bag} vanished" in kinds["trial_ended"].payload
    counts = messages(bag)
    assert counts.get("/joint_states", 0) > 0 and counts.get("/left_ankle_ft", 0) > 0, counts
    assert custom_data(bag)["outcome"] == "aborted"
