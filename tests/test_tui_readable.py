"""What the operator reads at 80x24 and 100x30: counts that stay visible, controls that say their state in
text, messages that never cover a decision. Pilot tests that assert on the rendered terminal text."""

from __future__ import annotations

import pytest
from tui_helpers import SIZES, screen_text, trial_at, wait_for

from conductor.results.rows import TrialRow
from conductor.run.protocol import schedule_for
from conductor.tui.app import I3saApp
from conductor.tui.screens.modals import OutcomeModal
from conductor.tui.screens.start import StartScreen
from conductor.tui.screens.trial import TrialScreen
from conductor.tui.services.records import progress_rows
from conductor.tui.widgets.progress_table import fitting_marks
from db.store import Store
from robot_config import load_robot_config

AT_25 = ["success", "invalid", "aborted", "success", "invalid", "aborted", "interrupted", None]
"""Eight trials at 25 %: 2 successes, 5 not counted, 1 still open."""


@pytest.fixture
def store(data_dir):
    s = Store.open()
    yield s
    s.close()


def levels():
    return schedule_for(load_robot_config("sim-reemc").config)


def many_trials() -> list[TrialRow]:
    """Three successes at 20 %, then the eight trials of AT_25 at 25 %."""
    lv, outcomes = levels(), [(0, "success")] * 3 + [(1, o) for o in AT_25]
    return [trial_at(i, lv[index], o) for i, (index, o) in enumerate(outcomes, 1)]


def row_line(text: str, percent: str) -> str:
    """The progress table's line of one level (`  25 21.50 ...`)."""
    return next(line for line in text.splitlines() if line.startswith(f"│  {percent} "))


async def trial_screen(app, pilot) -> TrialScreen:
    await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
    screen = TrialScreen(robot_name="sim-reemc")
    await app.switch_screen(screen)
    screen.show_progress(progress_rows(levels(), many_trials(), upto=1), 1, "Level 25 %\nattempt 2 (trial 9)", 19)
    screen.set_phase("ready")
    await pilot.pause()
    return screen


def test_marks_keep_the_latest_that_fit_after_a_count_of_the_earlier():
    assert fitting_marks(list("✓✓✓"), 13) == (0, list("✓✓✓"))
    assert fitting_marks(list("✓✗✓✓✓✓✓✓"), 13) == (3, list("✓✓✓✓✓"))
    assert fitting_marks(list("✓" * 40), 13) == (35, list("✓" * 5))


@pytest.mark.parametrize("size", SIZES)
async def test_counts_stay_visible_with_eight_trials_at_a_level(store, size):
    app = I3saApp(store=store)
    async with app.run_test(size=size) as pilot:
        await trial_screen(app, pilot)
        text = screen_text(app)
        header = next(line for line in text.splitlines() if " status" in line)
        for column in ("✓", "✗", "⊘", "·", "status", "latest"):
            assert column in header
        line = row_line(text, "25")
        assert line.split()[1:8] == ["25", "21.50", "2", "0", "5", "1", "current"], line
        assert "+3 ✓ ∅ ⊘ ! ·" in line
        assert "✓ success" in text and "∅ invalid" in text and "⊘ aborted" in text and "· open" in text


@pytest.mark.parametrize("size", SIZES)
async def test_checklist_reads_ticked_in_text_and_the_panel_follows_the_phase(store, size):
    app = I3saApp(store=store)
    async with app.run_test(size=size) as pilot:
        screen = await trial_screen(app, pilot)
        assert "─ Next trial " in screen_text(app)
        await pilot.press("2")
        await wait_for(pilot, lambda: "[x] 2 lift slack" in screen_text(app), what="item 2 ticked")
        text = screen_text(app)
        assert "[ ] 1 robot at the start line" in text and "[ ] 3 area clear" in text
        for phase, title in (("recording", "Running"), ("ended", "Ended"), ("ready", "Next trial")):
            screen.set_phase(phase)
            await wait_for(pilot, lambda title=title: f"─ {title} " in screen_text(app), what=f"title {title}")


