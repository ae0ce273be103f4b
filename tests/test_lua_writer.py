"""The export's RBDL Lua twin of a URDF model reads back (analysis.lua_model) as the same mass, CoM and foot poses."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from analysis.lua_model import load_lua_model
from analysis.pipeline import load_model
from conductor.results.eurobench.lua_writer import lua_model_text
from robot_config import load_robot_config


def test_sim_reemc_lua_twin_matches_the_urdf(tmp_path):
    loaded = load_robot_config("sim-reemc")
    robot = load_model(loaded)
    text = lua_model_text(robot)
    assert text is not None
    path = tmp_path / "sim.lua"
    path.write_text(text)
    twin = load_lua_model(path)
    urdf = robot.model
    assert abs(sum(i.mass for i in twin.inertias) - sum(i.mass for i in urdf.inertias)) < 1e-9
    names = [n for n in urdf.names[2:]]
    assert [n for n in twin.names[2:]] == names
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = pin.randomConfiguration(urdf, -0.5 * np.ones(urdf.nq), 0.5 * np.ones(urdf.nq))
        q[3:7] = pin.Quaternion(pin.exp3(rng.normal(size=3) * 0.3)).coeffs()
        d_urdf, d_twin = urdf.createData(), twin.createData()
        np.testing.assert_allclose(pin.centerOfMass(twin, d_twin, q), pin.centerOfMass(urdf, d_urdf, q), atol=1e-9)
        pin.forwardKinematics(urdf, d_urdf, q)
        pin.forwardKinematics(twin, d_twin, q)
        for foot in ("leg_left_6_joint", "leg_right_6_joint"):
            a, b = d_urdf.oMi[urdf.getJointId(foot)], d_twin.oMi[twin.getJointId(foot)]
            np.testing.assert_allclose(b.homogeneous, a.homogeneous, atol=1e-9)
