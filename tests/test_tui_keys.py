"""No key is lost: keys pressed while a dialog closes and the runner is still busy with what it asked for go to
the screen that now shows, or are refused there with a reason.

The robot is the in-process stand-in of `tests/fake_link.py` whose lift reset (or outcome record) the test holds
until it has pressed its keys; the runner, the adapter, the store and the app are the real ones.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from test_session import short_config
from test_tui_faults import to_trial
from tui_helpers import app_on_fake_robot, said_by, screen_text, wait_for

from conductor.tui.app import I3saApp
from conductor.tui.screens.modals import OutcomeModal, ResetModal
from conductor.tui.screens.trial import TrialScreen
from conductor.tui.widgets.checklist import Checklist
from db.store import Store
from tests.fake_link import FakeLink


class HeldLink(FakeLink):
    """A fake robot whose lift reset, and the publishing of the trial's outcome event, wait for `release`."""

    def __init__(self, config, plan: list[str]) -> None:
        super().__init__(config, plan)
        self.hold_reset = threading.Event()
        self.hold_outcome = threading.Event()
        self.release = threading.Event()
        self.held = threading.Event()

    def call_trigger(self, service: str, timeout: float):
        if service.endswith("/reset") and self.hold_reset.is_set():
            self._hold()
        return super().call_trigger(service, timeout)

    def publish_event(self, text: str) -> None:
        if '"kind": "outcome"' in text and self.hold_outcome.is_set():
            self._hold()
        super().publish_event(text)

    def _hold(self) -> None:
        self.held.set()
        self.release.wait(60)


@pytest.fixture
def store(data_dir):
    s = Store.open()
    yield s
    s.close()


def held_app(store: Store, tmp_path: Path, plan: list[str]) -> tuple[I3saApp, list[HeldLink]]:
    return app_on_fake_robot(store, short_config(tmp_path), lambda config: HeldLink(config, plan))


async def outcome_entered(pilot, app: I3saApp) -> None:
    await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal) and app.screen.prefilled, 20,
                   "the outcome dialog")
    await pilot.press("s", "enter")


async def test_keys_typed_as_the_reset_dialog_closes_tick_the_checklist_and_the_early_enter_is_refused(
        store, tmp_path):
    app, links = held_app(store, tmp_path, ["success", "success"])
    async with app.run_test(size=(80, 24)) as pilot:
        said = said_by(app)
        await to_trial(pilot, app)
        link = links[0]
        link.hold_reset.set()
        await outcome_entered(pilot, app)
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), 20, "the reset dialog")
        screen = app.trial_screen
        await pilot.press("enter", "1", "2", "3", "enter")  # the reset dialog closes; its reset is still held
        await wait_for(pilot, link.held.is_set, 10, "the robot's reset under way")
        assert app.screen is screen and screen.phase == "resetting"
        checklist = screen.query_one("#checklist", Checklist)
        await wait_for(pilot, lambda: checklist.complete, 10, "the three ticks typed during the reset")
        refused = [m for m in said if m.startswith("trial not started:")]
        assert refused and "lift reset is still being confirmed" in refused[0], said
        assert "Lift reset…" in screen_text(app), "the trial panel says what it waits for"
        link.release.set()
        await wait_for(pilot, lambda: screen.phase == "ready", 20, "the next trial ready")
        assert checklist.complete, "the ticks typed during the reset are kept for the trial they were typed for"
        await pilot.press("enter")
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), 20, "the second trial, started")
        session_id = app.session.session_id
    assert [t.state for t in store.trials(session_id)][:2] == ["reset", "ended"]


async def test_a_tick_while_the_outcome_is_recorded_is_refused_with_its_reason(store, tmp_path):
    app, links = held_app(store, tmp_path, ["success"])
    async with app.run_test(size=(80, 24)) as pilot:
        said = said_by(app)
        await to_trial(pilot, app)
        link = links[0]
        link.hold_outcome.set()
        await outcome_entered(pilot, app)
        await wait_for(pilot, link.held.is_set, 10, "the outcome being recorded")
        screen = app.trial_screen
        await wait_for(pilot, lambda: app.screen is screen and screen.phase == "saving", 10, "the trial screen")
        await pilot.press("1")
        await wait_for(pilot, lambda: any(m.startswith("checklist not ticked:") for m in said), 10, "the refusal")
        assert "the outcome is being recorded" in next(m for m in said if m.startswith("checklist not ticked:"))
        assert not screen.query_one("#checklist", Checklist).complete
        link.release.set()
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), 20, "the reset dialog")
    assert isinstance(screen, TrialScreen)
