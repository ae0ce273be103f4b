"""A fall through the database, the report tables and the EUROBENCH export, and back through `i3sa analyze`.

The simulator's own walks and falls (sim-small, recorded offline the way its node publishes them): at 30 % two
successes and a fall in the second step, at 35 % a lone fall. Stored, analysed (`analyze_session`), exported;
then the export's CSV folders are analysed with their outcome from `index.yaml`.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

from analysis.names import TABLE2_KEYS
from conductor.results.analysis_service import analyze_session
from conductor.results.eurobench.dataset import export_session
from conductor.results.reports.tables import table2_csv, table2_markdown
from conductor.results.session_analysis import latest_run, stored_levels, stored_trials
from db.store import Store
from robot_config import load_robot_config
from tests.cli_run import i3sa

pytestmark = pytest.mark.slow
PLAN = [(0.30, "success", None), (0.30, "success", None), (0.30, "fall", 1), (0.35, "fall", 0)]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from benchmarks import sim_recording as recording

    folder = tmp_path_factory.mktemp("fall-export")
    loaded = load_robot_config("sim-small")
    store = Store.open(f"sqlite:///{folder / 'store.db'}")
    robot = store.robot_for_config("sim-small", loaded.path.read_text(), str(loaded.path), loaded.config.leg_length,
                                   loaded.config.mass)
    session = store.create_session(robot.id, "ada")
    truth = {}
    for k, (ratio, outcome, step) in enumerate(PLAN):
        bag = folder / f"bag{k}"
        steps = 6
        trial_sim = recording.record_sim_trial(bag, loaded, steps, ratio=ratio, step_time=0.9, fall_step=step,
                                               outcome=outcome, seed=k)
        trial = store.create_trial(session.id, level_index=round((ratio - 0.2) / 0.05), ratio=ratio,
                                   step_length=ratio * loaded.config.leg_length, step_count=steps, step_time=0.9,
                                   attempt=k % 3 + 1, trial_number=k + 1)
        store.update_trial(trial.id, state="reset", outcome=outcome, bag_path=str(bag))
        truth[trial.id] = trial_sim.fall_start
    analyze_session(store, session.id)
    run = latest_run(store.analysis_runs(session.id))
    out = folder / "dataset"
    result = export_session(store, session.id, out, workers=2)
    store.close()
    return loaded, out, result, stored_levels(run.results), stored_trials(run.results), truth


def test_the_stored_fall_is_aligned_and_has_its_own_table2_entry(exported):
    loaded, out, result, levels, trials, truth = exported
    first, second = levels
    fall_trial = next(t for t in trials if t.outcome == "fall" and math.isclose(t.ratio, 0.30))
    assert abs(fall_trial.tipping_time - truth[fall_trial.trial_id]) < 0.2
    assert first.cycles > 0 and first.fall.trial_id == fall_trial.trial_id
    # fell in its second step (the right swing): it starts at TO_R (s = 0) and tips before TD_R's mean place
    assert first.fall.s[0] == 0.0 and 0.0 < first.fall.tipping < first.double_support[0][0]
    assert first.fall.tipping_time == pytest.approx(fall_trial.tipping_time)
    assert first.fall.aligned_to == "successful cycles"
    assert set(first.fall.table2) == set(TABLE2_KEYS) and all(v is not None for v in first.fall.table2.values())
    # the lone fall at 35 % borrows the 30 % level's phases; that level has no successful statistics
    assert second.cycles == 0 and second.fall.aligned_to == "successful cycles at ratio 0.3"
    assert all(mean is None for mean, _sd in second.table2.values())
    md = table2_markdown(levels)
    assert "(30 %) fall, tipping at" in md and "(35 %) fall, tipping at" in md
    rows = [r.split(",") for r in table2_csv(levels).splitlines()[1:]]
    assert [r[-2] for r in rows] == ["successful", "fall", "successful", "fall"]


def test_pi_files_have_no_holes(exported):
    loaded, out, result, levels, trials, truth = exported
    by_trial = {r.trial_id: r for r in result.runs}
    for trial in trials:
        run = by_trial[trial.trial_id]
        folder = out / "pi" / f"cond_{run.condition}_run_{run.run}"
        for key in TABLE2_KEYS:
            doc = yaml.safe_load((folder / f"{key}.yaml").read_text())
            assert doc["value"] and all(np.isfinite(doc["value"])) and len(doc["label"]) == len(doc["value"])
            if trial.outcome == "fall":
                assert doc["label"][-1] == "fall_up_to_tipping"
    assert {p.stem for p in (out / "pi" / "cond_1").glob("*.yaml")} == set(TABLE2_KEYS)
    assert not (out / "pi" / "cond_2").exists()  # the lone fall's level has no successful trial: no level file
    for path in (out / "pi").rglob("*.yaml"):
        assert ".nan" not in path.read_text() and "[]" not in path.read_text(), path


def test_the_csv_folders_of_the_fall_level_give_its_statistics_and_its_fall(exported):
    loaded, out, result, levels, trials, truth = exported
    index = yaml.safe_load((out / "index.yaml").read_text())
    assert [r["outcome"] for r in index["runs"]] == [o for _, o, _ in PLAN]
    folders = [out / "eb_hum_bench" / f"cond_1_run_{k}" for k in (1, 2, 3)]
    cli = i3sa("analyze", *map(str, folders), "--robot", str(loaded.path), "--json", "--workers", "2")
    assert cli.returncode == 0, cli.stderr
    doc = json.loads(cli.stdout)
    assert [(t["outcome"], t["outcome_source"]) for t in doc["trials"]] == [("success", "index")] * 2 + [
        ("fall", "index")]
    (level,) = doc["levels"]
    stored = levels[0]
    assert level["ratio"] == pytest.approx(0.30) and level["cycles"] == stored.cycles
    for key in TABLE2_KEYS:
        assert level["table2"][key]["mean"] == pytest.approx(stored.table2[key][0], rel=1e-6, abs=1e-12), key
    fall = level["fall"]
    fall_id = next(r["trial_id"] for r in index["runs"] if r["condition"] == 1 and r["outcome"] == "fall")
    assert abs(fall["tipping_time"] - truth[fall_id]) < 0.2
    assert fall["tipping_fraction"] == pytest.approx(stored.fall.tipping, abs=0.01)
    assert fall["s"][-1] == fall["tipping_fraction"] and len(fall["curves"]["d_bp"]) == len(fall["s"])
    assert all(fall["table2"][k] is not None for k in TABLE2_KEYS)
