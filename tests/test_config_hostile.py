"""Hostile robot configs of issue 29's table: each refused as `file:line: key: expectation`, none a traceback.

Every input is generated here from the shipped sim-reemc config (a copy beside the shipped models): services
that are one service, numeric keys spelt twice, a distance of no step, numbers of thousands of digits,
unphysical masses, self-crossing or far-away soles, over-long ROS names, sensor rates too slow to use, YAML
values PyYAML cannot build, and a model path that is a symlink loop.
"""

from __future__ import annotations

import io
import math
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conductor.cli import main
from robot_config import ConfigError, load_robot_config
from robot_config.paths import SHIPPED_CONFIGS
from robot_config.schema import MAX_ROS_NAME, MAX_SOLE_REACH

BASE_TEXT = (SHIPPED_CONFIGS / "sim-reemc.yaml").read_text()
EXAMPLES = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def config_file(directory: Path, text: str) -> Path:
    """`text` as robot.yaml in `directory`, beside a link to the shipped models."""
    models = directory / "models"
    if not models.exists():
        models.symlink_to(SHIPPED_CONFIGS / "models")
    path = directory / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def edited(change) -> str:
    data = yaml.safe_load(BASE_TEXT)
    change(data)
    return yaml.safe_dump(data, sort_keys=False)


def refusal(directory: Path, text: str) -> str:
    """The message `load_robot_config` refuses `text` with (it must refuse it)."""
    path = config_file(directory, text)
    with pytest.raises(ConfigError) as info:
        load_robot_config(path)
    message = str(info.value)
    assert message.startswith(f"{path}:"), message
    return message


def check_cli(directory: Path, text: str) -> tuple[int, str]:
    """`i3sa robots check` on `text`, in process: (exit status, stderr)."""
    path = config_file(directory, text)
    err = io.StringIO()
    with redirect_stdout(io.StringIO()), redirect_stderr(err):
        code = main(["robots", "check", str(path)])
    assert "Traceback" not in err.getvalue()
    return code, err.getvalue()


@pytest.mark.parametrize(("key", "same_as"), [("stop_service", "start_service"), ("reset_service", "start_service"),
                                              ("reset_service", "stop_service")])
def test_a_service_used_for_two_commands_is_refused_naming_the_key(tmp_path, key, same_as):
    data = yaml.safe_load(BASE_TEXT)
    controller = data["controller"]
    controller.setdefault("start_service", "/walking_controller/start")
    controller.setdefault("stop_service", "/walking_controller/stop")
    controller[key] = controller[same_as]
    text = yaml.safe_dump(data, sort_keys=False)
    code, err = check_cli(tmp_path, text)
    assert code == 2
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.strip().startswith(f"{key}:"))
    assert f"robot.yaml:{line}: controller.{key}: expected a service other than {same_as}" in err, err


@EXAMPLES
@given(ratio=st.sampled_from(["0.20", "0.35", "0.40", "0.45"]), zeros=st.integers(1, 6), form=st.integers(0, 3))
def test_a_step_time_ratio_spelt_twice_is_a_duplicate(tmp_path_factory, ratio, zeros, form):
    value = float(ratio)
    spelling = [ratio + "0" * zeros, f"{value * 10:.1f}e-1", f"+{ratio}", ratio.rstrip("0")][form]
    assume(spelling != ratio)
    assert float(spelling) == value
    text = BASE_TEXT.replace("step_times:\n", f"step_times:\n  {spelling}: 5.0\n")
    message = refusal(tmp_path_factory.mktemp("dup"), text)
    assert f"step_times.{ratio}: duplicate key" in message and f"as {spelling}" in message, message


@EXAMPLES
@given(distance=st.floats(min_value=1e-300, max_value=0.0999))
def test_a_distance_shorter_than_a_step_is_refused(tmp_path_factory, distance):
    message = refusal(tmp_path_factory.mktemp("dist"), edited(lambda d: d["protocol"].__setitem__("distance", distance)))
    assert "protocol.distance: expected greater than or equal to 0.1" in message, message


@EXAMPLES
@given(digits=st.integers(65, 6000), key=st.sampled_from(["attempts_per_level", "successes_to_advance", "distance"]))
def test_a_number_of_thousands_of_digits_is_refused_cleanly(tmp_path_factory, digits, key):
    text = BASE_TEXT.replace("protocol:\n", f"protocol:\n  {key}: {'7' * digits}\n")
    message = refusal(tmp_path_factory.mktemp("digits"), text)
    assert f"protocol.{key}: expected a number of at most 64 characters, got one of {digits}" in message


@pytest.mark.parametrize("mass", [1e-300, 0.0, 0.05, -77.5])
def test_an_unphysical_mass_is_refused(tmp_path, mass):
    message = refusal(tmp_path, edited(lambda d: d.__setitem__("mass", mass)))
    assert " mass: expected greater than or equal to 0.1" in message


def star(points: int, every: int, radius: float) -> list[list[float]]:
    """The corners of a regular star polygon {points/every} (every > 1 crosses its own edges)."""
    return [[radius * math.cos(2 * math.pi * every * k / points), radius * math.sin(2 * math.pi * every * k / points)]
            for k in range(points)]


@EXAMPLES
@given(shape=st.sampled_from([(5, 2), (7, 2), (7, 3), (9, 4), (8, 3)]), radius=st.floats(0.05, 0.2),
       side=st.sampled_from(["left", "right"]))
