"""A Lua model is data: endless loops (inside `pcall`, coroutines, string patterns), escapes to Python or the OS,
oversized and self-referencing tables, non-finite numbers and unphysical bodies are refused, each as one message.

Every hostile model is generated here; the sandbox runs in its real child process.
"""

from __future__ import annotations

import io
import math
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analysis import lua_sandbox
from analysis.lua_model import LuaModelError, load_lua_model
from analysis.lua_sandbox import MAX_INSTRUCTIONS, LuaSandboxError, evaluate
from analysis.model import ModelError, load_pinocchio_model
from conductor.cli import main
from robot_config.paths import SHIPPED_CONFIGS

FIXTURE = Path(__file__).parent / "fixtures" / "two_link_biped.lua"
REEMC_LUA = SHIPPED_CONFIGS / "models" / "reemc.lua"
ONE_FRAME = "{frames = {{name = 'base_link', parent = 'ROOT', body = {mass = 1}}}}"
OVER = f"more than {MAX_INSTRUCTIONS} Lua instructions"


def endless(depth: int, wrapper: str) -> str:
    """A loop that never ends, inside `depth` layers of `wrapper` (pcall, xpcall, a coroutine), retried forever."""
    body = "while true do end"
    for _ in range(depth):
        if wrapper == "pcall":
            body = f"while true do pcall(function() {body} end) end"
        elif wrapper == "xpcall":
            body = f"while true do xpcall(function() {body} end, function(e) return e end) end"
        else:
            body = f"local co = coroutine.create(function() {body} end) while true do coroutine.resume(co) end"
    return body


@settings(max_examples=12, deadline=None)
@given(depth=st.integers(0, 4), wrapper=st.sampled_from(["pcall", "xpcall", "coroutine"]))
@pytest.mark.slow
def test_an_endless_loop_is_stopped_inside_pcall_and_coroutines(depth, wrapper):
    with pytest.raises(LuaSandboxError, match=OVER):
        evaluate(endless(depth, wrapper), "@m.lua")


def test_a_model_that_swallows_the_limit_and_returns_is_still_refused():
    source = f"local ok = pcall(function() while true do end end) return {ONE_FRAME}"
    with pytest.raises(LuaSandboxError, match=OVER):
        evaluate(source, "@m.lua")


@pytest.mark.parametrize("length", [30_000, 60_000])
def test_a_backtracking_pattern_is_stopped_by_the_wall_clock(monkeypatch, length):
    monkeypatch.setattr(lua_sandbox, "WALL_SECONDS", 3.0)
    source = f"local s = string.rep('a', {length}) local i = s:find('.-.-.-.-.-.-.-b') return {ONE_FRAME}"
    with pytest.raises(LuaSandboxError, match="did not finish within 3 s"):
        evaluate(source, "@m.lua")


@pytest.mark.parametrize("escape", [
    "python.eval('1')", "python.none.__class__.__base__.__subclasses__()", "os.execute('touch {marker}')",
    "io.open('{marker}', 'w')", "require('os')", "load('return 1')()", "debug.sethook()", "dofile('{marker}')",
    "string.dump(print)", "setmetatable({{}}, {{__gc = function() while true do end end}})",
])
def test_no_way_out_of_the_sandbox(tmp_path, escape):
    marker = tmp_path / "escaped"
    with pytest.raises(LuaSandboxError, match="Lua error"):
        evaluate(escape.format(marker=marker) + f" return {ONE_FRAME}", "@m.lua")
    assert not marker.exists()


def test_bytecode_is_refused():
    with pytest.raises(LuaSandboxError, match="binary chunk"):
        evaluate("\x1bLua" + "\x00" * 40, "@m.lua")


@pytest.mark.parametrize("joints", [2_000, 300_000])
def test_a_model_of_too_many_bodies_is_refused(tmp_path, joints):
    path = tmp_path / "huge.lua"
    path.write_text("local f = {{name = 'b1', parent = 'ROOT', body = {mass = 1}}}\n"
                    f"for i = 2, {joints} do f[i] = {{name = 'b' .. i, parent = 'b' .. (i - 1), "
                    "joint = {{0, 0, 1, 0, 0, 0}}} end\nreturn {frames = f}\n")
    with pytest.raises(LuaModelError, match="huge.lua: (the model table holds more than|expected at most 1000 frames)"):
        load_lua_model(path)


def test_a_table_that_contains_itself_is_refused():
    with pytest.raises(LuaSandboxError, match="refers to itself"):
        evaluate(f"local m = {ONE_FRAME} m.loop = m return m", "@m.lua")


