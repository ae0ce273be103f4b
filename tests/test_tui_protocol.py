"""The operator UI against a real `i3sa sim` process: a whole protocol to the fall, and the stop key.

The app is driven only through keys (Textual pilot); the robot is the simulator in its own process on this
run's private ROS 2 domain; the database is checked afterwards for exactly the trials that were entered.
"""

from __future__ import annotations

import json
import os
import queue
import signal
from pathlib import Path

import pytest
import yaml
from tui_helpers import wait_for

from conductor.run.session import MOVING
from conductor.run.session_events import StopSent
from conductor.run.sim_process import SimProcess
from conductor.tui.app import I3saApp
from conductor.tui.screens.help import HelpScreen
from conductor.tui.screens.modals import FaultModal, NoteModal, OutcomeModal, ResetModal
from conductor.tui.screens.preflight import PreflightScreen
from conductor.tui.screens.start import StartScreen
from conductor.tui.screens.summary import SummaryScreen
from conductor.tui.screens.trial import TrialScreen
from db.store import Store
from robot_config.paths import SHIPPED_CONFIGS

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SIM_SPEED = 4.0


def short_robot(directory: Path, name: str, *, distance: float, capability: float) -> Path:
    """A sim-reemc variant with a short walk and a sharp capability, so a protocol ends in seconds."""
    data = yaml.safe_load((SHIPPED_CONFIGS / "sim-reemc.yaml").read_text())
    data["name"] = name
    data["model"]["file"] = str(SHIPPED_CONFIGS / "models" / "sim_biped.urdf")
    data["protocol"] = {"distance": distance, "start_ratio": 0.30, "max_ratio": 0.45}
    data["sim"].update(capability=capability, fall_steepness=300.0,
                       rates={"joint_states": 100.0, "wrench": 200.0, "imu": 100.0})
    data["topics"]["extra"] = []
    for role in ("joint_states", "left_wrench", "right_wrench", "imu"):
        data["topics"][role]["max_silence"] = 2.0  # a loaded CI machine must not look like a lost link
    path = directory / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture
def robot_dir(tmp_path, monkeypatch) -> Path:
    directory = tmp_path / "robots"
    directory.mkdir()
    monkeypatch.setenv("I3SA_CONFIG_DIR", str(directory))
    return directory


@pytest.fixture
def store(data_dir):
    s = Store.open()
    yield s
    s.close()


def sim_for(config: Path, ros_env, tmp_path: Path, speed: float = SIM_SPEED) -> SimProcess:
    return SimProcess(config, speed, env=ros_env, log_path=tmp_path / "sim.log")


async def open_session(pilot, app: I3saApp) -> None:
    """Start screen -> new session -> pre-flight passed -> trial screen."""
    await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="the start screen")
    await pilot.press("ctrl+n")
    await wait_for(pilot, lambda: isinstance(app.screen, PreflightScreen), 30, "the pre-flight screen")
    await wait_for(pilot, lambda: app.screen.view.ready, 60, "a passing pre-flight (sim topics and services)")
    await pilot.press("enter")
    await wait_for(pilot, lambda: isinstance(app.screen, TrialScreen) and app.screen.phase == "ready", 20,
                   "the trial screen, ready")


async def start_trial(pilot, app: I3saApp) -> None:
    await wait_for(pilot, lambda: app.trial_screen is not None and app.trial_screen.phase == "ready"
                   and app.screen is app.trial_screen, 20, "a trial ready to start")
    await pilot.press("enter")
    assert app.trial_screen.phase == "ready", "the checklist must block the start"
    await pilot.press("1", "2", "3", "enter")
    await wait_for(pilot, lambda: app.trial_screen.phase in ("recording", "ended"), 20, "the trial under way")


async def acknowledge_faults(pilot, app: I3saApp, faults: list[str], until: tuple[type, ...]) -> None:
    """Read (enter) every fault dialog that comes up, noting its kind, until one of `until` is on top."""
    while not isinstance(app.screen, until):
        await wait_for(pilot, lambda: isinstance(app.screen, (FaultModal, *until)), 30,
                       f"a fault or one of {[t.__name__ for t in until]}")
        if isinstance(app.screen, FaultModal):
            modal = app.screen
            faults.append(modal.kind)
            await pilot.press("enter")
            await wait_for(pilot, lambda modal=modal: app.screen is not modal, 10, "the fault read")
        assert len(faults) < 50, faults


