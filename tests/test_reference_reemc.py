"""The indicators reproduce eb_hum_bench's own outputs for REEM-C run 14/1 (its conventions, its bugs shown apart):
CP, FPE and CoP BoS distances, centroidal angular momentum, stance-foot angular velocity, CoM speed.

Reference conventions: its `gaitEvents.yaml` turned into per-frame phases with `searchsorted`, its cropping
(`truncate_gait(remove_ds=True, remove_hs=True)`) and per-phase step lists, its capture-point variant (V2), its
CoP convention (CSV wrench world-aligned at the sole centre), RBDL's 15-step FPE search. Reference values are
[mean, SD] over steps of the per-step min and max. Its double-support CoP is wrong twice (indicators.md §13.1 and
`environment.py` building both DS FootContacts with (force_l, force_r) as (force, moment)): the test shows that
our CoP differs there and that an emulation of both bugs gives the reference figures.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from analysis.gait_events import events_to_contacts
from analysis.indicators import (
    IndicatorConfig,
    WrenchConvention,
    compute_indicators,
    kinematic_samples,
    support_distances,
)
from analysis.model import eb_hum_bench_soles, load_robot_model
from analysis.phases import Phase
from analysis.sources.csv_folder import read_csv_folder
from tests.conftest import SHARED_DATA

DATA = SHARED_DATA / "tests"
RUN = DATA / "input/2021_02_19/14/1"
OUT = DATA / "output/2021_02_19/14/1"
pytestmark = pytest.mark.skipif(not (RUN / "gaitEvents.yaml").is_file(), reason="eb_hum_bench data not present")
TOL = 5e-4  # m; the spec asks for 5 mm, we reach < 0.3 mm
PHASES = {"fl_single": Phase.SS_L, "fr_single": Phase.SS_R, "fl_double": Phase.DS_FL, "fr_double": Phase.DS_FR}


def reference_steps(phase: np.ndarray) -> dict[str, list[np.ndarray]]:
    """eb_hum_bench's per-phase step index lists after `truncate_gait(remove_ds=True, remove_hs=True)`.

    Reproduces `crop_start_end_phases` / `crop_start_end_halfstep` / `truncate_step_list` including their
    quirk: when the first single support is on the left foot nothing is cropped at the front.
    """
    fl, fr = phase == Phase.SS_L, phase == Phase.SS_R
    n = phase.size
    start = min(int(np.argmax(fl)), int(np.argmax(fr))) - 1
    end = max(n - 1 - int(np.argmax(fl[::-1])), n - 1 - int(np.argmax(fr[::-1]))) + 1
    if fl[start + 1]:
        front = -1
    else:
        k = start + 1
        while fr[k]:
            k += 1
        front = k - 1
    last = fl if fl[end - 1] else fr
    back = end - 1
    while last[back]:
        back -= 1
    out = {}
    for key, code in PHASES.items():
        idx = np.flatnonzero(phase == code)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) != 1) + 1) if idx.size else []
        out[key] = [r for r in runs if r.min() >= front and r.max() <= back]
    return out


def step_stats(values: np.ndarray, steps: list[np.ndarray]) -> tuple[tuple[float, float], tuple[float, float], float]:
    mins = np.array([values[s].min() for s in steps])
    maxs = np.array([values[s].max() for s in steps])
    means = np.array([values[s].mean() for s in steps])
    return (mins.mean(), mins.std(ddof=1)), (maxs.mean(), maxs.std(ddof=1)), means.mean()


def reference(pi: str, stat: str, phase: str):
    return yaml.safe_load((OUT / f"{pi}_{stat}_bos_dist_{phase}.yaml").read_text())["value"]


@pytest.fixture(scope="module")
def run():
    robot = load_robot_model(DATA / "reemc_conf/reemc.lua", *eb_hum_bench_soles(DATA / "reemc_conf/robot.yaml"))
    trial = read_csv_folder(RUN, robot.joint_names)
    left, right = events_to_contacts(trial.gait_events, trial.t)
    wrench = WrenchConvention(world_aligned=True)
    config = IndicatorConfig(leg_length=0.85853, norm_mass=77.5, cp_variant="V2", fpe_solver="pattern15",
                             wrench=wrench, smoothing_lam=0.0101)
    ind = compute_indicators(robot, trial, left, right, config)
    return robot, trial, ind, reference_steps(ind.phase)


@pytest.mark.parametrize("phase", ["fl_single", "fr_single"])
@pytest.mark.parametrize(("name", "pi"), [("d_bc", "capture_point"), ("d_bf", "foot_placement_estimator")])
def test_single_support_distances_match_the_reference(run, phase, name, pi):
    _, _, ind, steps = run
    assert len(steps[phase]) >= 7
    (mn, mn_sd), (mx, mx_sd), avg = step_stats(getattr(ind, name), steps[phase])
    ref = reference(pi, "min_max", phase)
    assert mn == pytest.approx(ref[0][0], abs=TOL) and mn_sd == pytest.approx(ref[0][1], abs=TOL)
    assert mx == pytest.approx(ref[1][0], abs=TOL) and mx_sd == pytest.approx(ref[1][1], abs=TOL)
    assert avg == pytest.approx(reference(pi, "average", phase)[0], abs=TOL)


@pytest.mark.parametrize("phase", ["fl_double", "fr_double"])
@pytest.mark.parametrize(("name", "pi"), [("d_bc", "capture_point"), ("d_bf", "foot_placement_estimator")])
def test_double_support_distances_match_the_reference(run, phase, name, pi):
    _, _, ind, steps = run
    (mn, _), (mx, _), _ = step_stats(getattr(ind, name), steps[phase])
    ref = reference(pi, "min_max", phase)
    assert mn == pytest.approx(ref[0][0], abs=TOL) and mx == pytest.approx(ref[1][0], abs=TOL)


def test_bracketed_fpe_is_within_microns_of_the_pattern_search(run):
    robot, trial, ind, _ = run
    left, right = events_to_contacts(trial.gait_events, trial.t)
    config = IndicatorConfig(leg_length=0.85853, wrench=WrenchConvention(world_aligned=True), smoothing_lam=0.0101)
    ours = compute_indicators(robot, trial, left, right, config)
    ok = np.isfinite(ours.d_bf)
    assert np.max(np.abs(ours.d_bf[ok] - ind.d_bf[ok])) < 5e-5


def reference_cop(robot, trial, ind) -> np.ndarray:
    """eb_hum_bench `cop.py` + `create_contacts`, bugs included (module docstring)."""
    kin = kinematic_samples(robot, trial.q, trial.v, WrenchConvention(world_aligned=True))
    pl, pr = kin.sole_position
    fl, ml, fr, mr = trial.left.force, trial.left.torque, trial.right.force, trial.right.torque
    cop = np.column_stack([pr[:, 0] - mr[:, 1] / fr[:, 2], pr[:, 1] + mr[:, 0] / fr[:, 2], pr[:, 2]])
    left = ind.phase == Phase.SS_L
    cop[left] = np.column_stack([pl[:, 0] - ml[:, 1] / fl[:, 2], pl[:, 1] + ml[:, 0] / fl[:, 2], pl[:, 2]])[left]
    ds = ~left & (ind.phase != Phase.SS_R)
    f1 = f2 = fl  # both DS contacts get force_l as force ...
    m1 = m2 = fr  # ... and force_r as moment
    fz = f1[:, 2] + f2[:, 2]
    cop_ds = np.column_stack([(-m1[:, 1] - m2[:, 1] + f1[:, 2] * pl[:, 0] + f2[:, 2] * pr[:, 0]) / fz,
                              (m1[:, 0] + m2[:, 0] + (f1[:, 2] + f2[:, 2]) * pl[:, 1]) / fz, pr[:, 2]])
    cop[ds] = cop_ds[ds]
    return support_distances(robot, kin, ind.phase, cop[:, None, :])[:, 0]


def test_cop_distances_single_support_match_and_double_support_shows_the_reference_bugs(run):
    robot, trial, ind, steps = run
    bugged = reference_cop(robot, trial, ind)
    for phase in ("fl_single", "fr_single"):
        ref = reference("center_of_pressure", "min_max", phase)
        clean = [s[np.isfinite(ind.d_bp[s])] for s in steps[phase]]  # yaml events mark a foot at -60 N as loaded
        (mn, _), (mx, _), _ = step_stats(ind.d_bp, clean)
        assert mn == pytest.approx(ref[0][0], abs=TOL) and mx == pytest.approx(ref[1][0], abs=TOL)
    for phase in ("fl_double", "fr_double"):
        ref = reference("center_of_pressure", "min_max", phase)
        (mn_bug, _), (mx_bug, _), _ = step_stats(bugged, steps[phase])
        assert mn_bug == pytest.approx(ref[0][0], abs=2e-3) and mx_bug == pytest.approx(ref[1][0], abs=TOL)
        (mn, _), _, _ = step_stats(ind.d_bp, steps[phase])
        assert mn > 0.0 > ref[0][0]  # ours: the CoP stays inside the DS hull; the reference's leaves it


def reference_vector(name: str) -> np.ndarray:
    return np.asarray(yaml.safe_load((OUT / f"{name}.yaml").read_text())["value"], dtype=float)


@pytest.mark.parametrize("phase", list(PHASES))
def test_centroidal_angular_momentum_matches_rbdl(run, phase):
    """The reference exports per-step means of |H_C| (RBDL CalcCenterOfMass, not normalised despite its name)."""
    _, _, ind, steps = run
    h = np.abs(ind.am * 77.5 * 0.85853**2)
    per_step = np.array([h[s].mean(axis=0) for s in steps[phase]])
    ref = reference_vector(f"center_of_mass_average_normalized_ang_mom_{phase}")  # rows x, y, z: [mean, SD]
    np.testing.assert_allclose(per_step.mean(axis=0), ref[:, 0], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(per_step.std(axis=0, ddof=1), ref[:, 1], rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("phase", list(PHASES))
def test_stance_foot_angular_velocity_matches_rbdl(run, phase):
    _, _, ind, steps = run
    speed = np.linalg.norm(ind.foot_angular_velocity, axis=1)
    per_step = np.array([speed[s].mean() for s in steps[phase]])
    ref = reference_vector(f"foot_contact_velocity_aggregated_angular_velocity_{phase}")
    assert per_step.mean() == pytest.approx(ref[0], abs=1e-6)
    assert per_step.std(ddof=1) == pytest.approx(ref[1], abs=1e-6)


def test_com_speed_matches_rbdl(run):
    _, _, ind, steps = run
    every = np.concatenate([np.concatenate(v) for v in steps.values()])
    speed = np.linalg.norm(ind.vcom[every.min(): every.max() + 1], axis=1)  # the reference's cropped range
    ref = reference_vector("center_of_mass_avg_velocity_")
    assert speed.mean() == pytest.approx(ref[0], abs=1e-7)
    assert speed.std(ddof=1) == pytest.approx(ref[1], abs=1e-7)
