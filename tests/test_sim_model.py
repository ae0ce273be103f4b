"""The authored biped models and their configs: masses, leg lengths, frames, sensor heights, joint order."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from robot_config.loader import load_robot_config
from sim.main import load
from sim.model import SENSOR_FRAMES, SOLE_FRAMES, SimModelError, load_sim_model
from sim.params import SimConfigError, params_from_config
from sim.urdf_writer import REEMC_SIZED, SMALL, urdf_text
from testkit.sim_process import CONFIGS, sim_config

MODELS = CONFIGS / "models"


@pytest.mark.parametrize("design, mass, leg", [(REEMC_SIZED, 77.5, 0.86), (SMALL, 30.0, 0.55)])
def test_models_have_the_published_size_and_frames(design, mass, leg):
    path = MODELS / f"{design.name}.urdf"
    assert path.read_text() == urdf_text(design), "regenerate with python -m sim.urdf_writer"
    sm = load_sim_model(path)
    assert sm.mass == pytest.approx(mass, rel=1e-6)
    assert sm.leg_length == pytest.approx(leg, abs=1e-6)
    assert sm.sensor_height == pytest.approx(design.wrench_sensor_height, abs=1e-9)
    assert sm.joint_names[:12] == tuple(f"leg_{s}_{i}_joint" for s in ("left", "right") for i in range(1, 7))
    assert len(sm.joint_names) == 22
    data = sm.model.createData()
    pin.framesForwardKinematics(sm.model, data, sm.neutral())
    for sole, sensor in zip(SOLE_FRAMES, SENSOR_FRAMES, strict=True):
        s, f = data.oMf[sm.model.getFrameId(sole)], data.oMf[sm.model.getFrameId(sensor)]
        assert s.translation[2] == pytest.approx(-leg, abs=1e-6)
        assert np.allclose(s.rotation, np.eye(3)) and np.allclose(f.rotation, np.eye(3))
        assert f.translation - s.translation == pytest.approx([0.0, 0.0, design.wrench_sensor_height], abs=1e-9)
    masses = {sm.model.names[i]: sm.model.inertias[i].mass for i in range(sm.model.njoints)}
    assert masses["torso_2_joint"] > masses["leg_left_3_joint"] > masses["leg_left_6_joint"] > 0


@pytest.mark.parametrize("robot", ["sim-reemc", "sim-small"])
def test_shipped_sim_configs_match_their_models(robot):
    sm, params = load(robot)
    loaded = load_robot_config(robot)
    assert params.leg_length == loaded.config.leg_length
    assert sm.sensor_height == pytest.approx(params.wrench_sensor_height, abs=1e-6)
    assert params.base_rate == 1000.0 and params.decimation(params.rate_joint_states) == 2


def test_bad_sim_configs_are_refused_with_the_key(tmp_path):
    with pytest.raises(SimConfigError, match="sim.rates.imu"):
        params_from_config(load_robot_config(sim_config(tmp_path, rates={"joint_states": 500, "wrench": 1000,
                                                                          "imu": 300})))
    with pytest.raises(SimConfigError, match="wrench_sensor_height"):
        load(str(sim_config(tmp_path, wrench_sensor_height=0.05)))
    with pytest.raises(SimConfigError, match="sim: missing"):
        params_from_config(load_robot_config("reemc"))
    with pytest.raises(SimModelError, match="not found"):
        load_sim_model(tmp_path / "nope.urdf")
