"""End to end: a synthetic bag through `analyze_trial` / `analyze_paths`, checked against the analytic schedule and
CoP; the real REEM-C CSV runs through the same pipeline (skipped without the data)."""

import os

import numpy as np
import pytest

from analysis.events import detect_contacts
from analysis.indicators import IndicatorConfig, compute_indicators
from analysis.levels import analyze_level
from analysis.pipeline import (
    AnalysisSettings,
    WorkerDiedError,
    analyze_paths,
    analyze_recordings,
    analyze_trial,
    load_model,
    map_recordings,
    wrench_convention,
)
from analysis.preprocess import preprocess
from analysis.refusals import RecordingRefused
from analysis.sources.bag import BagTopics, read_bag
from robot_config import load_robot_config
from testkit import synthetic_trial as st
from tests.conftest import SHARED_DATA

DATA = SHARED_DATA / "tests"


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    folder = tmp_path_factory.mktemp("synthetic")
    config = st.write_config(folder)
    loaded = load_robot_config(config)
    truth = st.write_bag(folder / "bag", duration=12.0, custom={"ratio": "0.25", "outcome": "success"})
    return folder, loaded, load_model(loaded), truth


def test_cop_and_events_match_the_analytic_signals(setup):
    folder, loaded, model, truth = setup
    trial = read_bag(folder / "bag", BagTopics.from_config(loaded.config), model.joint_names, rate=200.0)
    ev = detect_contacts(trial.t, trial.left.force[:, 2], trial.right.force[:, 2])
    full = preprocess(model, trial, ev.left, ev.right, torques=False)
    cfg = IndicatorConfig(leg_length=loaded.config.leg_length, wrench=wrench_convention(loaded, model, csv=False))
    ind = compute_indicators(model, full, ev.left, ev.right, cfg)
    t = trial.t
    fl, fr = st.vertical_loads(truth.sched, t, truth.weight)
    cl, cr = st.cop_offsets(truth.sched.left, t), st.cop_offsets(truth.sched.right, t)
    down = ev.left | ev.right
    wl = np.where(ev.left, fl, 0.0)
    wr = np.where(ev.right, fr, 0.0)
    expected_x = (wl * cl + wr * cr) / (wl + wr)
    expected_y = (wl * st.HIP_WIDTH - wr * st.HIP_WIDTH) / (wl + wr)
    np.testing.assert_allclose(ind.cop[down, 0], expected_x[down], atol=1e-6)
    np.testing.assert_allclose(ind.cop[down, 1], expected_y[down], atol=1e-6)
    ss_l = ev.left & ~ev.right
    d_expected = np.minimum.reduce([0.07 + 0 * cl, 0.12 - cl, cl + 0.09])
    np.testing.assert_allclose(ind.d_bp[ss_l], d_expected[ss_l], atol=1e-6)


def test_analyze_trial_cycles_and_table2(setup):
    folder, loaded, model, truth = setup
    result = analyze_trial(folder / "bag", loaded, model)
    assert result.ratio == 0.25 and result.outcome == "success"
    assert np.isclose(result.step_length, 0.25 * loaded.config.leg_length)
    period = 2 * (truth.sched.single + truth.sched.double)
    # right toe-offs at 1.5 + 2k; the first cycle starts after the first half-step (TD_R at 2.2) and ends by the last TO
    assert result.cycles == 3
    for (a, b), row in zip(result.cycle_times, result.table2, strict=True):
        assert abs((b - a) - period) < 0.011
        assert 0.0 < row["min_d_bp"] <= 0.07 + 1e-9
    assert result.curves["d_bp"].shape == (3, 101)
    ge = result.gait_events
    assert len(ge.r_heel_strike) == len(truth.sched.right)  # incl. the initial stance at t = 0


