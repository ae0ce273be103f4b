"""The fault flow as an operator meets it: a link loss, a stop the robot never confirmed, the reset after it.

The robot is the in-process stand-in of `tests/fake_link.py` (its walks are scripted, its link can go
silent); the runner, the adapter, the store and the app are the real ones, driven by key presses.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_session import short_config
from tui_helpers import app_on_fake_robot, wait_for

from conductor.tui.app import I3saApp
from conductor.tui.screens.modals import FaultModal, OutcomeModal, ResetModal
from conductor.tui.screens.preflight import PreflightScreen
from conductor.tui.screens.start import StartScreen
from conductor.tui.screens.trial import TrialScreen
from db.store import Store
from tests.fake_link import FakeLink


@pytest.fixture
def store(data_dir):
    s = Store.open()
    yield s
    s.close()


def app_with(store: Store, tmp_path: Path, plan: list[str]) -> tuple[I3saApp, list[FakeLink]]:
    return app_on_fake_robot(store, short_config(tmp_path), lambda config: FakeLink(config, plan))


async def to_trial(pilot, app: I3saApp) -> None:
    await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="the start screen")
    await pilot.press("ctrl+n")
    await wait_for(pilot, lambda: isinstance(app.screen, PreflightScreen) and app.screen.view.ready, 20,
                   "a passing pre-flight")
    await pilot.press("enter")
    await wait_for(pilot, lambda: isinstance(app.screen, TrialScreen) and app.screen.phase == "ready", 20,
                   "the trial screen")
    await pilot.press("1", "2", "3", "enter")


@pytest.mark.slow
async def test_a_link_loss_with_an_unconfirmed_stop_and_the_reset_after_it(store, tmp_path):
    app, links = app_with(store, tmp_path, ["silent", "success"])
    async with app.run_test(size=(80, 24)) as pilot:
        await to_trial(pilot, app)
        def faults() -> list[FaultModal]:
            return [s for s in app.screen_stack if isinstance(s, FaultModal)]

        await wait_for(pilot, lambda: [f.kind for f in faults()] == ["link_lost", "stop_failed"], 20,
                       "the link-loss dialog, and the unconfirmed stop over it")
        lost = faults()[0]
        assert lost.stop_sent
        text = str(lost.query_one("#fault-stop").render())
        assert "STOP NOT CONFIRMED" in text and "emergency stop" in text and "confirmed the stop" not in text
        failed = app.screen
        assert failed.kind == "stop_failed" and "NOT CONFIRMED" in failed.message
        await pilot.press("enter")  # read the stop failure; the retries go on
        await wait_for(pilot, lambda: app.screen is lost, 10, "back to the link-loss dialog")
        await pilot.press("enter")
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), 20, "the reset dialog")
        reset = app.screen
        assert reset.moving == "walking", "the robot's last word was `walking`"
        assert "waiting for the robot to stop" in str(reset.query_one("#reset-wait").render())
        await pilot.press("enter")
        assert app.screen is reset, "a reset cannot be confirmed while the robot has not stopped"
        link = links[0]
        link.silent = False  # the robot answers again: the retried stop is confirmed, it reports rest
        link._status("done")
        await wait_for(pilot, lambda: reset.moving is None, 10, "the robot at rest")
        await pilot.press("enter")
        await wait_for(pilot, lambda: isinstance(app.screen, TrialScreen) and app.screen.phase == "ready", 20,
                       "the next trial ready")
        assert not [s for s in app.screen_stack if isinstance(s, FaultModal)]
        await pilot.press("1", "2", "3", "enter")
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), 20, "the next trial's outcome")
        assert not [s for s in app.screen_stack if isinstance(s, FaultModal)], "no fault of the trial before"
        session_id = app.session.session_id
    kinds = [e.kind for e in store.events(session_id)]
    assert "stop_unconfirmed" in kinds and "stop_confirmed" in kinds


async def test_the_e_key_records_that_the_robot_was_stopped_by_its_emergency_stop(store, tmp_path):
    app, links = app_with(store, tmp_path, ["silent"])
    async with app.run_test(size=(80, 24)) as pilot:
        await to_trial(pilot, app)
        await wait_for(pilot, lambda: isinstance(app.screen, FaultModal) and app.screen.kind == "stop_failed", 20,
                       "the unconfirmed stop")
        await pilot.press("e")
        await wait_for(pilot, lambda: not app.session.runner.stop_unconfirmed, 10, "the retries ended")
        while isinstance(app.screen, FaultModal):
            modal = app.screen
            await pilot.press("enter")
            await wait_for(pilot, lambda modal=modal: app.screen is not modal, 10, "the dialog read")
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), 20, "the reset dialog")
        assert app.screen.moving is None, "after the e-stop the robot's stale `walking` no longer holds the reset"
        session_id = app.session.session_id
    assert "stop_acknowledged" in [e.kind for e in store.events(session_id)]
