"""`I3saError`: the one base of the errors whose message is meant for the user.

It sits below every package (it imports nothing of i3sa), so the analysis, the database, the robot config and the
conductor can all derive from it. `i3sa` (conductor/cli.py) maps any of them that reaches it to exit status 2 with
`i3sa COMMAND: MESSAGE` on stderr; the subclasses keep their other bases (`ValueError`, `RuntimeError`, `OSError`)
so existing `except` clauses still catch them. `user_message(exc)` is an error's one line for the command line;
`describe(exc)` the operator app's words for any failure, which never end empty.

Every subclass crosses a process boundary intact (a worker of the analysis' process pool raises them): pickling
keeps the instance as built — its `args` (the message) and its attributes — without calling `__init__` again,
so a subclass whose constructor takes other arguments than its message (`SourceError(where, problem)`) needs
nothing of its own.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class I3saError(Exception):
    """An error the user can act on; `str()` is the message shown, exit status 2."""

    def __reduce__(self) -> tuple[Callable[..., I3saError], tuple[type[I3saError], tuple[Any, ...], dict[str, Any]]]:
        return _rebuilt, (type(self), self.args, self.__dict__)


def _rebuilt(cls: type[I3saError], args: tuple[Any, ...], state: dict[str, Any]) -> I3saError:
    """An unpickled `I3saError`: the class's instance with the pickled `args` and attributes, `__init__` not run."""
    error = cls.__new__(cls, *args)
    error.args = args
    error.__dict__.update(state)
    return error


def user_message(exc: BaseException) -> str:
    """The one line a user is shown for `exc`: the message of an `I3saError`, `ValueError` (the analysis states
    what is wrong with the data in them) or `OSError`, else the text of an unexpected error (a fault of i3sa, not
    of the input), marked as such; never the Python class name."""
    text = str(exc).strip()
    if isinstance(exc, (I3saError, ValueError, OSError)) and text:
        return text
    return f"internal error: {text}" if text else "internal error (no message; run with -vv for the traceback)"


def describe(exc: BaseException) -> str:
    """A failure in the operator app's words, which never end empty: an `I3saError`'s own message; any other
    exception its type, text and the cause it came from (`TimeoutError`, `RuntimeError (from OSError: [Errno 28]
    No space left on device)`): the operator must see what failed, even where the exception says nothing."""
    text = str(exc).strip()
    if isinstance(exc, I3saError) and text:
        return text
    said = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    cause = exc.__cause__ if exc.__cause__ is not None or exc.__suppress_context__ else exc.__context__
    return f"{said} (from {describe(cause)})" if cause is not None and cause is not exc else said
