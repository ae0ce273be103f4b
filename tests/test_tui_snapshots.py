"""Snapshots (pytest-textual-snapshot) at 80x24 and 100x30 of the start, pre-flight (connecting, waiting for the
robot, and two that cannot start: a wrong topic type, too little disk), trial (live, and with 8 trials at its
level), outcome dialog with a held notification, summary (with Table II and the ranking) and results browser
screens; and at 80x24 the trial screen while the sim slips and the display lags (the lag banner in the header,
every live row kept).

Live content is made deterministic by feeding fixed data through the same widget APIs the running app uses
(`PreflightScreen.show`, `TrialScreen.show_progress`/`update_health`, `LivePanel.add_readings`).
Update after an intended change with `pytest tests/test_tui_snapshots.py --snapshot-update`.
"""

from __future__ import annotations

import dataclasses
import math
from datetime import datetime, timezone

import pytest
from textual.widgets import Input
from tui_helpers import trial_at

from analysis.names import TABLE2_KEYS, paper_unit
from conductor.results.rows import Table2Row, TrialRow
from conductor.run.preflight_problem import Problem, ProblemKind
from conductor.run.protocol import schedule_for
from conductor.run.session_events import PreflightReport
from conductor.run.topic_health import TopicHealth
from conductor.tui.app import I3saApp
from conductor.tui.screens import start as start_screen
from conductor.tui.screens.modals import OutcomeModal
from conductor.tui.screens.preflight import PreflightScreen
from conductor.tui.screens.results import ResultsScreen
from conductor.tui.screens.start import StartScreen
from conductor.tui.screens.summary import SummaryScreen
from conductor.tui.screens.trial import TrialScreen
from conductor.tui.services.analysis_job import RankingView, RankLine
from conductor.tui.services.display_lag import lag_text
from conductor.tui.services.records import progress_rows, robot_choices
from conductor.tui.services.views import LiveReading, PreflightView
from db.store import Store
from robot_config import load_robot_config

SHIPPED = ("reemc", "sim-reemc", "sim-small")
STAMP = datetime(2026, 12, 13, 10, 15, tzinfo=timezone.utc)
SIZES = pytest.mark.parametrize("size", [(80, 24), (100, 30)], ids=["80x24", "100x30"])


@pytest.fixture
def app(data_dir, monkeypatch):
    """An app on an empty store whose robot list is the three configs the snapshots were taken with."""
    monkeypatch.setattr(start_screen, "robot_choices",
                        lambda extra=None: [c for c in robot_choices() if c.name in SHIPPED])
    store = Store.open()
    yield I3saApp(store=store, robot="sim-reemc", operator="ana")
    store.close()


def no_blink(app) -> None:
    for widget in app.screen.query(Input):
        widget.cursor_blink = False


def levels():
    return schedule_for(load_robot_config("sim-reemc").config)


def topic(name: str, msgtype: str, required: bool, rate_hz: float, silent: bool, type_mismatch: bool) -> TopicHealth:
    """A topic's health as the link would measure it: heard unless `silent`, another type when mismatched."""
    return TopicHealth(name, msgtype, required, max_silence=0.5, count=0, rate_hz=rate_hz, age_s=None, publishers=1,
                       published_types=("std_msgs/msg/String",) if type_mismatch else (msgtype,), heard=not silent)


def topics(rate_scale: float = 1.0) -> tuple[TopicHealth, ...]:
    return (
        topic("/joint_states", "sensor_msgs/msg/JointState", True, 500.0 * rate_scale, False, False),
        topic("/left_ankle_ft", "geometry_msgs/msg/WrenchStamped", True, 1000.0 * rate_scale, False, False),
        topic("/right_ankle_ft", "geometry_msgs/msg/WrenchStamped", True, 0.0, True, False),
        topic("/base_imu", "sensor_msgs/msg/Imu", True, 500.0 * rate_scale, False, True),
        topic("/sim/ground_truth/com", "geometry_msgs/msg/PointStamped", False, 0.0, True, False),
    )


