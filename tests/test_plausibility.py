"""Recordings checked for physics, not only shape (issue 29, item 2): each mistake a refusal or a named warning.

Damaged inputs are made here from a clean simulated walk (`benchmarks.sim_recording`, the simulator's own walk with
its sensor rates and noise), rewritten the way a broken driver, converter or recorder leaves it
(`tests.bag_edits`): feet swapped, a wrench clock 0.2 s off, torques in N·mm, joints in degrees, frozen joint
states, another robot's config or model, a bag cut before the walk ended stated a success. Every case runs
`i3sa analyze` in-process through the CLI. The controls (the clean walk, a clean fall, the real REEM-C runs of
eb_hum_bench) must pass every check without a warning.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from analysis.pipeline import AnalysisSettings, analyze_trial, load_model, prepare_trial
from analysis.preprocess import preprocess
from analysis.refusals import RecordingRefused
from benchmarks.sim_recording import record_sim_trial
from conductor.cli import main
from robot_config import load_robot_config
from tests.bag_edits import bag_times, rewrite, scaled_joints, scaled_torques, stamp_ns, with_stamp

WRENCHES = ("/left_ankle_ft", "/right_ankle_ft")
JOINTS = ("/joint_states",)
STEPS, RATIO = 6, 0.25
FACTS = {"step_count": str(STEPS), "step_length": f"{RATIO * 0.86:.4f}", "outcome": "success"}
REEMC_RUNS = Path("tests/input/2021_02_19")


def analyze(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, dict[str, Any], str]:
    """(exit status, the --json output, stderr) of `i3sa analyze ARGV --json`."""
    code = main(["analyze", *argv, "--json", "--workers", "1"])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, json.loads(out) if out.strip() else {}, err


@pytest.fixture(scope="module")
def sim(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Folder with `walk`: a clean simulated walk of 6 steps at 25 % stated a success with its steps, and `fall`:
    a clean simulated fall in the third step stated a fall."""
    folder = tmp_path_factory.mktemp("sim")
    loaded = load_robot_config("sim-reemc")
    record_sim_trial(folder / "recorded", loaded, STEPS, RATIO, 1.0)
    rewrite(folder / "recorded", folder / "walk", custom=FACTS)
    record_sim_trial(folder / "fall", loaded, STEPS, RATIO, 1.0, fall_step=2, outcome="fall")
    return folder


def damaged(sim: Path, tmp_path: Path, **changes: Any) -> list[str]:
    """`i3sa analyze` arguments for a rewritten copy of the clean walk (`tests.bag_edits.rewrite` keywords)."""
    return [str(rewrite(sim / "walk", tmp_path / "damaged", **changes)), "--robot", "sim-reemc"]


def findings(result: dict[str, Any], check: str) -> list[str]:
    """The trial's warnings of one check."""
    return [w for w in result["trials"][0]["warnings"] if w.startswith(f"{check}: ")]


@pytest.mark.parametrize("name", ["walk", "fall"])
def test_clean_simulated_trials_pass_every_check(sim: Path, capsys: pytest.CaptureFixture[str], name: str) -> None:
    code, result, err = analyze([str(sim / name), "--robot", "sim-reemc"], capsys)
    assert code == 0 and result["refused"] == [], err
    assert result["trials"][0]["warnings"] == [] and err == ""
    assert result["trials"][0]["outcome"] == ("success" if name == "walk" else "fall")