async def test_whole_protocol_to_the_fall_stores_exactly_the_entered_trials(robot_dir, store, ros_env, tmp_path):
    config = short_robot(robot_dir, "sim-tui-fall", distance=0.6, capability=0.32)
    with sim_for(config, ros_env, tmp_path):
        app = I3saApp(store=store, robot="sim-tui-fall", operator="tester")
        entered: list[str] = []
        faults: list[str] = []
        async with app.run_test() as pilot:
            await open_session(pilot, app)
            while not isinstance(app.screen, SummaryScreen):
                await start_trial(pilot, app)
                await wait_for(pilot, lambda: isinstance(app.screen, (OutcomeModal, FaultModal, ResetModal)), 60,
                               "the end of the trial")
                await acknowledge_faults(pilot, app, faults, (OutcomeModal, ResetModal))
                if isinstance(app.screen, OutcomeModal):
                    modal = app.screen
                    await wait_for(pilot, lambda modal=modal: modal.prefilled, 10, "the prefilled outcome")
                    assert modal.detected in ("success", "fall"), modal.detected
                    entered.append(modal.chosen)
                    await pilot.press("enter")
                else:  # a refused command: the runner recorded it aborted
                    assert "command_failed" in faults, faults
                    entered.append("aborted")
                await acknowledge_faults(pilot, app, faults, (ResetModal, SummaryScreen))
                if isinstance(app.screen, ResetModal):
                    reset = app.screen
                    await wait_for(pilot, lambda reset=reset: reset.moving is None, 30, "the robot at rest")
                    await pilot.press("enter")
                assert len(entered) < 12, "the protocol should have ended"
            session_id = app.screen.session_id
            score = app.screen.score
    assert [o for o in entered if o != "aborted"] == ["success", "success", "success", "fall"]
    assert "fall" in faults and "link_lost" not in faults and "stop_failed" not in faults, faults
    assert score == "best 30 %; ended 35 % attempt 1"
    trials = store.trials(session_id)
    assert [t.outcome for t in trials] == entered
    counted = [t for t in trials if t.outcome != "aborted"]
    assert [(round(t.ratio, 2), t.attempt) for t in counted] == [(0.30, 1), (0.30, 2), (0.30, 3), (0.35, 1)]
    assert all(Path(t.bag_path, "metadata.yaml").is_file() for t in trials)
    session = store.get_session(session_id)
    assert session.state == "concluded" and session.highest_ratio == pytest.approx(0.30)


def stopped_message(message: str) -> bool:
    """The sim's answer to a stop: mid-walk (`stopping at stamp ...`) or before it (the plan cancelled)."""
    return message.startswith("stopping at stamp") or "the walk being planned was cancelled" in message