def fixture_with(replace: str, by: str) -> str:
    text = FIXTURE.read_text()
    assert replace in text
    return text.replace(replace, by, 1)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(value=st.sampled_from(["0/0", "1/0", "-1/0", "math.huge"]),
       where=st.sampled_from(["r = {0.0, 0.1, -0.1}", "com = {0.0, 0.0, -0.2}", "mass = 2.0", "gravity = {0, 0, -9.81}"]))
def test_a_non_finite_number_anywhere_is_refused(tmp_path, value, where):
    key, numbers = where.split(" = ")
    if numbers.startswith("{"):
        changed = f"{key} = {{{value}, " + numbers[1:].split(",", 1)[1]
    else:
        changed = f"{key} = {value}"
    path = tmp_path / "bad.lua"
    path.write_text(fixture_with(where, changed))
    with pytest.raises(LuaModelError, match="bad.lua: .*(not finite|must be a number)"):
        load_lua_model(path)


@pytest.mark.parametrize("body", ["mass = -2.0", "mass = 1e6", "mass = 'heavy'",
                                  "mass = 1, inertia = {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}",
                                  "mass = 1, inertia = {{1, 0.5, 0}, {0, 1, 0}, {0, 0, 1}}"])
def test_an_unphysical_body_is_refused(tmp_path, body):
    path = tmp_path / "bad.lua"
    path.write_text(fixture_with("body = {mass = 2.0, com = {0.0, 0.0, -0.2}, inertia = {{0.02, 0, 0}, {0, 0.02, 0}, "
                                 "{0, 0, 0.005}}}", f"body = {{{body}}}"))
    with pytest.raises(LuaModelError, match="frame 'leg_left_1_link': 'body.(mass|inertia)'"):
        load_lua_model(path)


@pytest.mark.parametrize("field", ["body = 5", "joint_frame = 'x'", "joint = {a = 1}", "name = {1}"])
def test_a_field_of_the_wrong_kind_is_refused(tmp_path, field):
    path = tmp_path / "bad.lua"
    path.write_text(f"return {{frames = {{{{name = 'base_link', parent = 'ROOT'}}, {{name = 'x', parent = 'base_link', "
                    f"{field}}}}}}}")
    with pytest.raises(LuaModelError, match="bad.lua: "):
        load_lua_model(path)


def test_a_nan_joint_offset_is_refused_by_robots_check_not_measured_as_nan(tmp_path):
    text = REEMC_LUA.read_text().replace("return model", "model.frames[3].joint_frame.r = {0/0, 0, 0}\nreturn model")
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "reemc.lua").write_text(text)
    (tmp_path / "robot.yaml").write_text((SHIPPED_CONFIGS / "reemc.yaml").read_text())
    err = io.StringIO()
    with redirect_stdout(io.StringIO()) as out, redirect_stderr(err):
        code = main(["robots", "check", str(tmp_path / "robot.yaml")])
    assert code == 2, out.getvalue()
    assert "model.file: expected a URDF or RBDL Lua model" in err.getvalue() and "not finite" in err.getvalue()
    assert "nan" not in out.getvalue()


def urdf(masses: list[str], origin: str = "0 0 -0.1") -> str:
    links = "".join(f'<link name="l{i}"><inertial><mass value="{m}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" '
                    f'iyz="0" izz="0.01"/></inertial></link>' for i, m in enumerate(masses))
    joints = "".join(f'<joint name="j{i}" type="fixed"><parent link="l{i - 1}"/><child link="l{i}"/>'
                     f'<origin xyz="{origin}"/></joint>' for i in range(1, len(masses)))
    return f'<?xml version="1.0"?><robot name="r">{links}{joints}</robot>'


@pytest.mark.parametrize(("masses", "origin", "message"), [
    (["5", "-1", "3"], "0 0 -0.1", "link 'l1': expected a mass of kg >= 0"),
    (["5", "nan", "3"], "0 0 -0.1", "link 'l1': expected a mass of kg >= 0"),
    (["0", "0"], "0 0 -0.1", "the model has no mass"),
    (["5", "2"], "nan 0 0", "cannot parse URDF"),  # urdfdom refuses it itself
    (["5", "2"], "1e400 0 0", "cannot parse URDF"),
])
def test_an_unphysical_urdf_is_refused(tmp_path, masses, origin, message):
    path = tmp_path / "bad.urdf"
    path.write_text(urdf(masses, origin))
    with pytest.raises(ModelError, match=message):
        load_pinocchio_model(path)


def test_the_shipped_lua_model_still_loads_in_the_sandbox():
    model = load_lua_model(REEMC_LUA)
    assert (model.nq, model.nv) == (7 + 102, 6 + 102)
    assert math.isclose(sum(x.mass for x in model.inertias), 68.61622, abs_tol=1e-6)
