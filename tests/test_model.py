"""RobotModel: sole frames added to a Lua model or taken from a URDF, sole polygons, errors naming the culprit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from analysis.model import (
    ModelError,
    SoleFrame,
    SoleSpec,
    eb_hum_bench_soles,
    load_robot_model,
    robot_model_from_config,
)
from tests.conftest import SHARED_DATA

CONF = SHARED_DATA / "tests" / "reemc_conf"
FIXTURES = Path(__file__).parent / "fixtures"
needs_data = pytest.mark.skipif(not (CONF / "reemc.lua").is_file(), reason="eb_hum_bench data not present")


@needs_data
def test_reemc_sole_frames_are_level_and_a_leg_length_below_the_base():
    robot = load_robot_model(CONF / "reemc.lua", *eb_hum_bench_soles(CONF / "robot.yaml"))
    data = robot.create_data()
    pin.framesForwardKinematics(robot.model, data, pin.neutral(robot.model))
    for sole, y in ((robot.left_sole, 0.075), (robot.right_sole, -0.075)):
        np.testing.assert_allclose(data.oMf[sole].rotation, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(data.oMf[sole].translation, [0.0, y, -0.74353 - 0.12], atol=1e-12)
    np.testing.assert_allclose(robot.left_polygon, [[-0.09, -0.06], [0.12, -0.06], [0.12, 0.08], [-0.09, 0.08]])
    np.testing.assert_allclose(robot.right_polygon, [[-0.09, -0.08], [0.12, -0.08], [0.12, 0.06], [-0.09, 0.06]])
    assert robot.mass == pytest.approx(68.61622, abs=1e-6)
    assert robot.model.frames[robot.left_foot].name == "leg_left_6_link"
    assert len(robot.joint_names) == 102 and robot.joint_names[0] == "leg_left_1_joint"


@needs_data
def test_sole_corners_map_to_their_world_positions():
    left, right = eb_hum_bench_soles(CONF / "robot.yaml")
    robot = load_robot_model(CONF / "reemc.lua", left, right)
    data = robot.create_data()
    q = pin.neutral(robot.model)
    q[7:] = np.random.default_rng(3).uniform(-0.4, 0.4, robot.model.nq - 7)
    pin.framesForwardKinematics(robot.model, data, q)
    foot, sole = data.oMf[robot.left_foot], data.oMf[robot.left_sole]
    world_from_foot = np.array([foot.act(np.asarray(c)) for c in left.corners])
    world_from_sole = np.array([sole.act(np.array([x, y, 0.0])) for x, y in robot.left_polygon])
    dist = np.linalg.norm(world_from_foot[:, None] - world_from_sole[None], axis=2)
    assert np.all(dist.min(axis=1) < 1e-12)


def test_urdf_robot_from_config_uses_its_sole_frames():
    from robot_config import load_robot_config

    loaded = load_robot_config("sim-reemc")
    robot = robot_model_from_config(loaded)
    assert robot.model.frames[robot.left_sole].name == "left_sole_link"
    assert robot.model.frames[robot.left_foot].type == pin.FrameType.BODY
    assert robot.mass == pytest.approx(sum(i.mass for i in robot.model.inertias))
    np.testing.assert_allclose(robot.left_polygon, np.asarray(loaded.config.sole.left))


def test_lua_without_soles_needs_sole_specs(tmp_path):
    spec = SoleSpec("leg_left_foot_link", (0.0, 0.0, 0.0), ((0.1, 0.05, 0.0), (-0.1, 0.05, 0.0), (-0.1, -0.05, 0.0)))
    with pytest.raises(ModelError, match="foot frame 'nope' not in the model"):
        load_robot_model(FIXTURES / "two_link_biped.lua", SoleSpec("nope", (0, 0, 0), spec.corners), spec)
    with pytest.raises(ModelError, match="not in the sole plane"):
        bent = SoleSpec("leg_right_foot_link", (0, 0, 0), ((0.1, 0, 0.0), (0, 0.1, 0.0), (0, 0, 0.1)))
        load_robot_model(FIXTURES / "two_link_biped.lua", spec, bent)
    with pytest.raises(ModelError, match="both soles as existing frames or both"):
        load_robot_model(FIXTURES / "two_link_biped.lua", spec, SoleFrame("x", ((0, 0), (1, 0), (0, 1))))
    with pytest.raises(ModelError, match="model file not found"):
        load_robot_model(tmp_path / "missing.urdf", spec, spec)
    (tmp_path / "m.sdf").write_text("")
    with pytest.raises(ModelError, match="unknown model format"):
        load_robot_model(tmp_path / "m.sdf", spec, spec)


def test_sole_mount_of_the_reemc_config_matches_eb_hum_bench_soles(shared_data):
    """`reemc.yaml`'s `model.sole_mount` puts the soles where eb_hum_bench's robot.yaml does, on PAL's Lua model."""
    from analysis.model import eb_hum_bench_soles, robot_model_from_config
    from robot_config import load_robot_config

    conf = shared_data / "tests" / "reemc_conf"
    loaded = load_robot_config("reemc")
    mounted = robot_model_from_config(loaded, model_path=conf / "reemc.lua")
    reference = robot_model_from_config(loaded, model_path=conf / "reemc.lua", soles=eb_hum_bench_soles(conf / "robot.yaml"))
    q = pin.neutral(mounted.model)
    placements = []
    for model in (mounted, reference):
        data = model.create_data()
        pin.framesForwardKinematics(model.model, data, q)
        placements.append([data.oMf[f].homogeneous.copy() for f in model.sole_frames])
    for a, b in zip(*placements, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-12)
    np.testing.assert_allclose(mounted.left_polygon, reference.left_polygon, atol=1e-12)
    np.testing.assert_allclose(mounted.right_polygon, reference.right_polygon, atol=1e-12)


