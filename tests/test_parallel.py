"""The machine hold of the xdist workers: shared tests run side by side, an `alone` test runs with none beside it
and is not starved by tests that keep arriving. Threads stand in for the workers (each opens its own lock files,
so each has flock locks of its own)."""

from __future__ import annotations

import fcntl
import threading
from pathlib import Path

from tests.parallel import machine_hold
from tests.waiting import wait_until


def hold_in_thread(directory: Path, alone: bool, log: list[str], name: str) -> tuple[threading.Thread,
                                                                                    threading.Event]:
    """Take the hold in a thread of its own (its own open files, so its own flock locks); it logs its entry and
    leaves when the returned event is set."""
    leave = threading.Event()

    def run() -> None:
        with machine_hold(directory, alone):
            log.append(name)
            leave.wait(60)
        log.append(f"{name} left")

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread, leave


def turnstile_taken(directory: Path) -> bool:
    with open(directory / "turnstile.lock", "a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(fh, fcntl.LOCK_UN)
        return False


def test_shared_holds_run_side_by_side(tmp_path):
    log: list[str] = []
    a, leave_a = hold_in_thread(tmp_path, False, log, "a")
    b, leave_b = hold_in_thread(tmp_path, False, log, "b")
    assert wait_until(lambda: {"a", "b"} <= set(log), 20), log
    leave_a.set(), leave_b.set()
    a.join(20), b.join(20)


def test_an_alone_hold_waits_for_the_running_tests_and_goes_before_the_ones_that_arrive_after_it(tmp_path):
    log: list[str] = []
    running, leave_running = hold_in_thread(tmp_path, False, log, "running")
    assert wait_until(lambda: "running" in log, 20)
    alone, leave_alone = hold_in_thread(tmp_path, True, log, "alone")
    assert wait_until(lambda: turnstile_taken(tmp_path), 20), "the alone test queues at the turnstile"
    later, leave_later = hold_in_thread(tmp_path, False, log, "later")
    assert log == ["running"], "neither enters while a shared test runs"
    leave_running.set()
    assert wait_until(lambda: "alone" in log, 20), log
    assert "later" not in log, "a test that arrived after the alone one waits for it"
    leave_alone.set()
    assert wait_until(lambda: "later" in log, 20), log
    assert log.index("alone left") < log.index("later")
    leave_later.set()
    for thread in (running, alone, later):
        thread.join(20)
