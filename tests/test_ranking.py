"""Ranking: score first, then margins / leg length at the common level; latest analysis version per session."""

from __future__ import annotations

import json
import os

import pytest
from session_rows import make_robot, make_session

from conductor.results.ranking import LevelMargin, RobotRecord, SessionRecord, common_ratio, rank, rank_store
from conductor.results.result_keys import RUN_FAILED, RUN_OK, version_key
from db.store import Store
from tests.cli_run import i3sa


def session(sid, highest, ended, ok, margins=()):
    return SessionRecord(sid, highest, ended, ok, tuple(LevelMargin(*m) for m in margins))


def test_higher_ratio_completed_wins_regardless_of_margins():
    tall = RobotRecord("tall", 1.0, (session("a", 0.35, 0.40, 2, [(0.2, "min_d_bc", 0.001, 10)]),))
    wide = RobotRecord("wide", 1.0, (session("b", 0.30, 0.35, 2, [(0.2, "min_d_bc", 0.09, 10)]),))
    assert [r.robot for r in rank([wide, tall]).robots] == ["tall", "wide"]


def test_successes_at_the_ending_level_break_a_ratio_tie():
    two = RobotRecord("two", 1.0, (session("a", 0.30, 0.35, 2),))
    one = RobotRecord("one", 1.0, (session("b", 0.30, 0.35, 1),))
    none = RobotRecord("none", 1.0, (session("c", None, 0.20, 2),))
    assert [(r.rank, r.robot) for r in rank([one, none, two]).robots] == [(1, "two"), (2, "one"), (3, "none")]


def test_best_session_counts_and_margins_are_normalised_by_leg_length():
    # Same score; raw min d_BC favours `big` (0.05 m > 0.04 m) but per leg length `small` is safer (0.08 > 0.05).
    big = RobotRecord("big", 1.0, (
        session("b1", 0.20, 0.25, 0, [(0.2, "min_d_bc", 0.05, 8), (0.25, "min_d_bc", 0.03, 2)]),
        session("b2", 0.25, 0.30, 1, [(0.2, "min_d_bc", 0.05, 8), (0.25, "min_d_bc", 0.03, 8)]),
    ))
    small = RobotRecord("small", 0.5, (session("s1", 0.25, 0.30, 1, [(0.2, "min_d_bc", 0.04, 8),
                                                                      (0.25, "min_d_bc", 0.04, 8)]),))
    result = rank([big, small])
    assert result.common_ratio == pytest.approx(0.25)
    assert [r.robot for r in result.robots] == ["small", "big"]
    by = {r.robot: r for r in result.robots}
    assert by["big"].best_session == "b2"
    assert by["small"].margins["min_d_bc_per_leg"] == pytest.approx(0.08)
    assert by["big"].margins["min_d_bc_per_leg"] == pytest.approx(0.03)  # both sessions pooled, cycle-weighted
    assert by["big"].margins["min_d_bf_per_leg"] is None


def test_common_level_is_the_highest_every_robot_has():
    a = RobotRecord("a", 1.0, (session("a", 0.3, 0.35, 0, [(r, "min_d_bc", 0.1, 1) for r in (0.2, 0.25, 0.3)]),))
    b = RobotRecord("b", 1.0, (session("b", 0.25, 0.3, 0, [(r, "min_d_bc", 0.1, 1) for r in (0.2, 0.25)]),))
    c = RobotRecord("c", 1.0, (session("c", None, 0.2, 0),))
    assert common_ratio([a, b]) == pytest.approx(0.25)
    assert common_ratio([a, b, c]) is None
    assert all(v is None for r in rank([a, b, c]).robots for v in r.margins.values())


def test_a_missing_margin_ranks_last_and_equal_keys_share_a_place():
    x = RobotRecord("x", 1.0, (session("x", 0.2, 0.25, 1, [(0.2, "min_d_bc", 0.02, 3)]),))
    y = RobotRecord("y", 1.0, (session("y", 0.2, 0.25, 1, [(0.2, "min_d_bc", 0.02, 3)]),))
    assert [r.rank for r in rank([x, y]).robots] == [1, 1]


