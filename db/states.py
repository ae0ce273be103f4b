"""The states a stored trial and session can be in (no SQLAlchemy here: the command line offers them as choices)."""

TRIAL_STATES = ("ready", "recording", "ended", "outcome", "reset")
SESSION_STATES = ("active", "concluded")
