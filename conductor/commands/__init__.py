"""One module per `i3sa` subcommand; each exposes `add_parser(subparsers)` that sets `func` on its parser."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from analysis.writable import write_failed
from i3sa_errors import I3saError

SESSION_HELP = "session id, unique prefix (dashes optional), or `latest` (the newest session with trials)"


@contextmanager
def written_into(out: Path) -> Iterator[None]:
    """A failed write into `--out` (disk full, a race after the check) raised as one line (`UnwritableOutput`)."""
    try:
        yield
    except OSError as exc:
        failed = None if isinstance(exc, I3saError) else write_failed(out, exc)
        if failed is None:
            raise
        raise failed from exc


def out_dir(text: str) -> Path:
    """`--out DIR` of `export` and `report`: a directory path; an empty one (it would mean the current directory)
    is refused (whether the path can be written is `analysis.writable.require_writable`'s)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a directory, got an empty path")
    return Path(text).expanduser()
