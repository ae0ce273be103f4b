"""A one-line progress bar on stderr for long commands (`analyze`, `export`, `report`), drawn only on a terminal."""

from __future__ import annotations

import sys
from typing import TextIO


class Progress:
    """`progress(done, total)` redraws `label [####....] done/total` in place; nothing when the stream is no tty."""

    def __init__(self, stream: TextIO | None = None, label: str = "analysing") -> None:
        self.stream = stream or sys.stderr
        self.label = label
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(width * done / max(total, 1))
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done == total:
            self.stream.write("\n")
        self.stream.flush()
