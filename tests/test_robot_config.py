"""Robot configs: the shipped ones validate, and each kind of mistake is refused with file, key and expectation."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from robot_config import ConfigError, list_configs, load_robot_config
from robot_config.paths import SHIPPED_CONFIGS
from tests.cli_run import i3sa

GOOD = SHIPPED_CONFIGS / "sim-reemc.yaml"


def write_config(tmp_path: Path, text: str) -> Path:
    """A config file in tmp_path next to a (dummy) model file it can point at."""
    (tmp_path / "models").mkdir(exist_ok=True)
    (tmp_path / "models" / "sim_biped.urdf").write_text("<robot name='dummy'/>")
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return path


def mutated(change) -> str:
    """The good config's text after `change(data)` edits its parsed YAML."""
    data = yaml.safe_load(GOOD.read_text())
    change(data)
    return yaml.safe_dump(data, sort_keys=False)


def test_shipped_configs_validate():
    names = {path.stem for path in list_configs()}
    assert {"sim-reemc", "reemc", "sim-small"} <= names
    for path in list_configs():
        loaded = load_robot_config(path)
        assert loaded.config.name == path.stem
        assert loaded.model_path.is_file()


def test_reemc_facts():
    cfg = load_robot_config("reemc").config
    assert cfg.leg_length == pytest.approx(0.8585)
    assert cfg.mass == pytest.approx(77.5)
    assert [t.name for t in cfg.topics.all()] == ["/joint_states", "/left_ankle_ft", "/right_ankle_ft", "/base_imu"]
    xs = [p[0] for p in cfg.sole.left]
    ys = [p[1] for p in cfg.sole.left]
    assert max(xs) - min(xs) == pytest.approx(0.21)
    assert max(ys) - min(ys) == pytest.approx(0.14)
    assert cfg.step_time(0.35) == pytest.approx(1.04)
    assert cfg.step_time(0.40) == pytest.approx(1.15)
    assert cfg.step_time(0.25) == pytest.approx(1.00)


def test_good_copy_loads(tmp_path):
    path = write_config(tmp_path, GOOD.read_text())
    assert load_robot_config(path).config.name == "sim-reemc"


def _del(key):
    return lambda d: d.pop(key)


BAD_CASES = {
    "missing key": (_del("leg_length"), "leg_length", "missing required key"),
    "wrong type": (lambda d: d.__setitem__("mass", "heavy"), "mass", "valid number"),
    "negative leg length": (lambda d: d.__setitem__("leg_length", -0.8), "leg_length", "greater than 0"),
    "unknown command kind": (lambda d: d["controller"].__setitem__("kind", "teleport"), "controller.kind",
                             "'walk_steps', 'footsteps' or 'manual'"),
    "sole with two corners": (lambda d: d["sole"].__setitem__("left", [[0, 0], [0.1, 0]]), "sole.left",
                              "at least 3 corners"),
    "non-convex sole": (lambda d: d["sole"].__setitem__("right", [[0, 0], [0.2, 0], [0.05, 0.05], [0.2, 0.1],
                                                                  [0, 0.1]]), "sole.right", "convex"),
    "model file missing": (lambda d: d["model"].__setitem__("file", "models/nope.urdf"), "model.file",
                           "existing model file"),
    "unknown topic type": (lambda d: d["topics"]["extra"].append({"name": "/x", "type": "foo_msgs/msg/Bar"}),
                           "topics.extra[3].type", "unknown type 'foo_msgs/msg/Bar'"),
    "duplicate topic": (lambda d: d["topics"]["extra"].append({"name": "/base_imu", "type": "sensor_msgs/msg/Imu"}),
                        "topics", "/base_imu twice"),
    "step time out of range": (lambda d: d["step_times"].__setitem__(0.3, 25.0), "step_times.0.3",
                               "less than or equal to 10"),
    "step time ratio out of range": (lambda d: d["step_times"].__setitem__(3.0, 1.0), "step_times",
                                     "ratios in (0, 2]"),
    "role with wrong type": (lambda d: d["topics"]["imu"].__setitem__("type", "sensor_msgs/msg/JointState"),
                             "topics.imu", "expected message type sensor_msgs/msg/Imu"),
    "unknown key": (lambda d: d.__setitem__("leg_lenght", 0.8), "leg_lenght", "unknown key"),
    "relative topic name": (lambda d: d["topics"]["joint_states"].__setitem__("name", "joint_states"),
                            "topics.joint_states.name", "absolute ROS topic name"),
    "protocol inconsistent": (lambda d: d["protocol"].__setitem__("successes_to_advance", 5), "protocol",
                              "successes_to_advance <= attempts_per_level"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_config_is_refused_with_key_and_expectation(tmp_path, case):
    change, key, expectation = BAD_CASES[case]
    path = write_config(tmp_path, mutated(change))
    with pytest.raises(ConfigError) as info:
        load_robot_config(path)
    message = str(info.value)
    assert str(path) in message
    assert f" {key}:" in message, message
    assert expectation in message, message


def test_key_errors_carry_the_line(tmp_path):
    text = GOOD.read_text().replace("leg_length: 0.86", "leg_length: -1")
    path = write_config(tmp_path, text)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.startswith("leg_length"))
    with pytest.raises(ConfigError) as info:
        load_robot_config(path)
    assert f"{path}:{line}: leg_length:" in str(info.value)


def test_yaml_syntax_error_names_its_line(tmp_path):
    text = GOOD.read_text().replace("mass: 77.5", "mass: [77.5")
    path = write_config(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_robot_config(path)
    message = str(info.value)
    assert "YAML syntax error" in message
    line = int(message.split(":")[1])
    bad_line = next(i for i, row in enumerate(text.splitlines(), 1) if row.startswith("mass"))
    assert bad_line <= line <= bad_line + 2


def test_not_a_mapping(tmp_path):
    path = write_config(tmp_path, "- just\n- a list\n")
    with pytest.raises(ConfigError, match="mapping"):
        load_robot_config(path)


def test_unknown_robot_name_lists_known():
    with pytest.raises(ConfigError, match="known: .*sim-reemc"):
        load_robot_config("no-such-robot")


@pytest.mark.parametrize("case", ["negative leg length", "unknown command kind", "duplicate topic"])
def test_cli_check_exits_2(tmp_path, case):
    change, key, _ = BAD_CASES[case]
    path = write_config(tmp_path, mutated(change))
    result = i3sa("robots", "check", str(path))
    assert result.returncode == 2
    assert str(path) in result.stderr and key in result.stderr


def test_cli_check_good_exits_0():
    result = i3sa("robots", "check", str(GOOD))
    assert result.returncode == 0, result.stderr
    assert "ok" in result.stdout


def test_cli_robots_lists_shipped():
    result = i3sa("robots")
    assert result.returncode == 0, result.stderr
    for name in ("sim-reemc", "reemc", "sim-small"):
        assert name in result.stdout


def test_the_known_message_types_are_the_jazzy_store_as_rosbags_builds_it():
    """The names read from the store's source (no classes built) are exactly those of the built store."""
    from robot_config import message_types

    source = message_types.store_source()
    assert source is not None
    names = message_types.names_in_store_source(source.read_text(encoding="utf-8"))
    assert names == message_types.built_store_names()
    assert "sensor_msgs/msg/JointState" in names and "geometry_msgs/msg/WrenchStamped" in names