def trials() -> list[TrialRow]:
    outcomes = [(0, "success"), (0, "invalid"), (0, "success"), (0, "success"), (1, "success"), (1, "success")]
    rows, lv = [], levels()
    for i, (index, outcome) in enumerate(outcomes, 1):
        rows.append(trial_at(i, lv[index], outcome))
    return rows


def readings() -> list[LiveReading]:
    """A fixed 6 s of a walk: touch-downs every 0.5 s, the CoP margin swinging between the feet."""
    out = []
    for k in range(60):
        t = k * 0.1
        margin = 0.03 + 0.025 * math.sin(2 * math.pi * t / 1.0)
        out.append(LiveReading(t, int(t / 0.5), 1.5 + 0.5 * math.sin(t), margin if k % 10 else None))
    return out


async def _settle(pilot) -> None:
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()
    no_blink(pilot.app)


@SIZES
def test_start_screen(app, snap_compare, size):
    async def run_before(pilot):
        while not isinstance(pilot.app.screen, StartScreen):
            await pilot.pause(0.02)
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=size)


DISK = {"disk_free_bytes": 52_300_000_000, "disk_path": "/data"}


async def _show_preflight(pilot, report: PreflightReport) -> None:
    """The pre-flight screen showing `report` as a finished check."""
    screen = PreflightScreen(robot_name="sim-reemc", levels=levels(), poll=False)
    await pilot.app.switch_screen(screen)
    screen.show(PreflightView(report, checked=True))
    await _settle(pilot)


@SIZES
def test_preflight_screen(app, snap_compare, size):
    async def run_before(pilot):
        await _show_preflight(pilot, PreflightReport(
            False, ("the start service /walking_controller/start is not available",), topics=topics(),
            controller_ok=False, controller_detail="the start service /walking_controller/start is not available",
            **DISK))

    assert snap_compare(app, run_before=run_before, terminal_size=size)


@SIZES
def test_trial_screen_live(app, snap_compare, size):
    async def run_before(pilot):
        screen = TrialScreen(robot_name="sim-reemc")
        await pilot.app.switch_screen(screen)
        lv = levels()
        rows = progress_rows(lv, trials(), upto=1)
        screen.show_progress(rows, 1, "Level 25 %  ·  21.50 cm × 19  ·  1.00 s\nattempt 3 (trial 3)", 19)
        screen.set_phase("recording")
        screen.update_health(topics())
        screen.live.add_readings(readings())
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=size)


def slipping_readings() -> list[LiveReading]:
    """A walk at 12 s on the robot's clock while the sim slips to 0.52× and the runner takes its samples 11 s late;
    the robot's last status (`planning`) is older than its touch-downs."""
    taken = 1_797_397_160_000_000_000
    return [LiveReading(40.0 + k * 0.1, 6, 1.5, 0.02 + 0.01 * math.sin(k), "planning", (0.52, 1.0), 12.0 + k * 0.05,
                        11.0, taken, 6.0) for k in range(20)]


def lagging_topics() -> tuple[TopicHealth, ...]:
    """The sim-reemc topics after a stall: a burst's rate on one wrench, another topic silent, one duplicated."""
    return (
        topic("/joint_states", "sensor_msgs/msg/JointState", True, 480.0, False, False),
        topic("/left_ankle_ft", "geometry_msgs/msg/WrenchStamped", True, 12400.0, False, False),
        topic("/right_ankle_ft", "geometry_msgs/msg/WrenchStamped", True, 0.0, False, False),
        topic("/base_imu", "sensor_msgs/msg/Imu", True, 0.0, True, False),
        topic("/sim/ground_truth/com", "geometry_msgs/msg/PointStamped", False, 1000.0, False, True),
        topic("/sim/ground_truth/cop", "geometry_msgs/msg/PointStamped", False, 1000.0, False, False),
        dataclasses.replace(topic("/sim/ground_truth/base", "nav_msgs/msg/Odometry", False, 1000.0, False, False),
                            publishers=2),
    )


