"""Python `logging` for the command line: warnings and faults timestamped on stderr, `-v`/`-q` set the level.

Command results (tables, JSON, the per-trial lines of a headless run) are printed on stdout; everything a user
should notice on the side (faults, stop commands, retries) is logged under the `i3sa` logger. The operator UI
logs to a file instead (`to_file`: `<data dir>/logs/run.log`), with the session's events from INFO up.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

from conductor.text_safety import terminal_safe

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"
DATE_FORMAT = "%Y-%m-%d %H:%M:%S"


class SafeFormatter(logging.Formatter):
    """The house format, with control characters of logged text (a robot's message, a topic name) escaped."""

    def format(self, record: logging.LogRecord) -> str:
        return terminal_safe(super().format(record), newlines=True)


def level_for(verbosity: int) -> int:
    """0 -> WARNING, 1 (-v) -> INFO, 2+ (-vv) -> DEBUG, -1 (-q) -> ERROR."""
    if verbosity < 0:
        return logging.ERROR
    return (logging.WARNING, logging.INFO, logging.DEBUG)[min(verbosity, 2)]


def configure(verbosity: int = 0, stream=None) -> logging.Handler:
    """Send log records at the chosen level to stderr (or `stream`), replacing the handler set here before."""
    handler = logging.StreamHandler(stream or sys.stderr)
    handler.setFormatter(SafeFormatter(FORMAT, DATE_FORMAT))
    _install(handler, level_for(verbosity), logging.NOTSET)
    return handler


def to_file(path: Path) -> logging.Handler:
    """Log to `path` instead of stderr (for the full-screen UI, which owns the terminal).

    The file is the session's record: i3sa's own loggers write to it from INFO up (trials, outcomes, resets,
    overrides; DEBUG too after `-vv`), the libraries' at the level chosen on the command line.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(path, encoding="utf-8")
    handler.setFormatter(SafeFormatter(FORMAT, DATE_FORMAT))
    level = logging.getLogger().level
    _install(handler, level, min(level, logging.INFO))
    return handler


def _install(handler: logging.Handler, level: int, i3sa_level: int) -> None:
    """Put `handler` on the root logger in place of the one installed here before (others, e.g. pytest's, stay);
    `i3sa_level` is the level of the `i3sa` loggers (NOTSET: the root's)."""
    root = logging.getLogger()
    for old in [h for h in root.handlers if getattr(h, "_i3sa", False)]:
        root.removeHandler(old)
        old.close()
    handler._i3sa = True  # type: ignore[attr-defined]
    root.addHandler(handler)
    root.setLevel(level)
    logging.getLogger("i3sa").setLevel(i3sa_level)