@pytest.mark.parametrize("size", SIZES)
async def test_outcome_dialog_footer_names_every_outcome_key(store, size):
    app = I3saApp(store=store)
    async with app.run_test(size=size) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        app.push_screen(OutcomeModal(detected="success"))
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), what="outcome dialog")
        await pilot.pause()
        footer = screen_text(app).splitlines()[-1]
        for key in ("s Success", "f Fall", "i Invalid", "a Aborted", "⏎ Confirm", "STOP"):
            assert key in footer, footer


@pytest.mark.parametrize("size", SIZES)
async def test_a_message_that_comes_while_a_dialog_is_up_waits_for_it_to_close(store, size):
    app = I3saApp(store=store)
    async with app.run_test(size=size, notifications=True) as pilot:
        screen = await trial_screen(app, pilot)
        app.notify("before the dialog", timeout=30)
        await wait_for(pilot, lambda: "before the dialog" in screen_text(app), what="the first toast")
        entries = []
        app.push_screen(OutcomeModal(detected="success"), entries.append)
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), what="outcome dialog")
        app.notify("robot confirmed: stopping at +3.42 s", title="STOP", timeout=30)
        await wait_for(pilot, lambda: "shown when this closes" in screen_text(app), what="the held line")
        text = screen_text(app)
        assert "STOP: robot confirmed: stopping at +3.42 s" in text and "2 messages shown when this closes" in text
        assert not list(app._notifications), "no toast while the dialog is up"
        assert "s  success" in text and "a  aborted" in text, "the choices stay readable"
        await pilot.press("enter")
        await wait_for(pilot, lambda: app.screen is screen, what="back on the trial screen")
        await wait_for(pilot, lambda: "stopping at +3.42 s" in screen_text(app), what="the held toast")
        assert entries[0].outcome == "success"


async def test_a_dialogs_own_warning_is_said_inside_it(store):
    app = I3saApp(store=store)
    async with app.run_test(notifications=True) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        app.push_screen(OutcomeModal(detected=None))
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), what="outcome dialog")
        await pilot.press("i", "enter")
        await wait_for(pilot, lambda: "an invalid trial needs a reason" in screen_text(app), what="the warning")
        assert not list(app._notifications)


def test_robot_stamps_read_as_times_from_the_trial_start():
    from conductor.tui.services.robot_text import first_stamp, readable

    zero = first_stamp("walking from stamp 1797397147100640914: 6 steps of 0.215 m at 1.00 s")
    assert zero == 1797397147100640914
    text = readable("stopping at stamp 1797397150520640914: 6 steps in all, then at rest", zero)
    assert text == "stopping at +3.42 s: 6 steps in all, then at rest"
    assert readable("walking from stamp 1797397147100640914: 6 steps", zero) == "walking from +0.00 s: 6 steps"
    assert "1797" not in readable("stopping at stamp 1797397150520640914", None)


class SlowLink:
    """A session whose pre-flight has not finished its first full check until `done` is set."""

    robot_name = "sim-reemc"

    def __init__(self) -> None:
        self.done = False
        self.levels = levels()

    def preflight(self):
        from conductor.run.session_events import PreflightReport
        from conductor.tui.services.views import PreflightView

        report = PreflightReport(False, ("the start service /walking_controller/start is not available",),
                                 controller_detail="missing /walking_controller/start")
        return PreflightView(report, checked=self.done)

    def close(self) -> None:
        """Nothing to close."""


