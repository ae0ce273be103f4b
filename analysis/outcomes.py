"""Trial outcomes: what a recording states, what its data show, and the outcome the analysis goes by.

Stated outcomes are the protocol's: `success`, `fall`, `invalid`, `interrupted`, `aborted`. A recording that
states none gets a *detected* one: `fall` when the fall detector fires (`analysis.fall_detection`), `success`
when it ends at rest on both feet after complete gait cycles (and all commanded steps, where the recording says
how many), otherwise `unknown`. Only `success` trials are pooled into a level; `unknown` is never a success.

Where the stated outcome comes from [DECISION], the first found wins:
1. the user (`i3sa analyze --outcome PATH=...`) or, for a stored session, the database: the operator's word;
2. the bag's final `outcome` event on `/i3sa/events`: it is inside the message data, so it survives tools
   that drop the bag's metadata (a conversion to ROS 1);
3. the bag's custom data (`outcome`, written when the bag closes); metadata.yaml is plain text and easily
   edited, so where it disagrees with the event the event wins and the result carries a warning;
4. for a CSV folder exported by i3sa, its run's `outcome` in the export's `index.yaml`.
The detector runs on every recording: where it contradicts a stated outcome about a fall (a stated fall it
does not see, or a fall it sees in a trial stated otherwise), the result carries a warning; it never overrides.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum
from typing import Any

from i3sa_records.event_kinds import EventKind
from i3sa_records.events import message_events


class Outcome(str, Enum):
    """How a trial ended, as stated (by the operator, the runner or a recovery)."""

    SUCCESS = "success"
    FALL = "fall"
    INVALID = "invalid"
    INTERRUPTED = "interrupted"
    ABORTED = "aborted"

    @property
    def counts(self) -> bool:
        """Whether the trial uses up one of the level's attempts."""
        return self in (Outcome.SUCCESS, Outcome.FALL)


SUCCESS = Outcome.SUCCESS.value
FALL = Outcome.FALL.value
INVALID = Outcome.INVALID.value
INTERRUPTED = Outcome.INTERRUPTED.value
ABORTED = Outcome.ABORTED.value
UNKNOWN = "unknown"
STATED = tuple(o.value for o in Outcome)
EVENTS_TOPIC = "/i3sa/events"
OUTCOME_EVENT = EventKind.OUTCOME.value

SOURCE_USER = "user"
SOURCE_DATABASE = "database"
SOURCE_EVENTS = "events"
SOURCE_CUSTOM_DATA = "custom_data"
SOURCE_INDEX = "index"
SOURCE_DETECTED = "detected"


@dataclass(frozen=True)
class StatedOutcome:
    """An outcome someone stated: which, where it was found, the invalid reason, notes, the stated tipping time."""

    outcome: str
    source: str
    reason: str = ""
    notes: str = ""
    tipping_time: float | None = None


@dataclass(frozen=True)
class DetectedOutcome:
    """The outcome the data show (`fall`, `success`, `unknown`) and why."""

    outcome: str
    why: str


@dataclass(frozen=True)
class TrialOutcome:
    """The outcome the analysis goes by, its source (`detected` when nobody stated one), and the detector's view."""

    outcome: str
    source: str
    detected: str
    reason: str = ""
    notes: str = ""
    warnings: tuple[str, ...] = ()

    @property
    def is_detected(self) -> bool:
        """Whether the outcome was detected from the data rather than stated."""
        return self.source == SOURCE_DETECTED

    @property
    def pooled(self) -> bool:
        """Whether the trial's cycles go into its level's statistics (successes only)."""
        return self.outcome == SUCCESS


def _float(value: Any) -> float | None:  # any field value: what float() refuses is None
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None


def outcome_record(outcome: str, detected: str | None, reason: str, notes: str,
                   tipping_time: float | None) -> dict[str, object]:
    """The fields a recording carries about its outcome (the final event's payload and the bag's custom data)."""
    return {"outcome": outcome, "detected_outcome": detected or "",
            "invalid_reason": reason if outcome == INVALID else "", "reason": reason, "notes": notes,
            "tipping_time": tipping_time}


