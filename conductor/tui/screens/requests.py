"""What a screen asks the app to do, as Textual messages: a screen posts one, it bubbles to the app, and the
app's `on_<name>` handler (`on_begin_session`, `on_open_results`, ...) does it.

A request and a key pressed after it pass the screen's message queue in order, so the app has answered the
request before it runs the next key's action, as it did when the screens called the app directly.
"""

from __future__ import annotations

from textual.message import Message

from conductor.tui.services.session_request import SessionRequest


class BeginSession(Message):
    """Open (or resume) the session the start screen describes, then show its pre-flight."""

    def __init__(self, request: SessionRequest) -> None:
        super().__init__()
        self.request = request


class OpenResults(Message):
    """Push the results browser over the current screen."""


class NewSession(Message):
    """Close the session and go back to the start screen."""


class PreflightPassed(Message):
    """Go on to the trials; `override` lists what was wrong when the operator overrode (None: it passed)."""

    def __init__(self, override: list[str] | None) -> None:
        super().__init__()
        self.override = override


class AbandonSetup(Message):
    """Back from the pre-flight to the start screen (the session stays resumable)."""


class StartTrial(Message):
    """Start recording and send the walking command (the checklist is ticked)."""


class AddNote(Message):
    """Ask the operator for a note on the session and the current trial."""
