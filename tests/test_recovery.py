"""Crash recovery: an abandoned, cut bag is rebuilt from its complete chunks and its trial marked interrupted."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from rosbags.highlevel import AnyReader

from conductor.bag_writer import typestore
from conductor.recorder import EVENTS_TOPIC, RecordedTopic, TrialRecorder
from conductor.recovery import find_unclosed_bags, is_unclosed, recover_all, recover_bag
from db.store import Store
from tests.test_recorder import WRENCH, wrench_bytes


def wait_for_size_change(path: Path, before: int) -> None:
    deadline = time.monotonic() + 10
    while path.stat().st_size == before and time.monotonic() < deadline:
        time.sleep(0.01)


def abandoned_bag(bag: Path, flushed: int, unflushed: int, cut_bytes: int) -> None:
    """A bag whose writer is left without close(): `flushed` messages on disk, `unflushed` in memory only."""
    recorder = TrialRecorder(bag, [RecordedTopic("/left_ankle_ft", WRENCH)], {"session": "s1", "attempt": 1},
                             flush_period=0.05)
    recorder.open()
    mcap = bag / f"{bag.name}.mcap"
    t0 = time.time_ns()
    time.sleep(0.3)  # the first chunk (schemas, channels, recording_started) is flushed by now
    before = mcap.stat().st_size
    for i in range(flushed):
        recorder.put("/left_ankle_ft", t0 + i, wrench_bytes(float(i), t0 + i))
    wait_for_size_change(mcap, before)
    time.sleep(0.2)
    recorder.flush_period = 3600.0
    time.sleep(0.1)
    for i in range(unflushed):
        recorder.put("/left_ankle_ft", t0 + flushed + i, wrench_bytes(float(flushed + i), t0 + flushed + i))
    time.sleep(0.1)
    if cut_bytes:
        with mcap.open("r+b") as fh:
            fh.truncate(mcap.stat().st_size - cut_bytes)


def test_abandoned_bag_is_found_and_rebuilt_from_its_flushed_chunks(tmp_path: Path) -> None:
    bag = tmp_path / "sessions" / "s1" / "0.20" / "1"
    abandoned_bag(bag, flushed=300, unflushed=200, cut_bytes=0)
    closed = tmp_path / "sessions" / "s1" / "0.20" / "2"
    closed_recorder = TrialRecorder(closed, [], {})
    closed_recorder.open()
    closed_recorder.close()
    assert is_unclosed(bag)
    assert find_unclosed_bags(tmp_path) == [bag]

    result = recover_bag(bag)
    assert result.broken_path.is_dir() and (bag / "metadata.yaml").is_file()
    assert result.counts["/left_ankle_ft"] == 300
    with AnyReader([bag], default_typestore=typestore()) as reader:
        forces = [reader.deserialize(raw, c.msgtype).wrench.force.z
                  for c, _t, raw in reader.messages() if c.topic == "/left_ankle_ft"]
        events = [json.loads(reader.deserialize(raw, c.msgtype).data)
                  for c, _t, raw in reader.messages() if c.topic == EVENTS_TOPIC]
    assert forces == [float(i) for i in range(300)]
    assert events[0]["kind"] == "recording_started"
    meta = (bag / "metadata.yaml").read_text()
    assert "session: s1" in meta and "recovered_from" in meta
    assert find_unclosed_bags(tmp_path) == []


def test_a_chunk_cut_in_the_middle_is_dropped_and_the_rest_kept(tmp_path: Path) -> None:
    bag = tmp_path / "sessions" / "s1" / "0.20" / "1"
    abandoned_bag(bag, flushed=300, unflushed=0, cut_bytes=300 * 16 + 2000)
    result = recover_bag(bag)
    assert result.truncated
    kept = result.counts["/left_ankle_ft"]
    assert 0 <= kept < 300
    with AnyReader([bag], default_typestore=typestore()) as reader:
        forces = [reader.deserialize(raw, c.msgtype).wrench.force.z
                  for c, _t, raw in reader.messages() if c.topic == "/left_ankle_ft"]
    assert forces == [float(i) for i in range(kept)]


def test_half_done_recovery_is_redone(tmp_path: Path) -> None:
    bag = tmp_path / "sessions" / "s1" / "0.20" / "1"
    abandoned_bag(bag, flushed=50, unflushed=0, cut_bytes=0)
    (bag.with_name("1.broken")).mkdir()
    os.rename(bag / "1.mcap", bag.with_name("1.broken") / "1.mcap")
    assert find_unclosed_bags(tmp_path) == [bag]
    assert recover_bag(bag).counts["/left_ankle_ft"] == 50


def test_recover_all_marks_the_trial_interrupted(tmp_path: Path, data_dir: Path) -> None:
    store = Store.open()
    robot = store.robot_for_config("r", "text", "p", 0.8, 70.0)
    session = store.create_session(robot.id, "op")
    bag = data_dir / "sessions" / session.id / "0.20" / "1"
    trial = store.create_trial(session.id, level_index=0, ratio=0.2, step_length=0.17, step_count=24,
                               step_time=1.0, attempt=1, trial_number=1, bag_path=str(bag))
    store.update_trial(trial.id, state="recording")
    abandoned_bag(bag, flushed=20, unflushed=0, cut_bytes=0)
    [result] = recover_all(data_dir, store)
    assert result.trial_id == trial.id
    after = store.get_trial(trial.id)
    assert after.outcome == "interrupted" and after.state == "outcome"
    assert [e.kind for e in store.events(session.id)] == ["bag_recovered"]
    store.close()
