"""`EventKind`: every kind of event the conductor records (the `kind` of an `events` row and of an `/i3sa/events`
message), as the strings stored since the first release."""

from __future__ import annotations

from i3sa_records.words import Word


class EventKind(Word):
    """What happened, as stored."""

    SESSION_OPENED = "session_opened"
    SESSION_RESUMED = "session_resumed"
    CONFIG_CHANGED = "config_changed"
    PREFLIGHT_OVERRIDE = "preflight_override"
    TRIAL_STARTED = "trial_started"
    COMMAND_SENT = "command_sent"
    RECORDING_STARTED = "recording_started"  # the bag's first annotation: its custom data, for a recovery
    RECORDING_SUMMARY = "recording_summary"  # the bag's last annotation: its per-topic message account
    RECORDING_CLOSED = "recording_closed"
    RECORDING_FAILED = "recording_failed"  # the recorder stopped on a write error or a lost bag directory
    TRIAL_ENDED = "trial_ended"
    OUTCOME = "outcome"
    NOTE = "note"
    PROTOCOL_CONCLUDED = "protocol_concluded"
    RESET_NOT_NEEDED = "reset_not_needed"
    RESET_FAILED = "reset_failed"
    RESET_CONFIRMED = "reset_confirmed"
    STOP_CONFIRMED = "stop_confirmed"
    STOP_UNCONFIRMED = "stop_unconfirmed"
    STOP_ACKNOWLEDGED = "stop_acknowledged"
    STOP_FAILED = "stop_failed"  # a stop that started a walk (conductor.run.stop_check)
    CONDUCTOR_LAG = "conductor_lag"  # a gap of this machine's intake (conductor.run.liveness)
    CONDUCTOR_STALL = "conductor_stall"  # the conductor process itself was held up (conductor.run.liveness)
    ROBOT_GAP = "robot_gap"  # a gap the robot's own stamps show
    LINK_LOSS_CAUSE = "link_loss_cause"
    COMPLETED_DETECTED = "completed_detected"
    FALL_DETECTED = "fall_detected"
    LINK_LOST_DETECTED = "link_lost_detected"
    PLAN_FAILED_DETECTED = "plan_failed_detected"
    BAG_RECOVERED = "bag_recovered"

    @classmethod
    def detected(cls, finding: str) -> EventKind:
        """The event of a terminal monitor finding (`fall` -> `fall_detected`)."""
        return cls(f"{finding}_detected")
