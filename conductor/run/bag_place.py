"""Whether a recording bag is still where it was opened, and keeping what it holds when it is not.

A bag's MCAP file is written through an open descriptor, so deleting its directory (or the file) does not make a
write fail: the recording would go on into a file nobody can open, and the trial be stored as a success pointing
at a path that no longer exists. `place_problem` says, each time the writer flushes, whether the directory is
gone, replaced, its file deleted, or the directory unwritable (read-only: its metadata.yaml could not be written
at close). `rescue_target` and `copy_open_file` keep what was recorded: the deleted file is still readable through
`/proc/self/fd` while the writer holds it open (Linux).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

VANISHED = "vanished"
UNWRITABLE = "unwritable"


@dataclass(frozen=True)
class BagPlace:
    """A bag directory as it was when the bag was opened (its path and inode)."""

    path: Path
    device: int
    inode: int


@dataclass(frozen=True)
class PlaceProblem:
    """Why the bag can no longer be written where it was opened: `vanished` (directory or file gone, or the
    directory replaced) or `unwritable`; `cause` in the operator's words, naming the path."""

    kind: str
    cause: str


def place_of(path: Path) -> BagPlace:
    """The place of the bag directory `path` now."""
    st = os.stat(path)
    return BagPlace(Path(path), st.st_dev, st.st_ino)


def place_problem(place: BagPlace, fd: int | None = None) -> PlaceProblem | None:
    """What happened to the bag's place since it was opened (`fd`: its open MCAP file), None while it is fine."""
    path = place.path
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return PlaceProblem(VANISHED, f"the bag directory {path} vanished while recording (deleted or moved)")
    except OSError as exc:
        return PlaceProblem(VANISHED, f"the bag directory {path} cannot be reached ({exc.strerror})")
    if (st.st_dev, st.st_ino) != (place.device, place.inode):
        return PlaceProblem(VANISHED, f"the bag directory {path} was replaced by another while recording")
    if fd is not None and os.fstat(fd).st_nlink == 0:
        return PlaceProblem(VANISHED, f"the bag's MCAP file in {path} was deleted while recording")
    try:
        read_only = bool(os.statvfs(path).f_flag & os.ST_RDONLY) or not os.access(path, os.W_OK)
    except FileNotFoundError:
        return PlaceProblem(VANISHED, f"the bag directory {path} vanished while recording (deleted or moved)")
    if read_only:
        return PlaceProblem(UNWRITABLE, f"the bag directory {path} became unwritable (read-only) while recording")
    return None


def rescue_target(place: BagPlace) -> Path:
    """Where a vanished bag is kept: its own path made again (or still there, its file deleted), else beside it
    (`<path>.rescued`) when another directory has taken the path."""
    path = place.path
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return path
    if (st.st_dev, st.st_ino) == (place.device, place.inode) or not any(path.iterdir()):
        return path
    return path.with_name(path.name + ".rescued")


def open_for_reading(fd: int):
    """A reading handle on the file open as `fd` in this process, deleted or not (Linux `/proc/self/fd`)."""
    return open(f"/proc/self/fd/{fd}", "rb")  # noqa: SIM115 - the caller closes it


def copy_open_file(reader, dest: Path) -> None:
    """Write everything `reader` holds (from its start) to `dest`, durably (a temporary name, fsync, rename)."""
    reader.seek(0)
    tmp = dest.with_name(dest.name + ".tmp")
    with tmp.open("wb") as out:
        shutil.copyfileobj(reader, out, 1 << 20)
        out.flush()
        os.fsync(out.fileno())
    tmp.replace(dest)
