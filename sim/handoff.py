"""Handing a planned trial between the sim and its planning worker without pushing it through the pipe.

A trial is ~12 MB of numpy arrays. Sent as one pickle through the worker's pipe, the receiving sim thread reads
it in 64 kB chunks, taking the GIL back after each, and copies it whole under the GIL: the streaming thread and
the command services wait meanwhile (their pauses were this handoff). Here the pickle (protocol 5) carries only
the small objects; the arrays' bytes go, with one write per array, into an anonymous memory file whose
descriptor travels over the pipe's socket, and the receiver maps that file: its arrays are views of the
mapping (copy on write), made without copying. Nothing is left on disk, whatever process dies.
"""

from __future__ import annotations

import mmap
import os
import pickle
import tempfile
from multiprocessing import reduction
from multiprocessing.connection import Connection
from typing import Any


def _memory_file() -> int:
    """A descriptor of an anonymous file in memory (a memfd; an unlinked temporary file where there is none)."""
    if hasattr(os, "memfd_create"):
        return os.memfd_create("i3sa-sim-handoff", os.MFD_CLOEXEC)
    with tempfile.TemporaryFile() as f:
        return os.dup(f.fileno())


def send(conn: Connection, obj: Any) -> None:
    """Send `obj` on `conn`: its pickle in a message, its large contiguous buffers in a memory file alongside."""
    buffers: list[pickle.PickleBuffer] = []
    header = pickle.dumps(obj, protocol=5, buffer_callback=buffers.append)
    fd = _memory_file()
    try:
        spans = []
        with os.fdopen(fd, "wb", buffering=0, closefd=False) as f:
            offset = 0
            for buf in buffers:
                raw = buf.raw()
                done = 0
                while done < raw.nbytes:
                    done += f.write(raw[done:])
                spans.append((offset, raw.nbytes))
                offset += raw.nbytes
        conn.send((header, spans))
        reduction.send_handle(conn, fd, os.getpid())
    finally:
        os.close(fd)


def recv(conn: Connection) -> Any:
    """Receive what `send` sent: the object, its arrays views of the mapped memory file."""
    header, spans = conn.recv()
    fd = reduction.recv_handle(conn)
    try:
        size = spans[-1][0] + spans[-1][1] if spans else 0
        mapped = memoryview(mmap.mmap(fd, size, flags=mmap.MAP_PRIVATE)) if size else memoryview(b"")
    finally:
        os.close(fd)
    return pickle.loads(header, buffers=[mapped[offset:offset + n] for offset, n in spans])
