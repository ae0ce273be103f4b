"""The lab lead's queries (`i3sa sessions/show/trials`) over rows created through the store, on SQLite and PostgreSQL."""

from __future__ import annotations

import json
import os
import subprocess

import pytest
from session_rows import make_robot, make_session

from conductor.results import queries
from db.store import Store
from tests.cli_run import i3sa

PAPER = ["success"] * 12 + ["success", "success", "fall"]  # REEM-C in the paper: 20..35 % passed, 40 %: 2 + fall


@pytest.fixture
def filled(db_url):
    store = Store.open(db_url)
    big = make_robot(store, "big", 0.86)
    small = make_robot(store, "small", 0.55)
    a = make_session(store, big, PAPER, minutes=0)
    b = make_session(store, small, ["success", "invalid", "success", "success", "fall"], minutes=10, operator="bo")
    c = make_session(store, big, ["success", "success"], minutes=20, concluded=False)
    yield store, (a, b, c)
    store.close()


def test_session_summaries_are_newest_first_with_counts_and_score(filled):
    store, (a, b, c) = filled
    rows = queries.list_sessions(store)
    assert [r.id for r in rows] == [c.id, b.id, a.id]
    by_id = {r.id: r for r in rows}
    assert (by_id[a.id].trials, by_id[a.id].successes, by_id[a.id].falls) == (15, 14, 1)
    assert by_id[a.id].highest_ratio == pytest.approx(0.35)
    assert (by_id[a.id].ended_ratio, by_id[a.id].ended_attempt) == (pytest.approx(0.40), 3)
    assert by_id[b.id].highest_ratio == pytest.approx(0.20) and by_id[b.id].ended_ratio == pytest.approx(0.25)
    assert by_id[c.id].state == "active"
    assert [r.id for r in queries.list_sessions(store, robot="small")] == [b.id]
    assert [r.id for r in queries.list_sessions(store, state="active")] == [c.id]


def test_show_lists_levels_trials_and_resolves_prefixes(filled):
    store, (a, b, _c) = filled
    detail = queries.show_session(store, a.id[:-2])
    assert detail.summary.id == a.id
    assert [(round(lv.ratio, 2), lv.successes, lv.falls) for lv in detail.levels] == [
        (0.2, 3, 0), (0.25, 3, 0), (0.3, 3, 0), (0.35, 3, 0), (0.4, 2, 1)]
    assert detail.levels[0].step_count == 24  # ceil(4 / (0.2 * 0.86))
    assert len(detail.trials) == 15 and detail.trials[-1].outcome == "fall"
    small = queries.show_session(store, b.id)
    assert [(lv.successes, lv.falls, lv.uncounted) for lv in small.levels] == [(3, 0, 1), (0, 1, 0)]
    assert queries.show_session(store, "latest").summary.robot == "big"
    with pytest.raises(LookupError, match="no session"):
        queries.show_session(store, "1999")
    with pytest.raises(LookupError, match="ambiguous"):
        queries.show_session(store, "2026")


def test_trials_filter_by_robot_ratio_and_outcome(filled):
    store, (a, b, c) = filled
    assert len(queries.find_trials(store)) == 15 + 5 + 2
    falls = queries.find_trials(store, outcome="fall")
    assert [(t.session_id, round(t.ratio, 2)) for t in falls] == [(a.id, 0.4), (b.id, 0.25)]
    at35 = queries.find_trials(store, robot="big", ratio=0.35)
    assert len(at35) == 3 and {t.session_id for t in at35} == {a.id}
    assert [t.invalid_reason == "" and t.outcome for t in queries.find_trials(store, outcome="invalid")] == ["invalid"]
    assert queries.find_trials(store, robot="small", ratio=0.2, outcome="success")[0].step_length == pytest.approx(0.11)


def test_parse_ratio_accepts_ratios_and_percent_and_refuses_nonsense():
    assert queries.parse_ratio("0.35") == pytest.approx(0.35)
    assert queries.parse_ratio("35") == pytest.approx(0.35)
    assert queries.parse_ratio("35%") == pytest.approx(0.35)
    with pytest.raises(ValueError, match="expected a ratio"):
        queries.parse_ratio("big")
    with pytest.raises(ValueError, match="lies in"):
        queries.parse_ratio("-3")
    with pytest.raises(ValueError, match="--outcome"):
        queries.filter_trials([], outcome="won")


def cli(url: str, *args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, I3SA_DATABASE_URL=url)
    return i3sa(*args, env=env)


