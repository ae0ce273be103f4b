"""The `i3sa` command line: a thin dispatcher over the subcommand modules in conductor/commands/."""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from robot_config import ConfigError

COMMANDS = (
    "conductor.commands.run",
    "conductor.commands.robots",
    "conductor.commands.schedule",
    "conductor.commands.db",
    "conductor.commands.sim",
    "conductor.commands.sessions",
    "conductor.commands.rank",
    "conductor.commands.report",
    "conductor.commands.export",
    "analysis.cli",
    "conductor.commands.analyze_session",
)


def build_parser() -> argparse.ArgumentParser:
    """The parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="i3sa",
        description="Run the I3SA (Increased Step Size Stability Assessment) protocol on a humanoid robot, "
        "record every trial, analyse the recordings and compare robots.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(name).add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status (2 for bad input)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["sim"]:
        # The simulator parses its own options (argparse cannot pass leading options through a subcommand).
        from sim.main import main as sim_main

        return sim_main(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"i3sa: bad robot config\n{exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # The reader went away (`i3sa schedule | head`): silence the final flush, exit quietly.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
