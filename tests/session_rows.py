"""Test helper: stored sessions built through the store from a list of trial outcomes, scored by the protocol rules."""

from __future__ import annotations

import math
from datetime import datetime, timedelta, timezone

from conductor.run.protocol import Outcome, Rules, ratio_of, record, score, start
from db.store import Store

START = datetime(2026, 12, 1, 9, 0, tzinfo=timezone.utc)


def make_robot(store: Store, name: str, leg_length: float, mass: float = 50.0):
    return store.robot_for_config(name, f"name: {name}\nleg_length: {leg_length}\n", f"/cfg/{name}.yaml",
                                  leg_length, mass)


def make_session(store: Store, robot, outcomes: list[str], *, operator: str = "ada", minutes: int = 0,
                 rules: Rules = Rules(), concluded: bool = True, session_id: str | None = None):
    """A session whose trials have `outcomes` in order, levels advancing as the protocol rules say."""
    at = START + timedelta(minutes=minutes)
    session = store.create_session(robot.id, operator, session_id=session_id or f"{at:%Y%m%d-%H%M%S}-{robot.id:04x}",
                                   protocol={"distance": rules.distance})
    store.update_session(session.id, started_at=at)
    state = start(rules, 17)
    for number, text in enumerate(outcomes):
        outcome = Outcome(text)
        ratio = ratio_of(rules, state.level_index)
        step_length = ratio * robot.leg_length
        trial = store.create_trial(
            session.id, level_index=state.level_index, ratio=ratio, step_length=step_length,
            step_count=math.ceil(rules.distance / step_length - 1e-9), step_time=1.0, attempt=state.attempt,
            trial_number=state.trial_number, bag_path=f"/bags/{session.id}/{ratio:.2f}/{state.trial_number}",
        )
        store.update_trial(trial.id, state="reset", outcome=outcome.value, started_at=at + timedelta(seconds=number),
                           ended_at=at + timedelta(seconds=number + 0.5))
        state = record(state, outcome)
    sc = score(state)
    changes = {"highest_ratio": sc.highest_ratio, "ended_ratio": sc.ended_ratio, "ended_attempt": sc.ended_attempt}
    if concluded:
        changes.update(state="concluded", ended_at=at + timedelta(minutes=30))
    store.update_session(session.id, **changes)
    return store.get_session(session.id)
