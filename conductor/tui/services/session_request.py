"""What the start screen hands to the app: a new session's details, or the id of a session to resume."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class SessionRequest:
    """A new session on `robot_path` by `operator`, or (with `resume_id`) the continuation of a stored one."""

    robot_path: Path | None
    operator: str
    controller_name: str = ""
    controller_version: str = ""
    notes: str = ""
    resume_id: str | None = None

    def problem(self) -> str | None:
        """Why the request cannot start a session, or None."""
        if self.resume_id:
            return None
        if self.robot_path is None:
            return "choose a robot config first"
        if not self.operator.strip():
            return "enter the operator's name"
        return None
