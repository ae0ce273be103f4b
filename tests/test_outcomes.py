"""Outcomes travel with the recording: precedence (user, events, custom data, index), detection, pooling.

Real bags written by the synthetic writer (MCAP and ROS 1), the simulator's own falls recorded offline, and the
shared REEM-C runs (no false fall; successes without any flag).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from analysis.cli import main
from analysis.outcomes import (
    EVENTS_TOPIC,
    SOURCE_CUSTOM_DATA,
    SOURCE_EVENTS,
    SOURCE_INDEX,
    DetectedOutcome,
    StatedOutcome,
    decide,
    detected_outcome,
    outcome_record,
    stated_in_recording,
)
from analysis.pipeline import AnalysisSettings, TrialFacts, analyze_paths, analyze_trial, load_model
from analysis.sources.bag import recording_meta
from robot_config import load_robot_config
from testkit import synthetic_trial as st


def outcome_event(outcome: str, **more) -> tuple[float, dict]:
    return 11.5, {"kind": "outcome", **outcome_record(outcome, more.pop("detected", None), more.pop("reason", ""),
                                                      more.pop("notes", ""), more.pop("tipping_time", None))}


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    folder = tmp_path_factory.mktemp("outcomes")
    config = st.write_config(folder)
    loaded = load_robot_config(config)
    return folder, config, loaded, load_model(loaded)


# --- the rules, on plain metadata --------------------------------------------------------------------------


def meta_with(events=(), **custom) -> dict[str, str]:
    return {**custom, EVENTS_TOPIC: json.dumps([[t, json.dumps(e)] for t, e in events])}


def test_events_win_over_custom_data_with_a_warning():
    stated, notes = stated_in_recording(meta_with([outcome_event("aborted")], outcome="success"))
    assert (stated.outcome, stated.source) == ("aborted", SOURCE_EVENTS)
    assert notes == ("metadata.yaml says outcome = 'success' but the recording's outcome event says 'aborted': "
                     "the event wins (metadata edited after recording?)",)
    stated, notes = stated_in_recording({"outcome": "fall", "notes": "left arm", "tipping_time": "2.5"})
    assert (stated.outcome, stated.source, stated.notes, stated.tipping_time, notes) == (
        "fall", SOURCE_CUSTOM_DATA, "left arm", 2.5, ())
    stated, _ = stated_in_recording({"format": "eurobench_csv", "outcome": "success"})
    assert stated.source == SOURCE_INDEX
    assert stated_in_recording({"outcome": "great"})[0] is None  # not a protocol outcome: nothing stated


def test_the_last_outcome_event_counts_and_other_events_are_ignored():
    events = [(1.0, {"kind": "note", "text": "x"}), (2.0, outcome_event("invalid", reason="tether")[1]),
              (3.0, {"kind": "outcome", **outcome_record("success", None, "", "", None)})]
    stated, _ = stated_in_recording(meta_with(events))
    assert stated.outcome == "success"
    stated, _ = stated_in_recording(meta_with(events[:2]))
    assert (stated.outcome, stated.reason) == ("invalid", "tether")


def test_detected_outcomes_and_the_cross_check():
    assert detected_outcome(True, "tilt", False, "", 0, 0, None).outcome == "fall"
    assert detected_outcome(False, "", True, "", 0, 10, None) == DetectedOutcome("unknown", "no complete gait cycle")
    assert detected_outcome(False, "", True, "", 3, 8, 10).why == "8 of 10 commanded steps"
    assert detected_outcome(False, "", False, "not on both feet", 3, 10, 10).outcome == "unknown"
    assert detected_outcome(False, "", True, "", 3, 10, 10).outcome == "success"
    unknown = decide(None, DetectedOutcome("unknown", "no complete gait cycle"))
    assert unknown.is_detected and not unknown.pooled
    assert unknown.warnings == ("outcome unknown (no complete gait cycle): left out of Table II",)
    said = decide(StatedOutcome("success", "user"), DetectedOutcome("fall", "base tilt 80°"))
    assert (said.outcome, said.detected) == ("success", "fall")  # a warning, never an override
    assert said.warnings == ("stated success (user), but the fall detector found a fall (base tilt 80°)",)
    assert decide(StatedOutcome("fall", "events"), DetectedOutcome("success", "at rest")).warnings[0].startswith(
        "stated fall (events), but the fall detector found none")


# --- bags ---------------------------------------------------------------------------------------------------


def test_an_aborted_bag_is_not_pooled_and_its_cycles_stay_for_inspection(synthetic, tmp_path):
    folder, config, loaded, _model = synthetic
    st.write_bag(tmp_path / "ok", duration=12.0, custom={"ratio": "0.25"}, events=[outcome_event("success")])
    st.write_bag(tmp_path / "cut", duration=12.0, custom={"ratio": "0.25", "outcome": "aborted"},
                 events=[outcome_event("aborted")])
    trials, (level,) = analyze_paths([tmp_path / "ok", tmp_path / "cut"], str(config), workers=1)
    assert [(t.outcome, t.outcome_source) for t in trials] == [("success", "events"), ("aborted", "events")]
    assert trials[1].cycles == 3 and len(trials[1].table2) == 3  # per-cycle values for inspection
    assert level.cycles == 3 and level.excluded == (f"{tmp_path / 'cut'}: aborted",)
    np.testing.assert_allclose(level.bands["d_bp"].mean, trials[0].curves["d_bp"].mean(axis=0))


def test_an_edited_metadata_loses_to_the_event_inside_the_bag(synthetic, tmp_path):
    folder, config, loaded, model = synthetic
    bag = tmp_path / "edited"
    st.write_bag(bag, duration=12.0, custom={"ratio": "0.25", "outcome": "success"},
                 events=[outcome_event("invalid", reason="wrong start position")])
    assert recording_meta(bag)["outcome"] == "success"
    result = analyze_trial(bag, loaded, model)
    assert (result.outcome, result.outcome_source) == ("invalid", "events")
    assert any("the event wins" in w for w in result.warnings)


@pytest.mark.slow
def test_a_ros1_bag_keeps_its_outcome_in_the_events(synthetic, tmp_path):
    """A conversion to ROS 1 drops the custom data; the final outcome event on /i3sa/events survives it."""
    folder, config, loaded, model = synthetic
    bag = tmp_path / "trial.bag"
    st.write_bag(bag, duration=12.0, storage="ros1", events=[outcome_event("interrupted")])
    result = analyze_trial(bag, loaded, model, AnalysisSettings(ratio=0.25))
    assert (result.outcome, result.outcome_source) == ("interrupted", "events")


def test_without_an_outcome_a_walk_ending_at_rest_is_a_detected_success(synthetic, tmp_path):
    folder, config, loaded, model = synthetic
    st.write_bag(tmp_path / "plain", duration=12.0, custom={"ratio": "0.25"})
    result = analyze_trial(tmp_path / "plain", loaded, model)
    assert (result.outcome, result.outcome_source, result.detected_outcome) == ("success", "detected", "success")
    assert result.outcome_detected and not result.warnings


def test_a_recording_cut_mid_walk_is_unknown_named_and_left_out(synthetic, tmp_path, capsys):
    folder, config, loaded, _model = synthetic

    def cut(name, stamps, rows):  # every stream ends at 7.0 s, in the middle of a step
        keep = stamps < stamps[0] + int(7.0e9)
        return stamps[keep], rows[keep]

    st.write_bag(tmp_path / "ok", duration=12.0, custom={"ratio": "0.25"})
    st.write_bag(tmp_path / "cut", duration=12.0, custom={"ratio": "0.25"}, mutate=cut)
    args = [str(tmp_path / "ok"), str(tmp_path / "cut"), "--robot", str(config), "--json", "--workers", "1"]
    assert main(args) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    ok, unknown = doc["trials"]
    assert (ok["outcome"], ok["detected"], ok["pooled"]) == ("success", True, True)
    assert (unknown["outcome"], unknown["detected"], unknown["pooled"]) == ("unknown", True, False)
    (level,) = doc["levels"]
    assert level["cycles"] == ok["cycles"] and level["excluded"] == [f"{tmp_path / 'cut'}: unknown"]
    [warning] = doc["warnings"]
    assert warning.startswith(f"{tmp_path / 'cut'}: outcome unknown (does not end at rest") and "Table II" in warning
    assert warning in captured.err


def test_the_user_states_outcomes_over_the_recording(synthetic, tmp_path, capsys):
    folder, config, loaded, _model = synthetic
    bag = tmp_path / "said"
    st.write_bag(bag, duration=12.0, custom={"ratio": "0.25", "outcome": "success"}, events=[outcome_event("success")])
    assert main([str(bag), "--robot", str(config), "--json", "--outcome", f"{bag}=invalid"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert (doc["trials"][0]["outcome"], doc["trials"][0]["outcome_source"]) == ("invalid", "user")
    assert doc["levels"][0]["cycles"] == 0
    assert main([str(bag), "--robot", str(config), "--outcome", f"{bag}=great"]) == 2
    assert "expected PATH=OUTCOME" in capsys.readouterr().err
    assert main([str(bag), "--robot", str(config), "--outcome", f"{tmp_path / 'other'}=fall"]) == 2
    assert "not given" in capsys.readouterr().err


# --- the simulator's falls, recorded offline the way its node publishes them ------------------------------------


@pytest.fixture(scope="module")
def sim_falls(tmp_path_factory):
    from benchmarks import sim_recording as recording

    folder = tmp_path_factory.mktemp("sim-falls")
    loaded = load_robot_config("sim-small")
    truth = {}
    for name, step in (("walk", None), ("fall0", 0), ("fall1", 1), ("fall2", 2)):
        trial = recording.record_sim_trial(folder / name, loaded, 6, ratio=0.30, step_time=0.9, fall_step=step,
                                           outcome=None, seed=7 + (step or 0))
        truth[name] = trial.fall_start
    trials, levels = analyze_paths([folder / n for n in truth], str(loaded.path), workers=2)
    return truth, trials, levels


@pytest.mark.slow
def test_simulated_falls_are_detected_with_their_tipping_time(sim_falls):
    truth, trials, (level,) = sim_falls
    walk, *falls = trials
    assert (walk.outcome, walk.outcome_source) == ("success", "detected") and walk.tipping_time is None
    for result, name in zip(falls, list(truth)[1:], strict=True):
        assert (result.outcome, result.outcome_source) == ("fall", "detected"), result.fall_detail
        assert abs(result.tipping_time - truth[name]) < 0.2, (name, result.tipping_time, truth[name])
    assert level.cycles == walk.cycles >= 1 and level.fall is falls[0]


@pytest.mark.slow
def test_the_fall_is_drawn_aligned_to_the_phases_it_reached(sim_falls):
    truth, trials, (level,) = sim_falls
    fall = level.fall_cycle
    layout = level.layout
    # fall0 tipped in the first swing, of the left foot (the simulator steps left first): its cycle starts at that
    # TO_L, which sits at the level's mean TO_L position, and it tips within the SS-R phase that follows
    assert fall.aligned_to == "successful cycles" and fall.start == pytest.approx(layout.fractions[2])
    assert layout.fractions[2] < fall.tipping < layout.fractions[3]
    expected = layout.fractions[2] + (layout.fractions[3] - layout.fractions[2]) * (
        trials[1].tipping_time - dict(trials[1].fall_segment.window.events)["to_l"]) / layout.durations[2]
    assert fall.tipping == pytest.approx(min(expected, layout.fractions[3]))
    assert fall.s[-1] == fall.tipping and all(np.isfinite(v).all() for v in fall.curves.values())
    assert fall.table2_window == "up to tipping (no right swing reached)"
    assert abs(fall.table2["min_d_bp"]) < 0.01  # the CoP is at the sole edge when it tips


# --- the shared REEM-C runs ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_the_eight_reemc_runs_are_successes_without_any_flag(shared_data):
    """Each at its level: the folders are named by their step count, 14 steps at 35 % and 24 at 20 % (Table I)."""
    loaded = load_robot_config("reemc")
    ratios = {14: 0.35, 24: 0.20}
    runs = [(steps, run) for steps in ratios for run in (1, 2, 3, 4)]
    paths = [shared_data / "tests/input/2021_02_19" / f"{steps}/{run}" for steps, run in runs]
    trials, levels = analyze_paths(paths, str(loaded.path), str(shared_data / "tests/reemc_conf/reemc.lua"),
                                   facts=[TrialFacts(ratio=ratios[steps]) for steps, _ in runs])
    falls = [t.source for t in trials if t.detected_outcome == "fall"]
    print(f"\nfalse falls on the shared REEM-C runs: {len(falls)} of {len(trials)}")
    assert falls == []
    assert [(t.outcome, t.outcome_source, t.warnings) for t in trials] == [("success", "detected", ())] * 8
    assert len(levels) == 2 and sum(lv.cycles for lv in levels) == sum(t.cycles for t in trials)


def test_an_export_index_states_the_outcome_of_its_csv_folders(tmp_path):
    from analysis.sources.export_index import export_run_meta, run_numbers

    run = tmp_path / "eb_hum_bench" / "cond_2_run_3"
    run.mkdir(parents=True)
    assert run_numbers(run) == (2, 3) and export_run_meta(run) == {}
    (tmp_path / "index.yaml").write_text(yaml.safe_dump({"runs": [
        {"condition": 2, "run": 3, "trial_id": 9, "ratio": 0.3, "outcome": "fall", "tipping_time": 2.5}]}))
    (tmp_path / "condition_2.yaml").write_text(yaml.safe_dump({"step_length": 0.165, "step_count": 7}))
    meta = export_run_meta(run)
    assert {k: meta[k] for k in ("outcome", "ratio", "trial_id", "tipping_time", "step_length", "step_count")} == {
        "outcome": "fall", "ratio": "0.3", "trial_id": "9", "tipping_time": "2.5", "step_length": "0.165",
        "step_count": "7"}
    (tmp_path / "index.yaml").write_text("runs: [unclosed")
    with pytest.raises(ValueError, match="index.yaml: cannot read the export index"):
        export_run_meta(run)
