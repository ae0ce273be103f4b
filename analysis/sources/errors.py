"""`SourceError`: a recording that cannot be read, with the file (or topic) and what is wrong with it."""

from __future__ import annotations

from pathlib import Path

from i3sa_errors import I3saError


class SourceError(ValueError, I3saError):
    """Raised by every reader for unreadable input; the message names the file/topic and the problem."""

    def __init__(self, where: str | Path, problem: str) -> None:
        self.where = str(where)
        self.problem = problem
        super().__init__(f"{self.where}: {problem}")