@pytest.mark.slow
def test_analyze_paths_groups_levels_in_parallel(setup, tmp_path):
    folder, loaded, model, truth = setup
    st.write_bag(tmp_path / "fall", duration=12.0, custom={"ratio": "0.25", "outcome": "fall"})
    st.write_bag(tmp_path / "other", duration=12.0, custom={"ratio": "0.30", "outcome": "success"})
    trials, levels = analyze_paths([folder / "bag", tmp_path / "fall", tmp_path / "other"], str(loaded.path), workers=2)
    assert [t.outcome for t in trials] == ["success", "fall", "success"]
    assert [lv.ratio for lv in levels] == [0.25, 0.30]
    level = levels[0]
    assert level.cycles == 3 and level.fall is not None and level.fall.source.endswith("fall")
    np.testing.assert_allclose(level.bands["d_bp"].mean, trials[0].curves["d_bp"].mean(axis=0))


def test_a_refused_recording_leaves_the_others_analysed(setup, tmp_path):
    folder, loaded, _model, _truth = setup
    st.write_bag(tmp_path / "still", duration=12.0,
                 mutate=lambda name, stamps, rows: (stamps, 0 * rows if name.endswith("_ft") else rows))
    analysed = analyze_recordings([folder / "bag", tmp_path / "still", folder / "bag"], str(loaded.path), workers=2)
    assert [t.source for t in analysed.trials] == [str(folder / "bag")] * 2 and analysed.levels[0].cycles == 6
    (refused,) = analysed.refused
    assert refused.source == str(tmp_path / "still") and refused.reason.startswith(f"{tmp_path / 'still'}: no contact")
    with pytest.raises(RecordingRefused, match="still: no contact ever"):
        analyze_paths([folder / "bag", tmp_path / "still"], str(loaded.path), workers=1)


def _dies_on(loaded, model, job: str) -> str:
    """A `map_recordings` task whose process dies on the job "die" (as one killed, or out of memory, would)."""
    if job == "die":
        os._exit(9)
    return job.upper()


def test_a_worker_that_dies_fails_only_its_job(setup):
    _folder, loaded, _model, _truth = setup
    jobs = ["a", "b", "die", "c", "d"]
    done = []
    results = map_recordings(_dies_on, jobs, str(loaded.path), workers=2, on_crash=lambda job: f"lost {job}",
                             progress=lambda n, total: done.append((n, total)))
    assert results == ["A", "B", "lost die", "C", "D"]
    assert done[-1] == (5, 5) and [n for n, _ in done] == sorted(n for n, _ in done)
    with pytest.raises(WorkerDiedError, match="^die: the process working on it died"):
        map_recordings(_dies_on, jobs, str(loaded.path), workers=2)


@pytest.mark.parametrize("run", ["14/1", "24/1"])
def test_reemc_csv_through_the_pipeline(run):
    folder = DATA / "input" / "2021_02_19" / run
    lua = DATA / "reemc_conf" / "reemc.lua"
    if not folder.is_dir() or not lua.is_file():
        pytest.skip("eb_hum_bench data not present")
    loaded = load_robot_config("reemc")
    model = load_model(loaded, lua)
    result = analyze_trial(folder, loaded, model, AnalysisSettings(ratio=0.35 if run == "14/1" else 0.20))
    assert result.cycles >= 5
    touchdowns = len(result.gait_events.l_heel_strike) + len(result.gait_events.r_heel_strike)
    assert touchdowns >= {"14/1": 14, "24/1": 24}[run]  # at least the commanded steps
    if run == "14/1":  # the reference's own events: the right foot's (which define the cycles) agree within 4 samples
        from analysis.sources.gait_events_file import read_gait_events

        ref = read_gait_events(folder / "gaitEvents.yaml")
        for key in ("r_heel_strike", "r_toe_off"):
            ours = np.array(getattr(result.gait_events, key))
            for x in getattr(ref, key):
                assert np.min(np.abs(ours - x)) < 0.08, (key, x)
    mean_cycle = np.mean([b - a for a, b in result.cycle_times])
    assert 1.5 < mean_cycle < 2.5  # two ~1 s steps per cycle (Table I)


