"""The TUI's store-backed screens and modals, driven with Textual's pilot (no robot needed)."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.widgets import DataTable, Input, OptionList
from tui_helpers import screen_text, stored_session, wait_for

from conductor.run.protocol import Level, Outcome
from conductor.run.session_events import TrialEnded, TrialInfo
from conductor.tui.app import I3saApp
from conductor.tui.screens.help import HelpScreen
from conductor.tui.screens.modals import OutcomeEntry, OutcomeModal
from conductor.tui.screens.results import ResultsScreen
from conductor.tui.screens.start import StartScreen
from conductor.tui.services import messages
from conductor.tui.services.records import level_marks, session_progress
from db.store import Store
from robot_config import list_configs


@pytest.fixture
def store(data_dir):
    s = Store.open()
    yield s
    s.close()


async def test_start_screen_lists_every_robot_config_and_preselects(store):
    app = I3saApp(store=store, robot="sim-small", operator="ana")
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        robots = app.screen.query_one("#robots", OptionList)
        names = [robots.get_option_at_index(i).id for i in range(robots.option_count)]
        assert names == sorted(p.stem for p in list_configs())
        assert names[robots.highlighted] == "sim-small"
        assert app.screen.query_one("#operator", Input).value == "ana"


async def test_resumable_sessions_show_robot_level_and_attempt(store):
    # 3 successes pass 20 %; a success and an invalid (not counted) at 25 % leave its attempt 2 next.
    resumable = stored_session(store, "sim-reemc", ["success", "success", "success", "success", "invalid"])
    stored_session(store, "sim-small", ["success", "fall"], state="concluded")
    app = I3saApp(store=store)
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await app.workers.wait_for_complete()
        table = app.screen.query_one("#resumable", DataTable)
        await wait_for(pilot, lambda: table.row_count == 1, what="one resumable session")
        assert [str(c) for c in table.get_row_at(0)] == [resumable, "sim-reemc", "ana", "25 %", "2", "5"]


async def test_new_session_needs_an_operator(store):
    app = I3saApp(store=store, robot="sim-reemc", operator="")
    opened = []
    app.begin_session = opened.append
    async with app.run_test(notifications=True) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await pilot.press("ctrl+n")
        assert opened == []
        assert app.screen.query_one("#operator", Input).has_focus
        await pilot.press(*"bea", "tab", *"wpg", "tab", *"2.0", "tab", *"dry run", "enter")
        assert len(opened) == 1
        request = opened[0]
        assert (request.operator, request.controller_name, request.controller_version, request.notes) == (
            "bea", "wpg", "2.0", "dry run")
        assert request.robot_path.stem == "sim-reemc"


async def test_results_browser_drills_into_session_trials_and_events(store):
    sid = stored_session(store, "sim-reemc", ["success", "invalid", "fall"], state="concluded")
    app = I3saApp(store=store)
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await pilot.press("f2")
        await wait_for(pilot, lambda: isinstance(app.screen, ResultsScreen), what="results screen")
        sessions = app.screen.query_one("#sessions", DataTable)
        await wait_for(pilot, lambda: sessions.row_count == 1, what="the stored session")
        assert [str(c) for c in sessions.get_row_at(0)[1:5]] == ["sim-reemc", "ana", "concluded", "3"]
        await pilot.press("enter")
        trials = app.screen.query_one("#trials", DataTable)
        await wait_for(pilot, lambda: trials.row_count == 3, what="the session's trials")
        assert [str(trials.get_row_at(i)[3]) for i in range(3)] == ["✓ success", "∅ invalid", "✗ fall"]
        await pilot.press("down", "enter")
        screen = app.screen
        await wait_for(pilot, lambda: screen.shown_trial is not None, what="the trial detail")
        text = screen_text(app)
        second = store.trials(sid)[1]
        assert f"note {second.id}" in text and "outcome" in text and "started" in text and "events" in text
        await pilot.press("escape", "escape", "escape")
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="back at the start")


async def test_help_opens_from_every_main_screen(store):
    app = I3saApp(store=store)
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await pilot.press("f1")
        await wait_for(pilot, lambda: isinstance(app.screen, HelpScreen), what="help")
        await pilot.press("escape")
        await pilot.press("f2")
        await wait_for(pilot, lambda: isinstance(app.screen, ResultsScreen), what="results")
        await pilot.press("question_mark")
        await wait_for(pilot, lambda: isinstance(app.screen, HelpScreen), what="help over results")


@pytest.mark.parametrize("detected, keys, expected", [
    ("success", ["enter"], OutcomeEntry("success", "", "")),
    ("fall", ["s", "enter"], OutcomeEntry("success", "", "")),
    ("aborted", ["enter"], OutcomeEntry("aborted", "", "")),
    (None, ["i", *"tether", "tab", *"caught", "enter"], OutcomeEntry("invalid", "tether", "caught")),
])
async def test_outcome_modal_is_prefilled_and_invalid_needs_a_reason(store, detected, keys, expected):
    app = I3saApp(store=store)
    results = []
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        app.push_screen(OutcomeModal(detected=detected), results.append)
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), what="outcome modal")
        if detected is None:
            await pilot.press("i", "enter")
            assert results == [] and isinstance(app.screen, OutcomeModal)
            await pilot.press("shift+tab")
        await pilot.press(*keys)
        await wait_for(pilot, lambda: bool(results), what="the entry")
    assert results == [expected]


def test_progress_of_a_stored_session_follows_the_protocol_rules(store):
    sid = stored_session(store, "sim-reemc", ["success", "invalid", "success", "success", "success"])
    progress = session_progress(store, sid)
    assert progress.current == 1 and not progress.concluded
    assert [level_marks(r) for r in progress.rows] == ["✓ ∅ ✓ ✓", "✓"]
    assert progress.expected_steps == 19  # 25 % of 0.86 m: ceil(4 / 0.215)
    assert "attempt 2 (trial 2)" in progress.heading
    assert progress.score == "best 20 %; running at 25 %"
    ended = session_progress(store, stored_session(store, "sim-reemc", ["success"] * 3 + ["success", "fall"]))
    assert ended.concluded and ended.current is None
    assert ended.score == "best 20 %; ended 25 % attempt 2"


async def test_a_config_file_outside_the_config_dirs_is_listed_and_preselected(store, tmp_path):
    from robot_config.paths import SHIPPED_CONFIGS

    text = (SHIPPED_CONFIGS / "sim-small.yaml").read_text().replace("name: sim-small", "name: lab-copy", 1)
    text = text.replace("file: models/", f"file: {SHIPPED_CONFIGS / 'models'}/", 1)
    path = tmp_path / "lab-copy.yaml"
    path.write_text(text)
    app = I3saApp(store=store, robot=str(path))
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        choice = app.screen.selected_robot()
        assert (choice.name, choice.path, choice.error) == ("lab-copy", path, "")


@pytest.mark.slow
async def test_summary_analysis_key_runs_the_analysis_process_and_reports(store):
    from conductor.tui.screens.summary import SummaryScreen
    from conductor.tui.services.records import session_progress

    sid = stored_session(store, "sim-reemc", ["success", "fall"], state="concluded")
    progress = session_progress(store, sid)
    app = I3saApp(store=store)
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        screen = SummaryScreen(session_id=sid, robot_name="sim-reemc", score=progress.score, rows=progress.rows,
                               store=store)
        await app.switch_screen(screen)
        await pilot.press("a")
        await wait_for(pilot, lambda: screen.outcome is not None, 120, "the analysis job")
    # the stored trials have no recordings: the analysis says so instead of inventing figures
    assert not screen.outcome.ok and screen.outcome.table2 == ()
    assert "analysis not available" in screen.outcome.message and "recording" in screen.outcome.message


async def test_summary_shows_stored_table2_in_display_units(store):
    from analysis.names import TABLE2_KEYS, in_paper_units
    from analysis.ratios import percent
    from conductor.results.result_keys import RUN_OK
    from conductor.tui.screens.summary import SummaryScreen
    from conductor.tui.services.analysis_job import table2_rows
    from conductor.tui.services.records import session_progress

    sid = stored_session(store, "sim-reemc", ["success"] * 3 + ["fall"], state="concluded")
    run = store.create_analysis_run(sid, "0.1.0")
    si = {"min_d_bp": 0.0312, "min_d_bc": -0.0150, "min_d_bf": 0.0825, "max_dd_bf": 0.41,
          "max_abs_am_x": 0.012, "max_abs_am_y": 0.034, "max_abs_am_z": 0.0056}
    rows = [{"scope": "level", "key": k, "ratio": 0.20, "value": v} for k, v in si.items()]
    rows.append({"scope": "level", "key": "cycles", "ratio": 0.20, "value": 12.0})
    store.add_results(run.id, rows)
    store.finish_analysis_run(run.id, RUN_OK)
    (row,) = table2_rows(store, sid)
    assert percent(row.ratio) == 20 and row.cycles == 12
    shown = tuple(in_paper_units(k, row.mean.get(k)) for k in TABLE2_KEYS)
    assert shown == pytest.approx((3.12, -1.50, 8.25, 41.0, 0.012, 0.034, 0.0056))
    assert len(row.mean) == len(TABLE2_KEYS)
    progress = session_progress(store, sid)
    app = I3saApp(store=store)
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        screen = SummaryScreen(session_id=sid, robot_name="sim-reemc", score=progress.score, rows=progress.rows,
                               store=store)
        await app.switch_screen(screen)
        table = screen.query_one("#table2", DataTable)
        await wait_for(pilot, lambda: len(table.columns) == 2, what="the stored Table II")
        assert [str(table.get_row_at(i)[1]) for i in range(table.row_count)] == [
            "3.12", "-1.50", "8.25", "41.00", "0.012", "0.034", "0.006"]


async def test_a_trial_whose_outcome_the_runner_records_asks_the_operator_nothing(store):
    # a link loss: the runner records `aborted` itself; an outcome dialog would only race its record
    app = I3saApp(store=store, robot="sim-small", operator="ana")
    info = TrialInfo(1, Level(0, 0.2, 0.17, 24, 1.0), 1, 1, Path("trial.mcap"))
    async with app.run_test() as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        app.post_message(messages.TrialEnded(TrialEnded(info, Outcome.ABORTED, "link lost", 2.0, {},
                                                        recorded_by_runner=True)))
        await pilot.pause()
        assert isinstance(app.screen, StartScreen)
        app.post_message(messages.TrialEnded(TrialEnded(info, Outcome.ABORTED, "operator key", 2.0, {})))
        await wait_for(pilot, lambda: isinstance(app.screen, OutcomeModal), what="the outcome asked for")
        assert app.screen.detected == "aborted"