def test_cli_json_and_text(filled, db_url):
    _store, (a, b, c) = filled
    out = cli(db_url, "sessions", "--json")
    assert out.returncode == 0, out.stderr
    assert [r["id"] for r in json.loads(out.stdout)] == [c.id, b.id, a.id]
    out = cli(db_url, "show", a.id, "--json")
    assert out.returncode == 0, out.stderr
    shown = json.loads(out.stdout)
    assert shown["summary"]["highest_ratio"] == pytest.approx(0.35) and len(shown["trials"]) == 15
    out = cli(db_url, "trials", "--ratio", "40", "--outcome", "fall", "--json")
    assert [t["session_id"] for t in json.loads(out.stdout)] == [a.id]
    text = cli(db_url, "show", a.id)
    assert "35 %" in text.stdout and "fall" in text.stdout
    assert cli(db_url, "sessions").stdout.count("\n") == 4
    missing = cli(db_url, "show", "nope")
    assert missing.returncode == 2 and "no session 'nope'" in missing.stderr
    bad = cli(db_url, "trials", "--ratio", "x")
    assert bad.returncode == 2 and "expected a ratio" in bad.stderr


@pytest.fixture
def reasons(db_url):
    """A session whose trials were aborted by a link loss, by the operator, voided, and cut by a crash."""
    store = Store.open(db_url)
    robot = make_robot(store, "big", 0.86)
    session = make_session(store, robot, ["aborted", "aborted", "invalid", "interrupted", "success"], minutes=0,
                           concluded=False)
    lost, stopped, voided, crashed, ok = store.trials(session.id)
    store.add_event(session.id, "trial_ended", {"detected": "aborted", "reason": "link_lost (topic=/joint_states, "
                    "silent_s=0.69)"}, trial_id=lost.id)
    store.add_event(session.id, "outcome", {"outcome": "aborted", "reason": "accepted by --auto"}, trial_id=lost.id)
    store.add_event(session.id, "trial_ended", {"detected": "aborted", "reason": "stopped (operator)"},
                    trial_id=stopped.id)
    store.add_event(session.id, "note", {"text": "robot drifted left"}, trial_id=stopped.id)
    store.update_trial(stopped.id, notes="stopped before the wall")
    store.update_trial(voided.id, invalid_reason="tether caught")
    store.add_event(session.id, "bag_recovered", {"bag": crashed.bag_path}, trial_id=crashed.id)
    empty = store.create_session(robot.id, "ada", session_id="20261201-093000-ffff")  # left empty by a quit
    yield store, session, empty, (lost, stopped, voided, crashed, ok)
    store.close()


def test_trials_and_show_say_why_a_trial_was_aborted_voided_or_cut(reasons, db_url):
    store, session, _empty, (lost, stopped, voided, crashed, ok) = reasons
    rows = {t.id: t for t in queries.show_session(store, session.id).trials}
    assert rows[lost.id].abort_reason == "link_lost (topic=/joint_states, silent_s=0.69)"
    assert rows[lost.id].outcome_reason == "accepted by --auto"
    assert rows[stopped.id].abort_reason == "stopped (operator)"
    assert rows[stopped.id].notes == "stopped before the wall; robot drifted left"
    assert rows[voided.id].reason == "tether caught" and rows[voided.id].abort_reason == ""
    assert rows[crashed.id].abort_reason == "conductor crashed; bag recovered"
    assert rows[ok.id].reason == "" and rows[ok.id].notes == ""
    assert {t.id: t.abort_reason for t in queries.find_trials(store, outcome="aborted")} == {
        lost.id: rows[lost.id].abort_reason, stopped.id: "stopped (operator)"}
    shown = json.loads(cli(db_url, "show", session.id, "--json").stdout)["trials"]
    assert [t["abort_reason"] for t in shown][:2] == ["link_lost (topic=/joint_states, silent_s=0.69)",
                                                     "stopped (operator)"]
    assert shown[2]["invalid_reason"] == "tether caught" and "robot drifted left" in shown[1]["notes"]
    listed = json.loads(cli(db_url, "trials", "--outcome", "interrupted", "--json").stdout)
    assert [t["abort_reason"] for t in listed] == ["conductor crashed; bag recovered"]
    text = cli(db_url, "trials").stdout
    assert "aborted: link_lost (topic=/joint_states, silent_s=0.69)" in text and "invalid: tether caught" in text
    assert "notes: stopped before the wall; robot drifted left" in cli(db_url, "show", session.id).stdout


def test_latest_skips_an_empty_session_and_prefixes_ignore_dashes(reasons, db_url):
    store, session, empty, _trials = reasons
    assert empty.id > session.id
    assert queries.show_session(store, "latest").summary.id == session.id
    assert queries.find_session_id(store, session.id.replace("-", "")[:14]) == session.id
    assert queries.find_session_id(store, session.id[:15]) == session.id
    with pytest.raises(LookupError, match="ambiguous"):
        queries.find_session_id(store, "20261201")
    picked = cli(db_url, "-v", "show", "latest")
    assert picked.returncode == 0 and f"session {session.id}" in picked.stdout
    assert f"latest: session {session.id} (skipped empty {empty.id})" in picked.stderr


def test_latest_of_only_empty_sessions_is_the_newest(db_url):
    store = Store.open(db_url)
    robot = make_robot(store, "big", 0.86)
    first = store.create_session(robot.id, "ada", session_id="20261201-090000-0001")
    second = store.create_session(robot.id, "ada", session_id="20261201-100000-0001")
    assert queries.find_session_id(store, "latest") == second.id != first.id
    store.close()