@pytest.mark.parametrize("size", SIZES)
async def test_preflight_says_connecting_and_offers_no_override_until_its_first_full_check(store, size):
    from conductor.tui.screens.preflight import PreflightScreen
    from conductor.tui.services.records import robot_choices  # noqa: F401 - the start screen's list

    link = SlowLink()
    app = I3saApp(store=store, session_factory=lambda request, store, post: link, robot="sim-reemc",
                  operator="ana")
    async with app.run_test(size=size) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await pilot.press("ctrl+n")
        await wait_for(pilot, lambda: isinstance(app.screen, PreflightScreen), what="pre-flight")
        await wait_for(pilot, lambda: "connecting…" in screen_text(app), what="connecting")
        text = screen_text(app)
        assert "NOT READY" not in text and "unreachable" not in text and "override" not in text.lower(), text
        await pilot.press("o")
        assert isinstance(app.screen, PreflightScreen), "no override before the first full check"
        link.done = True
        await wait_for(pilot, lambda: "o: override (logged)" in screen_text(app), what="the finished check")
        text = screen_text(app)
        assert "NOT READY" in text and "unreachable" in text and "o Override" in text.splitlines()[-1]


@pytest.mark.parametrize("size", SIZES)
async def test_preflight_says_cannot_start_for_what_waiting_will_not_fix(store, tmp_path, size):
    """The runner's own check over a stand-in link: a bag of hundreds of terabytes fits no disk; a silent topic
    is waited for. Each reads as such, to its last line, at 80x24."""
    from dataclasses import replace

    from test_preflight import BOTH, LEVEL, WALK, Link, topic

    from conductor.run.preflight import check
    from conductor.tui.screens.preflight import PreflightScreen
    from conductor.tui.services.views import PreflightView

    app = I3saApp(store=store, robot="sim-reemc", operator="ana")
    async with app.run_test(size=size) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        screen = PreflightScreen(robot_name="sim-reemc", levels=levels(), poll=False)
        await app.switch_screen(screen)
        huge = replace(topic(), rate_hz=1e9, message_bytes=10_000)
        screen.show(PreflightView(check(Link([huge], BOTH), WALK, tmp_path, LEVEL, trial_number=1), checked=True))
        await wait_for(pilot, lambda: "cannot start: low disk" in screen_text(app), what="cannot start")
        text = screen_text(app)
        assert "(waiting will not fix it)" in text and "o: override (logged)" in text, text
        assert "waiting for the robot" not in text and "needs " in text, text
        screen.show(PreflightView(check(Link([topic(heard=False)], BOTH), WALK, tmp_path, LEVEL), checked=True))
        await wait_for(pilot, lambda: "waiting for the robot…" in screen_text(app), what="waiting")
        assert "cannot start" not in screen_text(app)
        two = check(Link([topic(publishers=2)], BOTH, ["/i3sa_conductor_2"]), WALK, tmp_path, LEVEL)
        screen.show(PreflightView(two, checked=True))
        await wait_for(pilot, lambda: "REFUSED" in screen_text(app), what="two robots")
        text = screen_text(app)  # the verdict first: each refusal's sentence takes several lines of the box
        assert "cannot start: 2 robots, 2" in text and "o: override (logged)" in text, text


SI = {"min_d_bp": (0.0312, 0.0045), "min_d_bc": (-0.0150, 0.0021), "min_d_bf": (0.0825, 0.011),
      "max_dd_bf": (0.41, 0.052), "max_abs_am_x": (0.012, 0.0031), "max_abs_am_y": (0.034, 0.0042),
      "max_abs_am_z": (0.0056, 0.0009)}


def analysed_session(store, robot: str, outcomes, ratios=(0.20,), shift: float = 0.0) -> str:
    """A concluded session of `robot` with a stored analysis: Table II at each of `ratios`."""
    import json

    from tui_helpers import stored_session

    from conductor.results.result_keys import RUN_OK

    sid = stored_session(store, robot, outcomes, state="concluded")
    store.update_session(sid, highest_ratio=0.20, ended_ratio=0.25)
    run = store.create_analysis_run(sid, "0.1.0")
    rows = []
    for ratio in ratios:
        rows += [{"scope": "level", "key": k, "ratio": ratio, "value": v + shift,
                  "data": json.dumps({"sd": sd, "n": 12})} for k, (v, sd) in SI.items()]
        rows.append({"scope": "level", "key": "cycles", "ratio": ratio, "value": 12.0})
    store.add_results(run.id, rows)
    store.finish_analysis_run(run.id, RUN_OK)
    return sid


