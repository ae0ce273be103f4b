"""Snapshots (pytest-textual-snapshot, 80x24) of the start, pre-flight, trial (live) and summary screens.

Live content is made deterministic by feeding fixed data through the same widget APIs the running app uses
(`PreflightScreen.show`, `TrialScreen.show_progress`/`update_health`, `LivePanel.add_readings`).
Update after an intended change with `pytest tests/test_tui_snapshots.py --snapshot-update`.
"""

from __future__ import annotations

import math
from datetime import datetime, timezone

import pytest
from textual.widgets import Input

from conductor.protocol import schedule_for
from conductor.tui.app import I3saApp
from conductor.tui.screens import start as start_screen
from conductor.tui.screens.preflight import PreflightScreen
from conductor.tui.screens.start import StartScreen
from conductor.tui.screens.summary import SummaryScreen
from conductor.tui.screens.trial import TrialScreen
from conductor.tui.services.records import TrialRow, level_rows, robot_choices
from conductor.tui.services.views import PreflightView, TopicView
from conductor.tui.widgets.live_panel import LiveReading
from db.store import Store
from robot_config import load_robot_config

SHIPPED = ("reemc", "sim-reemc", "sim-small")
STAMP = datetime(2026, 12, 13, 10, 15, tzinfo=timezone.utc)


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


def topics(rate_scale: float = 1.0) -> tuple[TopicView, ...]:
    return (
        TopicView("/joint_states", "sensor_msgs/msg/JointState", True, 500.0 * rate_scale, False, False),
        TopicView("/left_ankle_ft", "geometry_msgs/msg/WrenchStamped", True, 1000.0 * rate_scale, False, False),
        TopicView("/right_ankle_ft", "geometry_msgs/msg/WrenchStamped", True, 0.0, True, False),
        TopicView("/base_imu", "sensor_msgs/msg/Imu", True, 500.0 * rate_scale, False, True),
        TopicView("/sim/ground_truth/com", "geometry_msgs/msg/PointStamped", False, 0.0, True, False),
    )


def trials() -> list[TrialRow]:
    outcomes = [(0, "success"), (0, "invalid"), (0, "success"), (0, "success"), (1, "success"), (1, "success")]
    rows, lv = [], levels()
    for i, (index, outcome) in enumerate(outcomes, 1):
        rows.append(TrialRow(i, index, lv[index].ratio, 1, i, "reset", outcome, outcome, "", "", "", STAMP))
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


def test_start_screen(app, snap_compare):
    async def run_before(pilot):
        while not isinstance(pilot.app.screen, StartScreen):
            await pilot.pause(0.02)
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before)


def test_preflight_screen(app, snap_compare):
    async def run_before(pilot):
        screen = PreflightScreen(robot_name="sim-reemc", levels=levels(), poll=False)
        await pilot.app.switch_screen(screen)
        screen.show(PreflightView(topics(), False, "missing /walking_controller/start", 52_300_000_000, "/data",
                                 checked=True))
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before)


def test_trial_screen_live(app, snap_compare):
    async def run_before(pilot):
        screen = TrialScreen(robot_name="sim-reemc")
        await pilot.app.switch_screen(screen)
        lv = levels()
        rows = level_rows(lv, trials(), upto=1)
        screen.show_progress(rows, 1, "Level 25 %  ·  21.50 cm × 19  ·  1.00 s\nattempt 3 (trial 3)", 19)
        screen.set_phase("recording")
        screen.update_health(topics())
        screen.live.add_readings(readings())
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before)


def test_summary_screen(app, snap_compare):
    async def run_before(pilot):
        lv = levels()
        rows = level_rows(lv, trials() + [TrialRow(7, 1, lv[1].ratio, 3, 3, "reset", "fall", "fall", "", "", "",
                                                    STAMP)], upto=1)
        screen = SummaryScreen(session_id="20261213-101500-ab12", robot_name="sim-reemc",
                               score="best 20 %; ended 25 % attempt 3", rows=rows)
        await pilot.app.switch_screen(screen)
        await _settle(pilot)

    assert snap_compare(app, run_before=run_before)
