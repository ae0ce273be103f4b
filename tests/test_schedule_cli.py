"""`i3sa schedule`: the paper's Table I for REEM-C, as text and as JSON, up to the configured maximum ratio."""

from __future__ import annotations

import json
import subprocess

from robot_config import load_robot_config
from tests.cli_run import i3sa


def run(*args: str) -> subprocess.CompletedProcess:
    return i3sa(*args)


def test_reemc_json_gives_table_one():
    result = run("schedule", "--robot", "reemc", "--json")
    assert result.returncode == 0, result.stderr
    levels = json.loads(result.stdout)["levels"]
    first = [(lv["percent"], lv["step_length_cm"], lv["step_count"], lv["step_time"]) for lv in levels[:5]]
    assert first == [(20, 17.17, 24, 1.0), (25, 21.46, 19, 1.0), (30, 25.75, 16, 1.0), (35, 30.04, 14, 1.04),
                     (40, 34.34, 12, 1.15)]
    max_ratio = load_robot_config("reemc").config.protocol.max_ratio
    assert levels[-1]["ratio"] == max_ratio
    assert all(lv["covered_m"] >= 4.0 for lv in levels)


def test_text_table_lists_every_level():
    result = run("schedule", "--robot", "reemc")
    assert result.returncode == 0, result.stderr
    assert "17.17 cm" in result.stdout and "34.34 cm" in result.stdout
    rows = [line for line in result.stdout.splitlines() if line.strip().endswith(" m") and "cm" in line]
    assert len(rows) == len(json.loads(run("schedule", "--robot", "reemc", "--json").stdout)["levels"])


def test_unknown_robot_exits_2():
    result = run("schedule", "--robot", "nobody")
    assert result.returncode == 2
    assert "no robot config" in result.stderr


def test_sim_subcommand_passes_its_options_through():
    result = run("sim", "--speed", "3", "--robot", "nobody")
    assert result.returncode == 2
    assert "nobody" in result.stderr and "unrecognized arguments" not in result.stderr
