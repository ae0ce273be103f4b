"""The trial modals: outcome entry (prefilled with the detection), lift-reset confirmation, faults, notes."""

from __future__ import annotations

from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label, OptionList, Static
from textual.widgets.option_list import Option

from analysis.outcomes import Outcome
from conductor.tui.services.held_notes import HeldNote
from conductor.tui.services.literal import literal
from conductor.tui.services.trial_analysis import TrialFigures
from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.plain_input import PlainInput
from conductor.tui.widgets.trial_figures import figures_table


class Dialog(ModalScreen):
    """A modal dialog that shows its own warnings inside itself and lists the notifications held behind it."""

    def dialog_lines(self) -> ComposeResult:
        """The dialog's message lines (its own warnings; notifications waiting for it to close)."""
        yield Static(id="dialog-says", classes="dialog-says")
        yield Static(id="dialog-held", classes="dialog-held")

    def on_mount(self) -> None:
        for line in self.query(".dialog-says, .dialog-held").results(Static):
            line.display = False

    def notify(self, message: str, *, title: str = "", severity: str = "information", timeout: float | None = None,
               markup: bool = True) -> None:
        """Said inside the dialog, never as a toast over it (as plain text, like every notification)."""
        for line in self.query("#dialog-says").results(Static):
            line.update(literal(message))
            line.set_class(severity == "warning", "-warning")
            line.set_class(severity == "error", "-error")
            line.display = True

    def show_held(self, count: int, latest: HeldNote | None) -> None:
        """Show how many notifications wait for this dialog to close, and the newest one."""
        for line in self.query("#dialog-held").results(Static):
            what = "1 message" if count == 1 else f"{count} messages"
            newest = f"{what} shown when this closes; the newest:\n{latest.line}" if latest is not None else ""
            line.update(literal(newest))
            line.display = count > 0


OUTCOME_CHOICES = ((Outcome.SUCCESS.value, "s  success"), (Outcome.FALL.value, "f  fall"),
                   (Outcome.INVALID.value, "i  invalid (give a reason)"),
                   (Outcome.ABORTED.value, "a  aborted (stopped; repeated, not counted)"))


@dataclass(frozen=True)
class OutcomeQuestion:
    """What the outcome dialog asks about: the monitor's detection and how the trial ended."""

    detected: str | None
    detail: str = ""


@dataclass(frozen=True)
class OutcomeEntry:
    """What the operator entered for a trial."""

    outcome: Outcome
    reason: str
    note: str


class OutcomeModal(Dialog, ModalScreen[OutcomeEntry]):
    """Choose success / fall / invalid (prefilled with the monitor's detection), a reason, an optional note."""

    BINDINGS = [
        Binding("s", "choose('success')", "Success"),
        Binding("f", "choose('fall')", "Fall"),
        Binding("i", "choose('invalid')", "Invalid"),
        Binding("a", "choose('aborted')", "Aborted"),
        Binding("enter", "confirm", "Confirm", priority=False),
    ]

    def __init__(self, *, detected: str | None, detail: str = "", title: str = "Trial ended") -> None:
        super().__init__()
        self.detected = detected if detected in dict(OUTCOME_CHOICES) else None
        self.detail = detail
        self.title_text = title
        self.prefilled = False

    def compose(self) -> ComposeResult:
        with Vertical(id="outcome-dialog", classes="dialog"):
            yield Label(literal(self.title_text), classes="dialog-title")
            detected = f"monitor detected: {self.detected or 'nothing conclusive'}"
            yield Static(literal(f"{detected}{'  (' + self.detail + ')' if self.detail else ''}"), id="detected")
            yield OptionList(*[Option(label, id=key) for key, label in OUTCOME_CHOICES], id="outcome-choice")
            yield PlainInput(placeholder="reason (required for invalid)", id="reason")
            yield PlainInput(placeholder="note (optional)", id="note")
            yield from self.dialog_lines()
        yield KeyBar()

    def on_mount(self) -> None:
        choice = self.query_one("#outcome-choice", OptionList)
        keys = [k for k, _ in OUTCOME_CHOICES]
        choice.highlighted = keys.index(self.detected) if self.detected else None
        choice.focus()
        self.prefilled = True

    @property
    def chosen(self) -> str | None:
        """The highlighted outcome, None when nothing is highlighted."""
        index = self.query_one("#outcome-choice", OptionList).highlighted
        return OUTCOME_CHOICES[index][0] if index is not None else None

    def action_choose(self, outcome: str) -> None:
        self.query_one("#outcome-choice", OptionList).highlighted = [k for k, _ in OUTCOME_CHOICES].index(outcome)
        if outcome == Outcome.INVALID:
            self.query_one("#reason", Input).focus()

    @on(OptionList.OptionSelected, "#outcome-choice")
    def _selected(self, _event: OptionList.OptionSelected) -> None:
        self.action_confirm()

    @on(Input.Submitted)
    def _submitted(self, _event: Input.Submitted) -> None:
        self.action_confirm()

    def action_confirm(self) -> None:
        outcome = self.chosen
        reason = self.query_one("#reason", Input).value.strip()
        if outcome is None:
            self.notify("choose an outcome: s, f, i or a", severity="warning")
            return
        if outcome == Outcome.INVALID and not reason:
            self.notify("an invalid trial needs a reason", severity="warning")
            self.query_one("#reason", Input).focus()
            return
        self.dismiss(OutcomeEntry(Outcome(outcome), reason, self.query_one("#note", Input).value.strip()))