@pytest.mark.parametrize("size", SIZES)
async def test_summary_shows_table2_with_sd_and_units_and_the_ranking_values(store, size):
    from conductor.tui.screens.summary import SummaryScreen
    from conductor.tui.services.records import session_progress

    sid = analysed_session(store, "sim-reemc", ["success"] * 3 + ["success", "fall"], ratios=(0.20, 0.25))
    analysed_session(store, "sim-small", ["success"] * 3 + ["fall"], shift=0.01)
    progress = session_progress(store, sid)
    app = I3saApp(store=store)
    async with app.run_test(size=size) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        screen = SummaryScreen(session_id=sid, robot_name="sim-reemc", score=progress.score, rows=progress.rows,
                               store=store)
        await app.switch_screen(screen)
        await wait_for(pilot, lambda: "−1.50" in screen_text(app) or "-1.50 ± 0.21" in screen_text(app),
                       what="the stored Table II")
        text = screen_text(app)
        for label in ("min d_BP (cm)", "min d_BC (cm)", "max d/dt d_BF (cm/s)", "max abs AM_z (1/s)"):
            assert label in text, label
        assert "3.12 ± 0.45" in text and "0.00560 ± 0.00090" in text and "20 % (12 cyc.)" in text
        lines = text.splitlines()
        reemc = next(line for line in lines if " sim-reemc " in line and line.count("│") == 4)
        small = next(line for line in lines if " sim-small " in line and line.count("│") == 4)
        # score first (1 success at 25 % beats none), then d_BC/leg at the common level 20 %
        assert reemc.split("│")[3].split() == ["1", "sim-reemc", "20", "%", "1✓", "25", "%", "-0.017"], reemc
        assert small.split("│")[3].split() == ["2", "sim-small", "20", "%", "0✓", "25", "%", "-0.009"], small
        assert "stored analysis" in text
        assert "d_BC/leg at 20 %" in text
        score_line = next(line for line in lines if line.startswith("│   %") or " status" in line)
        assert "✓" in score_line and "status" in score_line


def trial_with_events(store) -> tuple[str, int]:
    """A concluded session whose second trial has the events a real run stores (reason and note in events)."""
    from tui_helpers import stored_session

    sid = stored_session(store, "sim-reemc", ["success"], state="concluded")
    level = levels()[0]
    trial = store.create_trial(sid, level_index=0, ratio=level.ratio, step_length=level.step_length,
                               step_count=level.step_count, step_time=level.step_time, attempt=2, trial_number=2)
    store.add_event(sid, "trial_started", {"level": 0, "ratio": 0.2, "attempt": 2, "trial_number": 2,
                                           "preflight_overridden": []}, trial_id=trial.id)
    store.add_event(sid, "command_sent", {"controller": "walk_steps", "nsteps": 24,
                                          "step_length": 0.17200000000000001, "step_time": 1.0, "success": True,
                                          "message": "walking from stamp 1797397147100640914: 24 steps"},
                    trial_id=trial.id)
    store.add_event(sid, "stop_confirmed", {"reason": "operator stop key", "attempt": 1, "confirmed": True,
                                            "message": "stopping at stamp 1797397150520640914: 6 steps in all"},
                    trial_id=trial.id)
    store.add_event(sid, "trial_ended", {"detected": "aborted", "reason": "operator stop", "duration_s": 3.417,
                                         "touchdowns": 6}, trial_id=trial.id)
    store.add_event(sid, "outcome", {"outcome": "aborted", "detected": "aborted", "reason": "tether caught",
                                     "note": ""}, trial_id=trial.id)
    store.add_event(sid, "note", {"text": "lift rope snagged"}, trial_id=trial.id)
    store.update_trial(trial.id, state="reset", outcome="aborted", detected_outcome="aborted")
    return sid, trial.id


