"""EUROBENCH / eb_hum_bench CSV folder reader: synthetic folders, malformed inputs, the real REEM-C runs."""


import numpy as np
import pytest

from analysis import base_coordinates as bc
from analysis.sources.csv_folder import read_csv_folder
from analysis.sources.errors import SourceError
from tests.conftest import SHARED_DATA

DATA = SHARED_DATA / "tests" / "input" / "2021_02_19"
JOINTS = ("leg_left_1_joint", "leg_right_1_joint", "torso_1_joint")


def write_csv(path, header, rows):
    path.write_text(";".join(header) + "\n" + "\n".join(";".join(repr(float(x)) for x in r) for r in rows) + "\n")


def make_folder(folder, n=50, dt=0.02, with_events=False):
    folder.mkdir(parents=True, exist_ok=True)
    t = np.arange(n) * dt
    base = np.column_stack([0.1 * t, 0.02 * np.sin(t), 0.8 + 0 * t, 0.3 * t, 0.05 * np.sin(2 * t), -0.04 * t])
    dbase = np.column_stack([0.1 + 0 * t, 0.02 * np.cos(t), 0 * t, 0.3 + 0 * t, 0.1 * np.cos(2 * t), -0.04 + 0 * t])
    joints = np.column_stack([np.sin(t), 2 * np.cos(t), 0.5 * t])
    header = ["time", *bc.BASE_COLUMNS, *JOINTS]
    write_csv(folder / "pos.csv", header, np.column_stack([t, base, joints]))
    write_csv(folder / "vel.csv", header, np.column_stack([t, dbase, np.cos(t), -2 * np.sin(t), 0.5 + 0 * t]))
    wrench_header = ["time", "force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"]
    fz = 300 + 100 * np.sin(t)
    write_csv(folder / "ftl.csv", wrench_header, np.column_stack([t, 0 * t, 0 * t, fz, 1 + 0 * t, 2 + 0 * t, 0 * t]))
    # right sensor stamps are shifted by 10 ms: must be interpolated onto pos.csv's time base
    write_csv(folder / "ftr.csv", wrench_header, np.column_stack([t + 0.01, 0 * t, 0 * t, 10 * (t + 0.01), 0 * t, 0 * t, 0 * t]))
    if with_events:
        (folder / "gaitEvents.yaml").write_text("l_heel_strike: [0.0]\nl_toe_off: [0.5]\nr_heel_strike: [0.2]\nr_toe_off: []\n")
    return t, base, dbase, joints


def test_synthetic_folder_values(tmp_path):
    t, base, dbase, joints = make_folder(tmp_path / "run", with_events=True)
    order = ("torso_1_joint", "leg_left_1_joint")  # model order differs from the file's
    trial = read_csv_folder(tmp_path / "run", joint_names=order)
    np.testing.assert_allclose(trial.t, t)
    assert trial.joint_names == order
    np.testing.assert_allclose(trial.q[:, 7], joints[:, 2])
    np.testing.assert_allclose(trial.q[:, 8], joints[:, 0])
    np.testing.assert_allclose(trial.q[:, :3], base[:, :3])
    np.testing.assert_allclose(trial.v[:, :6], bc.base_velocity(base, dbase))
    np.testing.assert_allclose(trial.v[:, 6], 0.5)
    assert trial.a is None and trial.tau is None and trial.has_base_pose
    np.testing.assert_allclose(trial.left.torque[:, 1], 2.0)
    # interpolated: right fz = 10 * t exactly inside the shifted range
    np.testing.assert_allclose(trial.right.force[1:, 2], 10 * t[1:], atol=1e-9)
    assert trial.gait_events.r_heel_strike == (0.2,)


def test_default_joint_order_is_the_files(tmp_path):
    make_folder(tmp_path / "run")
    assert read_csv_folder(tmp_path / "run").joint_names == JOINTS


def test_eurobench_prefixed_names(tmp_path):
    make_folder(tmp_path / "run")
    for p in (tmp_path / "run").glob("*.csv"):
        p.rename(p.with_name("cond_1_run_2_" + p.name))
    assert read_csv_folder(tmp_path / "run").n == 50


def test_link_columns_stand_for_joints(tmp_path):
    make_folder(tmp_path / "run")
    for name in ("pos.csv", "vel.csv"):
        p = tmp_path / "run" / name
        p.write_text(p.read_text().replace("torso_1_joint", "torso_1_link"))
    trial = read_csv_folder(tmp_path / "run", joint_names=("torso_1_joint",))
    assert trial.q.shape == (50, 8)


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: (d / "ftr.csv").unlink(), "missing ftr.csv"),
        (lambda d: (d / "pos.csv").write_text((d / "pos.csv").read_text().replace("leg_right_1_joint", "xx")),
         "missing column 'leg_right_1_joint'"),
        (lambda d: (d / "pos.csv").write_text((d / "pos.csv").read_text().replace("base_link_ry", "yy")),
         "missing column 'base_link_ry'"),
        (lambda d: (d / "ftl.csv").write_text((d / "ftl.csv").read_text().rsplit(";", 3)[0] + "\n"), "truncated"),
        (lambda d: (d / "ftl.csv").write_text((d / "ftl.csv").read_text().replace("300.0", "nan", 1)), "non-finite"),
        (lambda d: (d / "vel.csv").write_text((d / "vel.csv").read_text().replace("time", "t")), "missing column 'time'"),
    ],
)
def test_malformed_inputs(tmp_path, edit, match):
    make_folder(tmp_path / "run")
    edit(tmp_path / "run")
    with pytest.raises(SourceError, match=match):
        read_csv_folder(tmp_path / "run", joint_names=JOINTS)


@pytest.mark.parametrize("kind, stamp, match", [("dup", 0.02, "duplicate time"), ("back", 0.01, "non-monotonic time")])
def test_bad_stamps(tmp_path, kind, stamp, match):
    make_folder(tmp_path / "run")
    p = tmp_path / "run" / "pos.csv"
    lines = p.read_text().splitlines()
    cells = lines[3].split(";")
    cells[0] = repr(stamp)
    lines[3] = ";".join(cells)
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(SourceError, match=match) as err:
        read_csv_folder(tmp_path / "run")
    assert "pos.csv" in str(err.value)


def test_not_a_folder(tmp_path):
    with pytest.raises(SourceError, match="not a directory"):
        read_csv_folder(tmp_path / "nope")


@pytest.mark.parametrize("run", ["14/1", "14/2", "24/1", "24/4"])
def test_real_reemc_runs(run):
    folder = DATA / run
    if not folder.is_dir():
        pytest.skip("eb_hum_bench data not present")
    trial = read_csv_folder(folder)
    assert trial.q.shape == (trial.n, 7 + 102) and trial.v.shape == trial.a.shape == trial.tau.shape == (trial.n, 108)
    assert trial.joint_names[0] == "leg_left_1_joint"
    np.testing.assert_allclose(np.linalg.norm(trial.q[:, 3:7], axis=1), 1.0, atol=1e-12)
    total = trial.left.force[:, 2] + trial.right.force[:, 2]
    assert 600 < np.median(total) < 720  # ~68 kg robot (eurobench.md §2)
    assert (run == "14/1") == (trial.gait_events is not None)