def test_trial_screen_lagging_at_80x24(app, snap_compare):
    async def run_before(pilot):
        screen = TrialScreen(robot_name="sim-reemc")
        await pilot.app.switch_screen(screen)
        rows = progress_rows(levels(), trials(), upto=1)
        screen.show_progress(rows, 1, "Level 25 %  ·  21.50 cm × 19  ·  1.00 s\nattempt 3 (trial 3)", 19)
        screen.set_phase("recording")
        screen.update_health(lagging_topics())
        screen.live.add_readings(slipping_readings())
        screen.show_lag(lag_text(12.4, 11.0))
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=(80, 24))


@SIZES
def test_summary_screen(app, snap_compare, size):
    async def run_before(pilot):
        lv = levels()
        rows = progress_rows(lv, trials() + [trial_at(7, lv[1], "fall", attempt=3, trial_number=3)], upto=1)
        screen = SummaryScreen(session_id="20261213-101500-ab12", robot_name="sim-reemc",
                               score="best 20 %; ended 25 % attempt 3", rows=rows, store=pilot.app.store)
        await pilot.app.switch_screen(screen)
        await _settle(pilot)
        screen.show_table2(table2())
        screen.show_ranking(RankingView(20, (RankLine(1, "sim-small", 30, 35, 2, 0.0312),
                                             RankLine(2, "sim-reemc", 20, 25, 2, -0.0174))))
        await pilot.pause()

    assert snap_compare(app, run_before=run_before, terminal_size=size)


def table2() -> tuple[Table2Row, ...]:
    """Two levels of Table II (given in display units, stored in SI), with SDs."""
    values = (3.12, -1.50, 8.25, 41.0, 0.012, 0.034, 0.0056)
    sds = (0.45, 0.21, 1.1, 5.2, 0.0031, 0.0042, 0.0009)
    return (table2_row(0.20, values, 12, sds), table2_row(0.25, tuple(v * 0.8 for v in values), 9, sds))


def table2_row(ratio: float, values: tuple[float, ...], cycles: int, sds: tuple[float, ...]) -> Table2Row:
    """A Table II row from display-unit values and SDs in TABLE2_KEYS order."""
    si = lambda shown: {k: v / paper_unit(k)[1] for k, v in zip(TABLE2_KEYS, shown, strict=True)}  # noqa: E731
    return Table2Row(ratio, ratio * 0.86, cycles, si(values), si(sds))


def many_trials() -> list[TrialRow]:
    """Three successes at 20 %, then eight trials at 25 %: 2 successes, 5 not counted, 1 open."""
    lv = levels()
    at_25 = ["success", "invalid", "aborted", "success", "invalid", "aborted", "interrupted", None]
    outcomes = [(0, "success")] * 3 + [(1, o) for o in at_25]
    return [trial_at(i, lv[index], o) for i, (index, o) in enumerate(outcomes, 1)]


async def _many_trials_screen(pilot) -> TrialScreen:
    screen = TrialScreen(robot_name="sim-reemc")
    await pilot.app.switch_screen(screen)
    screen.show_progress(progress_rows(levels(), many_trials(), upto=1), 1,
                         "Level 25 %  ·  21.46 cm × 19  ·  1.00 s\nattempt 2 (trial 9)", 19)
    screen.set_phase("ready")
    screen.update_health(topics())
    return screen


@SIZES
def test_preflight_connecting(app, snap_compare, size):
    async def run_before(pilot):
        screen = PreflightScreen(robot_name="sim-reemc", levels=levels(), poll=False)
        await pilot.app.switch_screen(screen)
        screen.show(PreflightView())
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=size)


@SIZES
def test_preflight_ready(app, snap_compare, size):
    async def run_before(pilot):
        healthy = tuple(t for t in topics() if t.rate_hz > 0 and not t.duplicated)
        wrong = [f"{t.name} is published as {t.published_types[0]}" for t in healthy if t.type_mismatch]
        await _show_preflight(pilot, PreflightReport(not wrong, tuple(wrong), topics=healthy, controller_ok=True,
                                                     controller_detail="walk_steps at /walking_controller", **DISK,
                                                     issues=tuple(Problem(ProblemKind.WRONG_TYPE, w) for w in wrong)))

    assert snap_compare(app, run_before=run_before, terminal_size=size)


