"""Property-based attacks on a good robot config (Hypothesis): every hostile mutation is refused, none hangs.

`i3sa robots check FILE` runs in-process through the CLI entry point for each generated file and must exit with
status 2 and a `FILE:LINE: key: expectation` message, without a traceback, well within a per-example guard (an
alarm that turns a hang into a failure). A second property feeds arbitrary finite protocol numbers to
`i3sa schedule`: it answers a bounded table or refuses the config, and never hangs.
"""

from __future__ import annotations

import io
import json
import math
import signal
import tempfile
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from pathlib import Path

import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from conductor.cli import main
from robot_config.loader import MAX_ALIASES
from robot_config.paths import SHIPPED_CONFIGS
from robot_config.schema import MAX_LEVELS, MAX_STEPS

BASE_TEXT = (SHIPPED_CONFIGS / "reemc.yaml").read_text()
BASE = yaml.safe_load(BASE_TEXT)
GUARD_S = 30
PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _numeric_paths(node, prefix=()) -> list[tuple]:
    if isinstance(node, dict):
        return [p for k, v in node.items() for p in _numeric_paths(v, (*prefix, k))]
    if isinstance(node, list):
        return [p for i, v in enumerate(node) for p in _numeric_paths(v, (*prefix, i))]
    return [prefix] if isinstance(node, (int, float)) and not isinstance(node, bool) else []


NUMERIC_PATHS = _numeric_paths(BASE)
# Values no numeric field accepts: not finite, not a number, or beyond every stated bound.
HOSTILE = [math.inf, -math.inf, math.nan, True, False, "0.5", "", 1e308, -1e308, None, [], {}, [1.0, 2.0]]


class Hang(Exception):
    """The per-example guard fired."""


@contextmanager
def guard(seconds: int = GUARD_S):
    def fire(_signum, _frame):
        raise Hang(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, fire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with guard(), redirect_stdout(out), redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def check_refused(content: str | bytes) -> str:
    """Write `content` next to the shipped models, run `robots check` on it, assert the refusal; returns stderr."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "robot.yaml"
        (Path(tmp) / "models").symlink_to(SHIPPED_CONFIGS / "models")
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")
        code, _out, err = run(["robots", "check", str(path)])
    assert code == 2, err
    assert "Traceback" not in err
    assert f"{path}:" in err and ("expected" in err or "unknown key" in err or "missing required key" in err), err
    return err


def _set(data: dict, path: tuple, value) -> None:
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


@PROPERTY
@given(path=st.sampled_from(NUMERIC_PATHS), value=st.sampled_from(HOSTILE))
def test_a_hostile_number_anywhere_is_refused(path, value):
    data = yaml.safe_load(BASE_TEXT)
    _set(data, path, value)
    err = check_refused(yaml.safe_dump(data, sort_keys=False))
    dotted = ".".join(str(p) for p in path if not isinstance(p, int))
    assert dotted.split(".")[0] in err


@PROPERTY
@given(path=st.sampled_from(NUMERIC_PATHS), scale=st.sampled_from([-1.0, 1e4, 1e9]))
def test_a_number_far_out_of_bounds_is_refused(path, scale):
    data = yaml.safe_load(BASE_TEXT)
    node = data
    for key in path[:-1]:
        node = node[key]
    original = node[path[-1]]
    node[path[-1]] = (original or 1.0) * scale if scale > 0 else -abs(original or 1.0) - 2.0
    check_refused(yaml.safe_dump(data, sort_keys=False))


KEY_LINES = [i for i, line in enumerate(BASE_TEXT.splitlines()) if line and not line.startswith((" ", "#", "-"))
             and ":" in line]


@PROPERTY
@given(line=st.sampled_from(KEY_LINES), value=st.sampled_from(["1.0", "x", "[]", "{a: 1}"]))
def test_a_duplicate_key_is_refused_with_its_line(line, value):
    lines = BASE_TEXT.splitlines()
    key = lines[line].split(":", 1)[0]
    lines.append(f"{key}: {value}")
    err = check_refused("\n".join(lines) + "\n")
    assert f":{len(lines)}: {key}: duplicate key (first given at line {line + 1})" in err


@PROPERTY
@given(depth=st.integers(3, 12), fan=st.integers(2, 12))
def test_an_alias_bomb_is_refused_quickly(depth, fan):
    assume(depth * fan > MAX_ALIASES)
    bomb = "bomb0: &b0 [x, x, x]\n" + "".join(
        f"bomb{i}: &b{i} [{', '.join([f'*b{i - 1}'] * fan)}]\n" for i in range(1, depth + 1))
    assert f"expected at most {MAX_ALIASES} aliases" in check_refused(bomb + BASE_TEXT)


@PROPERTY
@given(depth=st.integers(33, 20_000), bracket=st.sampled_from(["[]", "{}"]))
def test_deep_nesting_is_refused_quickly(depth, bracket):
    opening, closing = bracket
    value = opening * depth + closing * depth if opening == "[" else "{a: " * depth + "1" + "}" * depth
    check_refused(BASE_TEXT + f"description: {value}\n")


@PROPERTY
@given(junk=st.binary(max_size=4000), at=st.integers(0, 4000))
def test_a_binary_file_is_refused(junk, at):
    check_refused(junk[:at] + b"\x00" + junk[at:])


@PROPERTY
@given(at=st.integers(0, len(BASE_TEXT)), byte=st.integers(0x80, 0xFF))
def test_a_non_utf8_byte_is_refused_with_its_line(at, byte):
    raw = BASE_TEXT.encode()
    err = check_refused(raw[:at] + bytes([byte]) + raw[at:])
    line = raw[:at].count(b"\n") + 1
    assert f":{line}: expected UTF-8 text" in err


@PROPERTY
@given(name=st.text(min_size=0, max_size=80).filter(
    lambda s: not (s[:1].isascii() and s[:1].isalnum() and all(c.isascii() and (c.isalnum() or c in "_.-") for c in s)
                   and len(s) <= 64)))
def test_an_unsafe_robot_name_is_refused(name):
    data = yaml.safe_load(BASE_TEXT)
    data["name"] = name
    err = check_refused(yaml.safe_dump(data, sort_keys=False, allow_unicode=False))
    assert " name:" in err


@PROPERTY
@given(values=st.fixed_dictionaries({
    "distance": st.floats(1e-300, 1e300), "start_ratio": st.floats(1e-300, 1e3),
    "ratio_increment": st.floats(1e-300, 1e3), "max_ratio": st.floats(1e-300, 1e300),
    "attempts_per_level": st.integers(1, 10**20), "successes_to_advance": st.integers(1, 10**20),
}))
def test_any_protocol_numbers_give_a_bounded_schedule_or_a_refusal(values):
    data = yaml.safe_load(BASE_TEXT)
    data["protocol"] = values
    data["step_times"] = {1e-300: 1.0}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "robot.yaml"
        (Path(tmp) / "models").symlink_to(SHIPPED_CONFIGS / "models")
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        code, out, err = run(["schedule", "--robot", str(path), "--json"])
    assert "Traceback" not in err
    if code == 2:
        assert f"{path}:" in err and "protocol" in err or "step_times" in err, err
        return
    assert code == 0, err
    levels = json.loads(out)["levels"]
    assert 1 <= len(levels) <= MAX_LEVELS
    assert all(1 <= lv["step_count"] <= MAX_STEPS for lv in levels)
