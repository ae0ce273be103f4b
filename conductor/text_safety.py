"""Text from outside (configs, bags, robots, operators, notes) made safe to show on a terminal.

A control character in a string is an instruction to the terminal: `ESC [2J` clears the screen, `ESC ]8;;URL`
plants a link, a carriage return or a right-to-left override rewrites what a line seems to say. `terminal_safe`
writes every such character as a visible escape (`\\x1b`, `\\r`, `\\u202e`), leaving all else as it is.
`safe_output()` applies it to everything a command prints on stdout and stderr (`conductor.cli` runs every
command inside it), so no command can forget; the Textual app, which writes to the terminal itself, shows
outside text as literal `Content`/`Text` (`conductor.tui.services.literal`).
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

UNSAFE = "\x00-\x09\x0b-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069"
"""C0 and C1 controls, DEL, line/paragraph separators and bidirectional overrides ("\\n" handled apart)."""
_UNSAFE = re.compile(f"[{UNSAFE}\n]")
_UNSAFE_KEEP_LINES = re.compile(f"[{UNSAFE}]")
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape(match: re.Match[str]) -> str:
    char = match.group()
    return _NAMED.get(char) or (f"\\x{ord(char):02x}" if ord(char) < 0x100 else f"\\u{ord(char):04x}")


def terminal_safe(text: object, *, newlines: bool = False) -> str:
    """`str(text)` with every control character written as an escape; line breaks kept when `newlines`."""
    return (_UNSAFE_KEEP_LINES if newlines else _UNSAFE).sub(_escape, str(text))


class SafeWriter:
    """A text stream that passes on what is written with its control characters escaped (line breaks kept).

    With `redraw`, a carriage return that opens a write is kept: a progress bar redrawing its line
    (`analysis.progress`) writes one; a message never starts with one (each begins with its own prefix).
    """

    def __init__(self, stream: TextIO, *, redraw: bool = False) -> None:
        self.stream = stream
        self.redraw = redraw

    def write(self, text: str) -> int:
        if self.redraw and text.startswith("\r"):
            self.stream.write("\r" + terminal_safe(text[1:], newlines=True))
        else:
            self.stream.write(terminal_safe(text, newlines=True))
        return len(text)

    def writelines(self, lines) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        self.stream.flush()

    def __getattr__(self, name: str):
        return getattr(self.stream, name)


@contextmanager
def safe_output() -> Iterator[None]:
    """Within the block, what is printed on stdout and stderr has its control characters escaped."""
    stdout, stderr = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = SafeWriter(stdout), SafeWriter(stderr, redraw=True)
    try:
        yield
    finally:
        sys.stdout, sys.stderr = stdout, stderr
