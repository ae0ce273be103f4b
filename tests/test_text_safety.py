"""Strings from configs, recordings, robots and operators cannot steer the terminal or the TUI (issue 29, item 6).

Hostile strings are generated here: ANSI colour and cursor sequences with random parameters, screen clears,
OSC 8 hyperlinks, bells, carriage returns, C1 controls, bidirectional overrides, and Textual/Rich markup
(`[bold red]`, `[link=…]`, `[@click=…]`). The CLI is run as a real process (stdout/stderr bytes inspected), the
TUI with Textual's pilot on the real screens (what the terminal would show inspected).
"""

from __future__ import annotations

import io
import logging
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from session_rows import make_robot, make_session
from test_session import short_config
from tui_helpers import screen_text, stored_session, wait_for

from conductor import log_setup
from conductor.run import session_events as ev
from conductor.run.autopilot import Autopilot
from conductor.run.session import SessionRunner
from conductor.text_safety import UNSAFE, safe_output, terminal_safe
from conductor.tui.app import I3saApp
from conductor.tui.screens.modals import FaultModal
from conductor.tui.screens.results import ResultsScreen
from conductor.tui.screens.start import StartScreen
from conductor.tui.services import messages
from db.store import Store
from robot_config.paths import SHIPPED_CONFIGS
from tests.fake_link import FakeLink

CONTROL = re.compile(f"[{UNSAFE}]")  # anything of these reaching a terminal is an instruction to it
MARKUP = ("[bold red]", "[link=https://evil.invalid]", "[@click=app.quit]", "[reverse]", "[/]")


def ansi(rng: random.Random) -> str:
    """One terminal instruction of a random kind and random parameters."""
    kind = rng.randrange(8)
    n = rng.randrange(100)
    return ["\x1b[%d;%dm" % (n, rng.randrange(100)), "\x1b[2J\x1b[H", f"\x1b]8;;https://e{n}.invalid\x1b\\",
            "\x07", f"\r{'#' * n}", f"\x9b{n}A", "\u202e", f"\x1b[{n}A\x1b[K"][kind]


def hostile(seed: int, base: str) -> str:
    """`base` with terminal instructions and markup woven in."""
    rng = random.Random(seed)
    return f"{rng.choice(MARKUP)}{base}{ansi(rng)}{rng.choice(MARKUP)}x{ansi(rng)}[/]"


@given(st.text())
def test_terminal_safe_leaves_no_control_and_keeps_lines_when_asked(text):
    one = terminal_safe(text)
    kept = terminal_safe(text, newlines=True)
    assert not CONTROL.search(one) and "\n" not in one
    assert not CONTROL.search(kept) and kept.count("\n") == text.count("\n")
    assert terminal_safe(one) == one  # already safe text stays as it is
    if not CONTROL.search(text) and "\n" not in text:
        assert one == text


def assert_clean(output: bytes | str) -> None:
    text = output.decode("utf-8") if isinstance(output, bytes) else output
    found = CONTROL.search(text)
    assert found is None, f"{found.group()!r} reached the terminal in {text!r}"


def cli(*argv: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "conductor.cli", *argv], capture_output=True, env=env, timeout=300)


@pytest.fixture
def store(data_dir):
    """The database of the test's own data directory."""
    s = Store.open()
    yield s
    s.close()


@pytest.fixture
def hostile_store(data_dir: Path) -> tuple[dict[str, str], dict[str, str]]:
    """A store whose robot, operator, notes, reason and bag path carry terminal instructions and markup."""
    words = {key: hostile(seed, key) for seed, key in enumerate(["robot", "operator", "notes", "reason", "bag"])}
    store = Store.open()
    session = make_session(store, make_robot(store, words["robot"], 0.86), ["success", "invalid"],
                           operator=words["operator"])
    store.update_session(session.id, notes=words["notes"])
    first, second = store.trials(session.id)
    store.update_trial(first.id, notes=words["notes"] + "\nline two", bag_path=words["bag"])
    store.update_trial(second.id, invalid_reason=words["reason"])
    store.close()
    env = {**os.environ, "I3SA_DATA_DIR": str(data_dir)}
    env.pop("I3SA_DATABASE_URL", None)
    return words, env


@pytest.mark.parametrize("argv", [["sessions"], ["show", "latest"], ["trials"]], ids=" ".join)
def test_query_commands_print_stored_strings_escaped(hostile_store, argv):
    words, env = hostile_store
    result = cli(*argv, env=env)
    assert result.returncode == 0, result.stderr
    assert_clean(result.stdout)
    assert_clean(result.stderr)
    out = result.stdout.decode()
    shown = [key for key, word in words.items() if terminal_safe(word) in out]
    assert shown, out  # the strings are there, written out (not dropped)
    assert "[bold red]" in out or "[link=" in out or "[@click" in out or "[reverse]" in out


def test_robots_lists_a_config_description_escaped(tmp_path, data_dir):
    description = hostile(7, "a lab biped") + "\u202eevil"
    data = yaml.safe_load((SHIPPED_CONFIGS / "sim-reemc.yaml").read_text())
    data["name"], data["description"] = "lab-biped", description
    data["model"]["file"] = str(SHIPPED_CONFIGS / "models" / "sim_biped.urdf")
    (tmp_path / "lab-biped.yaml").write_text(yaml.safe_dump(data, allow_unicode=False))
    env = {**os.environ, "I3SA_CONFIG_DIR": str(tmp_path)}
    result = cli("robots", env=env)
    assert result.returncode == 0, result.stderr
    assert_clean(result.stdout)
    assert terminal_safe(description) in result.stdout.decode()


