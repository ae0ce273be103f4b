"""The MCAP record scanner returns exactly what rosbags reads, with and without chunk compression."""

import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from analysis.sources.bag import read_bag
from analysis.sources.mcap_records import McapError, read_messages
from testkit import synthetic_trial as st

TOPICS = ("/joint_states", "/left_ankle_ft", "/base_imu", "/odom")


def rosbags_messages(path):
    out = {}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, t, data in reader.messages([c for c in reader.connections if c.topic in TOPICS]):
            times, datas = out.setdefault(conn.topic, ([], []))
            times.append(t)
            datas.append(bytes(data))
    return out


@pytest.mark.parametrize("compress", [False, True])
def test_same_messages_as_rosbags(tmp_path, compress):
    st.write_bag(tmp_path / "bag", duration=2.0, extras=True, compress=compress)
    files = sorted((tmp_path / "bag").glob("*.mcap"))
    assert read_messages(files, TOPICS) == rosbags_messages(tmp_path / "bag")


def test_compressed_bags_read_the_same(tmp_path):
    st.write_bag(tmp_path / "plain", duration=2.0)
    st.write_bag(tmp_path / "zstd", duration=2.0, compress=True)
    st.write_bag(tmp_path / "sqlite", duration=2.0, storage="sqlite3", compress=True)
    a, b, c = (read_bag(tmp_path / name) for name in ("plain", "zstd", "sqlite"))
    assert (a.left.torque == b.left.torque).all() and (a.q[:, 7:] == c.q[:, 7:]).all()


def test_bad_files(tmp_path):
    st.write_bag(tmp_path / "bag", duration=1.0)
    mcap = next((tmp_path / "bag").glob("*.mcap"))
    data = mcap.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[:-100])
    with pytest.raises(McapError, match="truncated"):
        read_messages([tmp_path / "cut.mcap"], TOPICS)
    (tmp_path / "junk.mcap").write_bytes(b"x" * 64)
    with pytest.raises(McapError, match="bad magic"):
        read_messages([tmp_path / "junk.mcap"], TOPICS)