def test_a_self_crossing_sole_is_refused(tmp_path_factory, shape, radius, side):
    corners = star(*shape, radius)
    message = refusal(tmp_path_factory.mktemp("star"), edited(lambda d: d["sole"].__setitem__(side, corners)))
    assert f"sole.{side}: expected a simple polygon" in message, message


@EXAMPLES
@given(dx=st.floats(-1.0, 1.0), dy=st.floats(-1.0, 1.0))
def test_a_sole_far_from_its_foot_is_refused(tmp_path_factory, dx, dy):
    square = [[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]]
    moved = [[x + dx, y + dy] for x, y in square]
    far = max(math.hypot(x, y) for x, y in moved)
    data = yaml.safe_load(BASE_TEXT)
    data["sole"]["left"] = moved
    path = config_file(tmp_path_factory.mktemp("far"), yaml.safe_dump(data, sort_keys=False))
    if far <= MAX_SOLE_REACH:
        assert load_robot_config(path).config.sole.left[0] == tuple(moved[0])
        return
    if any(abs(c) > 1.0 for p in moved for c in p):
        return  # refused by the coordinate bound already
    with pytest.raises(ConfigError, match=rf"sole.left: expected every corner within {MAX_SOLE_REACH} m"):
        load_robot_config(path)


@pytest.mark.parametrize("where", ["topic", "extra", "service"])
def test_a_ros_name_past_the_rmw_limit_is_refused(tmp_path, where):
    name = "/" + "/".join(["segment_" + "x" * 20] * 12)
    name = name[:MAX_ROS_NAME + 1].rstrip("/_")
    name += "a" * (MAX_ROS_NAME + 1 - len(name))
    assert len(name) == MAX_ROS_NAME + 1

    def change(d):
        if where == "topic":
            d["topics"]["imu"]["name"] = name
        elif where == "extra":
            d["topics"]["extra"][0]["name"] = name
        else:
            d["controller"]["stop_service"] = name
    message = refusal(tmp_path, edited(change))
    assert f"at most {MAX_ROS_NAME} characters" in message
    loaded = load_robot_config(config_file(tmp_path, edited(lambda d: d["topics"]["imu"].__setitem__("name", name[:-1]))))
    assert len(loaded.config.topics.imu.name) == MAX_ROS_NAME


@pytest.mark.parametrize("rate", [1e-9, 0.5, 9.99])
def test_a_sim_rate_too_slow_for_a_sensor_is_refused(tmp_path, rate):
    message = refusal(tmp_path, edited(lambda d: d["sim"].__setitem__("rates", {"imu": rate})))
    assert "sim.rates.imu: expected greater than or equal to 10" in message


def test_a_sim_rate_slower_than_its_topic_may_be_silent_is_refused(tmp_path):
    def change(d):
        d["topics"]["imu"]["max_silence"] = 0.05
        d["sim"]["rates"] = {"joint_states": 500, "wrench": 1000, "imu": 20}
    message = refusal(tmp_path, edited(change))
    assert "expected sim.rates.imu faster than once per max_silence of /base_imu (0.05 s), got 20" in message


@pytest.mark.parametrize("value", ["2001-13-45", "!!float not-a-number", "!!int 12x", "!!timestamp 1999-99-99"])
def test_a_yaml_value_that_cannot_be_built_is_a_line_not_a_traceback(tmp_path, value):
    text = BASE_TEXT + f"description2: {value}\n"
    line = len(text.splitlines())
    code, err = check_cli(tmp_path, text)
    assert code == 2
    assert f"robot.yaml:{line}: YAML value error: cannot read the value" in err, err


@pytest.mark.parametrize("target", ["loop_a", "loop_a/robot.urdf"])
def test_a_model_path_in_a_symlink_loop_is_refused(tmp_path, target):
    (tmp_path / "loop_a").symlink_to(tmp_path / "loop_b")
    (tmp_path / "loop_b").symlink_to(tmp_path / "loop_a")
    code, err = check_cli(tmp_path, edited(lambda d: d["model"].__setitem__("file", target)))
    assert code == 2
    assert "model.file: expected an existing model file" in err and "cannot be resolved" in err, err


def test_a_config_name_too_long_for_the_file_system_is_one_line(tmp_path):
    err = io.StringIO()
    with redirect_stderr(err), redirect_stdout(io.StringIO()):
        code = main(["robots", "check", "r" * 5000])
    assert code == 2
    assert "not a usable config path" in err.getvalue() and len(err.getvalue()) < 400


def test_a_bow_tie_sole_is_named_as_crossing_itself(tmp_path):
    bow_tie = [[-0.05, -0.05], [0.05, 0.05], [0.05, -0.05], [-0.05, 0.05]]
    message = refusal(tmp_path, edited(lambda d: d["sole"].__setitem__("right", bow_tie)))
    assert "sole.right: expected a simple polygon (its edges do not cross)" in message


@pytest.mark.parametrize("target", ["models", "/dev/null"])
def test_a_model_path_that_is_no_regular_file_says_so(tmp_path, target):
    message = refusal(tmp_path, edited(lambda d: d["model"].__setitem__("file", target)))
    assert "model.file: expected an existing model file" in message and "is not a regular file" in message
