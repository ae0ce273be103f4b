"""`i3sa analyze --session`: real bags through `analysis.pipeline` into the database, figures equal to the pipeline's."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from analysis.names import TABLE2_KEYS
from analysis.pipeline import analyze_level, analyze_trial, load_model
from conductor.results.ranking import latest_run
from conductor.results.session_analysis import stored_levels, stored_trials
from db.store import Store
from robot_config import load_robot_config
from testkit import synthetic_trial as st
from tests.cli_run import i3sa


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    folder = tmp_path_factory.mktemp("synthetic-session")
    config = st.write_config(folder)
    paths = []
    for k in range(3):  # the bags claim 0.20/success; the database says 0.25 and, for the last, fall
        st.write_bag(folder / f"bag{k}", duration=12.0, custom={"ratio": "0.20", "outcome": "success"})
        paths.append(folder / f"bag{k}")
    return config, paths


def stored_session(store, config, paths):
    loaded = load_robot_config(config)
    text = config.read_text()
    robot = store.robot_for_config(loaded.config.name, text, str(config), loaded.config.leg_length, loaded.config.mass)
    session = store.create_session(robot.id, "ada")
    for k, (path, outcome) in enumerate(zip(paths, ["success", "success", "fall"], strict=True)):
        trial = store.create_trial(session.id, level_index=1, ratio=0.25, step_length=0.25 * loaded.config.leg_length,
                                   step_count=10, step_time=1.0, attempt=k + 1, trial_number=k + 1)
        store.update_trial(trial.id, state="reset", outcome=outcome, bag_path=str(path))
    store.update_session(session.id, state="concluded", highest_ratio=0.2, ended_ratio=0.25, ended_attempt=3)
    return session


@pytest.mark.slow
def test_analyze_session_cli_stores_the_pipeline_figures(db_url, bags):
    config, paths = bags
    store = Store.open(db_url)
    session = stored_session(store, config, paths)
    env = dict(os.environ, I3SA_DATABASE_URL=db_url)
    out = i3sa("analyze", "--session", session.id, env=env)
    assert out.returncode == 0, out.stderr
    run = latest_run(store.analysis_runs(session.id))
    assert run.message == "3 trials, 1 levels"
    trials = stored_trials(run.results)
    assert [t.outcome for t in trials] == ["success", "success", "fall"]  # the database's outcomes, not the bags'
    assert all(math.isclose(t.ratio, 0.25) for t in trials)
    (level,) = stored_levels(run.results)
    assert math.isclose(level.ratio, 0.25) and level.cycles == 6  # 3 cycles in each successful 12 s bag

    loaded = load_robot_config(config)
    model = load_model(loaded)
    direct = [analyze_trial(p, loaded, model) for p in paths[:2]]
    expected = analyze_level(direct)
    for key in TABLE2_KEYS:
        mean, sd = level.table2[key]
        assert mean == pytest.approx(expected.table2[key]["mean"], rel=1e-9, abs=1e-12)
        assert sd == pytest.approx(expected.table2[key]["sd"], rel=1e-9, abs=1e-12)
    np.testing.assert_allclose(level.curves["d_bp"].mean, expected.bands["d_bp"].mean, rtol=1e-9)
    np.testing.assert_allclose(trials[0].per_cycle["min_d_bp"], [row["min_d_bp"] for row in direct[0].table2])
    store.close()


def test_analyze_keeps_its_path_mode_and_refuses_neither(bags, data_dir):
    config, paths = bags
    out = i3sa("analyze", str(paths[0]), "--robot", str(config), "--json")
    assert out.returncode == 0, out.stderr
    assert '"levels"' in out.stdout
    neither = i3sa("analyze")
    assert neither.returncode == 2 and "give PATH... and --robot CONFIG, or --session ID" in neither.stderr


def test_each_trial_is_analysed_once_and_again_only_when_its_recording_changes(bags, tmp_path, monkeypatch):
    from conductor.results import pipeline_adapter
    from conductor.results.analysis_service import TrialInput
    from conductor.results.trial_cache import TrialCache

    config, paths = bags
    analysed: list[str] = []
    real = pipeline_adapter.analyze_one

    def counting(loaded, model, job):
        analysed.append(job.source)
        return real(loaded, model, job)

    monkeypatch.setattr(pipeline_adapter, "analyze_one", counting)
    cache = TrialCache(tmp_path / "cache")
    inputs = [TrialInput(k + 1, 0.25, 0.2, 10, 1.0, "success", path) for k, path in enumerate(paths[:2])]
    settings = pipeline_adapter.AnalysisSettings()
    first = pipeline_adapter.run_trials(str(config), inputs[:1], settings, workers=1, cache=cache)
    both = pipeline_adapter.run_trials(str(config), inputs, settings, workers=1, cache=cache)
    assert analysed == [str(paths[0]), str(paths[1])]  # the first trial was read back, not analysed again
    assert [r.table2 for r in both[:1]] == [r.table2 for r in first]
    changed = TrialInput(1, 0.25, 0.2, 10, 1.0, "fall", paths[0])  # a corrected outcome is a new analysis
    pipeline_adapter.run_trials(str(config), [changed], settings, workers=1, cache=cache)
    assert analysed[-1] == str(paths[0]) and len(analysed) == 3


def test_every_job_and_result_carries_its_trial_id_through_the_pool_and_the_cache(bags, tmp_path, data_dir,
                                                                                monkeypatch):
    import dataclasses
    import pickle

    from analysis.levels import analyze_levels
    from analysis.pipeline import TrialJob, TrialResult
    from analysis.refusals import Refusal
    from conductor.results import pipeline_adapter
    from conductor.results.analysis_service import TrialInput
    from conductor.results.trial_cache import TrialCache

    config, paths = bags
    leg = load_robot_config(config).config.leg_length
    # trial 9 is recorded in the bag of trial 7 (a copied path) at another level: a path names no trial
    inputs = [TrialInput(7, 0.25, 0.25 * leg, 10, 1.0, "success", paths[0]),
              TrialInput(3, 0.25, 0.25 * leg, 10, 1.0, "fall", paths[1]),
              TrialInput(5, 0.25, 0.25 * leg, 10, 1.0, "success", tmp_path / "missing"),
              TrialInput(9, 0.30, 0.30 * leg, 10, 1.0, "success", paths[0])]
    settings = pipeline_adapter.AnalysisSettings()
    job = pipeline_adapter.trial_job(inputs[0], settings)
    assert pickle.loads(pickle.dumps(job)) == job == TrialJob(str(paths[0]), job.facts, settings, 7)

    results = pipeline_adapter.run_trials(str(config), inputs, settings, workers=2)  # through the process pool
    assert [r.trial_id for r in results] == [7, 3, 5, 9]
    assert [type(r) for r in results] == [TrialResult, TrialResult, Refusal, TrialResult]
    levels = analyze_levels([r for r in results if isinstance(r, TrialResult)])
    assert [lv.trial_ids for lv in levels] == [(7, 3), (9,)]
    assert levels[0].fall is not None and levels[0].fall.trial_id == 3

    analysed = pipeline_adapter.analyze_trials(str(config), inputs, settings, workers=1)  # all read back cached
    assert [(t.trial_id, t.ratio, bool(t.refused)) for t in analysed.trials] == [
        (7, 0.25, False), (3, 0.25, False), (5, 0.25, True), (9, 0.30, False)]
    assert [lv.ratio for lv in analysed.levels] == [0.25, 0.30]  # by path, level 0.30 took trial 7's ratio

    monkeypatch.setattr(pipeline_adapter, "analyze_one", lambda *_: pytest.fail("analysed again"))
    (again,) = pipeline_adapter.run_trials(str(config), [dataclasses.replace(inputs[0], trial_id=11)],
                                           settings, workers=1, cache=TrialCache())
    assert again.trial_id == 11  # read back from the cache for another trial: that trial's id
