"""`i3sa export`: EUROBENCH naming, separator and header rules, and the round trip export -> `i3sa analyze` (CSV)."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re

import numpy as np
import pytest
import yaml

from analysis.base_coordinates import BASE_COLUMNS
from analysis.gait_events import KEYS as GAIT_KEYS
from analysis.names import TABLE2_KEYS
from analysis.pipeline import load_model
from analysis.trial_data import TrialData, Wrench
from conductor.results.analysis_service import analyze_session
from conductor.results.eurobench.csv_files import table
from conductor.results.eurobench.dataset import ExportError, export_session
from conductor.results.ranking import latest_run
from conductor.results.session_analysis import stored_levels
from db.store import Store
from robot_config import load_robot_config
from testkit import synthetic_trial as st
from testkit.shared_data import SHARED_DATA
from tests.cli_run import i3sa

EUROBENCH_CSV = re.compile(r"^cond_(\d+)_run_(\d+)_(jointStates|wrench_left|wrench_right|com|angularMomentum)\.csv$")
PLAN = [(0.25, "success"), (0.25, "success"), (0.30, "success"), (0.30, "fall")]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    folder = tmp_path_factory.mktemp("export")
    config = st.write_config(folder)
    loaded = load_robot_config(config)
    store = Store.open(f"sqlite:///{folder / 'store.db'}")
    robot = store.robot_for_config(loaded.config.name, config.read_text(), str(config), loaded.config.leg_length,
                                   loaded.config.mass)
    session = store.create_session(robot.id, "ada")
    for k, (ratio, outcome) in enumerate(PLAN):
        bag = folder / f"bag{k}"
        st.write_bag(bag, duration=12.0 + k, custom={"ratio": str(ratio), "outcome": outcome})
        trial = store.create_trial(session.id, level_index=round((ratio - 0.2) / 0.05), ratio=ratio,
                                   step_length=ratio * loaded.config.leg_length, step_count=12, step_time=1.0,
                                   attempt=k % 2 + 1, trial_number=k % 2 + 1)
        store.update_trial(trial.id, state="reset", outcome=outcome, bag_path=str(bag))
    analyze_session(store, session.id)
    out = folder / "dataset"
    result = export_session(store, session.id, out)
    levels = stored_levels(latest_run(store.analysis_runs(session.id)).results)
    store.close()
    return folder, config, loaded, out, result, levels


def read_csv(path):
    text = path.read_text()
    lines = text.splitlines()
    return text, lines[0].split(";"), [line.split(";") for line in lines[1:]]


@pytest.mark.slow
def test_eurobench_names_separator_and_headers(exported):
    _folder, _config, loaded, out, result, _levels = exported
    joints = load_model(loaded).joint_names
    assert [(r.condition, r.run, r.outcome) for r in result.runs] == [(1, 1, "success"), (1, 2, "success"),
                                                                      (2, 1, "success"), (2, 2, "fall")]
    csvs = sorted(p.name for p in out.glob("*.csv"))
    assert len(csvs) == 5 * len(PLAN) and all(EUROBENCH_CSV.match(name) for name in csvs)
    for cond, run in [(r.condition, r.run) for r in result.runs]:
        times = []
        for kind in ("jointStates", "wrench_left", "wrench_right", "com", "angularMomentum"):
            text, header, rows = read_csv(out / f"cond_{cond}_run_{run}_{kind}.csv")
            assert "," not in text  # `;` separates, and `repr` floats never hold a comma
            assert header[0] == "time" and all(h and h == h.strip() for h in header)
            assert all(len(row) == len(header) for row in rows) and all(cell != "" for row in rows for cell in row)
            times.append(np.array([float(row[0]) for row in rows]))
        assert all(np.array_equal(times[0], t) for t in times[1:])  # one time reference per run
        assert np.all(np.diff(times[0]) > 0)
        _text, header, _rows = read_csv(out / f"cond_{cond}_run_{run}_jointStates.csv")
        assert header[1:] == [f"{j}_{k}" for j in joints for k in ("pos", "vel", "acc")]
        assert read_csv(out / f"cond_{cond}_run_{run}_wrench_left.csv")[1][1:] == [
            "force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"]
        assert read_csv(out / f"cond_{cond}_run_{run}_com.csv")[1][1:] == ["x", "y", "z", "vel_x", "vel_y", "vel_z"]
        assert read_csv(out / f"cond_{cond}_run_{run}_angularMomentum.csv")[1][1:] == ["x", "y", "z"]
        events = yaml.safe_load((out / f"cond_{cond}_run_{run}_gaitEvents.yaml").read_text())
        assert list(events) == list(GAIT_KEYS) and all(isinstance(x, float) for v in events.values() for x in v)
        ref = out / "eb_hum_bench" / f"cond_{cond}_run_{run}"
        for name in ("pos", "vel", "acc", "trq"):
            assert read_csv(ref / f"{name}.csv")[1] == ["time", *BASE_COLUMNS, *joints]
        assert (ref / "gaitEvents.yaml").is_file() and (ref / "ftl.csv").is_file() and (ref / "ftr.csv").is_file()
    assert "step_length: " in (out / "condition_2.yaml").read_text().splitlines()[0]  # `key: value` lines
    condition = yaml.safe_load((out / "condition_2.yaml").read_text())
    assert condition["step_length"] == pytest.approx(0.30 * loaded.config.leg_length)
    assert (condition["step_duration"], condition["step_amount"]) == (1.0, 12)
    assert all(re.fullmatch(r"[a-z]+(_[a-z]+)*", key) for key in condition)
    info = yaml.safe_load((out / "robot_info.yaml").read_text())
    assert info["leg_length"] == loaded.config.leg_length and (out / "robot_info.urdf").is_file()
    robot_yaml = yaml.safe_load((out / "eb_hum_bench" / "robot.yaml").read_text())
    assert robot_yaml["base_link"] == list(BASE_COLUMNS) and robot_yaml["foot_l"] in joints
    assert (out / "eb_hum_bench" / robot_yaml["robotmodel"]).is_file()
    # the EUROBENCH I3SA protocol's input_files name (a URDF without a Lua twin keeps its format)
    assert robot_yaml["robotmodel"] == f"robot_model.{robot_yaml['modelformat']}"
    pi = yaml.safe_load((out / "pi" / "cond_1_run_2" / "min_d_bc.yaml").read_text())
    assert pi["type"] == "vector" and len(pi["label"]) == len(pi["value"]) == 3
    assert {p.stem for p in (out / "pi" / "cond_1").glob("*.yaml")} == set(TABLE2_KEYS)


def significant_digits(text: str) -> int:
    mantissa = text.lstrip("-").split("e")[0].replace(".", "").lstrip("0")
    return len(mantissa)


@pytest.mark.slow
def test_files_are_written_at_the_data_precision_and_state_frame_and_units(exported):
    """CSV and YAML at 9 significant digits (no float noise such as 0.11000000000000001); z up stated."""
    _folder, _config, loaded, out, _result, _levels = exported
    for path in [*out.glob("cond_1_run_1_*.csv"), *(out / "eb_hum_bench" / "cond_1_run_1").glob("*.csv")]:
        _text, _header, rows = read_csv(path)
        assert max(significant_digits(cell) for row in rows for cell in row) <= 9, path.name
        if path.name.endswith("jointStates.csv"):  # measured values keep their digits (not cut to a few decimals)
            assert any(significant_digits(cell) == 9 for row in rows for cell in row[1:])
    for path in [out / "condition_2.yaml", out / "robot_info.yaml", out / "index.yaml",
                 out / "cond_1_run_1_gaitEvents.yaml", out / "eb_hum_bench" / "robot.yaml",
                 out / "pi" / "cond_1" / "min_d_bc.yaml"]:
        numbers = re.findall(r"(?<![\w.])-?\d+\.\d+(?:e[-+]?\d+)?", path.read_text())
        assert numbers and max(significant_digits(n) for n in numbers) <= 9, path.name
    condition = (out / "condition_2.yaml").read_text()
    assert f"step_length: {float(format(0.30 * loaded.config.leg_length, '.9g'))!r}" in condition
    index = yaml.safe_load((out / "index.yaml").read_text())
    assert index["frame"]["up"] == "z" and index["frame"]["gravity"] == [0.0, 0.0, -9.81]
    assert "y up" in index["frame"]["eurobench_global_frame"]
    assert index["units"]["length"] == "m" and index["units"]["force"] == "N"
    assert "z up" in yaml.safe_load((out / "robot_info.yaml").read_text())["frame"]


@pytest.mark.slow
def test_round_trip_csv_analysis_gives_the_same_table2(exported):
    _folder, config, loaded, out, result, levels = exported
    for level, cond in zip(levels, (1, 2), strict=True):
        folders = [str(out / "eb_hum_bench" / f"cond_{r.condition}_run_{r.run}")
                   for r in result.runs if r.condition == cond and r.outcome == "success"]
        cli = i3sa("analyze", *folders, "--robot", str(config), "--ratio", repr(level.ratio), "--json",
                   "--workers", "1")
        assert cli.returncode == 0, cli.stderr
        (csv_level,) = json.loads(cli.stdout)["levels"]
        assert csv_level["cycles"] == level.cycles
        for key in TABLE2_KEYS:
            bag_mean, _sd = level.table2[key]
            assert math.isclose(csv_level["table2"][key]["mean"], bag_mean, rel_tol=1e-6, abs_tol=1e-12), key


@pytest.mark.slow
def test_index_names_the_rate_and_the_derived_columns_of_each_run(exported):
    """A bag carries positions and velocities, never accelerations: acc is derived, vel is not; CoM and momentum
    come from the model; the reference's sole wrenches are moved. Stated per run, with how."""
    from conductor.results.eurobench.provenance import AT_SOLE, MODEL, SPLINE_ACCELERATION

    _folder, _config, _loaded, out, result, _levels = exported
    index = yaml.safe_load((out / "index.yaml").read_text())
    assert index["rate_hz"] == 200.0 and index["reference_pi"] is None
    assert len(index["runs"]) == len(result.runs)
    for run in index["runs"]:
        derived = run["derived"]
        assert derived["jointStates"] == {"*_acc": SPLINE_ACCELERATION}  # *_vel recorded: not named
        assert derived["com"] == derived["angularMomentum"] == {"all": MODEL}
        assert derived["eb_hum_bench/ftl.csv"] == {"all": AT_SOLE}
        assert derived["eb_hum_bench/acc.csv"]["joints"] == SPLINE_ACCELERATION
        assert "joints" not in derived.get("eb_hum_bench/vel.csv", {})


