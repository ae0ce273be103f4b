"""Commands checked for what they do (issue 29 item 1): a stop service that is the start service is refused by
`robots check` and by pre-flight, and a stop that starts a walk is a `stop_failed`, never confirmed.

Real parts: `i3sa robots check` as a command, `i3sa sim` and tests/fake_robot.py as processes of their own, the
runner's real ROS link, recorder process and database. The run-time cases get past the config's own check the
way a lab's controller plugin or a hand-built spec could (`model_copy`, which does not validate).
"""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import pytest
from test_ros_link import FakeRobotProcess, load_config
from test_run_headless import SPEED, sim_config

from conductor.run.preflight_problem import ProblemKind
from conductor.run.protocol import Outcome
from conductor.run.session import Phase, RunnerError, SessionRunner
from conductor.run.session_events import Fault, StopSent
from conductor.run.sim_process import SimProcess
from db.store import Store
from robot_config.loader import LoadedConfig, parse_robot_config
from testkit.sim_process import SimListener, private_domain
from tests.waiting import wait_until

REPO = Path(__file__).resolve().parent.parent
START = "/walking_controller/start"
WALKS = re.compile(r"planning \d+ steps of")  # the sim's log of each walk it accepted


def stop_is_start(loaded: LoadedConfig) -> LoadedConfig:
    """`loaded` with `controller.stop_service` set to the start service, past the config's validation."""
    controller = loaded.config.controller.model_copy(update={"stop_service": loaded.config.controller.start_service})
    return dataclasses.replace(loaded, config=loaded.config.model_copy(update={"controller": controller}))


