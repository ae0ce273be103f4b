"""The help screen (`?`): every key of the app and what it does."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.progress_table import LEGEND

HELP_TEXT = """\
[b]Everywhere[/b]
  ctrl+s      STOP: the robot's stop command, now; during a trial it
              also ends the recording and asks for the outcome
  ? or f1     this help        ctrl+q  quit (stops a trial first)
[b]Start[/b]       ctrl+n new session  ctrl+r resume  f2 results browser
            tab: robot list -> fields -> unfinished sessions
[b]Pre-flight[/b]  enter start (all required topics ok)  o override (logged)
            r re-check  escape back to the start
[b]Trial[/b]       1 2 3 tick the checklist  enter start the trial  n note
            marks: {legend}
[b]Outcome[/b]     s success  f fall  i invalid (reason)  a aborted
            enter confirm (the monitor's detection is preselected)
[b]Reset[/b]       enter once the lift has the robot back at the start line
[b]Summary[/b]     a analyse  f2 results browser  ctrl+n new session
[b]Results[/b]     enter open session / trial  escape back up  f5 reload
"""


class HelpScreen(ModalScreen[None]):
    """Key reference; escape or ? closes it."""

    BINDINGS = [Binding("escape,question_mark,f1", "close", "Close")]

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="help-dialog", classes="dialog"):
            yield Static(HELP_TEXT.format(legend=LEGEND.replace("\n", "\n                   ")))
        yield KeyBar()

    def action_close(self) -> None:
        self.dismiss(None)
