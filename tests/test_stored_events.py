"""The one reader of recorded events (`i3sa_records.events`) and the stored words (`i3sa_records`): a database row
and an `/i3sa/events` message read the same way; the enums are the strings stored since the first release."""

from __future__ import annotations

import json
from dataclasses import dataclass
from datetime import datetime

from db.states import SESSION_STATES, TRIAL_STATES
from db.store import Store
from i3sa_records.event_kinds import EventKind
from i3sa_records.events import from_message, from_row, message_events, readable_events, stored_events
from i3sa_records.states import SessionState, TrialState


@dataclass
class Row:
    kind: str
    payload: str | None
    trial_id: int | None = None
    at: datetime | None = None


def test_the_words_are_the_stored_strings() -> None:
    assert TRIAL_STATES == ("ready", "recording", "ended", "outcome", "reset")
    assert SESSION_STATES == ("active", "concluded")
    assert TrialState.OUTCOME == "outcome" and f"{SessionState.CONCLUDED}" == "concluded"
    assert json.dumps({"kind": EventKind.NOTE}) == '{"kind": "note"}'
    assert {EventKind.TRIAL_ENDED: 1}.get("trial_ended") == 1
    assert EventKind.detected("link_lost") is EventKind.LINK_LOST_DETECTED


def test_a_row_is_read_with_its_own_kind_trial_and_time() -> None:
    at = datetime(2026, 1, 2, 3, 4, 5)
    event = from_row(Row("trial_ended", '{"reason": "fall (by=tilt)"}', 7, at))
    assert event.is_(EventKind.TRIAL_ENDED) and event.trial_id == 7 and event.at == at
    assert event.text("reason") == "fall (by=tilt)" and event.text("missing") == "" and event.readable


def test_an_unreadable_payload_is_kept_for_a_lister_and_passed_over_by_a_reader() -> None:
    rows = [Row("note", "not json"), Row("note", "[1, 2]"), Row("note", None), Row("note", '{"text": "ok"}')]
    listed = stored_events(rows)
    assert [e.payload for e in listed] == [{"text": "not json"}, {"value": [1, 2]}, {}, {"text": "ok"}]
    assert [e.readable for e in listed] == [False, False, True, True]
    assert [e.payload for e in readable_events(rows)] == [{}, {"text": "ok"}]


def test_a_message_carries_its_kind_and_trial_inside() -> None:
    event = from_message('{"kind": "outcome", "trial_id": 3, "outcome": "fall"}')
    assert event.is_(EventKind.OUTCOME) and event.trial_id == 3 and event.payload["outcome"] == "fall"
    assert from_message('{"kind": "note", "trial_id": true}').trial_id is None
    assert [e.kind for e in message_events(['{"kind": "note"}', "garbage", "3", '{"kind": "outcome"}'])] == [
        "note", "outcome"]


def test_the_reader_reads_what_the_store_wrote(tmp_path) -> None:
    with Store.open(f"sqlite:///{tmp_path / 'i3sa.db'}") as store:
        robot = store.robot_for_config("r", "text: 1", "r.yaml", 0.8, 30.0)
        session = store.create_session(robot.id, "ana", controller_name="sim", protocol={})
        store.add_event(session.id, EventKind.NOTE, {"text": "tether touched"}, trial_id=None)
        (event,) = readable_events(store.events(session.id))
    assert event.is_(EventKind.NOTE) and event.text("text") == "tether touched" and event.at is not None