class ResetModal(Dialog, ModalScreen[bool]):
    """The lift reset: the operator confirms the robot is back at the start line before the next trial.

    While the robot still reports that it moves (`moving`: its controller status), the reset cannot be confirmed.
    """

    BINDINGS = [Binding("enter", "confirm", "Reset done")]

    def __init__(self, next_trial: str, moving: str | None = None, figures: TrialFigures | None = None) -> None:
        super().__init__()
        self.next_trial = next_trial
        self.moving = moving
        self.figures = figures
        self.analysis_message = "analysing the trial in the background…"
        self._composed = False

    def compose(self) -> ComposeResult:
        with Vertical(id="reset-dialog", classes="dialog"):
            yield Label("Lift reset", classes="dialog-title")
            yield Static(literal("Return the robot to the start line with the lift, then press enter.\n"
                                 f"Next: {self.next_trial}"))
            yield Static(literal(self._wait_text()), id="reset-wait")
            yield Static("analysing the trial in the background…", id="reset-analysis")
            yield Static(id="reset-figures")
            yield from self.dialog_lines()
        yield KeyBar()

    def _wait_text(self) -> str:
        return f"waiting for the robot to stop (status {self.moving})…" if self.moving else ""

    def on_mount(self) -> None:
        self._composed = True
        self.show_figures(self.figures, self.analysis_message)

    def show_figures(self, figures: TrialFigures | None, message: str = "") -> None:
        """The trial's Table II row beside its level's running mean and the previous level's (or why not)."""
        self.figures = figures
        self.analysis_message = message
        if not self._composed:
            return  # on_mount shows them
        for line in self.query("#reset-analysis").results(Static):
            said = message or "" if figures is None else f"trial analysed (Table II at {figures.percent} %):"
            line.update(literal(said))
        for table in self.query("#reset-figures").results(Static):
            table.update(figures_table(figures) if figures is not None else "")
            table.display = figures is not None

    def set_moving(self, status: str | None) -> None:
        """Show (or clear) that the robot has not come to rest yet."""
        self.moving = status
        for wait in self.query("#reset-wait").results(Static):
            wait.update(literal(self._wait_text()))

    def action_confirm(self) -> None:
        if self.moving:
            self.notify(f"the robot has not stopped yet (status {self.moving}): wait for it", severity="warning")
            return
        self.dismiss(True)


def stop_text(success: bool | None, message: str = "") -> str:
    """The fault dialog's line about the stop command: sent and waiting, confirmed, or plainly not confirmed."""
    if success is None:
        return "Stop command sent; waiting for the robot to confirm it…"
    if success:
        return f"The robot confirmed the stop: {message}"
    return (f"STOP NOT CONFIRMED: {message}. The robot may still be moving: use its own emergency stop."
            " Retrying.")


class FaultModal(Dialog, ModalScreen[bool]):
    """A fault shown at once, with what became of the stop command the runner sent for it (if it sent one).

    Dismissed with True when the operator says the robot was stopped by its own emergency stop (`e`, offered
    while a stop is unconfirmed), else False.
    """

    BINDINGS = [Binding("enter,escape", "close", "Acknowledge"),
                Binding("e", "estopped", "Robot stopped by its e-stop")]

    def __init__(self, kind: str, message: str, *, trial_id: int | None = None, stop_sent: bool = False) -> None:
        super().__init__()
        self.kind = kind
        self.message = message
        self.trial_id = trial_id
        self.stop_sent = stop_sent
        self.stop_confirmed: bool | None = False if kind == "stop_failed" else None

    def compose(self) -> ComposeResult:
        with Vertical(id="fault-dialog", classes="dialog"):
            yield Label(literal(f"FAULT: {self.kind}"), classes="dialog-title")
            yield Static(literal(self.message), id="fault-message")
            yield Static(literal(stop_text(None) if self.stop_sent else ""), id="fault-stop")
            yield from self.dialog_lines()
        yield KeyBar()

    def show_stop(self, success: bool, message: str) -> None:
        """The robot's answer to the stop command (a later confirmation replaces a failure)."""
        if self.stop_confirmed:
            return
        self.stop_confirmed = success
        if self.stop_sent or self.kind == "stop_failed":
            for line in self.query("#fault-stop").results(Static):
                line.update(literal(stop_text(success, message)))
        self.refresh_bindings()

    def check_action(self, action: str, parameters: tuple) -> bool | None:
        if action == "estopped":
            return self.stop_confirmed is False
        return True

    def action_estopped(self) -> None:
        self.dismiss(True)

    def action_close(self) -> None:
        self.dismiss(False)


class NoteModal(Dialog, ModalScreen[str]):
    """A free-text operator note, stored as an event of the session (and of the current trial)."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def compose(self) -> ComposeResult:
        with Vertical(id="note-dialog", classes="dialog"):
            yield Label("Note", classes="dialog-title")
            yield PlainInput(placeholder="type the note, enter to save", id="note-text")
            yield from self.dialog_lines()
        yield KeyBar()

    @on(Input.Submitted)
    def _save(self, event: Input.Submitted) -> None:
        self.dismiss(event.value.strip())

    def action_cancel(self) -> None:
        self.dismiss("")