def test_a_given_sole_beside_the_models_own_frame_of_that_name_is_kept_apart(tmp_path):
    """A URDF with its own `left_sole_link` and a sole given elsewhere (the reference's robot.yaml): the given one
    is added under a free name and is the sole; given at the very place, the model's own frame is the sole."""
    import pinocchio as pin

    from analysis.model import SoleSpec, load_robot_model
    from testkit import synthetic_trial as st

    urdf = st.write_biped(tmp_path)
    plain = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())

    def spec(side: str, point=None) -> SoleSpec:
        sole = plain.frames[plain.getFrameId(f"{side}_sole_link")]
        foot = plain.frames[sole.parentFrame]
        own = foot.placement.actInv(sole.placement)
        assert np.allclose(own.rotation, np.eye(3))  # the synthetic biped's soles are aligned with its feet
        at = tuple(own.translation) if point is None else point
        corners = tuple((at[0] + dx, at[1] + dy, at[2]) for dx, dy in ((0.1, 0.05), (-0.1, 0.05), (-0.1, -0.05),
                                                                       (0.1, -0.05)))
        return SoleSpec(foot_frame=foot.name, point=at, corners=corners)

    robot = load_robot_model(urdf, spec("left", (0.02, 0.0, -0.07)), spec("right", (0.02, 0.0, -0.07)))
    left = robot.model.frames[robot.sole_frames[0]]
    assert left.name == "left_sole_link_given" and robot.model.existFrame("left_sole_link")
    foot = robot.model.frames[left.parentFrame]
    assert np.allclose(foot.placement.actInv(left.placement).translation, (0.02, 0.0, -0.07))
    robot = load_robot_model(urdf, spec("left"), spec("right"))
    assert [robot.model.frames[f].name for f in robot.sole_frames] == ["left_sole_link", "right_sole_link"]


def test_sole_axes_read_from_the_corners_of_a_reference_robot_yaml():
    """REEM-C's foot link has x down through the sole and z forward; a z-up foot link reads as z up, x forward;
    corners off any one plane of the link's axes are refused by name."""
    from analysis.model import ModelError, sole_axes

    reemc = ((0.12, 0.08, -0.09), (0.12, 0.08, 0.12), (0.12, -0.06, 0.12), (0.12, -0.06, -0.09))
    assert sole_axes((0.12, 0.0, 0.0), reemc) == ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    flat = ((0.12, 0.05, -0.06), (-0.08, 0.05, -0.06), (-0.08, -0.05, -0.06), (0.12, -0.05, -0.06))
    assert sole_axes((0.02, 0.0, -0.06), flat) == ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    with pytest.raises(ModelError, match="plane of the foot link's axes"):
        sole_axes((0.0, 0.0, 0.0), ((0.1, 0.0, 0.0), (0.0, 0.1, 0.0), (0.0, 0.0, 0.1)))


@pytest.mark.parametrize(("old", "new"), [('ixx="', 'ixx="nan" x="'), ('<origin xyz="', '<origin xyz="0 0 inf" x="')])
def test_a_urdf_number_urdfdom_would_read_as_zero_is_refused(tmp_path, old, new):
    """urdfdom warns about `nan` inertia or an `inf` origin and loads a zero instead: refused, naming the link."""
    from analysis.model import ModelError, load_pinocchio_model
    from testkit import synthetic_trial as st

    urdf = st.write_biped(tmp_path)
    text = urdf.read_text()
    assert old in text
    urdf.write_text(text.replace(old, new, 1))
    with pytest.raises(ModelError, match="must be finite numbers"):
        load_pinocchio_model(urdf)
