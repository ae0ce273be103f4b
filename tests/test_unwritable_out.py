"""An unwritable `--out` of export, report and analyze: one line naming the path and why, exit status 2, no
traceback and nothing left behind; refused before any work, or when the write fails all the same."""

from __future__ import annotations

import errno
from pathlib import Path

import pytest
from session_rows import make_robot, make_session
from test_ranking import add_run

from analysis.writable import is_write_into, unwritable_reason
from conductor.cli import main
from conductor.results.result_keys import RUN_OK
from db.store import Store


@pytest.fixture
def analysed_session(data_dir: Path) -> str:
    """A concluded session with a stored analysis (no bags: the work stops at the output)."""
    store = Store.open()
    session = make_session(store, make_robot(store, "sim-small", 0.55), ["success"] * 6 + ["fall"])
    add_run(store, session.id, "0.3.0", RUN_OK, [(0.2, 0.010)])
    store.close()
    return session.id


@pytest.fixture
def a_file(tmp_path: Path) -> Path:
    path = tmp_path / "outputs" / "a-file"
    path.parent.mkdir()
    path.write_text("not a directory\n")
    return path


@pytest.mark.parametrize("command", ["export", "report"])
def test_an_out_under_a_file_is_one_line_and_exit_2(command, analysed_session, a_file, capsys):
    out = a_file / "dataset"
    assert main([command, analysed_session, "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.err == f"i3sa {command}: --out {out}: {a_file} is not a directory\n"
    assert captured.out == "" and a_file.read_text() == "not a directory\n"
    assert sorted(p.name for p in a_file.parent.iterdir()) == ["a-file"]


@pytest.mark.parametrize("command", ["export", "report"])
def test_a_write_that_fails_after_the_check_is_one_line_and_exit_2(command, analysed_session, capsys):
    """/proc passes the permission check (root may write there) but no directory can be made in it."""
    out = Path("/proc/i3sa-no-such-dir")
    if not Path("/proc/self").is_dir() or unwritable_reason(out) is not None:
        pytest.skip("needs a Linux /proc that looks writable")
    assert main([command, analysed_session, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"i3sa {command}: --out {out}: cannot write /proc/") and err.count("\n") == 1, err


def test_analyze_refuses_an_out_that_is_a_file_before_analysing(a_file, tmp_path: Path, capsys):
    recording = tmp_path / "not-analysed"
    recording.mkdir()  # never read: the --out is refused first
    assert main(["analyze", str(recording), "--robot", "sim-small", "--out", str(a_file)]) == 2
    assert capsys.readouterr().err == f"i3sa analyze: --out {a_file} exists and is not a directory\n"


def test_what_counts_as_a_write_into_out(tmp_path: Path):
    out = tmp_path / "dataset"
    into = [out, out / "cond_1_run_1" / "pos.csv", tmp_path / ".dataset.x1y2.partial" / "index.yaml", tmp_path]
    elsewhere = [tmp_path / "bags" / "trial.mcap", tmp_path / "dataset-other"]
    assert all(is_write_into(out, OSError(errno.ENOSPC, "No space left on device", str(p))) for p in into)
    assert not any(is_write_into(out, OSError(errno.EACCES, "Permission denied", str(p))) for p in elsewhere)
    assert not is_write_into(out, OSError("no file named"))