@pytest.mark.parametrize("size", SIZES)
async def test_results_trial_detail_is_a_readable_table(store, size):
    from textual.widgets import DataTable

    from conductor.tui.screens.results import ResultsScreen

    trial_with_events(store)
    for _ in range(5):
        trial_with_events(store)
    app = I3saApp(store=store)
    async with app.run_test(size=size) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await pilot.press("f2")
        await wait_for(pilot, lambda: isinstance(app.screen, ResultsScreen), what="results")
        screen = app.screen
        sessions = screen.query_one("#sessions", DataTable)
        await wait_for(pilot, lambda: sessions.row_count == 6, what="the sessions")
        await pilot.press("enter")
        trials = screen.query_one("#trials", DataTable)
        await wait_for(pilot, lambda: trials.row_count == 2, what="the trials")
        assert "┏" in screen_text(app) or "┃" in screen_text(app), "the focused panel has a heavy border"
        await pilot.press("down", "enter")
        await wait_for(pilot, lambda: screen.shown_trial is not None, what="the trial detail")
        text = screen_text(app)
        for words in ("reason", "tether caught", "ended by", "operator stop", "lift rope snagged", "3.42 s",
                      "6 of 24", "events"):
            assert words in text, words
        box = screen.query_one("#detail-box")
        while box.scroll_y < box.max_scroll_y:  # read it all the way down, a page at a time
            await pilot.press("pagedown")
            await pilot.pause()
            text += screen_text(app)
        for words in ("+3.42 s", "stop confirmed", "lift rope snagged"):
            assert words in text, words
        stop = next(e for e in screen.shown_trial.events if e.kind == "stop confirmed")
        assert "message stopping at +3.42 s: 6 steps in all" in stop.text
        assert "0.17200000000000001" not in text and "1797397" not in text and "{" not in text
        assert "reason: –" not in text
        assert "0.172" in text


async def test_the_last_operator_is_remembered_between_sessions(store, data_dir):
    opened = []
    first = I3saApp(store=store, robot="sim-reemc", operator="")
    first.session_factory = lambda request, store, post: opened.append(request) or (_ for _ in ()).throw(
        RuntimeError("no robot in this test"))
    async with first.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(first.screen, StartScreen), what="start screen")
        await pilot.press("ctrl+n", *"carla", "ctrl+n")
        await wait_for(pilot, lambda: bool(opened), what="the session request")
    assert (data_dir / "tui-state.json").is_file()
    again = I3saApp(store=store, robot="sim-reemc")
    async with again.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(again.screen, StartScreen), what="start screen")
        from textual.widgets import Input

        assert again.screen.query_one("#operator", Input).value == "carla"
    told = I3saApp(store=store, robot="sim-reemc", operator="dora")  # `--operator` still wins
    assert told.operator == "dora"


@pytest.mark.parametrize("size", SIZES)
async def test_results_show_more_than_four_trials_at_once(store, size):
    from textual.widgets import DataTable
    from tui_helpers import stored_session

    from conductor.tui.screens.results import ResultsScreen

    stored_session(store, "sim-reemc", ["success"] * 3 + ["success", "invalid", "success", "aborted", "fall"],
                   state="concluded")
    app = I3saApp(store=store)
    async with app.run_test(size=size) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await pilot.press("f2")
        await wait_for(pilot, lambda: isinstance(app.screen, ResultsScreen), what="results")
        await wait_for(pilot, lambda: app.screen.query_one("#sessions", DataTable).row_count == 1, what="session")
        await pilot.press("enter")
        trials = app.screen.query_one("#trials", DataTable)
        await wait_for(pilot, lambda: trials.row_count == 8, what="the trials")
        await pilot.pause()
        shown = [line for line in screen_text(app).splitlines() if "success" in line or "invalid" in line
                 or "aborted" in line or "fall" in line]
        assert len(shown) == 8, shown


