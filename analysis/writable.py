"""Whether an output directory (`--out DIR` of analyze, report, export) can be written, said before any work.

An unwritable `--out` is one line naming the path and why (`UnwritableOutput`, exit status 2) instead of a
traceback at the end of an analysis: the first part of the path that exists must be a directory this process may
write into, and `DIR` itself, when it exists, a directory.
"""

from __future__ import annotations

import os
from pathlib import Path

from i3sa_errors import I3saError


class UnwritableOutput(I3saError):
    """`--out DIR` cannot be made or written; the message names the path and why."""


def unwritable_reason(out: Path) -> str | None:
    """Why a directory cannot be made or written at `out`, else None."""
    out = Path(out).expanduser().absolute()
    if out.exists():
        if not out.is_dir():
            return f"{out} exists and is not a directory"
        return None if os.access(out, os.W_OK | os.X_OK) else f"{out} is not writable"
    existing = next(p for p in out.parents if p.exists())  # the root exists
    if not existing.is_dir():
        return f"{out}: {existing} is not a directory"
    return None if os.access(existing, os.W_OK | os.X_OK) else f"{out}: {existing} is not writable"


def require_writable(out: Path) -> None:
    """Raise `UnwritableOutput` when `out` cannot receive the files (`unwritable_reason`)."""
    reason = unwritable_reason(out)
    if reason:
        raise UnwritableOutput(f"--out {reason}")


def is_write_into(out: Path, exc: OSError) -> bool:
    """Whether `exc` is about `out`, something in it, or a sibling named after it (an export's staging folder)."""
    if not exc.filename:
        return False
    path, out = Path(exc.filename).absolute(), Path(out).expanduser().absolute()
    return (path == out or out in path.parents or path == out.parent
            or (path.parent == out.parent and path.name.startswith(f".{out.name}."))
            or any(p.parent == out.parent and p.name.startswith(f".{out.name}.") for p in path.parents))


def write_failed(out: Path, exc: OSError) -> UnwritableOutput | None:
    """The one-line error of a write into `out` that failed all the same (disk full, a race), else None."""
    if not is_write_into(out, exc):
        return None
    return UnwritableOutput(f"--out {out}: cannot write {exc.filename}: {exc.strerror or exc}")
