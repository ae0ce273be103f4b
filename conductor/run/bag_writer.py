"""A rosbags rosbag2 writer whose MCAP storage can flush its open chunk, so a crash loses at most that much.

rosbags' `McapWriter` closes a chunk only once it holds 1 MiB and has no option for a smaller chunk; at sensor
rates of a few hundred kB/s that would be seconds of data in memory. `FlushingMcapWriter.flush_chunk()` closes
the pending chunk (when it holds messages), flushes the file and fsyncs it; the recorder calls it periodically.
Everything else (summary, footer, metadata.yaml on close) is rosbags' own code, so the bags are standard.
Chunks are zstd-compressed by default (MCAP storage compression, `CompressionMode.STORAGE`): any MCAP reader
decompresses them, and `metadata.yaml` stays that of an uncompressed rosbag2 bag. `I3SA_BAG_COMPRESSION=none`
(or `i3sa run --bag-compression none`) writes plain chunks.
"""

from __future__ import annotations

import os
import struct
import zlib
from functools import lru_cache

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

FOREVER_NS = 2**63 - 1
COMPRESSION_ENV = "I3SA_BAG_COMPRESSION"
COMPRESSIONS = ("zstd", "none")


def default_compression() -> str:
    """The chunk compression of new bags: `$I3SA_BAG_COMPRESSION` (`zstd` or `none`), default `zstd`."""
    value = os.environ.get(COMPRESSION_ENV, "zstd").strip().lower() or "zstd"
    if value not in COMPRESSIONS:
        raise ValueError(f"${COMPRESSION_ENV}={value!r}: expected one of {', '.join(COMPRESSIONS)}")
    return value

CHUNK_CRC_OFFSET = 1 + 8 + 8 + 8 + 8  # opcode, record length, message start/end time, uncompressed size


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """The ROS 2 Jazzy type store (message definitions, hashes, CDR (de)serialisation)."""
    return get_typestore(Stores.ROS2_JAZZY)


class FlushingMcapWriter(McapWriter):
    """rosbags' MCAP storage plus `flush_chunk()`; the 1 MiB size cap of a chunk stays as an upper bound.

    Every chunk also gets its CRC-32 (rosbags writes 0, "not computed"), so that a reader or the crash recovery
    can tell a damaged chunk from a good one.
    """

    def close_chunk(self) -> None:
        """rosbags' `close_chunk`, then the chunk record's uncompressed CRC-32 written in place."""
        data = self.chunk.bio.getvalue()
        start = self.bio.tell()
        super().close_chunk()
        end = self.bio.tell()
        self.bio.seek(start + CHUNK_CRC_OFFSET)
        self.bio.write(struct.pack("<I", zlib.crc32(data)))
        self.bio.seek(end)

    def flush_chunk(self, *, sync: bool = True) -> bool:
        """Write the pending chunk (if it holds any message) to disk; True when one was written."""
        if not self.chunk.msgs:
            return False
        self.close_chunk()
        self.bio.flush()
        if sync:
            os.fsync(self.bio.fileno())
        return True


class FlushingWriter(Writer):
    """A rosbags `Writer` for MCAP bags whose storage is a `FlushingMcapWriter`."""

    STORAGE_PLUGINS = {StoragePlugin.MCAP: FlushingMcapWriter}  # type: ignore[dict-item]

    def __init__(self, path, compression: str | None = None) -> None:
        super().__init__(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
        if (compression or default_compression()) == "zstd":
            self.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)

    def flush_chunk(self, *, sync: bool = True) -> bool:
        """Put every message written so far on disk (see `FlushingMcapWriter.flush_chunk`)."""
        if self.storage is None:
            return False
        return self.storage.flush_chunk(sync=sync)


def _duration(ns: int) -> QosTime:
    if ns >= FOREVER_NS or ns < 0:
        return QosTime(0x7FFFFFFF, 0xFFFFFFFF)
    return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)


def rosbags_qos(history: str, depth: int, reliability: str, durability: str, deadline_ns: int,
                lifespan_ns: int, liveliness: str, liveliness_lease_ns: int,
                avoid_ros_namespace_conventions: bool) -> Qos:
    """A rosbags `Qos` from plain QoS values (rclpy enum names, durations in ns; 'forever' is the max)."""

    def member(enum, name: str):
        return enum[name] if name in enum.__members__ else enum.UNKNOWN

    return Qos(
        member(QosHistory, history), depth, member(QosReliability, reliability),
        member(QosDurability, durability), _duration(deadline_ns), _duration(lifespan_ns),
        member(QosLiveliness, liveliness), _duration(liveliness_lease_ns), avoid_ros_namespace_conventions,
    )
