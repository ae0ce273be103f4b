"""The one reader of recorded events: a database `events` row, or a message of a bag's `/i3sa/events` (the same
JSON object the runner published on the graph), as one `StoredEvent`.

Stored payloads are JSON objects; one that is not (an edited or damaged record) is still returned, marked
unreadable, with what it held under `text` (not JSON) or `value` (JSON but not an object), so that a reader who
lists events shows it and a reader who draws conclusions from them (`readable_events`) passes it over.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from datetime import datetime
from typing import Protocol

from i3sa_records.event_kinds import EventKind


class EventRow(Protocol):
    """What a stored event row offers (`db.models.Event`; this package imports no database)."""

    @property
    def kind(self) -> str: ...

    @property
    def payload(self) -> str | None: ...

    @property
    def trial_id(self) -> int | None: ...

    @property
    def at(self) -> datetime | None: ...


@dataclass(frozen=True)
class StoredEvent:
    """One recorded event: its kind, its payload, its trial (None between trials) and when it was stored."""

    kind: str
    payload: Mapping[str, object] = field(default_factory=dict)
    trial_id: int | None = None
    at: datetime | None = None
    readable: bool = True

    def is_(self, kind: EventKind) -> bool:
        """Whether this event is of `kind`."""
        return self.kind == kind.value

    def text(self, key: str) -> str:
        """A payload field as text ("" when absent or empty)."""
        return str(self.payload.get(key) or "")


def decoded(text: str | None) -> tuple[dict, bool]:
    """(the JSON object `text` holds, True); or (`{"text": text}` / `{"value": value}`, False) when it holds none."""
    try:
        value = json.loads(text or "{}")
    except (TypeError, ValueError):
        return {"text": text}, False
    return (value, True) if isinstance(value, dict) else ({"value": value}, False)


def from_row(row: EventRow) -> StoredEvent:
    """A database event row as a `StoredEvent` (its kind and trial from the row's own columns)."""
    payload, readable = decoded(row.payload)
    return StoredEvent(row.kind, payload, row.trial_id, row.at, readable)


def from_message(text: str) -> StoredEvent:
    """An `/i3sa/events` message as a `StoredEvent`: the whole JSON object is its payload (its `kind` included)."""
    payload, readable = decoded(text)
    trial = payload.get("trial_id") if readable else None
    return StoredEvent(str(payload.get("kind") or "") if readable else "", payload,
                       trial if isinstance(trial, int) and not isinstance(trial, bool) else None, None, readable)


def stored_events(rows: Iterable[EventRow]) -> list[StoredEvent]:
    """Every row as a `StoredEvent`, in the given order (the unreadable ones marked)."""
    return [from_row(row) for row in rows]


def readable_events(rows: Iterable[EventRow]) -> list[StoredEvent]:
    """The rows whose payload is a JSON object, as `StoredEvent`s, in order."""
    return [e for e in stored_events(rows) if e.readable]


def message_events(texts: Iterable[str]) -> list[StoredEvent]:
    """The `/i3sa/events` messages that hold a JSON object, as `StoredEvent`s, in order."""
    return [e for e in map(from_message, texts) if e.readable]
