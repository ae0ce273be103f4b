"""Analysis into the database: per-trial and per-level rows per version, failures kept, stored rows read back."""

from __future__ import annotations

import os

import pytest
from session_rows import make_robot, make_session

from conductor.results import queries
from conductor.results.analysis_service import AnalysisError, analyze_session, trial_inputs
from conductor.results.ranking import rank_store
from conductor.results.result_keys import RUN_FAILED, RUN_OK
from conductor.results.session_analysis import (
    Band,
    FallCurve,
    LevelAnalysis,
    SessionAnalysis,
    TrialAnalysis,
    mean_sd,
    stored_levels,
    stored_trials,
)
from db.store import Store
from tests.cli_run import i3sa


def fake_analyzer(offset: float):
    """Per-cycle min d_BC = offset + cycle index / 100 for every trial; levels pooled over successful trials."""

    def analyze(config, trials):
        results = []
        for t in trials:
            per_cycle = {"min_d_bc": [offset + k / 100 for k in range(3)], "max_abs_am_x": [0.01, float("nan"), 0.03]}
            results.append(TrialAnalysis(t.trial_id, t.ratio, t.outcome, per_cycle,
                                         tipping_time=2.5 if t.outcome == "fall" else None,
                                         gait_events={"l_heel_strike": [0.0, 1.0]}))
        levels = []
        for ratio in sorted({round(t.ratio, 6) for t in trials}):
            ok = [r for r in results if round(r.ratio, 6) == ratio and r.outcome == "success"]
            pooled = [v for r in ok for v in r.per_cycle["min_d_bc"]]
            fall = next((r for r in results if round(r.ratio, 6) == ratio and r.outcome == "fall"), None)
            curve = tuple(offset + s / 100 for s in range(101))
            levels.append(LevelAnalysis(
                ratio, ratio * 0.5, len(pooled), {"min_d_bc": mean_sd(pooled)},
                {"d_bc": Band(curve, tuple(c - 0.01 for c in curve), tuple(c + 0.01 for c in curve))},
                ((0.4, 0.5), (0.9, 1.0)),
                FallCurve(fall.trial_id, 0.6, (0.0, 0.3, 0.6), {"d_bc": (0.05, 0.0, -0.1)}) if fall else None,
            ))
        return SessionAnalysis(tuple(results), tuple(levels))

    return analyze


@pytest.fixture
def recorded(db_url, tmp_path):
    store = Store.open(db_url)
    robot = make_robot(store, "r", 0.5)
    session = make_session(store, robot, ["success", "invalid", "success", "success", "fall"])
    for trial in store.trials(session.id):
        bag = tmp_path / "bags" / str(trial.id)
        bag.mkdir(parents=True)
        store.update_trial(trial.id, bag_path=str(bag))
    yield store, store.get_session(session.id)
    store.close()


def test_results_are_stored_per_trial_and_level_and_read_back(recorded):
    store, session = recorded
    assert [t.outcome for t in trial_inputs(session)] == ["success", "success", "success", "fall"]
    run = analyze_session(store, session.id, analyzer=fake_analyzer(0.02), version="0.1.0")
    assert (run.status, run.version, run.message) == (RUN_OK, "0.1.0", "4 trials, 2 levels")
    rows = store.analysis_runs(session.id)[0].results
    trials = stored_trials(rows)
    assert len(trials) == 4 and trials[-1].outcome == "fall" and trials[-1].tipping_time == 2.5
    assert trials[0].per_cycle["min_d_bc"] == pytest.approx((0.02, 0.03, 0.04))
    nan_row = next(r for r in rows if r.scope == "trial" and r.key == "max_abs_am_x")
    assert nan_row.value == pytest.approx(0.02) and "NaN" not in nan_row.data  # NaN dropped from the statistics
    levels = stored_levels(rows)
    assert [round(lv.ratio, 2) for lv in levels] == [0.2, 0.25]
    first = levels[0]
    assert first.cycles == 9 and first.step_length == pytest.approx(0.1)
    assert first.table2["min_d_bc"][0] == pytest.approx(0.03)
    assert first.table2["min_d_bc"][1] == pytest.approx(0.0086603, rel=1e-4)  # SD ddof=1 of 3 x (0.02, 0.03, 0.04)
    assert first.curves["d_bc"].high[100] == pytest.approx(0.02 + 1.0 + 0.01) and first.double_support == ((0.4, 0.5), (0.9, 1.0))
    assert first.fall is None and levels[1].fall.tipping == pytest.approx(0.6)
    assert levels[1].fall.trial_id == trials[-1].trial_id


