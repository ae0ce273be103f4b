"""Resuming a session with an edited robot config: refused with the changed keys listed, or recorded when accepted.

A session's robot row holds the exact config text it was recorded with. At resume the current file is compared
with it (`robot_config.config_diff`): a changed value refuses the resume, naming the keys, unless the operator
accepts the change (`i3sa run --accept-config-change`); then the session points at a robot row with the new
snapshot and a `config_changed` event lists the keys and both config hashes. An edit that leaves the session's
levels short of the ones it already reached is refused either way (its trials would have no level).
"""

from __future__ import annotations

from conductor.run import protocol
from db.store import Store
from i3sa_errors import I3saError
from robot_config.config_diff import changed_keys
from robot_config.loader import LoadedConfig


class ConfigChangeRefused(RuntimeError, I3saError):
    """The config differs from the one the session was recorded with, and the change was not accepted."""


def check_resume_config(store: Store, session_id: str, loaded: LoadedConfig, *, accept: bool) -> list[str]:
    """The keys that changed since the session was recorded ([] when none); raises `ConfigChangeRefused`."""
    session = store.get_session(session_id)
    if session is None:
        return []
    keys = changed_keys(session.robot.config_snapshot, loaded.text)
    if not keys:
        return []
    levels = len(protocol.schedule_for(loaded.config))
    reached = max((t.level_index for t in session.trials), default=-1)
    if reached >= levels:
        raise ConfigChangeRefused(
            f"session {session_id}: the edited config {loaded.path} (changed: {', '.join(keys)}) has {levels} levels, "
            f"but the session already reached level {reached + 1}; resume with the config it was recorded with")
    if not accept:
        raise ConfigChangeRefused(
            f"session {session_id} was recorded with another version of {loaded.path} (changed: {', '.join(keys)}); "
            "resume with the config it was recorded with, or accept the change (i3sa run --accept-config-change), "
            "which records the new config in the session")
    config = loaded.config
    robot = store.robot_for_config(config.name, loaded.text, str(loaded.path), config.leg_length, config.mass)
    store.update_session(session_id, robot_id=robot.id)
    store.add_event(session_id, "config_changed", {"changed": keys, "from_config_hash": session.robot.config_hash,
                                                   "to_config_hash": robot.config_hash, "path": str(loaded.path)})
    return keys
