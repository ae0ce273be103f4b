"""How a session's rows begin: a new session for a robot config, or a stored one resumed (its robot checked, its
config compared, trials cut by a crash marked `interrupted`, the protocol replayed from the stored outcomes)."""

from __future__ import annotations

from conductor.run import protocol
from conductor.run.config_change import check_resume_config
from conductor.run.journal import Journal
from conductor.run.protocol import Outcome
from conductor.run.trial_machine import RunnerError
from db.models import Trial, utcnow
from db.store import Store
from i3sa_records.event_kinds import EventKind
from i3sa_records.states import TrialState
from robot_config.loader import LoadedConfig


def create_session(store: Store, journal: Journal, loaded: LoadedConfig, operator: str, rules) -> str:
    """A new session row for the robot config (its robot row created on first use); its id."""
    config = loaded.config
    robot = store.robot_for_config(config.name, loaded.text, str(loaded.path), config.leg_length, config.mass)
    session = journal.open_session(robot.id, operator, controller_name=config.controller.kind,
                                   protocol=rules.model_dump())
    journal.keep(EventKind.SESSION_OPENED, {"operator": operator})
    return session.id


def resume_session(store: Store, journal: Journal, loaded: LoadedConfig, session_id: str, operator: str, rules,
                   level_count: int, *, accept_config_change: bool) -> tuple[protocol.State, Trial | None]:
    """(the protocol's state replayed from the stored outcomes, the last stored trial) of a session resumed."""
    config = loaded.config
    session = store.get_session(session_id)
    if session is None:
        raise RunnerError(f"no session {session_id} in the database")
    if session.robot.name != config.name:
        raise RunnerError(f"session {session_id} ran robot {session.robot.name!r}, not {config.name!r}")
    check_resume_config(store, session_id, loaded, accept=accept_config_change)
    for trial in store.trials(session_id):
        if trial.state == TrialState.RECORDING and trial.outcome is None:
            journal.trial(trial.id, TrialState.OUTCOME, outcome=Outcome.INTERRUPTED.value,
                          detected_outcome=Outcome.INTERRUPTED.value, ended_at=utcnow())
    trials = store.trials(session_id)
    state = protocol.replay(rules, level_count, [Outcome(t.outcome) for t in trials if t.outcome])
    journal.keep(EventKind.SESSION_RESUMED, {"operator": operator, "trials": len(trials)})
    return state, trials[-1] if trials else None