class StoredSession:
    """The app's view of a session that only lives in the store (no robot): enough for outcome -> reset."""

    robot_name = "sim-reemc"
    robot_moving = None
    stop_unconfirmed = False

    def __init__(self, session_id: str, trial_id: int) -> None:
        self.session_id = session_id
        self.current_trial_id = trial_id

    def close(self) -> None:
        """Nothing to close."""


@pytest.mark.parametrize("size", SIZES)
async def test_reset_dialog_shows_the_trials_analysis_beside_the_level_means(store, size):
    from tui_helpers import FakeAnalysis, stored_session

    from conductor.tui.screens.modals import ResetModal
    from conductor.tui.services.records import session_progress

    sid = stored_session(store, "sim-reemc", ["success"] * 3 + ["success"])
    last = store.trials(sid)[-1]
    si = {k: v for k, (v, _sd) in SI.items()}
    analysis = FakeAnalysis(store, sid, {0.2: si, round(last.ratio, 6): {k: v * 2 for k, v in si.items()}})
    app = I3saApp(store=store)
    app.analysis_starter = analysis
    async with app.run_test(size=size) as pilot:
        await trial_screen(app, pilot)
        app.session = StoredSession(sid, last.id)
        app._analysed_trial = last.id
        app._after_outcome(session_progress(store, sid))  # what follows an entered outcome
        await wait_for(pilot, lambda: isinstance(app.screen, ResetModal), what="the reset dialog")
        await wait_for(pilot, lambda: "trial analysed" in screen_text(app) and "max abs AM_z" in screen_text(app),
                       what="the trial's analysis")
        text = screen_text(app)
        assert analysis.started == 1
        assert "25 % mean" in text and "20 % mean" in text
        d_bc = next(line for line in text.splitlines() if "min d_BC (cm)" in line)
        assert d_bc.split("█")[1].split()[-3:] == ["-3.30", "-3.00", "-1.50"], d_bc  # trial (10 % over), level, previous level
        assert "Lift reset" in text and "press enter" in text


async def test_the_summary_at_the_conclusion_shows_the_background_analysis(store):
    from tui_helpers import FakeAnalysis, stored_session

    from conductor.tui.screens.summary import SummaryScreen
    from conductor.tui.services.records import session_progress

    sid = stored_session(store, "sim-reemc", ["success"] * 3 + ["success", "fall"])
    last = store.trials(sid)[-1]
    si = {k: v for k, (v, _sd) in SI.items()}
    analysis = FakeAnalysis(store, sid, {0.2: si, round(last.ratio, 6): si})
    app = I3saApp(store=store)
    app.analysis_starter = analysis
    async with app.run_test() as pilot:
        await trial_screen(app, pilot)
        app.session = StoredSession(sid, last.id)
        app._analysed_trial = last.id
        progress = session_progress(store, sid)
        assert progress.concluded
        app._after_outcome(progress)
        await wait_for(pilot, lambda: isinstance(app.screen, SummaryScreen), what="the summary")
        await wait_for(pilot, lambda: "3.12" in screen_text(app), what="Table II from the background analysis")
        assert analysis.started == 1 and not app.analysing
        text = screen_text(app)
        assert "analysis done" in text or "stored analysis shown" in text  # it may finish before the summary opens


@pytest.mark.parametrize("size", SIZES)
async def test_the_help_screen_has_the_legend_of_the_marks(store, size):
    from conductor.tui.screens.help import HelpScreen

    app = I3saApp(store=store)
    async with app.run_test(size=size) as pilot:
        await trial_screen(app, pilot)
        await pilot.press("question_mark")
        await wait_for(pilot, lambda: isinstance(app.screen, HelpScreen), what="help")
        await pilot.pause()
        text = screen_text(app)
        for words in ("marks:", "✓ success", "✗ fall", "∅ invalid", "⊘ aborted", "! interrupted", "· open"):
            assert words in text, words