def test_cop_against_ground_truth_topic(tmp_path, setup):
    """The acceptance check of the simulated robot, on the synthetic bag's analytic ground-truth CoP topic."""
    from testkit.ground_truth import COP_TOPIC, horizontal_error, truth_on

    folder, loaded, model, truth = setup
    truth = st.write_bag(tmp_path / "gt", duration=8.0, extras=True)
    topics = BagTopics(extras=(COP_TOPIC,))
    trial = read_bag(tmp_path / "gt", topics, model.joint_names, rate=200.0)
    ev = detect_contacts(trial.t, trial.left.force[:, 2], trial.right.force[:, 2])
    full = preprocess(model, trial, ev.left, ev.right, torques=False)
    cfg = IndicatorConfig(leg_length=loaded.config.leg_length, wrench=wrench_convention(loaded, model, csv=False))
    ind = compute_indicators(model, full, ev.left, ev.right, cfg)
    gt = truth_on(trial, COP_TOPIC, trial.t)
    # the truth is sampled at 100 Hz and linearly interpolated: the CoP moves <= 0.1 m/s, so errors stay < 1 mm
    # except where the load jumps between feet (toe-off / touch-down)
    assert horizontal_error(ind.cop, gt, ev.left | ev.right) < 0.005
    n_td = ev.left_events.td_index.size + ev.right_events.td_index.size
    assert n_td == len(truth.sched.left) + len(truth.sched.right) - 2  # one touch-down per commanded step


def test_derive_velocities_ignores_recorded_ones(setup):
    import dataclasses

    folder, loaded, model, truth = setup
    trial = read_bag(folder / "bag", BagTopics.from_config(loaded.config), model.joint_names, rate=200.0)
    bogus = dataclasses.replace(trial, v=np.where(np.isnan(trial.v), np.nan, 3.0))  # the robot is in fact still
    kept = analyze_trial(bogus, loaded, model)
    derived = analyze_trial(bogus, loaded, model, AnalysisSettings(derive_velocities=True))
    assert max(row["max_abs_am_y"] for row in kept.table2) > 0.1
    assert max(row["max_abs_am_y"] for row in derived.table2) < 1e-6


def test_fall_trial_is_cut_at_the_tipping_time(setup, tmp_path):
    folder, loaded, model, truth = setup
    t_tilt = 8.0
    rate = 0.5  # rad/s

    def tip(name, stamps, rows):
        if name != "/base_imu":
            return stamps, rows
        rows = rows.copy()
        t = (stamps - stamps[0]) * 1e-9
        angle = np.clip(t - t_tilt, 0.0, None) * rate  # pitching forward at 0.5 rad/s from 8 s
        rows[:, 1], rows[:, 3] = np.sin(angle / 2), np.cos(angle / 2)
        return stamps, rows

    st.write_bag(tmp_path / "fall", duration=12.0, custom={"ratio": "0.25", "outcome": "fall"}, mutate=tip)
    result = analyze_trial(tmp_path / "fall", loaded, model)
    assert result.outcome == "fall" and result.detected_outcome == "fall" and not result.warnings
    # the tilt leaves its walking level (0 deg + the 0.5 deg onset margin) 17 ms after the rotation starts
    assert abs(result.tipping_time - (t_tilt + np.radians(0.5) / rate)) < 0.011
    level = analyze_level([result])
    fall = level.fall_cycle
    # the fall cycle starts at the last right toe-off before tipping (7.5 s), in the right swing (TO_R -> TD_R,
    # 0.7 s of a 2 s cycle): aligned to the trial's own cycles, it tips at 0.35 * (tipping - 7.5) / 0.7
    assert fall.start == 0.0 and fall.aligned_to == "the fall trial's own cycles"
    assert abs(fall.tipping - 0.35 * (result.tipping_time - 7.5) / 0.7) < 0.01
    assert fall.s[-1] == fall.tipping and np.all(np.diff(fall.s) > 0) and np.all(np.isfinite(fall.curves["d_bp"]))
    assert level.cycles == 0 and level.excluded == (f"{result.source}: fall",)
