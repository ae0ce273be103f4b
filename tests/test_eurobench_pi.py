"""The reference-PI mode's parts on their own: statistics, phase split and crop, file text, robot.yaml, the CLI.

The whole mode against the reference's outputs is `test_run_i3sa_parity.py`; here each rule of the reference is
checked on small cases where the right answer is known by hand, and the command line on bad input.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
import yaml

from analysis.eurobench_pi import statistics as st
from analysis.eurobench_pi.cli import main, parse
from analysis.eurobench_pi.documents import scalar, text, vector
from analysis.eurobench_pi.gait_split import PHASE_KEYS, crop, foot_contact, split
from analysis.eurobench_pi.robot_yaml import read_robot_yaml
from analysis.gait_events import GaitEvents
from analysis.phases import Phase
from analysis.sources.errors import SourceError
from testkit.shared_data import SHARED_DATA

DATA = SHARED_DATA / "tests"
RUN = DATA / "input/2021_02_19/14/1"
needs_data = pytest.mark.skipif(not (RUN / "gaitEvents.yaml").is_file(), reason="eb_hum_bench data not present")
L, R, D, FL, FR = Phase.SS_L, Phase.SS_R, Phase.DS, Phase.DS_FL, Phase.DS_FR


def test_simpson_is_exact_for_cubics_on_an_odd_count_and_averages_two_rules_on_an_even_count():
    x = np.arange(5.0)
    assert st.simpson(x**3) == pytest.approx(4.0**4 / 4)  # unit spacing, no dt
    # 0, 1, 4, 9: (Simpson on 0..2 + trapezoid 2..3 + trapezoid 0..1 + Simpson on 1..3) / 2 = 55/6, not 9
    assert st.simpson(np.arange(4.0) ** 2) == pytest.approx(55 / 6)
    assert st.simpson(np.array([2.0, 4.0])) == pytest.approx(3.0)
    assert st.simpson(np.array([7.0])) == 0.0


def test_aggregate_is_mean_and_sample_sd_zero_for_all_zeros_undefined_sd_for_one_step():
    assert st.mean_sd([1.0, 2.0, 4.0]) == pytest.approx([7 / 3, np.std([1, 2, 4], ddof=1)])
    assert st.mean_sd([0.0, 0.0]) == [0.0, 0.0]
    mean, sd = st.mean_sd([3.0])
    assert mean == 3.0 and math.isnan(sd)


def test_step_figures_take_each_step_then_aggregate():
    x = np.array([1.0, -1.0, 3.0, 5.0, -2.0, 4.0])
    steps = [np.array([0, 1]), np.array([3, 4, 5])]
    assert st.step_min_max(x, steps) == [st.mean_sd([-1.0, -2.0]), st.mean_sd([1.0, 5.0])]
    np.testing.assert_allclose(st.step_percentage(x, steps), [st.mean_sd([50.0, 200 / 3]), st.mean_sd([50.0, 100 / 3])])
    np.testing.assert_allclose(st.step_mean(x, steps), st.mean_sd([0.0, 7 / 3]))


def test_heel_strikes_pair_with_toe_offs_by_position():
    t = np.arange(10) * 0.1
    assert foot_contact(t, (0.0, 0.5), (0.3,)).tolist() == [1, 1, 1, 0, 0, 1, 1, 1, 1, 1]
    # a toe-off listed before its strike clears the contact before that strike (the reference's pairing)
    assert foot_contact(t, (0.4,), (0.2,)).tolist() == [0] * 10


def phases(*runs: tuple[Phase, int]) -> np.ndarray:
    return np.concatenate([np.full(n, code, dtype=np.int8) for code, n in runs])


def test_crop_drops_the_first_right_half_step_and_the_last_single_support():
    phase = phases((D, 3), (R, 4), (FR, 2), (L, 4), (FL, 2), (R, 4), (FR, 2), (L, 3), (D, 3))
    front, back = crop(phase)
    assert front == 6 and back == 20  # keep 7..20: from the DS after the first right step to the last DS


def test_crop_keeps_the_start_when_the_left_foot_has_the_first_single_support():
    phase = phases((D, 3), (L, 4), (FL, 2), (R, 4), (FR, 2), (L, 3), (D, 3))
    assert crop(phase)[0] == -1  # the reference's quirk: nothing cropped at the front


def events_for(phase: np.ndarray, t: np.ndarray) -> GaitEvents:
    left = np.isin(phase, (L, D, FL, FR))
    right = np.isin(phase, (R, D, FL, FR))

    def edges(mask):
        rise = [0] if mask[0] else []
        rise += (np.flatnonzero(mask[1:] & ~mask[:-1]) + 1).tolist()
        fall = (np.flatnonzero(~mask[1:] & mask[:-1]) + 1).tolist()
        return tuple(t[rise]), tuple(t[fall])

    (lhs, lto), (rhs, rto) = edges(left), edges(right)
    return GaitEvents(lhs, lto, rhs, rto)


def test_split_shifts_the_steps_inside_the_crop_to_the_kept_samples():
    phase = phases((D, 3), (R, 4), (FR, 2), (L, 4), (FL, 2), (R, 4), (FR, 2), (L, 3), (D, 3))
    t = np.arange(phase.size) * 0.02
    gait = split(t, events_for(phase, t), "gaitEvents.yaml")
    assert gait.keep == slice(7, 21)
    assert gait.phase.tolist() == phase[7:21].tolist()
    assert [s.tolist() for s in gait.steps["fl_single"]] == [[2, 3, 4, 5]]
    assert [s.tolist() for s in gait.steps["fr_single"]] == [[8, 9, 10, 11]]
    assert [s.tolist() for s in gait.steps["fr_double"]] == [[0, 1], [12, 13]]
    assert set(gait.steps) == set(PHASE_KEYS)


def test_split_refuses_a_run_the_reference_cannot_split():
    t = np.arange(20) * 0.02
    with pytest.raises(SourceError, match="no right heel strike"):
        split(t, GaitEvents((0.0,), (), (), ()), "g.yaml")
    flight = phases((D, 3), (R, 4), (FR, 2), (L, 4), (Phase.FLIGHT, 1), (R, 4), (FR, 2), (L, 3), (D, 3))
    t = np.arange(flight.size) * 0.02
    with pytest.raises(SourceError, match=r"no foot in contact at t = 0\.260 s"):
        split(t, events_for(flight, t), "g.yaml")


def test_files_read_as_the_references_vector_and_scalar_documents():
    assert text(vector([0.0416563, 0.01479024])) == "type: 'vector'\nvalue: [0.0416563 , 0.01479024]\n"
    assert text(vector([[100.0, 0.0], [0.0, 0.0]])) == "type: 'vector'\nvalue: [[100.,   0.], [  0.,   0.]]\n"
    assert text(vector(-17.76846168)) == "type: 'vector'\nvalue: -17.76846168\n"
    assert text(scalar(4.067061332914907)) == "type: 'scalar'\nvalue: 4.067061332914907\n"
    assert math.isnan(yaml.safe_load(text(vector([1.0, float("nan")])))["value"][1])


def test_robot_yaml_problems_name_the_file_and_the_key(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text("base_link: [a, b, c, d, e, f]\ngravity: [0, 0, -9.81]\nfoot_l: l\nfoot_r: r\nleg_length: 0.8\n"
                    "mass: 70\n")
    with pytest.raises(SourceError, match=r"robot\.yaml: missing key 'torso_link'"):
        read_robot_yaml(path)
    path.write_text(path.read_text() + "torso_link: torso_1_joint\n")
    assert read_robot_yaml(path).torso == "torso_1_link"


def test_both_call_forms_and_the_pi_name_of_the_docker_call_parse_to_the_same_files():
    names = ["robot.yaml", "m.lua", "pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv", "g.yaml", "out"]
    positional = parse(names)
    flags = parse(["run_i3sa.py", "--conf", "robot.yaml", "--model", "m.lua", "--pos", "pos.csv", "--vel", "vel.csv",
                   "--acc", "acc.csv", "--trq", "trq.csv", "--ftl", "ftl.csv", "--ftr", "ftr.csv", "--gait", "g.yaml",
                   "--out", "out"])
    assert vars(positional) == vars(flags) == vars(parse(["run_i3sa", *names]))


def test_a_wrong_argument_count_is_refused_with_the_expected_list(capsys):
    with pytest.raises(SystemExit) as exc:
        parse(["robot.yaml", "m.lua", "pos.csv"])
    assert exc.value.code == 2
    assert "expected 10 arguments (ROBOT_YAML MODEL POS VEL ACC TRQ FTL FTR GAIT_EVENTS OUT), got 3" in \
        capsys.readouterr().err


@needs_data
def test_a_missing_input_is_one_line_exit_2_and_nothing_written(tmp_path, capsys):
    out = tmp_path / "out"
    argv = [str(DATA / "reemc_conf/robot.yaml"), str(DATA / "reemc_conf/reemc.lua"), str(RUN / "pos.csv"),
            str(RUN / "vel.csv"), str(tmp_path / "acc.csv"), str(RUN / "trq.csv"), str(RUN / "ftl.csv"),
            str(RUN / "ftr.csv"), str(RUN / "gaitEvents.yaml"), str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"run_i3sa: {tmp_path / 'acc.csv'}: acc file not found"
    assert not out.exists()


@needs_data
def test_a_family_without_its_file_is_skipped_and_the_others_written(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["--conf", str(DATA / "reemc_conf/robot.yaml"), "--model", str(DATA / "reemc_conf/reemc.lua"),
            "--pos", str(RUN / "pos.csv"), "--vel", str(RUN / "vel.csv"), "--ftl", str(RUN / "ftl.csv"),
            "--ftr", str(RUN / "ftr.csv"), "--trq", str(RUN / "trq.csv"), "--gait", str(RUN / "gaitEvents.yaml"),
            "--out", str(out)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "skipped zero_moment_point: no acc file given" in err and "skipped center_of_mass: no acc file given" in err
    written = {p.stem for p in out.glob("*.yaml")}
    assert len(written) == 106 - 15 - 12
    assert not any(n.startswith(("zero_moment_point", "center_of_mass")) for n in written)


@needs_data
def test_a_robot_file_for_another_model_names_the_missing_link(tmp_path, capsys):
    conf = tmp_path / "robot.yaml"
    shutil.copy(DATA / "reemc_conf/robot.yaml", conf)
    conf.write_text(conf.read_text().replace("torso_link: 'torso_1_joint'", "torso_link: 'chest_joint'"))
    argv = [str(conf), str(DATA / "reemc_conf/reemc.lua"), *(str(RUN / f"{k}.csv") for k in
            ("pos", "vel", "acc", "trq", "ftl", "ftr")), str(RUN / "gaitEvents.yaml"), str(tmp_path / "out")]
    assert main(argv) == 2
    assert "torso link 'chest_link' is not a body of the model" in capsys.readouterr().err


def test_a_run_too_short_for_the_crop_is_refused():
    phase = phases((D, 3), (R, 2), (FR, 1), (L, 2), (D, 3))
    t = np.arange(phase.size) * 0.02
    with pytest.raises(SourceError, match="too few steps"):
        split(t, events_for(phase, t), "g.yaml")