async def test_stop_key_from_any_screen_reaches_the_sim_and_quit_stops_first(robot_dir, store, ros_env, tmp_path):
    config = short_robot(robot_dir, "sim-tui-stop", distance=2.5, capability=0.60)
    with sim_for(config, ros_env, tmp_path, speed=1.0):  # a 10 s walk: the stop always lands mid-walk
        app = I3saApp(store=store, robot="sim-tui-stop", operator="tester")
        async with app.run_test() as pilot:
            await open_session(pilot, app)
            events: queue.Queue = app.session.runner.event_queue()
            session_id = app.session.session_id
            overlays = [("question_mark", HelpScreen), ("n", NoteModal), (None, TrialScreen)]
            for key, screen_type in overlays:
                await start_trial(pilot, app)
                if key:
                    await pilot.press(key)
                await wait_for(pilot, lambda screen_type=screen_type: isinstance(app.screen, screen_type), 10,
                               f"{screen_type.__name__}")
                await pilot.press("ctrl+s")
                stop = await next_stop(pilot, events)
                assert stop.success and stopped_message(stop.message), stop.message
                await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal) and app.screen.prefilled, 20,
                               "the outcome modal, over whatever screen was open")
                assert app.screen.detected == "aborted" and app.screen.chosen == "aborted"
                await pilot.press("enter")
                await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), 20, "the reset confirmation")
                # the sim finishes the step it is on before it stands still; the lift comes after that
                await wait_for(pilot, lambda: app.session.runner.link.controller_status not in MOVING, 20,
                               "the robot at rest after the stop")
                await pilot.press("enter")
                await wait_for(pilot, lambda screen_type=screen_type: isinstance(app.screen, screen_type), 10,
                               "the screen open before")
                if key == "n":  # the note typed while the robot was stopped is kept
                    await pilot.press(*"tether ok", "enter")
                elif key:
                    await pilot.press("escape")
            await start_trial(pilot, app)
            await pilot.press("ctrl+q")
            stop = await next_stop(pilot, events)
            assert stop.success and stopped_message(stop.message), stop.message
            await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), 20, "the outcome asked before quit")
            await pilot.press("enter")
            await wait_for(pilot, lambda: not app.is_running, 30, "the app to quit")
    trials = store.trials(session_id)
    assert [t.outcome for t in trials] == ["aborted"] * 4
    assert [t.detected_outcome for t in trials] == ["aborted"] * 4
    assert app.stops_sent == 3
    notes = [json.loads(e.payload)["text"] for e in store.events(session_id) if e.kind == "note"]
    assert notes == ["tether ok"]


async def next_stop(pilot, events: queue.Queue) -> StopSent:
    """The next StopSent the runner reports (it carries the sim's answer to the stop service call)."""
    found: list[StopSent] = []

    def poll() -> bool:
        while not events.empty():
            event = events.get_nowait()
            if isinstance(event, StopSent):
                found.append(event)
        return bool(found)

    await wait_for(pilot, poll, 15, "the stop service's answer")
    return found[0]


async def test_link_loss_shows_a_fault_at_once_and_the_trial_is_recorded_aborted(robot_dir, store, ros_env,
                                                                                  tmp_path):
    config = short_robot(robot_dir, "sim-tui-link", distance=2.5, capability=0.60)
    sim = sim_for(config, ros_env, tmp_path, speed=1.0).start()
    try:
        app = I3saApp(store=store, robot="sim-tui-link", operator="tester")
        async with app.run_test() as pilot:
            await open_session(pilot, app)
            session_id = app.session.session_id
            await start_trial(pilot, app)
            os.killpg(sim.process.pid, signal.SIGKILL)  # the robot is gone at once: nothing answers the stop
            await wait_for(pilot, lambda: isinstance(app.screen, FaultModal), 20, "the fault modal")
            assert app.screen.kind == "link_lost"
            shown: list[str] = []
            # the unconfirmed stop's fault comes a second after the link loss, before or over the reset dialog
            while "stop_failed" not in shown or not isinstance(app.screen, ResetModal):
                try:
                    await wait_for(pilot, lambda: isinstance(app.screen, FaultModal)
                                   or ("stop_failed" in shown and isinstance(app.screen, ResetModal)), 45,
                                   "the next fault or the reset")
                except AssertionError as exc:
                    stored = [e.kind for e in store.events(session_id)]
                    raise AssertionError(f"{exc}; faults read: {shown}; stored events: {stored}") from None
                if isinstance(app.screen, FaultModal):
                    modal = app.screen
                    shown.append(modal.kind)
                    # the robot is gone: its stop cannot be confirmed, and the operator uses its emergency stop
                    await pilot.press("e" if modal.kind == "stop_failed" else "enter")
                    await wait_for(pilot, lambda modal=modal: app.screen is not modal, 10, "the fault acknowledged")
                assert len(shown) < 5, shown
            assert shown[0] == "link_lost" and "stop_failed" in shown
            assert app.screen.moving is None, "after the acknowledged e-stop the reset can be confirmed"
    finally:
        sim.stop()
    (trial, *_rest) = store.trials(session_id)
    assert (trial.outcome, trial.detected_outcome) == ("aborted", "aborted")
    kinds = [e.kind for e in store.events(session_id, trial.id)]
    assert "stop_unconfirmed" in kinds and "stop_acknowledged" in kinds


