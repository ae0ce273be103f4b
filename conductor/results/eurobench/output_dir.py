"""An export's output directory is written whole or not at all: built in a temporary sibling, renamed into place.

`whole_directory(out)` yields the temporary directory (`.<name>.<random>.partial` beside `out`, so the rename
stays on one file system); when the block ends without error it becomes `out`, and when it raises, or the user
interrupts it, the temporary directory is removed: a failed export leaves no partial dataset behind. `out` may be
missing, an empty directory, or a previous export (it holds `index.yaml`), which is replaced only once the new one
is complete; anything else is refused before any work (`check_output`), so no other directory is ever replaced.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

MARKER = "index.yaml"  # what every i3sa export holds, written last


def check_output(out: Path) -> str | None:
    """Why `out` cannot receive an export (a file, a directory that is not empty and not an export), else None."""
    if not out.exists():
        return None
    if not out.is_dir():
        return f"{out} exists and is not a directory"
    if any(out.iterdir()) and not (out / MARKER).is_file():
        return f"{out} is not empty and not an i3sa export (no {MARKER}): give a new or empty directory"
    return None


@contextmanager
def whole_directory(out: Path) -> Iterator[Path]:
    """A temporary sibling of `out` to write into; renamed to `out` at the end of the block (module docstring)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.parent))
    partial.chmod(0o777 & ~_umask())  # as a plain mkdir would make it, not mkdtemp's 0700
    try:
        yield partial
        _put_in_place(partial, out)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _put_in_place(partial: Path, out: Path) -> None:
    """Rename `partial` to `out`; a previous export there is moved aside first and removed after."""
    if not out.exists() or not any(out.iterdir()):
        os.replace(partial, out)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
    os.replace(out, old / out.name)
    try:
        os.replace(partial, out)
    except OSError:
        os.replace(old / out.name, out)  # the previous export back where it was
        shutil.rmtree(old, ignore_errors=True)
        raise
    shutil.rmtree(old, ignore_errors=True)