@SIZES
def test_preflight_cannot_start(app, snap_compare, size):
    """Too little disk, with every other line the box can hold (a sim's clock, a two-line controller): said as
    what waiting will not fix, and still readable to its last line at 80x24."""
    async def run_before(pilot):
        healthy = tuple(t for t in topics() if t.rate_hz > 0 and not t.type_mismatch)
        space = "need 193.6 MB free for trial 1 at 0.20 (2 × the expected bag of 96.8 MB), 31.3 MB free on /data"
        await _show_preflight(pilot, PreflightReport(
            False, (space,), topics=healthy, controller_ok=True, controller_detail="footsteps at /walking_controller",
            disk_free_bytes=31_300_000, disk_path="/data", space_problem=space, real_time_factor=(2.0, 2.0),
            issues=(Problem(ProblemKind.DISK_SPACE, space),), disk_needed_bytes=193_600_000))

    assert snap_compare(app, run_before=run_before, terminal_size=size)


@SIZES
def test_trial_screen_eight_trials_at_a_level(app, snap_compare, size):
    async def run_before(pilot):
        await _many_trials_screen(pilot)
        await pilot.press("1", "3")
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=size)


@SIZES
def test_outcome_dialog_with_a_held_notification(app, snap_compare, size):
    async def run_before(pilot):
        await _many_trials_screen(pilot)
        pilot.app.trial_screen = None
        pilot.app.push_screen(OutcomeModal(detected="success", detail="completed; 19.3 s, 61234 messages"))
        while not isinstance(pilot.app.screen, OutcomeModal):
            await pilot.pause(0.02)
        pilot.app.notify("robot confirmed: stopping at +3.42 s: 6 steps in all", title="STOP")
        while not any(line.display for line in pilot.app.screen.query("#dialog-held")):
            await pilot.pause(0.02)
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=size)


@SIZES
def test_results_browser(app, snap_compare, size):
    async def run_before(pilot):
        from tui_helpers import stored_session

        store = pilot.app.store
        sid = stored_session(store, "sim-reemc", ["success"] * 3 + ["success", "invalid", "fall"],
                             state="concluded")
        store.update_session(sid, started_at=STAMP.replace(tzinfo=None))
        from sqlalchemy import update

        from db.models import Event

        with store.unit() as orm:  # fixed event times: the detail's offsets must not depend on the machine's speed
            orm.execute(update(Event).where(Event.session_id == sid).values(at=STAMP.replace(tzinfo=None)))
        screen = ResultsScreen(store=store)
        await pilot.app.push_screen(screen)
        await _settle(pilot)
        await pilot.press("enter")
        await _settle(pilot)
        await pilot.press("down", "down", "down", "down", "enter")  # the invalid trial: its detail, no session id
        await _settle(pilot)
        while screen.shown_trial is None:
            await pilot.pause(0.02)
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=size)


@SIZES
def test_reset_dialog_with_the_trials_analysis(app, snap_compare, size):
    async def run_before(pilot):
        from conductor.tui.screens.modals import ResetModal
        from conductor.tui.services.trial_analysis import TrialFigures

        await _many_trials_screen(pilot)
        values = (3.12, -1.50, 8.25, 41.0, 0.012, 0.034, 0.0056)
        figures = TrialFigures(9, 25, tuple(v * 1.1 for v in values), tuple(v * 0.9 for v in values), 20, values)
        pilot.app.push_screen(ResetModal("Level 25 %  ·  21.46 cm × 19  ·  1.00 s, attempt 3 (trial 10)",
                                         None, figures))
        while not isinstance(pilot.app.screen, ResetModal):
            await pilot.pause(0.02)
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before, terminal_size=size)
