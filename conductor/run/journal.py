"""The session's journal: every record the runner makes goes through here, with its trial id and time.

Where a record goes depends on what it is: `record` (a trial's or the session's event) into the database, into
the recording trial's bag on `/i3sa/events` and onto the graph's `/i3sa/events`; `keep` into the database only
(the session's own bookkeeping: opened, resumed, the reset, the recording's account); `announce` into the
database and onto the graph (the pre-flight override, said before any trial records); and the trial and session
rows. Event kinds are `i3sa_records.event_kinds.EventKind`, trial states `i3sa_records.states.TrialState`.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping

from db.models import Session, Trial
from db.store import Store
from i3sa_records.event_kinds import EventKind
from i3sa_records.states import SessionState, TrialState


def _json(body: Mapping[str, object]) -> str:
    return json.dumps(body, sort_keys=True, default=str)


class Journal:
    """The one writer of a session's records (module docstring); `attach` names the bag of the recording trial."""

    def __init__(self, store: Store, session_id: str | None = None, link=None) -> None:
        self.store = store
        self.session_id = session_id
        self.link = link  # set once the runner has its link; needed only by `record` and `announce`
        self._bag: tuple[int, object] | None = None  # (trial id, its TrialRecorder) while a trial records

    def attach(self, trial_id: int, recorder) -> None:
        """From now on, `record` of trial `trial_id` also goes into its bag."""
        self._bag = (trial_id, recorder)

    def detach(self) -> None:
        """The recording trial's bag is closing: no more records go into it."""
        self._bag = None

    def record(self, kind: EventKind | str, trial_id: int | None, payload: Mapping[str, object]) -> None:
        """An event of trial `trial_id`: into the database, into its bag while it records, onto /i3sa/events.

        `kind` must be an `EventKind` (a plain string is taken only if it is one's value)."""
        kind = EventKind(kind)
        body = {"kind": kind.value, "session": self.session_id, "trial_id": trial_id, "wall_time": time.time(),
                **payload}
        self.store.add_event(self.session_id, kind.value, dict(payload), trial_id=trial_id)
        recording = self._bag is not None and self._bag[0] == trial_id
        text = self._bag[1].annotate(body) if recording else None
        try:
            self.link.publish_event(text or _json(body))
        except Exception:  # noqa: BLE001 - a publishing hiccup must not break the trial
            pass

    def keep(self, kind: EventKind, payload: Mapping[str, object], trial_id: int | None = None) -> None:
        """An event into the database only."""
        self.store.add_event(self.session_id, kind.value, dict(payload), trial_id=trial_id)

    def announce(self, kind: EventKind, payload: Mapping[str, object]) -> None:
        """A session event (no trial) into the database and onto /i3sa/events."""
        self.store.add_event(self.session_id, kind.value, dict(payload))
        self.link.publish_event(json.dumps({"kind": kind.value, "session": self.session_id, **payload}))

    def new_trial(self, **fields) -> Trial:
        """The next trial's row (state `ready`)."""
        return self.store.create_trial(self.session_id, **fields)

    def trial(self, trial_id: int, state: TrialState, **fields) -> None:
        """A trial row moves to `state` (with the fields that change with it), committed at once."""
        self.store.update_trial(trial_id, state=state.value, **fields)

    def amend_trial(self, trial_id: int, **fields) -> None:
        """A trial row's fields change without a change of state (its notes, where its bag is), committed at once."""
        self.store.update_trial(trial_id, **fields)

    def trial_row(self, trial_id: int) -> Trial | None:
        """A trial's row as stored now (None if there is none)."""
        return self.store.get_trial(trial_id)

    def session(self, state: SessionState, **fields) -> None:
        """The session row moves to `state`, committed at once."""
        self.store.update_session(self.session_id, state=state.value, **fields)

    def open_session(self, robot_id: int, operator: str, **fields) -> Session:
        """A new session row; the journal writes for it from now on."""
        session = self.store.create_session(robot_id, operator, **fields)
        self.session_id = session.id
        return session
