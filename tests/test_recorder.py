"""The trial recorder: bags rosbags can read, every message kept, annotations inside, chunks flushed on time."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosReliability

from analysis.message_loss import LossReport
from conductor.run.bag_writer import typestore
from conductor.run.recorder import EVENTS_TOPIC, RecordedTopic, TrialRecorder, qos_from_plain, trial_bag_path
from conductor.run.ros_link import PublisherQos

WRENCH = "geometry_msgs/msg/WrenchStamped"


def wrench_bytes(fz: float, stamp_ns: int) -> bytes:
    """CDR of a WrenchStamped with force z = fz and the given stamp."""
    store = typestore()
    t = store.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9,
                                                                           nanosec=stamp_ns % 10**9),
                                      frame_id="l_ft")
    vec = t["geometry_msgs/msg/Vector3"]
    msg = t[WRENCH](header=header, wrench=t["geometry_msgs/msg/Wrench"](force=vec(x=0.0, y=0.0, z=fz),
                                                                       torque=vec(x=0.0, y=0.0, z=0.0)))
    return bytes(store.serialize_cdr(msg, WRENCH))


def test_bag_path_layout(tmp_path: Path) -> None:
    assert trial_bag_path(tmp_path, "s1", 0.2, 3) == tmp_path / "sessions" / "s1" / "0.200" / "3"
    assert trial_bag_path(tmp_path, "s1", 0.35000000001, 1).parent.name == "0.350"
    assert trial_bag_path(tmp_path, "s1", 0.205, 1).parent.name == "0.205"


def test_records_every_message_with_custom_data_and_annotations(tmp_path: Path) -> None:
    qos = qos_from_plain([PublisherQos("KEEP_LAST", 10, "BEST_EFFORT", "VOLATILE", 2**63 - 1, 2**63 - 1,
                                       "AUTOMATIC", 2**63 - 1, False)])
    bag = tmp_path / "bag"
    recorder = TrialRecorder(bag, [RecordedTopic("/left_ankle_ft", WRENCH, qos),
                                   RecordedTopic("/right_ankle_ft", WRENCH)],
                             {"session": "s1", "ratio": 0.25, "attempt": 2})
    recorder.open()
    t0 = time.time_ns()
    for i in range(5000):
        recorder.put("/left_ankle_ft", t0 + i * 1_000_000, wrench_bytes(float(i), t0 + i * 1_000_000))
        if i % 2 == 0:
            recorder.put("/right_ankle_ft", t0 + i * 1_000_000, wrench_bytes(-float(i), t0 + i * 1_000_000))
    recorder.annotate({"kind": "command_sent", "steps": 7}, t0 + 10)
    summary = recorder.close()
    assert summary.error is None
    assert summary.counts == {"/left_ankle_ft": 5000, "/right_ankle_ft": 2500, EVENTS_TOPIC: 3}
    assert summary.loss.topics["/left_ankle_ft"]["expected"] == 5000
    assert summary.loss.topics["/right_ankle_ft"]["expected"] == 2500
    assert summary.loss.missing == 0

    with AnyReader([bag], default_typestore=typestore()) as reader:
        counts: dict[str, int] = {}
        forces = []
        events = []
        for conn, _t, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/left_ankle_ft":
                forces.append(msg.wrench.force.z)
            elif conn.topic == EVENTS_TOPIC:
                events.append(json.loads(msg.data))
        left = next(c for c in reader.connections if c.topic == "/left_ankle_ft")
        assert left.ext.offered_qos_profiles[0].reliability == QosReliability.BEST_EFFORT
    assert counts == {"/left_ankle_ft": 5000, "/right_ankle_ft": 2500, EVENTS_TOPIC: 3}
    assert forces == [float(i) for i in range(5000)]
    assert [e["kind"] for e in events] == ["recording_started", "command_sent", "recording_summary"]
    assert events[2]["topics"]["/left_ankle_ft"]["recorded"] == 5000
    assert events[0]["custom_data"]["ratio"] == "0.25"
    meta = (bag / "metadata.yaml").read_text()
    assert "session: s1" in meta and "attempt: '2'" in meta


def test_the_bag_states_the_messages_lost_from_the_header_stamps(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    recorder = TrialRecorder(bag, [RecordedTopic("/left_ankle_ft", WRENCH)], {"session": "s1"})
    recorder.open()
    t0 = 1_700_000_000 * 10**9
    lost = set(range(1000, 1150)) | set(range(3000, 3010))  # 150 ms and 10 ms holes at 1 kHz
    for i in range(4000):
        if i not in lost:
            recorder.put("/left_ankle_ft", time.time_ns(), wrench_bytes(0.0, t0 + i * 1_000_000))
    summary = recorder.close()
    left = summary.loss.topics["/left_ankle_ft"]
    assert (left["recorded"], left["expected"], left["missing"], left["holes"]) == (3840, 4000, 160, 2)
    assert [(h["after_s"], h["missing"]) for h in left["largest_holes"]] == [(0.999, 150), (2.999, 10)]
    assert "1 of 1" not in summary.loss.describe() and "4.0%" in summary.loss.describe()
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    stated = LossReport.from_json(meta["rosbag2_bagfile_information"]["custom_data"]["message_loss"])
    assert stated.topics["/left_ankle_ft"]["missing"] == 160


def test_pending_chunk_reaches_the_file_within_the_flush_period(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    recorder = TrialRecorder(bag, [RecordedTopic("/left_ankle_ft", WRENCH)], {}, flush_period=0.05)
    recorder.open()
    mcap = bag / "bag.mcap"
    size_before = mcap.stat().st_size
    recorder.put("/left_ankle_ft", 1, wrench_bytes(1.0, 1))
    deadline = time.monotonic() + 10
    while mcap.stat().st_size == size_before and time.monotonic() < deadline:
        time.sleep(0.01)
    assert mcap.stat().st_size > size_before
    recorder.close()


def test_refuses_an_existing_bag(tmp_path: Path) -> None:
    (tmp_path / "bag").mkdir()
    with pytest.raises(RuntimeError, match="exists already"):
        TrialRecorder(tmp_path / "bag", [], {}).open()


def chunk_compressions(mcap: Path) -> set[str]:
    from mcap.reader import make_reader

    with mcap.open("rb") as fh:
        return {c.compression for c in make_reader(fh).get_summary().chunk_indexes}


@pytest.mark.parametrize("compression", [None, "none"])
def test_chunks_are_zstd_by_default_and_read_by_rosbags_and_the_mcap_ros2_decoder(tmp_path: Path, compression):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    bag = tmp_path / "bag"
    recorder = TrialRecorder(bag, [RecordedTopic("/left_ankle_ft", WRENCH)], {"session": "s1"}, compression=compression)
    recorder.open()
    for i in range(3000):
        recorder.put("/left_ankle_ft", 10**9 + i * 10**6, wrench_bytes(0.5 * i, 10**9 + i * 10**6))
    assert recorder.close().error is None
    assert chunk_compressions(bag / "bag.mcap") == {"zstd" if compression is None else ""}
    with AnyReader([bag], default_typestore=typestore()) as reader:
        forces = [reader.deserialize(raw, c.msgtype).wrench.force.z for c, _t, raw in reader.messages()
                  if c.topic == "/left_ankle_ft"]
    with (bag / "bag.mcap").open("rb") as fh:
        decoded = [(ch.topic, msg) for _s, ch, _m, msg in
                   make_reader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages()]
    assert forces == [0.5 * i for i in range(3000)]
    assert [m.wrench.force.z for topic, m in decoded if topic == "/left_ankle_ft"] == forces
    assert json.loads(next(m.data for topic, m in decoded if topic == EVENTS_TOPIC))["kind"] == "recording_started"


def test_compression_is_turned_off_by_the_environment_and_a_bad_value_is_named(tmp_path: Path, monkeypatch):
    monkeypatch.setenv("I3SA_BAG_COMPRESSION", "none")
    recorder = TrialRecorder(tmp_path / "bag", [RecordedTopic("/left_ankle_ft", WRENCH)], {})
    recorder.open()
    recorder.put("/left_ankle_ft", 1, wrench_bytes(1.0, 1))
    recorder.close()
    assert chunk_compressions(tmp_path / "bag" / "bag.mcap") == {""}
    monkeypatch.setenv("I3SA_BAG_COMPRESSION", "lz5")
    with pytest.raises(ValueError, match=r"\$I3SA_BAG_COMPRESSION='lz5': expected one of zstd, none"):
        TrialRecorder(tmp_path / "other", [], {})
