"""The simulated robot as a child process of the conductor (`i3sa run --with-sim`), in its own process group.

Started as `python -m sim --robot <config path> --speed F`; stopped with SIGINT, then SIGTERM, then SIGKILL,
each after a grace period, so that a hung simulator never keeps the conductor from exiting.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path


class SimProcess:
    """One running simulator (a context manager)."""

    def __init__(self, config_path: Path, speed: float = 1.0, extra_args: Sequence[str] = (),
                 env: dict[str, str] | None = None, log_path: Path | None = None) -> None:
        self.command = [sys.executable, "-m", "sim", "--robot", str(config_path), "--speed", f"{speed:g}",
                        *extra_args]
        self.env = env
        self.log_path = log_path
        self.process: subprocess.Popen | None = None
        self.exited_early = False

    def start(self) -> SimProcess:
        """Launch the simulator in a new session (own process group)."""
        log = open(self.log_path, "ab") if self.log_path else subprocess.DEVNULL  # noqa: SIM115
        self.process = subprocess.Popen(self.command, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
        if self.log_path:
            log.close()
        return self

    @property
    def running(self) -> bool:
        """Whether the simulator process is alive."""
        return self.process is not None and self.process.poll() is None

    def stop(self, grace: float = 5.0) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL to the simulator's process group; returns its exit status."""
        if self.process is None:
            return None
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