async def test_preflight_override_is_logged_and_lets_the_trial_start(robot_dir, store):
    short_robot(robot_dir, "sim-tui-nobody", distance=0.6, capability=0.32)  # no sim: every topic is silent
    app = I3saApp(store=store, robot="sim-tui-nobody", operator="tester")
    async with app.run_test(notifications=True) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="the start screen")
        await pilot.press("ctrl+n")
        await wait_for(pilot, lambda: isinstance(app.screen, PreflightScreen) and app.screen.view.checked, 30,
                       "the first full check")
        assert not app.screen.view.ready and app.screen.view.report.topics
        await pilot.press("enter")
        assert isinstance(app.screen, PreflightScreen), "enter must not pass a failed pre-flight"
        session_id = app.session.session_id
        await pilot.press("o")
        await wait_for(pilot, lambda: isinstance(app.screen, TrialScreen), 20, "the trial screen")
        await wait_for(pilot, lambda: any(e.kind == "preflight_override" for e in store.events(session_id)), 10,
                       "the logged override")
        await pilot.press("1", "2", "3", "enter")
        await wait_for(pilot, lambda: isinstance(app.screen, FaultModal), 30, "the fault of the absent robot")
    override = next(e for e in store.events(session_id) if e.kind == "preflight_override")
    assert "/joint_states is silent" in override.payload, "the runner's own words are logged"
    started = [e for e in store.events(session_id) if e.kind == "trial_started"]
    assert started and "/joint_states" in started[0].payload, "the trial must record what was overridden"
    assert store.trials(session_id)[0].state != "ready"


async def test_a_session_quit_after_one_trial_resumes_at_the_next_attempt(robot_dir, store, ros_env, tmp_path):
    config = short_robot(robot_dir, "sim-tui-resume", distance=0.6, capability=0.32)
    with sim_for(config, ros_env, tmp_path):
        first = I3saApp(store=store, robot="sim-tui-resume", operator="tester")
        async with first.run_test() as pilot:
            await open_session(pilot, first)
            session_id = first.session.session_id
            await start_trial(pilot, first)
            await wait_for(pilot, lambda: isinstance(first.screen, OutcomeModal) and first.screen.prefilled, 60,
                           "the outcome modal")
            await pilot.press("s", "enter")
            await wait_for(pilot, lambda: isinstance(first.screen, ResetModal), 20, "the reset confirmation")
            await pilot.press("enter")
            await wait_for(pilot, lambda: first.screen is first.trial_screen and first.trial_screen.phase == "ready",
                           20, "the next trial ready")
            await pilot.press("ctrl+q")
            await wait_for(pilot, lambda: not first.is_running, 30, "the app to quit")
        again = I3saApp(store=store, operator="tester")
        async with again.run_test() as pilot:
            await wait_for(pilot, lambda: isinstance(again.screen, StartScreen), what="the start screen")
            table = again.screen.query_one("#resumable")
            await wait_for(pilot, lambda: table.row_count == 1, 10, "the unfinished session listed")
            assert [str(c) for c in table.get_row_at(0)[:5]] == [session_id, "sim-tui-resume", "tester", "30 %", "2"]
            await pilot.press("ctrl+r")
            await wait_for(pilot, lambda: isinstance(again.screen, PreflightScreen) and again.screen.view.ready, 60,
                           "the resumed session's pre-flight")
            await pilot.press("enter")
            await wait_for(pilot, lambda: again.screen is again.trial_screen and again.trial_screen.phase == "ready",
                           20, "the trial screen of the resumed session")
            heading = str(again.trial_screen.query_one("#next-trial").render())
            assert again.session.session_id == session_id
            assert "attempt 2 (trial 2)" in heading
            await pilot.press("ctrl+q")
            await wait_for(pilot, lambda: not again.is_running, 30, "the app to quit")
    assert [(t.outcome, t.state) for t in store.trials(session_id)] == [("success", "reset"), (None, "ready")]
