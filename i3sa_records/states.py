"""The states a stored trial and session can be in, as stored (the command line offers them as choices)."""

from __future__ import annotations

from i3sa_records.words import Word


class TrialState(Word):
    """A trial row's state: set up, being recorded, ended (awaiting its outcome), outcome entered, robot reset."""

    READY = "ready"
    RECORDING = "recording"
    ENDED = "ended"
    OUTCOME = "outcome"
    RESET = "reset"


class SessionState(Word):
    """A session row's state: running, or its protocol concluded."""

    ACTIVE = "active"
    CONCLUDED = "concluded"
