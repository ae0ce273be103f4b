"""`i3sa` manners: --version, one line and exit 2 without ROS 2 or for any `I3saError`, logging levels and timestamps,
read-only `db current`."""

from __future__ import annotations

import ast
import io
import json
import logging
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import analysis
from analysis.lua_model import LuaModelError
from analysis.model import ModelError
from analysis.pipeline import WorkerDiedError
from analysis.preprocess import PreprocessError
from analysis.refusals import RecordingRefused
from analysis.sources.errors import SourceError
from conductor import log_setup
from conductor.cli import main
from conductor.commands.export import ExportFolderRefused
from conductor.results.analysis_service import AnalysisError
from conductor.results.eurobench.dataset import ExportError
from conductor.results.reports.report import ReportError
from conductor.run.autopilot import Autopilot
from conductor.run.config_change import ConfigChangeRefused
from conductor.run.recovery import RecoveryError
from conductor.run.session import RunnerError, SessionRunner
from db.errors import DatabaseUnavailable
from db.store import Store
from i3sa_errors import I3saError
from robot_config import ConfigError
from tests.cli_run import i3sa as in_process
from tests.fake_link import FakeLink
from tests.test_session import short_config

STAMPED = re.compile(r"^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d (WARNING|ERROR|INFO) i3sa\.\w+: ")


def i3sa(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "conductor.cli", *args], capture_output=True, text=True, **kwargs)


def test_version_names_the_distribution_and_the_analysis():
    result = i3sa("--version")
    assert result.returncode == 0
    assert re.fullmatch(rf"i3sa \d+\.\d+\.\d+\S* \(analysis {re.escape(analysis.__version__)}\)\n", result.stdout)


@pytest.mark.parametrize("command", [["run", "--headless", "--auto", "--operator", "t"], ["sim", "--speed", "2"]])
def test_without_rclpy_one_line_and_exit_2(command, monkeypatch, capsys, data_dir):
    monkeypatch.setitem(sys.modules, "rclpy", None)  # `import rclpy` raises ImportError, as without ROS 2
    assert main(command) == 2
    err = capsys.readouterr().err
    assert err == f"i3sa {command[0]} needs ROS 2: install i3sa[ros] or source /opt/ros/jazzy\n"


def test_log_lines_are_timestamped_and_levels_follow_v_and_q():
    stream = io.StringIO()
    log_setup.configure(0, stream)
    log = logging.getLogger("i3sa.run")
    log.info("hidden at the default level")
    log.warning("fault link_lost: no data for 0.5 s")
    assert STAMPED.match(stream.getvalue()) and "hidden" not in stream.getvalue()
    log_setup.configure(1, stream)
    log.info("shown with -v")
    log_setup.configure(-1, stream)
    log.warning("hidden with -q")
    log.error("shown with -q")
    lines = stream.getvalue().splitlines()
    assert [line.split(": ", 1)[1] for line in lines] == ["fault link_lost: no data for 0.5 s", "shown with -v",
                                                          "shown with -q"]
    assert all(STAMPED.match(line) for line in lines)
    log_setup.configure(0)


def test_headless_trial_lines_on_out_faults_and_stops_on_warn(tmp_path: Path, data_dir: Path):
    """What `i3sa run --headless` prints on stdout (per trial) and logs on stderr (faults and stops as warnings,
    giving up as an error)."""
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["refuse"] * 5))
    out: list[str] = []
    warn: list[str] = []
    fail: list[str] = []
    pilot = Autopilot(runner, out=out.append, warn=warn.append, fail=fail.append)
    runner.open()
    try:
        assert not pilot.run()
    finally:
        runner.close()
    trial_lines = [line for line in out if line.startswith("trial ")]
    assert len(trial_lines) == 3 and all(": aborted" in line for line in trial_lines)
    assert not [line for line in out if line.startswith(("fault", "stop ", "giving up"))]
    assert any(line.startswith("fault ") for line in warn)
    assert any(line.startswith("stop confirmed by the robot (command failed)") for line in warn)
    assert fail == ["giving up: 3 trials in a row were aborted"] and not any("giving up" in line for line in warn)


def test_a_wait_that_is_not_positive_is_refused(capsys, data_dir):
    assert main(["run", "--robot", "sim-small", "--headless", "--auto", "--operator", "t", "--wait", "0"]) == 2
    assert capsys.readouterr().err == "i3sa run: --wait must be positive, got 0\n"


