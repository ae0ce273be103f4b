"""Helpers shared by the TUI tests: waiting on conditions (never on pause counts) and stored sessions."""

from __future__ import annotations

import asyncio
import sys
import time
from collections.abc import Callable, Sequence

from conductor.results.rows import TrialRow
from conductor.run.protocol import Level, schedule_for
from db.store import Store
from robot_config import load_robot_config


async def wait_for(pilot, condition: Callable[[], bool], timeout: float = 20.0, what: str = "") -> None:
    """Let the app run until `condition()` holds; fail with `what` after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            app = pilot.app
            notes = [n.message for n in app._notifications]
            notes += [f"{s.kind}: {s.message}" for s in app.screen_stack if hasattr(s, "kind")]
            raise AssertionError(f"timed out after {timeout} s waiting for {what or condition}; "
                                 f"screens {[type(s).__name__ for s in app.screen_stack]}, notifications {notes}")
        await pilot.pause(0.02)
        await asyncio.sleep(0)


def stored_session(store: Store, robot: str, outcomes: Sequence[str | None], *, operator: str = "ana",
                   state: str = "active") -> str:
    """A session of `robot` with one trial per outcome, at the levels the protocol rules put them."""
    from conductor.run.protocol import Outcome, record, rules_from_config, start

    loaded = load_robot_config(robot)
    cfg = loaded.config
    levels = schedule_for(cfg)
    row = store.robot_for_config(cfg.name, loaded.text, str(loaded.path), cfg.leg_length, cfg.mass)
    session = store.create_session(row.id, operator, controller_name="walk_steps", controller_version="1.2")
    proto = start(rules_from_config(cfg), len(levels))
    for outcome in outcomes:
        level = levels[proto.level_index]
        trial = store.create_trial(session.id, level_index=level.index, ratio=level.ratio,
                                   step_length=level.step_length, step_count=level.step_count,
                                   step_time=level.step_time, attempt=proto.attempt,
                                   trial_number=proto.trial_number)
        store.add_event(session.id, "trial_started", {"level": level.index}, trial_id=trial.id)
        if outcome is not None:
            store.update_trial(trial.id, state="reset", outcome=outcome, detected_outcome=outcome,
                               notes=f"note {trial.id}")
            store.add_event(session.id, "outcome", {"outcome": outcome}, trial_id=trial.id)
            proto = record(proto, Outcome(outcome))
    if state != "active":
        store.update_session(session.id, state=state)
    return session.id


SIZES = ((80, 24), (100, 30))
"""The terminal sizes every screen must be readable at."""


def screen_text(app) -> str:
    """What the terminal shows now, as plain text lines (toasts and modals included)."""
    return "\n".join(strip.text for strip in app.screen._compositor.render_strips())


class FakeAnalysis:
    """Stands in for the `i3sa analyze` process: on its first poll it stores an analysis run (Table II per
    trial and per level, in SI) and exits 0. `values[ratio]` are the level figures; a trial's are 10 % higher."""

    def __init__(self, store: Store, session_id: str, values: dict[float, dict[str, float]]) -> None:
        self.store, self.session_id, self.values = store, session_id, values
        self.started = 0
        self.returncode: int | None = None

    def __call__(self, session_id: str) -> "FakeAnalysis":
        assert session_id == self.session_id
        self.started += 1
        self.returncode = None
        return self

    def poll(self) -> int | None:
        """Store the results and exit."""
        if self.returncode is None:
            from conductor.results.result_keys import RUN_OK

            run = self.store.create_analysis_run(self.session_id, "0.1.0")
            rows = []
            for trial in self.store.trials(self.session_id):
                figures = self.values.get(round(trial.ratio, 6), {})
                rows += [{"scope": "trial", "trial_id": trial.id, "ratio": trial.ratio, "key": k, "value": v * 1.1}
                         for k, v in figures.items()]
            for ratio, figures in self.values.items():
                rows += [{"scope": "level", "ratio": ratio, "key": k, "value": v} for k, v in figures.items()]
            self.store.add_results(run.id, rows)
            self.store.finish_analysis_run(run.id, RUN_OK)
            self.returncode = 0
        return self.returncode

    def terminate(self) -> None:
        """Nothing runs."""


def trial_at(number: int, level: Level, outcome: str | None, *, attempt: int = 1,
             trial_number: int | None = None) -> TrialRow:
    """Trial `number` at schedule `level`, stored and reset, as the progress tables list it."""
    return TrialRow(id=number, session_id="20261213-101500-ab12", robot="sim-reemc", level_index=level.index,
                    ratio=level.ratio, step_length=level.step_length, step_count=level.step_count,
                    step_time=level.step_time, attempt=attempt, trial_number=trial_number or number, state="reset",
                    outcome=outcome, detected_outcome=outcome, invalid_reason="", notes="", bag_path="",
                    started_at=None, ended_at=None)


def said_by(app) -> list[str]:
    """Every notification the app is asked to show from now on (toasted or held behind a dialog), in order; one
    held behind a dialog and shown again when it closes is said once."""
    said: list[str] = []
    notify = app.notify

    def noting(message: str, **kwargs) -> None:
        if sys._getframe(1).f_code.co_name != "_screen_changed":  # the held notices, shown again
            said.append(message)
        notify(message, **kwargs)

    app.notify = noting
    return said


def app_on_fake_robot(store: Store, loaded, make_link: Callable, *, resume: str | None = None):
    """An app whose sessions run the real runner and adapter over a stand-in link `make_link(config)` (the
    links made, one per session, are the second value)."""
    from conductor.run.session import SessionRunner
    from conductor.tui.app import I3saApp
    from conductor.tui.services.session_adapter import SessionAdapter

    links: list = []

    def factory(request, store_, post):
        link = make_link(loaded.config)
        links.append(link)
        runner = SessionRunner(loaded, request.operator, session_id=request.resume_id, store=store_, link=link)
        adapter = SessionAdapter(runner, store_, post)
        runner.open()
        return adapter

    return I3saApp(store=store, session_factory=factory, robot=None, operator="tester", resume=resume), links
