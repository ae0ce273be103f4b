"""Resume and pre-flight say why: a refused enter names what failed, a resumed trial that waits for its lift
reset is gone on to without an override, and `<data dir>/logs/run.log` holds the session's log, the override
included.

The robot is the in-process stand-in of `tests/fake_link.py` (silent until the test lets it answer); the
runner, the adapter, the store, the log file and the app are the real ones.
"""

from __future__ import annotations

import logging
from pathlib import Path

import pytest
from test_session import short_config
from test_tui_faults import to_trial
from tui_helpers import app_on_fake_robot, said_by, screen_text, wait_for

from conductor.tui.app import open_run_log
from conductor.tui.screens.modals import OutcomeModal, ResetModal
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


@pytest.fixture
def run_log(data_dir):
    """The UI's log file, as `i3sa run` opens it; closed afterwards."""
    handler = open_run_log()
    yield data_dir / "logs" / "run.log"
    logging.getLogger().removeHandler(handler)
    handler.close()
    logging.getLogger("i3sa").setLevel(logging.NOTSET)


def app_with(store: Store, tmp_path: Path, plan: list[str], *, silent: bool = False, resume: str | None = None):
    def make_link(config) -> FakeLink:
        link = FakeLink(config, plan)
        link.silent = silent
        return link

    return app_on_fake_robot(store, short_config(tmp_path), make_link, resume=resume)


async def test_an_override_and_the_trial_after_it_are_in_run_log(store, tmp_path, run_log):
    app, links = app_with(store, tmp_path, ["success"], silent=True)
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        said = said_by(app)
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="the start screen")
        await pilot.press("ctrl+n")
        await wait_for(pilot, lambda: isinstance(app.screen, PreflightScreen) and app.screen.view.checked, 20,
                       "the first full check")
        await pilot.press("enter")
        refusal = next(m for m in said if m.startswith("pre-flight not passed:"))
        assert "/joint_states is silent" in refusal and "is not available" in refusal, refusal
        await pilot.press("o")
        await wait_for(pilot, lambda: isinstance(app.screen, TrialScreen), 20, "the trial screen")
        links[0].silent = False  # the robot answers now
        await pilot.press("1", "2", "3", "enter")
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal) and app.screen.prefilled, 20, "outcome")
        await pilot.press("s", "enter")
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), 20, "the reset dialog")
        await pilot.press("enter")
        await wait_for(pilot, lambda: app.screen is app.trial_screen and app.trial_screen.phase == "ready", 20,
                       "the next trial ready")
        session_id = app.session.session_id
    text = run_log.read_text()
    assert f"session {session_id} opened" in text
    override = next(line for line in text.splitlines() if "pre-flight overridden" in line)
    assert "WARNING" in override and "/joint_states is silent" in override, override
    for said_there in ("trial 1 (20 %, attempt 1) started", "trial 1 (20 %, attempt 1) recorded as success",
                       "lift reset confirmed", "trial 2 (20 %, attempt 2) ready"):
        assert said_there in text, (said_there, text)


async def test_a_resumed_trial_waiting_for_its_reset_is_gone_on_to_without_an_override(store, tmp_path):
    first, _links = app_with(store, tmp_path, ["success"])
    async with first.run_test(size=(80, 24)) as pilot:
        await to_trial(pilot, first)
        await wait_for(pilot, lambda: isinstance(first.screen, OutcomeModal) and first.screen.prefilled, 20,
                       "the outcome dialog")
        await pilot.press("s", "enter")
        await wait_for(pilot, lambda: isinstance(first.screen, ResetModal), 20, "the reset dialog")
        session_id = first.session.session_id
        await pilot.press("ctrl+q")  # quit before the lift reset
        await wait_for(pilot, lambda: not first.is_running, 30, "the app to quit")
    again, _links = app_with(store, tmp_path, ["success"], resume=session_id)
    async with again.run_test(size=(80, 24)) as pilot:
        await wait_for(pilot, lambda: isinstance(again.screen, PreflightScreen) and again.screen.view.checked, 20,
                       "the resumed session's pre-flight")
        view = again.screen.view
        assert not view.ready and view.can_go_on, view.report.problems
        assert view.unfinished == "trial 1 awaits its lift reset"
        text = screen_text(again)
        assert "trial 1 awaits its lift" in text and "enter: go on to it" in text, text
        await pilot.press("enter")
        await wait_for(pilot, lambda: isinstance(again.screen, ResetModal), 20, "the resumed trial's reset")
        await pilot.press("enter")
        await wait_for(pilot, lambda: again.screen is again.trial_screen and again.trial_screen.phase == "ready", 20,
                       "the next trial ready")
    assert "preflight_override" not in [e.kind for e in store.events(session_id)]