def test_derived_columns_follow_what_the_recording_lacks():
    """Without recorded velocities the vel columns are named derived; recorded accelerations are not."""
    from conductor.results.eurobench.provenance import SPLINE_RATE, derived_columns

    n, nj = 20, 4
    zeros = np.zeros((n, 3))
    trial = TrialData(source="made", t=np.linspace(0, 1, n), joint_names=tuple(f"j{k}" for k in range(nj)),
                      q=np.zeros((n, 7 + nj)), v=np.zeros((n, 6 + nj)), a=None, tau=None,
                      left=Wrench(zeros, zeros), right=Wrench(zeros, zeros))
    with_all = derived_columns(dataclasses.replace(trial, a=np.zeros_like(trial.v), tau=np.zeros_like(trial.v)))
    assert "jointStates" not in with_all and "eb_hum_bench/trq.csv" not in with_all
    without_v = derived_columns(dataclasses.replace(trial, v=None))
    assert without_v["jointStates"]["*_vel"] == SPLINE_RATE
    assert without_v["eb_hum_bench/vel.csv"]["joints"] == SPLINE_RATE


@pytest.mark.slow
def test_export_at_the_reference_rate_with_its_pi_files(exported):
    """`--rate 50`: every CSV on a 50 Hz time base; `--pi`: each run's reference PI files under the protocol's
    names (the 106 of the reference's run 14/1 when the shared data are here), finite numbers."""
    folder, _config, _loaded, _out, _result, _levels = exported
    env = {**os.environ, "I3SA_DATABASE_URL": f"sqlite:///{folder / 'store.db'}"}
    cli = i3sa("export", "latest", "--out", str(folder / "at50"), "--rate", "50", "--pi", "--workers", "1", env=env)
    assert cli.returncode == 0, cli.stderr
    out = folder / "at50"
    index = yaml.safe_load((out / "index.yaml").read_text())
    assert index["rate_hz"] == 50.0 and index["reference_pi"] == "eb_hum_bench/cond_Y_run_Z/pi/"
    for path in [*out.glob("cond_1_run_1_*.csv"), *(out / "eb_hum_bench" / "cond_1_run_1").glob("*.csv")]:
        _text, _header, rows = read_csv(path)
        assert np.allclose(np.diff([float(row[0]) for row in rows]), 0.02), path.name
    pis = out / "eb_hum_bench" / "cond_2_run_1" / "pi"
    names = {p.name for p in pis.glob("*.yaml")}
    assert len(names) == 106
    reference = SHARED_DATA / "tests" / "output" / "2021_02_19" / "14" / "1"
    if reference.is_dir():
        assert names == {p.name for p in reference.glob("*.yaml")}
    for path in pis.glob("*.yaml"):
        doc = yaml.safe_load(path.read_text())
        values = np.asarray(doc["value"], dtype=float).ravel()
        assert doc["type"] in ("scalar", "vector") and values.size and np.all(np.isfinite(values)), path.name


