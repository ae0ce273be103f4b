"""Notifications held while a dialog is up, so that no toast ever covers a decision; toasted when it closes."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class HeldNote:
    """One notification waiting for the dialog above it to close."""

    message: str
    title: str
    severity: str
    timeout: float
    markup: bool

    @property
    def line(self) -> str:
        """The note in one line, as a dialog lists it."""
        return f"{self.title}: {self.message}" if self.title else self.message


class HeldNotes:
    """The waiting notifications, oldest first."""

    def __init__(self) -> None:
        self._notes: list[HeldNote] = []

    def __len__(self) -> int:
        return len(self._notes)

    def hold(self, note: HeldNote) -> None:
        """Keep a notification for later (an identical one already waiting is not repeated)."""
        if note not in self._notes:
            self._notes.append(note)

    def hold_before(self, notes: list[HeldNote]) -> None:
        """Keep notifications raised before every waiting one (the toasts showing when a dialog opened)."""
        self._notes = [n for n in notes if n not in self._notes] + self._notes

    def latest(self) -> HeldNote | None:
        """The newest waiting notification."""
        return self._notes[-1] if self._notes else None

    def drain(self) -> list[HeldNote]:
        """Every waiting notification, oldest first; none wait afterwards."""
        out, self._notes = self._notes, []
        return out
