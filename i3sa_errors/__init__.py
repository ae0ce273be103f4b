"""`I3saError`: the one base of the errors whose message is meant for the user.

It sits below every package (it imports nothing of i3sa), so the analysis, the database, the robot config and the
conductor can all derive from it. `i3sa` (conductor/cli.py) maps any of them that reaches it to exit status 2 with
`i3sa COMMAND: MESSAGE` on stderr; the subclasses keep their other bases (`ValueError`, `RuntimeError`, `OSError`)
so existing `except` clauses still catch them.
"""


class I3saError(Exception):
    """An error the user can act on; `str()` is the message shown, exit status 2."""
