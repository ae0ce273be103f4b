"""A minimal MCAP record scanner: the raw messages of selected topics, ~5x faster than a generic reader.

The bag reader opens every recording through rosbags (metadata, connections, types, custom data) and then, for
MCAP storage, takes the message bytes from this scanner: it walks the data section once, decompresses chunks
(none, zstd or lz4) and slices out the Message records of the wanted channels, skipping the rest by their
channel id. File layout per the MCAP specification (mcap.dev/spec): magic, records `opcode u8, length u64`,
chunks `start u64, end u64, size u64, crc u32, compression str, records (u64 length)`, DataEnd, summary, magic.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from pathlib import Path

MAGIC = b"\x89MCAP0\r\n"
OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_DATA_END = 0x04, 0x05, 0x06, 0x0F
_RECORD = struct.Struct("<BQ")
_MESSAGE = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHANNEL = struct.Struct("<HHI")  # id, schema id, topic length
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_CHUNK = struct.Struct("<QQQI")


class McapError(ValueError):
    """An MCAP file that cannot be scanned (bad magic, truncated, unknown compression)."""


def _decompress(kind: str, payload: bytes, size: int) -> bytes:
    if kind == "":
        return payload
    if kind == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(payload, max_output_size=size)
    if kind == "lz4":
        import lz4.frame

        data: bytes = lz4.frame.decompress(payload)
        return data
    raise McapError(f"unsupported chunk compression '{kind}'")


def _scan(buf: bytes, start: int, stop: int, topics: set[str], channels: dict[int, str],
          out: dict[str, tuple[list[int], list[bytes]]]) -> None:
    """Walk records in buf[start:stop], registering channels and collecting wanted messages."""
    pos = start
    record, message, channel, u32 = _RECORD.unpack_from, _MESSAGE.unpack_from, _CHANNEL.unpack_from, _U32.unpack_from
    while pos + 9 <= stop:
        op, length = record(buf, pos)
        body = pos + 9
        end = body + length
        if end > stop:
            raise McapError("record runs past the end of the data (truncated file?)")
        if op == OP_MESSAGE:
            cid, _, log_time, _ = message(buf, body)
            topic = channels.get(cid)
            if topic is not None:
                times, datas = out[topic]
                times.append(log_time)
                datas.append(buf[body + 22: end])
        elif op == OP_CHANNEL:
            cid, _, tlen = channel(buf, body)
            topic = buf[body + 8: body + 8 + tlen].decode()
            if topic in topics:
                channels[cid] = topic
        elif op == OP_CHUNK:
            _, _, size, _ = _CHUNK.unpack_from(buf, body)
            clen = u32(buf, body + 28)[0]
            kind = buf[body + 32: body + 32 + clen].decode()
            rlen = _U64.unpack_from(buf, body + 32 + clen)[0]
            rstart = body + 40 + clen
            records = _decompress(kind, buf[rstart: rstart + rlen], size)
            _scan(records, 0, len(records), topics, channels, out)
        elif op == OP_DATA_END:
            return
        pos = end


def read_messages(paths: Iterable[Path], topics: Iterable[str]) -> dict[str, tuple[list[int], list[bytes]]]:
    """{topic: (log times ns, raw CDR messages)} of the wanted topics over the MCAP files, in log-time order."""
    wanted = set(topics)
    out: dict[str, tuple[list[int], list[bytes]]] = {t: ([], []) for t in wanted}
    for path in paths:
        buf = Path(path).read_bytes()
        if len(buf) < 16 or buf[:8] != MAGIC:
            raise McapError(f"{path}: not an MCAP file (bad magic)")
        if buf[-8:] != MAGIC:
            raise McapError(f"{path}: file end magic is invalid (truncated file?)")
        _scan(buf, 8, len(buf) - 8, wanted, {}, out)
    for topic, (times, datas) in out.items():
        if times != sorted(times):  # chunks out of log-time order: restore it (stable)
            order = sorted(range(len(times)), key=times.__getitem__)
            out[topic] = ([times[i] for i in order], [datas[i] for i in order])
    return out
