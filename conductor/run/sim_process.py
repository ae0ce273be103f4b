"""The simulated robot as a child process of the conductor (`i3sa run --with-sim`), in its own process group.

Started as `python -m sim --robot <config path> --speed F --exit-with-parent` (so that a conductor killed
outright leaves no simulator streaming behind); stopped with SIGINT, then SIGTERM, then SIGKILL,
each after a grace period, so that a hung simulator never keeps the conductor from exiting.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

READY_MARK = "ready"


class SimProcess:
    """One running simulator (a context manager)."""

    def __init__(self, config_path: Path, speed: float = 1.0, extra_args: Sequence[str] = (),
                 env: dict[str, str] | None = None, log_path: Path | None = None) -> None:
        self.command = [sys.executable, "-m", "sim", "--robot", str(config_path), "--speed", f"{speed:g}",
                        "--exit-with-parent", *extra_args]
        self.env = env
        self.log_path = log_path
        self.process: subprocess.Popen | None = None
        self.exited_early = False
        self.stopping = False  # set by `stop` before its first signal: an exit after it is ours, not the sim's
        self._log_start = 0

    def start(self) -> SimProcess:
        """Launch the simulator in a new session (own process group)."""
        self.stopping = False
        self._log_start = self.log_path.stat().st_size if self.log_path and self.log_path.exists() else 0
        log = open(self.log_path, "ab") if self.log_path else subprocess.DEVNULL  # noqa: SIM115
        self.process = subprocess.Popen(self.command, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
        if self.log_path:
            log.close()
        return self

    def wait_ready(self, timeout: float = 60.0, poll: float = 0.1) -> str | None:
        """Wait until the simulator says it is ready (its log's ready line); None then, else why it is not.

        Needs a `log_path`. A simulator that exits first (a bad config, another simulator on the ROS domain)
        gives its exit status and its last log line.
        """
        deadline = time.monotonic() + timeout
        while True:
            lines = self.lines()
            if any(READY_MARK in line for line in lines):
                return None
            code = self.process.poll() if self.process else None
            if code is not None:
                said = [line for line in lines if line.strip()]
                return f"exited with status {code}: {said[-1] if said else '(no output)'}"
            if time.monotonic() >= deadline:
                return f"not ready after {timeout:g} s (log: {self.log_path})"
            time.sleep(poll)

    def lines(self) -> list[str]:
        """What the simulator has logged since this start (empty without a `log_path`)."""
        if self.log_path is None or not self.log_path.exists():
            return []
        return self.log_path.read_bytes()[self._log_start:].decode(errors="replace").splitlines()

    @property
    def pid(self) -> int | None:
        """The simulator's process id (None before `start`)."""
        return self.process.pid if self.process else None

    @property
    def domain(self) -> int | None:
        """The ROS domain the simulator is on (from its environment), None for the default."""
        value = (os.environ if self.env is None else self.env).get("ROS_DOMAIN_ID")
        return int(value) if value else None

    @property
    def running(self) -> bool:
        """Whether the simulator process is alive."""
        return self.process is not None and self.process.poll() is None

    def stop(self, grace: float = 5.0) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL to the simulator's process group; returns its exit status."""
        if self.process is None:
            return None
        self.stopping = True
        for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
            if self.process.poll() is not None:
                break
            try:
                os.killpg(self.process.pid, sig)
            except ProcessLookupError:
                break
            try:
                self.process.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                continue
        return self.process.poll()

    def __enter__(self) -> SimProcess:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