def test_version_key_orders_numerically():
    assert version_key("0.10.0") > version_key("0.9.7") > version_key("0.9")
    assert sorted(["1.0.0", "0.2.1", "0.11.0"], key=version_key) == ["0.2.1", "0.11.0", "1.0.0"]


def add_run(store, session_id, version, status, margins):
    run = store.create_analysis_run(session_id, version)
    store.add_results(run.id, [{"scope": "level", "ratio": r, "key": "min_d_bc", "value": v, "data": {"n": 5}}
                               for r, v in margins])
    store.finish_analysis_run(run.id, status)


def test_rank_from_store_uses_latest_successful_version(db_url):
    store = Store.open(db_url)
    a, b = make_robot(store, "a", 1.0), make_robot(store, "b", 1.0)
    sa = make_session(store, a, ["success"] * 3 + ["fall"])
    sb = make_session(store, b, ["success"] * 3 + ["fall"], minutes=5)
    make_session(store, b, ["success"] * 9, minutes=9, concluded=False)  # active: not ranked by default
    add_run(store, sa.id, "0.9.0", RUN_OK, [(0.2, 0.010)])
    add_run(store, sa.id, "0.10.0", RUN_OK, [(0.2, 0.050)])
    add_run(store, sa.id, "0.11.0", RUN_FAILED, [(0.2, 0.001)])
    add_run(store, sb.id, "0.10.0", RUN_OK, [(0.2, 0.030)])
    result = rank_store(store)
    assert [(r.robot, r.highest_ratio, r.successes_at_end) for r in result.robots] == [("a", 0.2, 0), ("b", 0.2, 0)]
    assert result.robots[0].margins["min_d_bc_per_leg"] == pytest.approx(0.05)
    active = rank_store(store, include_active=True)
    assert active.robots[0].robot == "b" and active.robots[0].highest_ratio == pytest.approx(0.3)
    store.close()


def test_two_sim_robots_two_sessions_each_rank_as_their_capabilities_imply(db_url):
    """Store rows as the runner leaves them for sim-reemc (capability 0.38) and sim-small (0.28)."""
    store = Store.open(db_url)
    reemc, small = make_robot(store, "sim-reemc", 0.86), make_robot(store, "sim-small", 0.55)
    for k in range(2):  # capability 0.38: passes 20..35 %, falls at 40 %; 0.28: passes 20, 25 %, falls at 30 %
        make_session(store, small, ["success"] * 6 + ["fall"], minutes=10 * k)
        make_session(store, reemc, ["success"] * 12 + ["fall"], minutes=10 * k + 5)
    env = dict(os.environ, I3SA_DATABASE_URL=db_url)
    out = i3sa("rank", "--json", env=env)
    assert out.returncode == 0, out.stderr
    robots = json.loads(out.stdout)["robots"]
    assert [(r["robot"], r["sessions"], round(r["highest_ratio"], 2)) for r in robots] == [
        ("sim-reemc", 2, 0.35), ("sim-small", 2, 0.25)]
    text = i3sa("rank", env=env)
    assert text.stdout.splitlines()[2].split()[:2] == ["1", "sim-reemc"]
    store.close()


def test_rank_text_fits_80_columns_and_says_what_the_margins_are(data_dir, capsys):
    from conductor.cli import main

    store = Store.open()
    reemc, small = make_robot(store, "sim-reemc", 0.86), make_robot(store, "sim-small", 0.55)
    add_run(store, make_session(store, small, ["success"] * 6 + ["fall"]).id, "0.3.0", RUN_OK, [(0.2, 0.010)])
    make_session(store, reemc, ["success"] * 12 + ["fall"], minutes=5)  # never analysed: no common level
    store.close()
    assert main(["rank"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "margins / leg length (/l): no level that every robot has analysed"
    assert lines[1].split() == ["#", "robot", "sessions", "highest", "ended", "ok@end", "d_BC/l", "d_BF/l", "d_BP/l"]
    assert [line.split()[:2] for line in lines[2:]] == [["1", "sim-reemc"], ["2", "sim-small"]]
    assert all(len(line) <= 80 for line in lines), lines
