"""One trial for a reader: its facts (outcome, reason, notes, duration, touch-downs, messages) and its events as
timed lines relative to the trial start; numbers rounded, robot stamps as times, no raw JSON.

Reason and notes come from where they are stored: the trial row and its `trial_ended`, `outcome` and `note`
events (through `conductor.results.queries`); duration and touch-downs from `trial_ended`; the message count from the
bag's metadata.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import yaml

from analysis.ratios import percent_text
from conductor.results.rows import TrialRow
from conductor.tui.services.robot_text import first_stamp, readable
from db.store import Store
from i3sa_records.event_kinds import EventKind
from i3sa_records.events import stored_events

HIDDEN_KEYS = {"session", "trial_id", "wall_time", "kind"}
"""Payload keys that say nothing to a reader of one trial's events."""
EVENT_WORDS = {EventKind.TRIAL_STARTED: "started", EventKind.COMMAND_SENT: "walk command",
               EventKind.TRIAL_ENDED: "ended", EventKind.OUTCOME: "outcome", EventKind.NOTE: "note",
               EventKind.STOP_CONFIRMED: "stop confirmed", EventKind.STOP_UNCONFIRMED: "stop NOT confirmed",
               EventKind.STOP_ACKNOWLEDGED: "robot e-stopped", EventKind.RESET_CONFIRMED: "lift reset",
               EventKind.RESET_FAILED: "lift reset failed"}


@dataclass(frozen=True)
class TimedEvent:
    """One event line: seconds from the trial start, what happened, its details in words."""

    offset_s: float | None
    kind: str
    text: str


@dataclass(frozen=True)
class TrialDetail:
    """What the results browser shows of one trial."""

    title: str
    facts: tuple[tuple[str, str], ...]
    events: tuple[TimedEvent, ...]


def number(value: float) -> str:
    """A measured number without float noise: 4 significant figures (0.17200000000000001 -> 0.172)."""
    return f"{value:.4g}"


def value_text(value: object, zero_ns: int | None) -> str:
    """A payload value in words: numbers rounded, lists joined, robot stamps as times."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return number(value)
    if isinstance(value, int) and value > 10**17:
        return readable(str(value), zero_ns)
    if isinstance(value, (list, tuple)):
        return ", ".join(value_text(v, zero_ns) for v in value) or "none"
    if isinstance(value, dict):
        return ", ".join(f"{k} {value_text(v, zero_ns)}" for k, v in value.items())
    return readable(str(value), zero_ns)


def payload_text(payload: dict, zero_ns: int | None) -> str:
    """An event payload as `key value; key value` (the reader-irrelevant keys left out)."""
    return "; ".join(f"{k.replace('_', ' ')} {value_text(v, zero_ns)}" for k, v in payload.items()
                     if k not in HIDDEN_KEYS and v not in ("", None, []))


def bag_messages(bag_path: str) -> int | None:
    """The message count in the bag's metadata, None when there is no readable metadata."""
    try:
        meta = yaml.safe_load((Path(bag_path) / "metadata.yaml").read_text())
        return int(meta["rosbag2_bagfile_information"]["message_count"])
    except (OSError, KeyError, TypeError, ValueError, yaml.YAMLError):
        return None


def timed_events(events, started: datetime | None) -> tuple[tuple[TimedEvent, ...], dict[str, dict]]:
    """The events (read by `i3sa_records.events`) as timed lines, and the last payload of each kind."""
    read = stored_events(events)
    zero_ns = next((first_stamp(e.text("message")) for e in read if e.is_(EventKind.COMMAND_SENT)), None)
    starts = [e.at for e in read if e.is_(EventKind.TRIAL_STARTED)]
    zero = starts[0] if starts else started
    lines, last = [], {}
    for e in read:
        last[e.kind] = e.payload
        offset = (e.at - zero).total_seconds() if zero is not None and e.at is not None else None
        lines.append(TimedEvent(offset, EVENT_WORDS.get(e.kind, e.kind.replace("_", " ")), payload_text(e.payload,
                                                                                                       zero_ns)))
    return tuple(lines), last


def trial_detail(store: Store, session_id: str, trial: TrialRow) -> TrialDetail:
    """The facts and timed events of one trial of a session."""
    events = store.events(session_id, trial.id)
    started = datetime.fromisoformat(trial.started_at) if trial.started_at else None
    if started is not None and events and events[0].at is not None and events[0].at.tzinfo is None:
        started = started.replace(tzinfo=None)
    lines, last = timed_events(events, started)
    ended = last.get(EventKind.TRIAL_ENDED.value, {})
    duration = ended.get("duration_s")
    touchdowns = ended.get("touchdowns")
    messages = bag_messages(trial.bag_path) if trial.bag_path else None
    reason = trial.invalid_reason or trial.outcome_reason or trial.reason
    facts = (
        ("outcome", f"{trial.outcome or trial.state} (detected {trial.detected_outcome or '–'})"),
        ("reason", reason or "–"),
        ("ended by", trial.end_reason or "–"),
        ("notes", trial.notes or "–"),
        ("step", f"{trial.step_length * 100:.2f} cm × {trial.step_count}, {trial.step_time:.2f} s"),
        ("duration", "–" if duration is None else f"{float(duration):.2f} s"),
        ("touch-downs", "–" if touchdowns is None else f"{touchdowns} of {trial.step_count}"),
        ("messages", "–" if messages is None else f"{messages} recorded"),
    )
    title = f"trial {trial.trial_number} at {percent_text(trial.ratio)} %, attempt {trial.attempt}"
    return TrialDetail(title, facts, lines)
