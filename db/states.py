"""The states a stored trial and session can be in (no SQLAlchemy here: the command line offers them as choices);
the words themselves are `i3sa_records.states`."""

from i3sa_records.states import SessionState, TrialState

TRIAL_STATES = tuple(s.value for s in TrialState)
SESSION_STATES = tuple(s.value for s in SessionState)
