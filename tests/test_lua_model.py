"""RBDL Lua model -> Pinocchio: the converted model equals its URDF twin (mass, CoM, foot poses), errors name the key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from analysis.lua_model import LuaFrame, LuaModelError, joint_name, load_lua_model, parse_frames
from tests.conftest import SHARED_DATA

FIXTURES = Path(__file__).parent / "fixtures"
REEMC_LUA = SHARED_DATA / "tests" / "reemc_conf" / "reemc.lua"


def urdf_from_frames(frames: list[LuaFrame]) -> str:
    """An independent URDF export of a parsed Lua model (single-row and fixed joints; root = free-flyer body)."""
    def vec(x) -> str:
        return " ".join(repr(float(c)) for c in x)

    out = ['<?xml version="1.0"?>', '<robot name="twin">']
    for fr in frames:
        i = fr.inertia
        out.append(
            f'<link name="{fr.name}"><inertial><origin xyz="{vec(fr.com)}" rpy="0 0 0"/>'
            f'<mass value="{float(fr.mass)!r}"/><inertia ixx="{float(i[0, 0])!r}" ixy="{float(i[0, 1])!r}" '
            f'ixz="{float(i[0, 2])!r}" iyy="{float(i[1, 1])!r}" iyz="{float(i[1, 2])!r}" izz="{float(i[2, 2])!r}"/>'
            f"</inertial></link>"
        )
    for fr in frames:
        if fr.parent == "ROOT":
            continue
        rpy = pin.rpy.matrixToRpy(fr.E.T)
        origin = f'<origin xyz="{vec(fr.r)}" rpy="{vec(rpy)}"/>'
        if fr.rows.shape[0] == 0:
            out.append(f'<joint name="{joint_name(fr.name)}" type="fixed"><parent link="{fr.parent}"/>'
                       f'<child link="{fr.name}"/>{origin}</joint>')
            continue
        (row,) = fr.rows
        kind, axis = ("revolute", row[:3]) if np.linalg.norm(row[:3]) > 0 else ("prismatic", row[3:])
        out.append(
            f'<joint name="{joint_name(fr.name)}" type="{kind}"><parent link="{fr.parent}"/><child link="{fr.name}"/>'
            f'{origin}<axis xyz="{vec(axis / np.linalg.norm(axis))}"/>'
            f'<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>'
        )
    out.append("</robot>")
    return "\n".join(out)


def random_q(model: pin.Model, rng: np.random.Generator) -> np.ndarray:
    q = pin.neutral(model)
    q[:3] = rng.normal(size=3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] = rng.uniform(-1.0, 1.0, size=model.nq - 7)
    return q


def assert_twins(lua_path: Path, tmp_path: Path, frame_names: list[str]) -> None:
    frames = parse_frames(lua_path)
    urdf = tmp_path / "twin.urdf"
    urdf.write_text(urdf_from_frames(frames))
    a = load_lua_model(lua_path)
    b = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    assert [a.names[j] for j in range(2, a.njoints)] == [b.names[j] for j in range(2, b.njoints)]
    da, db = a.createData(), b.createData()
    mass_a = sum(x.mass for x in a.inertias)
    assert mass_a == pytest.approx(sum(fr.mass for fr in frames), abs=1e-12)
    assert mass_a == pytest.approx(sum(x.mass for x in b.inertias), abs=1e-12)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = random_q(a, rng)
        np.testing.assert_allclose(pin.centerOfMass(a, da, q), pin.centerOfMass(b, db, q), atol=1e-10)
        pin.framesForwardKinematics(a, da, q)
        pin.framesForwardKinematics(b, db, q)
        for name in frame_names:
            ma, mb = da.oMf[a.getFrameId(name)], db.oMf[b.getFrameId(name)]
            np.testing.assert_allclose(ma.translation, mb.translation, atol=1e-10)
            np.testing.assert_allclose(ma.rotation, mb.rotation, atol=1e-10)
        v = rng.normal(size=a.nv)
        pin.ccrba(a, da, q, v)
        pin.ccrba(b, db, q, v)
        np.testing.assert_allclose(da.Ig.inertia, db.Ig.inertia, atol=1e-10)
        np.testing.assert_allclose(da.hg.vector, db.hg.vector, atol=1e-10)


def test_fixture_model_equals_its_urdf_twin(tmp_path):
    assert_twins(FIXTURES / "two_link_biped.lua", tmp_path, ["leg_left_foot_link", "leg_right_foot_link", "leg_left_2_link"])


def test_fixture_joint_kinds_and_names():
    model = load_lua_model(FIXTURES / "two_link_biped.lua")
    kinds = {model.names[j]: model.joints[j].shortname() for j in range(1, model.njoints)}
    assert kinds == {
        "root_joint": "JointModelFreeFlyer",
        "leg_left_1_joint": "JointModelRZ",
        "leg_left_2_joint": "JointModelRevoluteUnaligned",
        "leg_right_1_joint": "JointModelRX",
        "leg_right_2_joint": "JointModelPZ",
        "leg_right_foot_joint": "JointModelRY",
    }
    assert model.existFrame("leg_left_foot_link")  # the fixed body is a frame of leg_left_2_joint
    assert sum(x.mass for x in model.inertias) == pytest.approx(10 + 2 * (2 + 1.5 + 0.8))
    np.testing.assert_allclose(model.gravity.linear, [0, 0, -9.81])


def test_joint_frame_rotation_is_parent_to_child():
    """RBDL's E maps parent coordinates into child coordinates: the child's x axis seen from the parent is E[0]."""
    model = load_lua_model(FIXTURES / "two_link_biped.lua")
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    parent = data.oMf[model.getFrameId("leg_left_2_link")]
    foot = data.oMf[model.getFrameId("leg_left_foot_link")]
    local = parent.actInv(foot)
    e = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=float)
    np.testing.assert_allclose(local.rotation, e.T, atol=1e-12)
    np.testing.assert_allclose(local.translation, [0, 0, -0.35], atol=1e-12)


@pytest.mark.skipif(not REEMC_LUA.is_file(), reason="eb_hum_bench data not present")
def test_reemc_lua_equals_its_urdf_twin(tmp_path):
    assert_twins(REEMC_LUA, tmp_path, ["leg_left_6_link", "leg_right_6_link", "torso_2_link", "hand_right_thumb_link"])


@pytest.mark.skipif(not REEMC_LUA.is_file(), reason="eb_hum_bench data not present")
def test_reemc_lua_mass_and_layout():
    model = load_lua_model(REEMC_LUA)
    assert sum(x.mass for x in model.inertias) == pytest.approx(68.61622, abs=1e-6)
    assert (model.nq, model.nv) == (7 + 102, 6 + 102)
    assert model.names[2] == "leg_left_1_joint" and model.names[model.njoints - 1] == "head_2_joint"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("return {frames = {{name = 'a', parent = 'nowhere'}}}", "parent 'nowhere' is not defined"),
        ("return {frames = {{name = 'a', parent = 'ROOT', joint = {{0, 0, 1, 0, 0, 1}}}}}", "neither revolute nor prismatic"),
        ("return {frames = {{name = 'a', parent = 'ROOT', joint_frame = {E = {{2, 0, 0}, {0, 1, 0}, {0, 0, 1}}}}}}",
         "joint_frame.E is not a rotation"),
        ("return {frames = {{name = 'a', parent = 'ROOT', body = {mass = 1, com = {0, 0}}}}}", "'body.com' has shape"),
        ("return {gravity = {0, 0, -9.81}}", "no 'frames'"),
        ("return {frames = {", "Lua error"),
    ],
)
def test_bad_models_name_file_and_key(tmp_path, text, message):
    path = tmp_path / "bad.lua"
    path.write_text(text)
    with pytest.raises(LuaModelError, match=message) as info:
        load_lua_model(path)
    assert "bad.lua" in str(info.value)