def test_a_newer_version_is_kept_apart_and_used_for_ranking(recorded):
    store, session = recorded
    analyze_session(store, session.id, analyzer=fake_analyzer(0.02), version="0.9.0")
    analyze_session(store, session.id, analyzer=fake_analyzer(0.07), version="0.10.0")
    analyze_session(store, session.id, analyzer=fake_analyzer(0.00), version="0.2.0")  # older, re-run later
    runs = store.analysis_runs(session.id)
    assert [r.version for r in runs] == ["0.9.0", "0.10.0", "0.2.0"]
    assert all(len(r.results) == len(runs[0].results) for r in runs)
    ranked = rank_store(store).robots[0]
    assert ranked.margins["min_d_bc_per_leg"] == pytest.approx(0.08 / 0.5)  # 0.10.0: mean (0.07, 0.08, 0.09)
    detail = queries.show_session(store, session.id)
    assert detail.analysis_version == "0.10.0"
    assert [round(r.ratio, 2) for r in detail.table2] == [0.2, 0.25]
    assert detail.table2[0].mean["min_d_bc"] == pytest.approx(0.08) and detail.table2[0].cycles == 9


def test_a_failing_analysis_is_kept_as_a_failed_run(recorded):
    store, session = recorded

    def broken(config, trials):
        raise ValueError("bad bag")

    with pytest.raises(ValueError, match="bad bag"):
        analyze_session(store, session.id, analyzer=broken, version="1.0")
    run = store.analysis_runs(session.id)[-1]
    assert (run.status, run.message, run.results) == (RUN_FAILED, "bad bag", [])

    def buggy(config, trials):
        raise KeyError("left")

    with pytest.raises(KeyError):
        analyze_session(store, session.id, analyzer=buggy, version="1.0")
    assert store.analysis_runs(session.id)[-1].message == "internal error: 'left'"  # no Python class name


def test_a_missing_recording_is_refused_and_the_others_analysed(recorded, tmp_path):
    store, session = recorded
    gone = session.trials[0]
    store.update_trial(gone.id, bag_path=str(tmp_path / "gone"))
    seen = []

    def analyzer(config, trials):
        seen.extend(t.trial_id for t in trials)
        return fake_analyzer(0.0)(config, trials)

    run = analyze_session(store, session.id, analyzer=analyzer, version="1.0")
    assert gone.id not in seen and len(seen) == 3
    assert (run.status, run.message) == (RUN_OK, f"3 trials, 2 levels, 1 refused (trial {gone.id})")
    trials = {t.trial_id: t for t in stored_trials(store.analysis_runs(session.id)[-1].results)}
    assert trials[gone.id].refused == f"recording missing: {tmp_path / 'gone'}" and not any(trials[gone.id].per_cycle.values())
    assert all(not t.refused for k, t in trials.items() if k != gone.id)


def test_no_trial_analysable_is_a_failed_run_naming_each(recorded, tmp_path):
    store, session = recorded
    for trial in session.trials:
        store.update_trial(trial.id, bag_path=str(tmp_path / f"gone{trial.id}"))
    with pytest.raises(AnalysisError, match="no trial could be analysed: trial .*: recording missing: .*gone"):
        analyze_session(store, session.id, analyzer=fake_analyzer(0.0), version="1.0")
    run = store.analysis_runs(session.id)[-1]
    assert run.status == RUN_FAILED and run.message.count("recording missing") == 4


def test_an_unknown_session_is_a_clear_error(recorded):
    store, _session = recorded
    with pytest.raises(AnalysisError, match="no session"):
        analyze_session(store, "nope", analyzer=fake_analyzer(0.0))


def test_cli_session_without_recordings_exits_2(db_url):
    store = Store.open(db_url)
    session = make_session(store, make_robot(store, "r", 0.5), ["invalid"])
    store.close()
    env = dict(os.environ, I3SA_DATABASE_URL=db_url)
    out = i3sa("analyze", "--session", session.id, env=env)
    assert out.returncode == 2 and "no successful or fall trial" in out.stderr


def test_a_concluded_protocol_starts_the_analysis_of_its_session():
    from conductor.run.protocol import Rules, score, start
    from conductor.run.session_events import ProtocolConcluded, SessionEvent

    class Runner:
        session_id = "s-1"

        def __init__(self):
            self.callbacks = []

        def subscribe(self, callback):
            self.callbacks.append(callback)

    runner, started = Runner(), []
    from conductor.commands.run import analyze_when_concluded

    analyze_when_concluded(runner, start=started.append)
    runner.callbacks[0](SessionEvent())
    assert started == []
    runner.callbacks[0](ProtocolConcluded(score(start(Rules(), 3)), "level failed"))
    assert started == ["s-1"]


@pytest.mark.slow
def test_background_analysis_runs_the_cli_and_logs(db_url, data_dir):
    from conductor.results.analysis_service import analysis_log_path, start_background_analysis

    store = Store.open(db_url)
    session = make_session(store, make_robot(store, "r", 0.5), ["invalid"])
    store.close()
    proc = start_background_analysis(session.id, env=dict(os.environ, I3SA_DATABASE_URL=db_url))
    assert proc.wait(timeout=120) == 2
    assert "no successful or fall trial" in analysis_log_path(session.id).read_text()