def test_db_current_creates_nothing_and_speaks_json(tmp_path: Path, monkeypatch):
    data = tmp_path / "never-made"  # real processes: each one's database closed when it exits, as a user's
    env = {k: v for k, v in os.environ.items() if k != "I3SA_DATABASE_URL"}
    env["I3SA_DATA_DIR"] = str(data)
    result = i3sa("db", "current", "--json", env=env)
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["exists"] is False and doc["revision"] is None and doc["up_to_date"] is False and doc["head"]
    assert not data.exists()
    refused = i3sa("db", "current", env=env)
    assert refused.returncode == 2 and f"no database at {data / 'i3sa.db'}" in refused.stderr and not data.exists()
    assert i3sa("db", "upgrade", env=env).returncode == 0
    before = {p.name: p.stat().st_mtime_ns for p in data.iterdir() if p.name == "i3sa.db"}
    doc = json.loads(i3sa("db", "current", "--json", env=env).stdout)
    assert doc["exists"] is True and doc["revision"] == doc["head"] and doc["up_to_date"] is True
    assert {p.name: p.stat().st_mtime_ns for p in data.iterdir() if p.name == "i3sa.db"} == before


def test_db_current_of_an_unreachable_database_is_one_message(tmp_path: Path):
    env = {**os.environ, "I3SA_DATABASE_URL": "postgresql+psycopg://nobody@127.0.0.1:1/none"}
    result = in_process("db", "current", env=env)
    assert result.returncode == 2
    assert result.stderr.startswith("i3sa db current: cannot reach the database server at 127.0.0.1:1")
    assert "I3SA_DATABASE_URL" in result.stderr and result.stderr.count("\n") == 1
    assert "Traceback" not in result.stderr


def test_an_i3sa_error_from_a_command_is_its_message_and_exit_2(monkeypatch, capsys):
    def refuse(args):
        raise ReportError("no session 'nope'")

    monkeypatch.setattr("conductor.commands.robots.run_check", refuse)
    assert main(["robots", "check", "x.yaml"]) == 2
    assert capsys.readouterr().err == "i3sa robots check: no session 'nope'\n"


@pytest.mark.parametrize("command", ["export", "report"])
def test_export_and_report_of_an_unknown_session_say_so_and_exit_2(command, data_dir, tmp_path, capsys):
    Store.open().close()  # a database, without that session (no database at all is its own refusal)
    assert main([command, "nope", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"i3sa {command}: ") and "nope" in err and err.count("\n") == 1


USER_FACING = ("ConfigError", "DatabaseUnavailable", "SourceError", "ModelError", "LuaModelError", "PreprocessError",
               "RecordingRefused", "WorkerDiedError", "AnalysisError", "ReportError", "ExportError", "RunnerError",
               "ConfigChangeRefused", "RecoveryError", "ExportFolderRefused")
INTERNAL = ("McapError",  # a scan failure that analysis.sources.bag turns into a SourceError naming the file
            "LuaSandboxError")  # why a Lua model was refused, which analysis.lua_model turns into a LuaModelError


def test_every_user_facing_error_derives_from_i3sa_error_and_keeps_its_own_base():
    own = {ConfigError: Exception, DatabaseUnavailable: Exception, SourceError: ValueError, ModelError: ValueError,
           LuaModelError: ValueError, PreprocessError: ValueError, RecordingRefused: ValueError,
           WorkerDiedError: RuntimeError, AnalysisError: RuntimeError,
           ReportError: RuntimeError, ExportError: RuntimeError, RunnerError: RuntimeError,
           ConfigChangeRefused: RuntimeError, RecoveryError: OSError, ExportFolderRefused: ValueError}
    assert sorted(cls.__name__ for cls in own) == sorted(USER_FACING)
    assert [cls.__name__ for cls, base in own.items() if not (issubclass(cls, I3saError) and issubclass(cls, base))] == []


def test_every_error_class_outside_sim_is_sorted_as_user_facing_or_internal():
    root = Path(__file__).resolve().parents[1]
    defined = {node.name for package in ("conductor", "analysis", "db", "robot_config")
               for path in (root / package).rglob("*.py") for node in ast.walk(ast.parse(path.read_text()))
               if isinstance(node, ast.ClassDef) and node.name.endswith(("Error", "Refused", "Unavailable"))}
    assert sorted(defined) == sorted(USER_FACING + INTERNAL)


def test_analyze_is_one_command_with_session_an_ordinary_option(capsys):
    from conductor.cli import build_parser

    parser = build_parser()
    paths = parser.parse_args(["analyze", "a.mcap", "b.mcap", "--robot", "reemc", "--json"])
    session = parser.parse_args(["analyze", "--session", "latest", "--nice", "10"])
    assert (paths.paths, paths.robot, paths.session) == (["a.mcap", "b.mcap"], "reemc", None)
    assert (session.paths, session.robot, session.session, session.nice) == ([], None, "latest", 10)
    assert paths.func is session.func
    with pytest.raises(SystemExit):
        parser.parse_args(["analyze", "--help"])
    text = capsys.readouterr().out
    assert "--session ID" in text and "--outcome PATH=OUTCOME" in text and "With `--session ID`" in text
