"""What a plausibility check found: a `Finding`, a refusal or a named warning, with where, when and the numbers.

Every check of `analysis.plausibility` returns findings instead of raising, so that the pipeline decides what
to do with them in one place: the refusals of a recording become one `RecordingRefused` line, the warnings go
into `TrialResult.warnings` as `check-name: message` (printed by `i3sa analyze`, silenced by `-q`, stored with
the result).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum


class Severity(str, Enum):
    """A finding refuses the recording (its numbers would be wrong) or warns (doubtful, still analysed)."""

    REFUSE = "refuse"
    WARN = "warn"


@dataclass(frozen=True)
class Finding:
    """One check's verdict: its name (`check`), severity, the stream/joint/foot it is about (`where`), the number
    measured and the bound it broke, the stretch of the recording in seconds (None: all of it), and one line
    `message` naming all of these for the user."""

    check: str
    severity: Severity
    where: str
    measured: float
    bound: float
    message: str
    span: tuple[float, float] | None = None

    @property
    def refuses(self) -> bool:
        """Whether the recording is refused for it."""
        return self.severity is Severity.REFUSE

    def text(self) -> str:
        """The finding as the user reads it: `check: message`."""
        return f"{self.check}: {self.message}"


def refusal_reason(source: str, findings: Iterable[Finding]) -> str | None:
    """One line naming `source` and every refusing finding, or None when none refuses."""
    texts = [f.text() for f in findings if f.refuses]
    return f"{source}: {'; '.join(texts)}" if texts else None


def warning_texts(findings: Iterable[Finding]) -> tuple[str, ...]:
    """The warnings' texts, in order."""
    return tuple(f.text() for f in findings if not f.refuses)