@pytest.mark.slow
def test_an_error_message_and_a_log_line_carrying_outside_text_are_escaped(tmp_path):
    path = tmp_path / ("bag" + ansi(random.Random(3)) + "\x1b[2J")
    result = cli("analyze", str(path), "--robot", "sim-reemc", env=dict(os.environ))
    assert result.returncode == 2
    assert_clean(result.stderr)
    assert "\\x1b[2J" in result.stderr.decode()
    stream = io.StringIO()
    log_setup.configure(0, stream)
    try:
        logging.getLogger("i3sa.run").warning("robot says %s", hostile(4, "stop"))
    finally:
        log_setup.configure(0)
    assert_clean(stream.getvalue().rstrip("\n"))


def test_headless_run_lines_show_the_operator_escaped(tmp_path, data_dir, capfd):
    """`i3sa run --headless` prints the Autopilot's lines with `print` inside `conductor.cli`'s safe output."""
    operator = hostile(11, "ada")
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, operator, link=FakeLink(loaded.config, ["refuse"] * 5))
    pilot = Autopilot(runner, out=lambda line: print(line, flush=True), warn=lambda line: print(line, file=sys.stderr))
    with safe_output():
        runner.open()
        try:
            pilot.run()
        finally:
            runner.close()
    out, err = capfd.readouterr()
    assert f"operator {terminal_safe(operator)}" in out
    assert_clean(out.replace("\n", ""))
    assert_clean(err.replace("\n", ""))


async def test_results_screen_shows_operator_and_notes_literally(store):
    operator, notes = hostile(21, "bea"), hostile(22, "tether caught")
    sid = stored_session(store, "sim-reemc", ["success", "fall"], operator=operator, state="concluded")
    store.update_session(sid, notes=notes)
    app = I3saApp(store=store)
    async with app.run_test(size=(160, 40)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        await pilot.press("f2")
        await wait_for(pilot, lambda: isinstance(app.screen, ResultsScreen), what="results screen")
        sessions = app.screen.query_one("#sessions")
        await wait_for(pilot, lambda: sessions.row_count == 1, what="the stored session")
        cell = sessions.get_row_at(0)[2]
        assert cell.plain == terminal_safe(operator) and not cell.spans  # no style, no link: as written
        await pilot.press("enter")
        screen = app.screen
        await wait_for(pilot, lambda: screen.detail is not None, what="the session detail")
        await pilot.pause()
        text = screen_text(app)
        assert_clean(text)
        assert terminal_safe(notes)[:40] in text


async def test_start_screen_shows_a_config_description_literally(tmp_path, monkeypatch, store):
    description = "[link=https://evil.invalid]press here[/link] \x1b[2J[bold red]safe[/]"
    data = yaml.safe_load((SHIPPED_CONFIGS / "sim-reemc.yaml").read_text())
    data["name"], data["description"] = "aaa-lab", description
    data["model"]["file"] = str(SHIPPED_CONFIGS / "models" / "sim_biped.urdf")
    (tmp_path / "aaa-lab.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.setenv("I3SA_CONFIG_DIR", str(tmp_path))
    app = I3saApp(store=store, robot="aaa-lab")
    async with app.run_test(size=(160, 40)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        shown = app.screen.query_one("#robot-description")
        await wait_for(pilot, lambda: "press here" in str(shown.render()), what="the description")
        rendered = shown.render()
        assert rendered.plain == terminal_safe(description, newlines=True)
        assert not [span for span in rendered.spans if "link" in str(span.style) or "bold" in str(span.style)]
        assert_clean(screen_text(app))


async def test_robot_messages_in_a_fault_and_a_toast_show_literally(store):
    message = hostile(31, "stop refused") + "\x1b[2J"
    app = I3saApp(store=store)
    async with app.run_test(size=(120, 40), notifications=True) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        app.post_message(messages.LinkWarning(ev.LinkWarning(warning="robot_gap", message=message)))
        await wait_for(pilot, lambda: any("stop refused" in n.message for n in app._notifications), what="a toast")
        note = next(n for n in app._notifications if "stop refused" in n.message)
        assert not note.markup and note.message == terminal_safe(message, newlines=True)
        app.post_message(messages.Fault(ev.Fault(fault="command_failed", message=message)))
        await wait_for(pilot, lambda: isinstance(app.screen, FaultModal), what="the fault dialog")
        await pilot.pause()
        shown = app.screen.query_one("#fault-message").render()
        assert shown.plain == terminal_safe(message, newlines=True) and not shown.spans
        assert_clean(screen_text(app))


async def test_a_pasted_or_prefilled_escape_is_written_out_in_the_inputs(store):
    from textual import events

    operator = hostile(41, "cy")
    app = I3saApp(store=store, robot="sim-reemc", operator=operator)
    opened = []
    app.begin_session = opened.append
    async with app.run_test(size=(120, 40)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, StartScreen), what="start screen")
        notes = app.screen.query_one("#notes")
        notes.focus()
        pasted = "tether " + ansi(random.Random(42)) + "\x1b]8;;https://evil.invalid\x07here"
        notes.post_message(events.Paste(pasted + "\nsecond line"))
        await wait_for(pilot, lambda: "tether" in notes.value, what="the paste")
        assert notes.value == terminal_safe(pasted) and notes.cursor_position == len(notes.value)
        assert_clean(screen_text(app))
        await pilot.press("ctrl+n")
        assert [(r.operator, r.notes) for r in opened] == [(terminal_safe(operator).strip(), notes.value.strip())]
