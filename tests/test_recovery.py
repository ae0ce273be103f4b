"""Crash recovery: an abandoned, cut bag (plain or zstd chunks, or a recorder killed by SIGKILL) is rebuilt from its
complete chunks and its trial marked interrupted."""

from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.exceptions import EndOfFile
from mcap.records import Chunk
from mcap.stream_reader import StreamReader
from rosbags.highlevel import AnyReader

from conductor.run.bag_writer import typestore
from conductor.run.recorder import EVENTS_TOPIC, RecordedTopic, TrialRecorder
from conductor.run.recovery import find_unclosed_bags, is_unclosed, recover_all, recover_bag
from db.store import Store
from tests.test_recorder import WRENCH, wrench_bytes
from tests.waiting import wait_until


def abandoned_bag(bag: Path, flushed: int, unflushed: int, cut_bytes: int) -> int:
    """A bag whose writer is left without close(): `flushed` messages on disk, `unflushed` in memory only.

    Returns the file size before the flushed messages' chunk (where that chunk starts)."""
    recorder = TrialRecorder(bag, [RecordedTopic("/left_ankle_ft", WRENCH)], {"session": "s1", "attempt": 1},
                             flush_period=0.05)
    recorder.open()
    recorder.flush_period = 3600.0  # from now on only explicit flushes
    mcap = bag / f"{bag.name}.mcap"
    t0 = time.time_ns()
    assert recorder.flush()  # the first chunk: schemas, channels, recording_started
    before = mcap.stat().st_size
    for i in range(flushed):
        recorder.put("/left_ankle_ft", t0 + i, wrench_bytes(float(i), t0 + i))
    assert recorder.flush()
    for i in range(unflushed):
        recorder.put("/left_ankle_ft", t0 + flushed + i, wrench_bytes(float(flushed + i), t0 + flushed + i))
    wait_until(lambda: recorder.counts.get("/left_ankle_ft", 0) == flushed + unflushed, what="every message queued")
    if cut_bytes:
        with mcap.open("r+b") as fh:
            fh.truncate(mcap.stat().st_size - cut_bytes)
    return before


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


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_a_chunk_cut_in_the_middle_is_dropped_and_the_rest_kept(tmp_path: Path, monkeypatch, compression) -> None:
    monkeypatch.setenv("I3SA_BAG_COMPRESSION", compression)
    bag = tmp_path / "sessions" / "s1" / "0.20" / "1"
    chunk_start = abandoned_bag(bag, flushed=300, unflushed=0, cut_bytes=0)
    mcap = bag / "1.mcap"
    with mcap.open("r+b") as fh:  # cut the messages' chunk record (opcode 0x06, u64 length) in the middle
        fh.seek(chunk_start)
        opcode, length = struct.unpack("<BQ", fh.read(9))
        assert opcode == 0x06
        fh.truncate(chunk_start + (9 + length) // 2)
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


def chunk_compressions(mcap: Path) -> set[str]:
    """The compression of every complete chunk of a (possibly cut) MCAP file."""
    found = set()
    with mcap.open("rb") as fh:
        try:
            for record in StreamReader(fh, emit_chunks=True, validate_crcs=False).records:
                if isinstance(record, Chunk):
                    found.add(record.compression)
        except EndOfFile:
            pass
    return found


CHILD = """
import sys, time
from pathlib import Path
from conductor.run.recorder import RecordedTopic, TrialRecorder
from tests.test_recorder import WRENCH, wrench_bytes
from tests.waiting import wait_until

bag, flushed, unflushed = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
recorder = TrialRecorder(bag, [RecordedTopic("/left_ankle_ft", WRENCH)], {"session": "s1", "attempt": 1},
                         flush_period=0.05)
recorder.open()
recorder.flush_period = 3600.0  # from now on only explicit flushes
for i in range(flushed):
    recorder.put("/left_ankle_ft", 1000 + i, wrench_bytes(float(i), 1000 + i))
assert recorder.flush()
for i in range(flushed, flushed + unflushed):
    recorder.put("/left_ankle_ft", 1000 + i, wrench_bytes(float(i), 1000 + i))
wait_until(lambda: recorder.counts.get("/left_ankle_ft", 0) == flushed + unflushed, 30, "every message queued")
print("ready", flush=True)
time.sleep(3600)  # until the test's SIGKILL: the recorder dies holding an unclosed bag
"""


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_a_bag_cut_by_sigkill_is_recovered(tmp_path: Path, compression: str) -> None:
    """A recorder process killed with SIGKILL: every flushed (zstd-compressed) chunk comes back, in order."""
    bag = tmp_path / "sessions" / "s1" / "0.20" / "1"
    env = {**os.environ, "I3SA_BAG_COMPRESSION": compression, "PYTHONPATH": str(Path(__file__).parent.parent)}
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(bag), "400", "150"], stdout=subprocess.PIPE, text=True,
                             env=env)
    try:
        assert child.stdout.readline().strip() == "ready"
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
    assert find_unclosed_bags(tmp_path) == [bag]
    assert chunk_compressions(bag / "1.mcap") == {"" if compression == "none" else "zstd"}
    result = recover_bag(bag)
    assert result.truncated and result.counts["/left_ankle_ft"] == 400
    with AnyReader([bag], default_typestore=typestore()) as reader:
        forces = [reader.deserialize(raw, c.msgtype).wrench.force.z
                  for c, _t, raw in reader.messages() if c.topic == "/left_ankle_ft"]
    assert forces == [float(i) for i in range(400)]
    assert "session: s1" in (bag / "metadata.yaml").read_text()


def test_recovery_skips_and_counts_a_chunk_whose_crc_fails(tmp_path: Path) -> None:
    """A bit flipped inside one flushed chunk of an unclosed bag: that chunk is dropped, the others are kept."""
    from conductor.run.bag_writer import FlushingWriter
    from conductor.run.recorder import encode_string

    bag = tmp_path / "sessions" / "s1" / "0.20" / "1"
    writer = FlushingWriter(bag)
    writer.open()
    events = writer.add_connection(EVENTS_TOPIC, "std_msgs/msg/String", typestore=typestore())
    wrench = writer.add_connection("/left_ankle_ft", WRENCH, typestore=typestore())
    writer.write(events, 1, encode_string(json.dumps({"kind": "recording_started", "custom_data": {"ratio": "0.20"}})))
    mcap = bag / f"{bag.name}.mcap"
    ends = []
    for chunk in range(3):
        for i in range(100):
            n = chunk * 100 + i
            writer.write(wrench, 10 + n, wrench_bytes(float(n), 10 + n))
        writer.flush_chunk()
        ends.append(mcap.stat().st_size)
    writer.storage.bio.close()  # the process died: no summary, no footer, no metadata.yaml
    with mcap.open("r+b") as fh:
        fh.seek(ends[0] + 120)  # inside the second chunk's (compressed) records, past its header
        byte = fh.read(1)
        fh.seek(-1, os.SEEK_CUR)
        fh.write(bytes([byte[0] ^ 0x10]))

    result = recover_bag(bag)
    assert result.corrupt_chunks == 1
    assert result.counts["/left_ankle_ft"] == 200
    store = typestore()
    with AnyReader([bag]) as reader:
        assert reader.readers[0].storage.metadata.custom["recovered_corrupt_chunks"] == "1"
        forces = sorted(store.deserialize_cdr(raw, WRENCH).wrench.force.z
                        for conn, _t, raw in reader.messages() if conn.topic == "/left_ankle_ft")
    assert forces == [float(n) for n in (*range(100), *range(200, 300))]