def test_reemc_runs_pass_every_check(shared_data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """All eight eb_hum_bench REEM-C runs, at their levels (runs 14: 35 %, runs 24: 20 %): no refusal, no warning."""
    model = str(shared_data / "tests/reemc_conf/reemc.lua")
    for level, ratio in (("14", "0.35"), ("24", "0.20")):
        runs = sorted(str(p) for p in (shared_data / REEMC_RUNS / level).iterdir() if p.is_dir())
        code, result, err = analyze([*runs, "--robot", "reemc", "--model", model, "--ratio", ratio], capsys)
        assert code == 0 and len(result["trials"]) == 4 and err == "", err
        assert all(t["warnings"] == [] for t in result["trials"])


@pytest.mark.parametrize("changes", [
    {"rename": {WRENCHES[0]: WRENCHES[1], WRENCHES[1]: WRENCHES[0]}},
    {"edit": lambda _topic, m: dataclasses.replace(
        m, name=[n.replace("left", "@").replace("right", "left").replace("@", "right") for n in m.name]),
     "edited": JOINTS},
], ids=["wrench topics swapped", "legs' joint names swapped"])
def test_swapped_feet_are_refused(sim: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                  changes: dict[str, Any]) -> None:
    code, result, err = analyze(damaged(sim, tmp_path, **changes), capsys)
    assert code == 2 and result["trials"] == []
    assert "refused:" in err and "feet-swapped: in 6 of 6 single-support phases" in err, err
    assert "below the stance foot by the joint angles" in err


@pytest.mark.parametrize("topics, shift_s, expected", [
    (WRENCHES, 0.2, ["/left_ankle_ft is 0.20 s behind /joint_states", "/right_ankle_ft is 0.20 s behind"]),
    (WRENCHES[:1], -0.2, ["/left_ankle_ft is 0.20 s ahead of /joint_states"]),
], ids=["both wrenches 0.2 s late", "left wrench 0.2 s early"])
def test_a_wrench_clock_offset_is_refused(sim: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                          topics: tuple[str, ...], shift_s: float, expected: list[str]) -> None:
    """0.2 s is inside the header-stamp checks' 0.25 s tolerance: only the contacts against the joints show it."""
    shift = round(shift_s * 1e9)
    code, _, err = analyze(damaged(sim, tmp_path, edit=lambda _t, m: with_stamp(m, shift), edited=topics), capsys)
    assert code == 2 and all(e in err for e in expected), err
    assert "stream-offset:" in err and "(median over 6 events; bound 0.1 s)" in err
    assert ("/right_ankle_ft" in err) == (len(topics) == 2)


def test_a_wrench_clock_offset_within_the_bound_passes(sim: Path, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    code, result, err = analyze(damaged(sim, tmp_path, edit=lambda _t, m: with_stamp(m, 40_000_000),
                                        edited=WRENCHES), capsys)
    assert code == 0 and result["trials"][0]["warnings"] == [], err


def test_foot_torques_in_newton_millimetres_are_refused(sim: Path, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = analyze(damaged(sim, tmp_path, edit=lambda _t, m: scaled_torques(m, 1000.0), edited=WRENCHES),
                           capsys)
    assert code == 2 and "torque-units: /left_ankle_ft: its torques put the CoP up to" in err
    assert "/right_ankle_ft: its torques" in err and "bound 0.43 m): torques in N·mm instead of N m?" in err


def _prepared(sim: Path) -> tuple[Any, Any, Any]:
    loaded = load_robot_config("sim-reemc")
    model = load_model(loaded)
    return loaded, model, prepare_trial(sim / "walk", loaded, model, AnalysisSettings())


@pytest.mark.parametrize("scale", [1.0, 1000.0], ids=["N m", "N·mm"])
def test_joint_torques_in_newton_millimetres_are_refused(sim: Path, scale: float) -> None:
    """The walk's inverse-dynamics torques as recorded efforts: as they are, then in N·mm."""
    loaded, model, prepared = _prepared(sim)
    events = prepared.events
    tau = preprocess(model, prepared.raw, events.left, events.right, torques=True).tau
    trial = dataclasses.replace(prepared.raw, tau=tau * scale)
    if scale == 1.0:
        assert not any(w.startswith("torque-units") for w in analyze_trial(trial, loaded, model).warnings)
        return
    with pytest.raises(RecordingRefused, match=r"torque-units: /joint_states \(effort\): leg_\w+ carries \d+ "
                                               r"\(read as N m\) at [\d.]+ s, more than 5 × m g l = 3269 N m"):
        analyze_trial(trial, loaded, model)


def test_joint_angles_in_degrees_are_refused(sim: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    degrees = 180 / math.pi
    code, _, err = analyze(damaged(sim, tmp_path, edit=lambda _t, m: scaled_joints(m, degrees, degrees),
                                   edited=JOINTS), capsys)
    assert code == 2 and "joint-units: /joint_states: joint angles up to" in err
    assert "past a full turn (2π)" in err and "joint angles in degrees instead of radians?" in err


def test_joint_rates_in_degrees_per_second_are_refused(sim: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = analyze(damaged(sim, tmp_path, edit=lambda _t, m: scaled_joints(m, 1.0, 180 / math.pi),
                                   edited=JOINTS), capsys)
    assert code == 2 and "joint-units: /joint_states (velocity): the recorded joint rates are 57.2" in err
    assert "joint rates in deg/s instead of rad/s?" in err


def _set_joint(name: str, value: float):
    def edit(_topic: str, m: Any) -> Any:
        position = np.asarray(m.position, dtype=float).copy()
        position[list(m.name).index(name)] = value
        return dataclasses.replace(m, position=position)
    return edit


def test_a_joint_outside_the_models_range_is_a_warning(sim: Path, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    code, result, err = analyze(damaged(sim, tmp_path, edit=_set_joint("arm_left_1_joint", 2.0), edited=JOINTS),
                                capsys)
    assert code == 0
    found = findings(result, "joint-range")
    assert len(found) == 1 and found[0].startswith("joint-range: /joint_states: arm_left_1_joint reaches 2.000 rad")
    assert "outside the model's range -3.000..1.500 rad by 0.500 (tolerance 0.1)" in found[0] and found[0] in err


def _frozen_after(topic_share: float, fields: tuple[str, ...]):
    """An edit holding every message from `topic_share` of the bag on at the first such message's values."""
    held: dict[str, Any] = {}

    def edit(topic: str, m: Any) -> Any:
        if stamp_ns(m) < held["cut"]:
            return m
        first = held.setdefault(topic, m)
        return dataclasses.replace(m, **{f: getattr(first, f) for f in fields})
    return held, edit


@pytest.mark.parametrize("share, refused", [(0.6, False), (0.3, True)], ids=["last 40 %", "last 70 %"])
def test_frozen_joint_states(sim: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], share: float,
                             refused: bool) -> None:
    """Joint states stuck at one message while the IMU goes on: a warning whose stretch no cycle uses, or a refusal
    when more than half the recording is frozen."""
    start, end = bag_times(sim / "walk")
    held, edit = _frozen_after(share, ("position", "velocity"))
    held["cut"] = start + share * (end - start)
    code, result, err = analyze(damaged(sim, tmp_path, edit=edit, edited=JOINTS), capsys)
    expected = "frozen-stream: /joint_states repeats one value for"
    assert expected in err and "while /base_imu changes at nearly every sample" in err
    if refused:
        assert code == 2 and "refused:" in err and "(70% of the recording" in err
        return
    assert code == 0
    frozen = findings(result, "frozen-stream")
    assert any("(40% of the recording: 5.6" in w and "no gait cycle overlapping it is used" in w for w in frozen)
    cut = held["cut"] * 1e-9 - start * 1e-9
    assert result["trials"][0]["cycles"] >= 1
    assert all(stop <= cut + 0.01 for _, stop in result["trials"][0]["cycle_times"])


def test_a_frozen_wrench_is_refused(sim: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    start, end = bag_times(sim / "walk")
    held, edit = _frozen_after(0.3, ("wrench",))
    held["cut"] = start + 0.3 * (end - start)
    code, _, err = analyze(damaged(sim, tmp_path, edit=edit, edited=WRENCHES[:1]), capsys)
    assert code == 2 and "frozen-stream: /left_ankle_ft repeats one value for" in err


def test_quiet_silences_a_physics_warning_not_the_json(sim: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    args = damaged(sim, tmp_path, edit=_set_joint("arm_left_1_joint", 2.0), edited=JOINTS)
    code = main(["-q", "analyze", *args, "--json", "--workers", "1"])
    out, err = capsys.readouterr()
    assert code == 0 and err == "" and findings(json.loads(out), "joint-range")


def test_another_robots_config_is_refused(sim: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The REEM-C-sized walk analysed as the 30 kg sim-small: the feet carry 2.58 times its weight."""
    code, _, err = analyze([str(sim / "walk"), "--robot", "sim-small"], capsys)
    assert code == 2 and "model-fit: the feet (/left_ankle_ft, /right_ankle_ft) carry a median 760 N, 2.58 times" in err
    assert "(30 kg × g = 294 N; expected 0.5..2): another robot's config" in err


def test_another_robots_model_is_refused(sim: Path, capsys: pytest.CaptureFixture[str]) -> None:
    small = Path(load_robot_config("sim-small").model_path)
    code, _, err = analyze([str(sim / "walk"), "--robot", "sim-reemc", "--model", str(small)], capsys)
    assert code == 2 and "the config's leg_length 0.86 m is not the model's 0.5500 m" in err, err


def test_recorded_joints_the_model_lacks_are_a_warning(sim: Path, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    def extra(_topic: str, m: Any) -> Any:
        return dataclasses.replace(m, name=[*m.name, "tail_joint"], position=np.append(m.position, 0.1),
                                   velocity=np.append(m.velocity, 0.0))
    code, result, err = analyze(damaged(sim, tmp_path, edit=extra, edited=JOINTS), capsys)
    assert code == 0
    assert findings(result, "model-fit") == ["model-fit: 1 of the 23 joints in /joint_states are not in the model "
                                             "(tail_joint): their motion is ignored (a reduced model, or another "
                                             "robot's?)"]


def test_steps_of_another_size_are_a_warning(sim: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The bag states 0.40 m steps; the joint angles show the 0.215 m the simulator walked."""
    code, result, _ = analyze(damaged(sim, tmp_path, custom={"step_length": "0.40"}), capsys)
    assert code == 0
    fit = findings(result, "model-fit")
    assert len(fit) == 1 and "the steps measured with this model are 0.215 m" in fit[0]
    assert "0.54 times the level's 0.400 m (expected 0.7..1.4)" in fit[0]


def test_a_success_cut_before_the_walk_ended_is_a_warning(sim: Path, tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    """The bag cut at 70 % of its length, its custom data still saying success."""
    start, end = bag_times(sim / "walk")
    code, result, err = analyze(damaged(sim, tmp_path, keep=lambda _t, ns: ns <= start + 0.7 * (end - start)), capsys)
    assert code == 0 and result["trials"][0]["outcome"] == "success"
    short = findings(result, "short-walk")
    assert short == [f"short-walk: counted as a success (custom_data) but the recording holds 5 touch-downs of the "
                     f"{STEPS} commanded steps and ends at 6.61 s: cut before the walk ended?"], short
    assert short[0] in err