def custom_data_of(record: Mapping[str, object]) -> dict[str, str]:
    """`outcome_record` as bag custom data (strings; an unknown tipping time is empty)."""
    return {key: "" if value is None else str(value) for key, value in record.items()}


def recorded_events(meta: Mapping[str, str]) -> list[dict[str, Any]]:
    """The JSON payloads on `/i3sa/events` of a bag (as the reader keeps them in `meta`), in time order."""
    text = meta.get(EVENTS_TOPIC)
    if not text:
        return []
    try:
        items = json.loads(text)
    except ValueError:
        return []
    texts = []
    for item in items:
        try:
            texts.append(item[1])
        except (TypeError, IndexError, KeyError):
            continue
    return [dict(e.payload) for e in message_events(texts)]


def _stated(fields: Mapping[str, object], source: str) -> StatedOutcome | None:
    outcome = str(fields.get("outcome") or "").strip().lower()
    if outcome not in STATED:
        return None
    reason = str(fields.get("invalid_reason") or fields.get("reason") or "")
    notes = str(fields.get("notes") or fields.get("note") or "")
    return StatedOutcome(outcome, source, reason, notes, _float(fields.get("tipping_time")))


def stated_in_recording(meta: Mapping[str, str]) -> tuple[StatedOutcome | None, tuple[str, ...]]:
    """The outcome a recording states (module docstring, items 2-4) and warnings about disagreeing statements."""
    events = [e for e in recorded_events(meta) if e.get("kind") == OUTCOME_EVENT]
    from_event = _stated(events[-1], SOURCE_EVENTS) if events else None
    csv = meta.get("format") == "eurobench_csv"
    from_meta = _stated(meta, SOURCE_INDEX if csv else SOURCE_CUSTOM_DATA)
    warnings = []
    if from_event and from_meta and from_event.outcome != from_meta.outcome:
        where = "index.yaml" if csv else "metadata.yaml"
        warnings.append(f"{where} says outcome = {from_meta.outcome!r} but the recording's outcome event says "
                        f"{from_event.outcome!r}: the event wins (metadata edited after recording?)")
    return from_event or from_meta, tuple(warnings)


def detected_outcome(fell: bool, fall_detail: str, at_rest: bool, rest_detail: str, cycles: int,
                     touchdowns: int, expected_steps: int | None) -> DetectedOutcome:
    """`fall` / `success` / `unknown` from the detector's evidence (module docstring)."""
    if fell:
        return DetectedOutcome(FALL, fall_detail)
    if cycles < 1:
        return DetectedOutcome(UNKNOWN, "no complete gait cycle")
    if expected_steps is not None and touchdowns < expected_steps:
        return DetectedOutcome(UNKNOWN, f"{touchdowns} of {expected_steps} commanded steps")
    if not at_rest:
        return DetectedOutcome(UNKNOWN, f"does not end at rest: {rest_detail}")
    return DetectedOutcome(SUCCESS, f"at rest on both feet after {cycles} complete cycles, no fall")


def decide(stated: StatedOutcome | None, detected: DetectedOutcome,
           notes: tuple[str, ...] = ()) -> TrialOutcome:
    """The outcome to go by: the stated one if any, else the detected one; with the cross-check's warnings."""
    warnings = list(notes)
    if stated is None:
        if detected.outcome == UNKNOWN:
            warnings.append(f"outcome unknown ({detected.why}): left out of Table II")
        return TrialOutcome(detected.outcome, SOURCE_DETECTED, detected.outcome, warnings=tuple(warnings))
    if stated.outcome == FALL and detected.outcome != FALL:
        warnings.append(f"stated fall ({stated.source}), but the fall detector found none ({detected.why})")
    elif stated.outcome != FALL and detected.outcome == FALL:
        warnings.append(f"stated {stated.outcome} ({stated.source}), but the fall detector found a fall "
                        f"({detected.why})")
    return TrialOutcome(stated.outcome, stated.source, detected.outcome, stated.reason, stated.notes, tuple(warnings))
