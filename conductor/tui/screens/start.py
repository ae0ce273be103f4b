"""The start screen: pick a robot config and enter operator, controller and notes, or resume a session."""

from __future__ import annotations

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import DataTable, Header, Input, Label, OptionList, Static
from textual.widgets.option_list import Option

from conductor.tui.screens.requests import BeginSession, OpenResults
from conductor.tui.services.literal import cell, literal
from conductor.tui.services.records import Resumable, RobotChoice, resumable_sessions, robot_choices
from conductor.tui.services.session_request import SessionRequest
from conductor.tui.widgets.key_bar import KeyBar
from conductor.tui.widgets.plain_input import PlainInput
from db.store import Store


class StartScreen(Screen):
    """Session set-up; ctrl+n starts a new session, ctrl+r resumes the highlighted unfinished one."""

    BINDINGS = [
        Binding("ctrl+n", "new_session", "New session"),
        Binding("ctrl+r", "resume", "Resume"),
        Binding("f2", "results", "Results"),
    ]

    def __init__(self, *, store: Store, robot: str | None = None, operator: str = "") -> None:
        super().__init__()
        self.store = store
        self.preselect = robot
        self.operator = operator
        self.choices: list[RobotChoice] = []
        self.resumable: list[Resumable] = []

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="start-top"):
            with Vertical(id="robot-box", classes="box"):
                yield OptionList(id="robots")
            with Vertical(id="form-box", classes="box"):
                yield Label("Operator")
                yield PlainInput(value=self.operator, placeholder="who runs the session", id="operator")
                yield Label("Controller and version")
                with Horizontal(classes="pair"):
                    yield PlainInput(placeholder="controller name", id="controller-name")
                    yield PlainInput(placeholder="version", id="controller-version")
                yield Label("Notes")
                yield PlainInput(placeholder="optional", id="notes")
        yield Static(id="robot-description")
        with Vertical(id="resume-box", classes="box"):
            yield DataTable(id="resumable", cursor_type="row")
        yield KeyBar()

    def on_mount(self) -> None:
        self.query_one("#robot-box").border_title = "Robot"
        self.query_one("#form-box").border_title = "Session"
        self.query_one("#resume-box").border_title = "Unfinished sessions (ctrl+r resumes)"
        table = self.query_one("#resumable", DataTable)
        table.add_columns("session", "robot", "operator", "level", "attempt", "trials")
        self.load_choices()
        self.load_resumable()

    def load_choices(self) -> None:
        """Fill the robot list from the config directories."""
        self.choices = robot_choices(self.preselect)
        robots = self.query_one("#robots", OptionList)
        robots.clear_options()
        for c in self.choices:
            tag = "invalid" if c.error else ("sim" if c.simulated else "robot")
            robots.add_option(Option(literal(f"{c.name:<14} {tag}"), id=c.name, disabled=bool(c.error)))
        names = [c.name for c in self.choices]
        by_path = {str(c.path): c.name for c in self.choices}
        wanted = by_path.get(str(self.preselect), self.preselect)
        if wanted not in names:
            wanted = next((c.name for c in self.choices if not c.error), None)
        if wanted is not None:
            robots.highlighted = names.index(wanted)
        robots.focus()

    @work(thread=True, exclusive=True, group="start-resumable")
    def load_resumable(self) -> None:
        """Read the unfinished sessions from the store off the UI thread."""
        rows = resumable_sessions(self.store)
        self.app.call_from_thread(self._show_resumable, rows)

    def _show_resumable(self, rows: list[Resumable]) -> None:
        self.resumable = rows
        table = self.query_one("#resumable", DataTable)
        table.clear()
        for r in rows:
            level = f"{r.level_percent} %" if r.level_percent is not None else "?"
            s = r.session
            table.add_row(cell(s.id), cell(s.robot), cell(s.operator), level, str(r.attempt), str(s.trials), key=s.id)
        if not rows:
            self.query_one("#resume-box").border_subtitle = "none"

    @on(OptionList.OptionHighlighted, "#robots")
    def _describe(self, event: OptionList.OptionHighlighted) -> None:
        choice = next((c for c in self.choices if c.name == event.option_id), None)
        if choice is not None:
            self.query_one("#robot-description", Static).update(literal(choice.error or choice.description))

    @on(OptionList.OptionSelected, "#robots")
    def _robot_chosen(self, _event: OptionList.OptionSelected) -> None:
        self.query_one("#operator", Input).focus()

    @on(Input.Submitted)
    def _submitted(self, event: Input.Submitted) -> None:
        if event.input.id == "notes":
            self.action_new_session()
        else:
            self.focus_next()

    @on(DataTable.RowSelected, "#resumable")
    def _resume_selected(self, _event: DataTable.RowSelected) -> None:
        self.action_resume()

    def selected_robot(self) -> RobotChoice | None:
        """The highlighted robot config, None when the list is empty."""
        robots = self.query_one("#robots", OptionList)
        index = robots.highlighted
        if index is None or index >= len(self.choices):
            return None
        return self.choices[index]

    def request(self) -> SessionRequest:
        """The new-session request the form describes."""
        choice = self.selected_robot()
        value = lambda wid: self.query_one(wid, Input).value.strip()  # noqa: E731
        return SessionRequest(
            robot_path=choice.path if choice and not choice.error else None, operator=value("#operator"),
            controller_name=value("#controller-name"), controller_version=value("#controller-version"),
            notes=value("#notes"),
        )

    def action_new_session(self) -> None:
        request = self.request()
        problem = request.problem()
        if problem:
            self.notify(problem, severity="warning")
            if request.robot_path is not None:
                self.query_one("#operator", Input).focus()
            return
        self.post_message(BeginSession(request))

    def action_resume(self) -> None:
        table = self.query_one("#resumable", DataTable)
        if not self.resumable or table.cursor_row is None:
            self.notify("no unfinished session to resume", severity="warning")
            return
        session = self.resumable[table.cursor_row].session
        self.post_message(BeginSession(SessionRequest(robot_path=None, operator=session.operator,
                                                     resume_id=session.id)))

    def action_results(self) -> None:
        self.post_message(OpenResults())