@pytest.mark.parametrize("rate", ["0", "-5", "nan", "2001", "fast"])
def test_a_rate_out_of_bounds_is_refused_before_anything_is_read(rate, tmp_path):
    cli = i3sa("export", "latest", "--out", str(tmp_path / "x"), "--rate", rate)
    assert cli.returncode == 2 and "--rate" in cli.stderr and "expected a rate" in cli.stderr, cli.stderr
    assert not (tmp_path / "x").exists()


def test_empty_columns_are_refused():
    t = np.array([0.0, 0.1])
    with pytest.raises(ValueError, match="must be dropped"):
        table(("a", "b"), t, np.array([[1.0, np.nan], [2.0, np.nan]]))


def test_unknown_session_is_a_clear_error(tmp_path):
    store = Store.open(f"sqlite:///{tmp_path / 's.db'}")
    with pytest.raises(ExportError, match="no session"):
        export_session(store, "nope", tmp_path / "out")
    store.close()


@pytest.fixture(scope="module")
def sim_exported(tmp_path_factory):
    """Two walking trials of sim-reemc (the simulator's own walk, recorded offline the way its node publishes)."""
    from benchmarks import sim_recording as recording

    folder = tmp_path_factory.mktemp("sim-export")
    loaded = load_robot_config("sim-reemc")
    store = Store.open(f"sqlite:///{folder / 'store.db'}")
    robot = store.robot_for_config("sim-reemc", loaded.path.read_text(), str(loaded.path), loaded.config.leg_length,
                                   loaded.config.mass)
    session = store.create_session(robot.id, "ada")
    for k, ratio in enumerate((0.20, 0.25)):
        bag = folder / f"bag{k}"
        recording.write_sim_bag(bag, loaded, 6, ratio=ratio)
        trial = store.create_trial(session.id, level_index=k, ratio=ratio, step_length=ratio * loaded.config.leg_length,
                                   step_count=6, step_time=1.0, attempt=1, trial_number=1)
        store.update_trial(trial.id, state="reset", outcome="success", bag_path=str(bag))
    analyze_session(store, session.id)
    result = export_session(store, session.id, folder / "dataset")
    levels = stored_levels(latest_run(store.analysis_runs(session.id)).results)
    store.close()
    return loaded, folder / "dataset", result, levels


@pytest.mark.slow
def test_round_trip_of_a_walking_robot(sim_exported):
    """Reconstructed base, wrenches moved from the ankle sensors to the soles: the CSV analysis agrees to 1e-6."""
    loaded, out, result, levels = sim_exported
    assert all(lv.cycles >= 1 for lv in levels)
    from analysis.pipeline import AnalysisSettings, analyze_paths

    for level, run in zip(levels, result.runs, strict=True):
        _trials, (csv_level,) = analyze_paths([run.reference_folder], str(loaded.path),
                                              settings=AnalysisSettings(ratio=level.ratio), workers=1)
        assert csv_level.cycles == level.cycles
        for key in TABLE2_KEYS:
            bag_mean, _sd = level.table2[key]
            assert math.isclose(csv_level.table2[key]["mean"], bag_mean, rel_tol=1e-6, abs_tol=1e-12), key
        assert abs(level.table2["max_abs_am_y"][0]) > 1e-4  # the robot really moves
