"""Startup: the CPU each everyday command costs above `python -c pass`, measured in the same run.

Each round runs `python -c pass` and then every command below as a fresh child of this process, as a user types
it (the `i3sa` console script beside this interpreter, else `python -m conductor.cli`), and takes its CPU
(user + system) from the children's rusage, so a loaded machine's waiting is not counted. The figure is the
median over the rounds of (command - `python -c pass` of the same round). Target: each within 0.3 s.

Where the ROS wheels are installed (the `ros` extra), their `ros_wheels_bootstrapper.pth` re-executes every
interpreter of the venv once at start-up, before any i3sa code runs (it sets LD_LIBRARY_PATH and execs itself):
both `python -c pass` and the commands pay it, so it is in the baseline, and its own cost is printed (the same
`python -c pass` with the re-exec's guard variable already set). The children run with a temporary data dir and
an empty, migrated database. The figures assume compiled bytecode: an install without it (uv's default) under
PYTHONDONTWRITEBYTECODE compiles every imported module at every start (measured: `--version` +0.8 s instead of
+0.1 s, `sessions --json` +2.1 s instead of +0.6 s), so the bench says which it found.
"""

from __future__ import annotations

import importlib.util
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROUNDS = 5
TARGET_S = 0.3
REEXEC_GUARD = "_ROS_WHEELS_BOOTSTRAP_COMPLETE"
BAD_CONFIG = "name: [unclosed\n"


def i3sa() -> list[str]:
    """The command a user runs: the venv's console script, else the module."""
    script = Path(sys.executable).with_name("i3sa")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "conductor.cli"]


def cpu_s(argv: list[str], env: dict[str, str]) -> float:
    """CPU seconds (user + system) of one child, from this process' children rusage."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if result.returncode not in (0, 2):
        raise RuntimeError(f"{' '.join(argv)} exited {result.returncode}: {result.stderr.strip()}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def commands(bad_config: Path) -> dict[str, list[str]]:
    """The commands timed, by the name printed."""
    return {"--version": ["--version"], "robots": ["robots"], "schedule": ["schedule"],
            "robots check BAD": ["robots", "check", str(bad_config)], "sessions --json": ["sessions", "--json"],
            "analyze --help": ["analyze", "--help"], "sim --help": ["sim", "--help"]}


def bytecode_note() -> str:
    """Whether the installed packages have compiled bytecode: without it every start compiles them again."""
    spec = importlib.util.find_spec("sqlalchemy")
    cached = spec is not None and spec.origin is not None and (Path(spec.origin).parent / "__pycache__").is_dir()
    writes = not sys.dont_write_bytecode
    return (f"bytecode: site-packages {'compiled' if cached else 'NOT compiled'}, this environment "
            f"{'writes' if writes else 'never writes'} .pyc files (PYTHONDONTWRITEBYTECODE)")


def main() -> int:
    with tempfile.TemporaryDirectory(prefix="i3sa-bench-startup-") as tmp:
        env = {k: v for k, v in os.environ.items() if k not in (REEXEC_GUARD, "I3SA_DATABASE_URL")}
        env["I3SA_DATA_DIR"] = tmp
        bad = Path(tmp) / "bad.yaml"
        bad.write_text(BAD_CONFIG)
        base = i3sa()
        cpu_s(base + ["db", "upgrade"], env)
        timed = commands(bad)
        baseline, no_reexec = [], []
        above: dict[str, list[float]] = {name: [] for name in timed}
        for _ in range(ROUNDS):
            floor = cpu_s([sys.executable, "-c", "pass"], env)
            baseline.append(floor)
            no_reexec.append(cpu_s([sys.executable, "-c", "pass"], {**env, REEXEC_GUARD: "1"}))
            for name, args in timed.items():
                above[name].append(cpu_s(base + args, env) - floor)
    floor = statistics.median(baseline)
    print(f"python -c pass: {floor:.3f} s CPU (median of {ROUNDS}); without the ROS wheels' re-exec "
          f"{statistics.median(no_reexec):.3f} s")
    print(bytecode_note())
    failed = 0
    for name, extra in above.items():
        median = statistics.median(extra)
        ok = median <= TARGET_S
        failed += not ok
        print(f"  i3sa {name:<18} +{median:.3f} s CPU above it  {'ok' if ok else f'OVER the {TARGET_S} s target'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
