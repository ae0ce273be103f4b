"""Analysis of a simulated-robot recording against the simulator's ground truth (issue 6 acceptance).

The walk is precomputed by the simulator's own pure code and written into an MCAP bag the way `sim.node`
publishes it (`benchmarks.sim_recording`: sensor rates, noise, stamps, ground-truth topics) - no DDS needed.
Checks: CoP from the wrenches within 5 mm of `/sim/ground_truth/cop` (95th percentile), CoM within 5 mm of
`/sim/ground_truth/com`, one detected touch-down per commanded step.
"""

import pytest

from analysis.events import detect_contacts
from analysis.indicators import IndicatorConfig, compute_indicators
from analysis.pipeline import load_model, wrench_convention
from analysis.preprocess import preprocess
from analysis.sources.bag import BagTopics, read_bag
from benchmarks.sim_recording import write_sim_bag
from robot_config import load_robot_config
from testkit.ground_truth import COM_TOPIC, COP_TOPIC, horizontal_error, truth_on

NSTEPS = 6


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    loaded = load_robot_config("sim-reemc")
    bag = tmp_path_factory.mktemp("sim") / "trial"
    write_sim_bag(bag, loaded, NSTEPS)
    model = load_model(loaded)
    topics = BagTopics.from_config(loaded.config)
    trial = read_bag(bag, topics, model.joint_names, rate=200.0)
    ev = detect_contacts(trial.t, trial.left.force[:, 2], trial.right.force[:, 2])
    full = preprocess(model, trial, ev.left, ev.right, torques=False)
    cfg = IndicatorConfig(leg_length=loaded.config.leg_length, norm_mass=loaded.config.mass,
                          wrench=wrench_convention(loaded, model, csv=False))
    return trial, ev, compute_indicators(model, full, ev.left, ev.right, cfg)


def test_cop_within_5_mm_of_ground_truth(analysed):
    trial, ev, ind = analysed
    err = horizontal_error(ind.cop, truth_on(trial, COP_TOPIC, trial.t), ev.left | ev.right)
    assert err < 0.005, f"CoP 95th percentile error {err * 1000:.2f} mm"


def test_com_within_5_mm_of_ground_truth(analysed):
    trial, ev, ind = analysed
    err = horizontal_error(ind.com, truth_on(trial, COM_TOPIC, trial.t))
    assert err < 0.005, f"CoM 95th percentile error {err * 1000:.2f} mm"


def test_touchdowns_match_commanded_steps(analysed):
    _, ev, _ = analysed
    assert ev.left_events.td_index.size + ev.right_events.td_index.size == NSTEPS