@pytest.mark.parametrize(("key", "value", "said"), [
    ("stop_service", START, "controller.stop_service: expected a service other than start_service"
                            " (/walking_controller/start): start, stop and reset must be distinct services"),
    ("reset_service", "/walking_controller/stop", "controller.reset_service: expected a service other than"
                                                  " stop_service (/walking_controller/stop)"),
    ("reset_service", START, "controller.reset_service: expected a service other than start_service"),
])
def test_robots_check_refuses_a_service_named_twice_with_the_file_the_line_and_the_key(
        tmp_path: Path, key: str, value: str, said: str) -> None:
    text = (REPO / "configs" / "robots" / "sim-reemc.yaml").read_text()
    text = text.replace("file: models/sim_biped.urdf", f"file: {REPO / 'configs/robots/models/sim_biped.urdf'}")
    path = tmp_path / "robot.yaml"
    path.write_text(text.replace("  kind: walk_steps\n", f"  kind: walk_steps\n  {key}: {value}\n"))
    line = path.read_text().splitlines().index(f"  {key}: {value}") + 1
    done = subprocess.run([sys.executable, "-m", "conductor.cli", "robots", "check", str(path)], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done
    assert f"{path}:{line}: {said}" in done.stderr, done.stderr


def open_runner(loaded: LoadedConfig, events: list) -> SessionRunner:
    runner = SessionRunner(loaded, "op")
    runner.subscribe(events.append)
    runner.open()
    return runner


def wait_report(runner: SessionRunner, predicate, timeout: float = 60.0):
    """Pre-flight until `predicate(report)` (a robot's services and topics take a moment to be seen)."""
    holder = []

    def seen() -> bool:
        holder[:] = [runner.preflight()]
        return predicate(holder[0])

    wait_until(seen, timeout, "the pre-flight report expected", poll=0.2)
    return holder[0]


def services_seen(report) -> bool:
    return not any(p.kind in (ProblemKind.MISSING_SERVICE, ProblemKind.SILENT_TOPIC, ProblemKind.RATES_UNMEASURED)
                   for p in report.issues)


def stop_faults(events: list) -> list[Fault]:
    return [e for e in events if isinstance(e, Fault) and e.fault == "stop_failed"]


@pytest.mark.ros
@pytest.mark.slow
def test_a_stop_service_that_is_the_start_is_refused_by_preflight_and_its_walk_is_a_stop_failed(
        tmp_path: Path, data_dir: Path, ros_env: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    """The issue's reproduction: the robot at rest, a stop sent (on quit, or the stop key) to the start service."""
    domain = private_domain()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    loaded = sim_config(tmp_path, distance=1.0, max_ratio=0.20)
    events: list = []
    with SimProcess(loaded.path, SPEED, env={**ros_env, "ROS_DOMAIN_ID": str(domain)},
                    log_path=tmp_path / "sim.log") as sim:
        assert sim.wait_ready(60) is None, sim.lines()
        listener = SimListener(domain, sensors=False)
        runner = open_runner(stop_is_start(loaded), events)
        try:
            report = wait_report(runner, services_seen)
            assert not report.ok and not report.controller_ok
            [no_stop] = [p for p in report.issues if p.kind is ProblemKind.NO_STOP]
            assert no_stop.text.startswith(f"the stop service {START} is the start service: a stop would start a walk")
            assert not no_stop.may_resolve
            with pytest.raises(RunnerError, match="preflight failed: .*is the start service"):
                runner.start_trial().result(30)
            listener.wait_status("idle", 30)

            first = runner.stop("operator").result(30)  # past pre-flight: the stop key works in every phase
            assert not first.success and first.started_walk, first
            assert "planning" in first.message and first.message.startswith(f"STOP FAILED: the stop service {START}")
            listener.wait_for(lambda: "walking" in [s for _t, s in listener.statuses], 60, "the walk it started")
            wait_until(lambda: stop_faults(events), 10, "the stop_failed fault")
            [answer] = [e for e in events if isinstance(e, StopSent)]
            assert not answer.success and answer.final  # never "confirmed", never retried
            assert runner.stop_unconfirmed
            again = runner.stop("fall detected").result(10)
            assert not again.success and again.message.startswith("not sent: STOP FAILED")
            refused = wait_report(runner, lambda r: any("cannot be stopped from here" in p for p in r.problems))
            assert not refused.ok
            with pytest.raises(RunnerError, match="cannot be stopped from here"):
                runner.start_trial(override=True).result(30)  # not even overridden
            assert listener.trigger("/walking_controller/stop").success  # the real stop, as the operator would
            listener.wait_status("done", 120)
        finally:
            runner.close()
            listener.close()
        log = "\n".join(sim.lines())
    assert len(WALKS.findall(log)) == 1, log  # one walk only: the distrusted stop was never called again
    store = Store.open()
    try:
        [session] = store.list_sessions()
        kinds = [e.kind for e in store.events(session.id)]
    finally:
        store.close()
    assert kinds.count("stop_failed") >= 2 and "stop_confirmed" not in kinds, kinds


@pytest.mark.ros
@pytest.mark.slow
def test_an_overridden_preflight_walks_and_the_retried_stop_that_starts_the_next_walk_is_a_stop_failed(
        tmp_path: Path, data_dir: Path, ros_env: dict, monkeypatch: pytest.MonkeyPatch) -> None:
    """Pre-flight overridden: the trial walks; the 'stop' is refused while it walks (a start service's answer) and
    retried; the retry that starts the next walk ends the retries as a stop_failed."""
    domain = private_domain()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    loaded = sim_config(tmp_path, distance=1.0, max_ratio=0.20)
    events: list = []
    with SimProcess(loaded.path, SPEED, env={**ros_env, "ROS_DOMAIN_ID": str(domain)},
                    log_path=tmp_path / "sim.log") as sim:
        assert sim.wait_ready(60) is None, sim.lines()
        listener = SimListener(domain, sensors=False)
        runner = open_runner(stop_is_start(loaded), events)
        try:
            wait_report(runner, services_seen)
            runner.start_trial(override=True).result(60)
            listener.wait_status("walking", 60)
            first = runner.stop("operator").result(30)
            assert not first.success and "refused: the robot is" in first.message  # the start service refuses
            wait_until(lambda: stop_faults(events) and "STOP FAILED" in stop_faults(events)[-1].message, 120,
                       "the retry that started a walk", poll=0.2)
            assert runner.phase is Phase.ENDED and runner.detected is Outcome.ABORTED
            assert not any(e.success for e in events if isinstance(e, StopSent))
            assert listener.trigger("/walking_controller/stop").success
            listener.wait_for(lambda: listener.status in ("done", "idle"), 120, "the walk ended by the real stop")
        finally:
            runner.close()
            listener.close()
        log = "\n".join(sim.lines())
    assert len(WALKS.findall(log)) == 2, log  # the trial's walk and the retry's: no third


@pytest.mark.ros
def test_a_stop_whose_robot_begins_a_walk_after_it_is_a_stop_failed_whatever_its_reply_says(
        tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    """A robot whose start replies only `ok`: the status going from idle to walking after the stop fails it."""
    config = load_config(tmp_path)
    path = tmp_path / "robot.yaml"
    loaded = stop_is_start(parse_robot_config(path.read_text(), path))
    assert config.controller.start_service == loaded.config.controller.stop_service
    robot = FakeRobotProcess(ros_env, tmp_path, "--rate", "100", "--terse", "--speed", "0.2")
    events: list = []
    runner = open_runner(loaded, events)
    try:
        wait_until(lambda: runner.link.controller_status == "idle", 30, "the robot's status")
        result = runner.stop("conductor closed").result(30)
        assert not result.success and result.started_walk, result
        assert "the robot was idle and reports walking after the call; its reply: 'ok'" in result.message
        wait_until(lambda: stop_faults(events), 10, "the stop_failed fault")
        assert runner.stop_unconfirmed and runner.preflight().ok is False
    finally:
        runner.close()
        calls = robot.stop()["calls"]
    assert calls == ["start"], calls  # one call: the distrusted stop was not sent on close
