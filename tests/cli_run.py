"""`i3sa ARGS` run inside the test process (`conductor.cli.main`), for tests of what a command prints and returns.

The answer is the `subprocess.CompletedProcess` that `python -m conductor.cli ARGS` would give (exit status, stdout,
stderr as text, stdout and stderr not terminals), without an interpreter's cold start per call. Tests of the process
itself (what it imports, its signals, its bytes on a pipe, an installed script) keep running a real one.
"""

from __future__ import annotations

import io
import logging
import os
import subprocess
import sys
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path


def i3sa(*argv: str, env: Mapping[str, str] | None = None, cwd: Path | str | None = None
         ) -> subprocess.CompletedProcess:
    """Run `i3sa *argv` with `env` as the whole environment (default: this process's) and `cwd` as the working
    directory; what it printed and logged comes back as the completed process's stdout and stderr."""
    from conductor.cli import main

    out, err = io.StringIO(), io.StringIO()
    with _environment(env), _directory(cwd), _streams(out, err):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse's refusals and --help, as the process would exit
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            if isinstance(exc.code, str):
                print(exc.code, file=sys.stderr)
    return subprocess.CompletedProcess(["i3sa", *argv], code, out.getvalue(), err.getvalue())


@contextmanager
def _environment(env: Mapping[str, str] | None) -> Iterator[None]:
    saved = dict(os.environ)
    if env is not None:
        os.environ.clear()
        os.environ.update(env)
    try:
        yield
    finally:
        os.environ.clear()
        os.environ.update(saved)


@contextmanager
def _directory(cwd: Path | str | None) -> Iterator[None]:
    saved = os.getcwd()
    if cwd is not None:
        os.chdir(cwd)
    try:
        yield
    finally:
        os.chdir(saved)


@contextmanager
def _streams(out: io.StringIO, err: io.StringIO) -> Iterator[None]:
    """stdout and stderr to `out` and `err`; the log handler the command installs (on stderr) is taken off after
    and the log levels it set are put back."""
    root, own = logging.getLogger(), logging.getLogger("i3sa")
    saved, levels = (sys.stdout, sys.stderr), (root.level, own.level)
    sys.stdout, sys.stderr = out, err
    try:
        yield
    finally:
        sys.stdout, sys.stderr = saved
        for handler in [h for h in root.handlers if getattr(h, "_i3sa", False)]:
            root.removeHandler(handler)
            handler.close()
        root.setLevel(levels[0])
        own.setLevel(levels[1])
