"""The runner's trial state machine, pure: the phases a session's current trial goes through, the moves between
them, and what each command may do in each phase. No ROS, no database: `SessionRunner` asks it before acting.

    READY -> RECORDING -> ENDED -> AWAITING_RESET -> READY ...   (ENDED -> READY when the robot never moved,
                                                                  ENDED -> CONCLUDED when the protocol ends)
    any phase -> HALTED (a database write failed); any phase -> CLOSED
"""

from __future__ import annotations

from enum import Enum

from i3sa_errors import I3saError


class Phase(str, Enum):
    """Where the runner is in the trial lifecycle."""

    READY = "ready"
    RECORDING = "recording"
    ENDED = "ended"
    AWAITING_RESET = "awaiting_reset"
    CONCLUDED = "concluded"
    HALTED = "halted"  # a database write failed: nothing more can be recorded until the session is resumed
    CLOSED = "closed"


class RunnerError(RuntimeError, I3saError):
    """A runner call that does not fit the current phase, or a trial that cannot start."""


class Step(str, Enum):
    """A command of the runner that only some phases allow, in the words of its refusal (`cannot start a trial`)."""

    START_TRIAL = "start a trial"
    END_TRIAL = "end the trial"
    ENTER_OUTCOME = "enter an outcome"
    CONFIRM_RESET = "confirm the reset"


ALLOWED: dict[Step, Phase] = {
    Step.START_TRIAL: Phase.READY,
    Step.END_TRIAL: Phase.RECORDING,
    Step.ENTER_OUTCOME: Phase.ENDED,
    Step.CONFIRM_RESET: Phase.AWAITING_RESET,
}
"""The one phase in which each step may run (notes, stops and the pre-flight override run in any phase)."""

MOVES: dict[Phase, frozenset[Phase]] = {
    Phase.READY: frozenset({Phase.READY, Phase.RECORDING}),  # READY -> READY: the next trial set up (a new row)
    Phase.RECORDING: frozenset({Phase.ENDED}),
    Phase.ENDED: frozenset({Phase.AWAITING_RESET, Phase.CONCLUDED, Phase.READY}),
    Phase.AWAITING_RESET: frozenset({Phase.READY}),
    Phase.CONCLUDED: frozenset(),
    Phase.HALTED: frozenset(),
    Phase.CLOSED: frozenset(),
}
"""The moves between phases; besides these, HALTED and CLOSED are reachable from every phase (a database write
can fail, and the runner can be closed, at any time: a late failure on a closing runner still says HALTED)."""


class TrialMachine:
    """The current phase, moved only along `MOVES`; `require` refuses a step its phase does not allow."""

    def __init__(self, phase: Phase = Phase.READY) -> None:
        self.phase = phase

    def place(self, phase: Phase) -> None:
        """Put the machine in `phase` without a move: a resumed session starts where its stored trials left it."""
        self.phase = phase

    def can_move(self, to: Phase) -> bool:
        """Whether `to` is a move from the current phase."""
        if to in (Phase.HALTED, Phase.CLOSED):
            return True
        return to in MOVES[self.phase]

    def move(self, to: Phase) -> None:
        """Move to `to`; a move `MOVES` does not allow is a fault of the runner, raised as `RunnerError`."""
        if not self.can_move(to):
            raise RunnerError(f"the runner cannot go from {self.phase.value} to {to.value}")
        self.phase = to

    def allows(self, step: Step) -> bool:
        """Whether `step` may run in the current phase."""
        return self.phase is ALLOWED[step]

    def require(self, step: Step) -> None:
        """Raise `RunnerError` naming the phase when `step` may not run now."""
        if not self.allows(step):
            raise RunnerError(f"cannot {step.value}: the runner is {self.phase.value}, expected "
                              f"{ALLOWED[step].value}")
