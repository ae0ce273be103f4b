"""The headless run's watch on its simulator child: a sim that dies is a fault, a sim the conductor stops is not.

A real child process stands in for the sim (the watch only looks at the process); a recording runner stands
in for the `SessionRunner`, whose `stop` is what the watch calls.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from pathlib import Path

from conductor.commands.run import _watch_sim, sim_failed
from conductor.run.sim_process import SimProcess

SLEEPER = [sys.executable, "-c", "import time; time.sleep(120)"]


class StopRecorder:
    """The one part of the runner the watch uses: `stop(reason)`, here remembered."""

    def __init__(self) -> None:
        self.reasons: list[str] = []

    def stop(self, reason: str) -> None:
        self.reasons.append(reason)


def _watched(tmp_path: Path) -> tuple[SimProcess, threading.Event, StopRecorder, threading.Thread]:
    sim = SimProcess(tmp_path / "unused.yaml", log_path=tmp_path / "sim.log")
    sim.command = SLEEPER
    sim.start()
    stop, runner = threading.Event(), StopRecorder()
    watch = threading.Thread(target=_watch_sim, args=(sim, stop, runner), daemon=True)
    watch.start()
    return sim, stop, runner, watch


def test_a_simulator_that_dies_stops_the_run_and_is_reported(tmp_path: Path) -> None:
    sim, stop, runner, watch = _watched(tmp_path)
    os.killpg(sim.pid, signal.SIGKILL)
    watch.join(timeout=30)
    assert not watch.is_alive()
    assert stop.is_set()
    assert runner.reasons == ["simulator exited"]
    assert sim_failed(sim)


def test_a_simulator_the_conductor_stops_is_not_a_fault(tmp_path: Path) -> None:
    """The end of every `--with-sim` run: the sim is stopped after the session closed; no stop must follow it."""
    sim, stop, runner, watch = _watched(tmp_path)
    sim.stop()
    watch.join(timeout=30)
    assert not watch.is_alive()
    assert runner.reasons == []
    assert not stop.is_set()
    assert not sim_failed(sim)
