"""The `i3sa` command line: a thin dispatcher over the subcommand modules in conductor/commands/."""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from conductor import log_setup
from conductor.commands.extras import require_ros
from conductor.text_safety import safe_output
from i3sa_errors import I3saError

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
    "conductor.commands.analyze",
    "conductor.commands.completion",
)


def version_text() -> str:
    """`i3sa X.Y.Z (analysis A.B.C)`: the installed distribution's version and the analysis version of results."""
    from importlib.metadata import PackageNotFoundError, version

    import analysis

    try:
        installed = version("i3sa")
    except PackageNotFoundError:
        installed = "(not installed)"
    return f"i3sa {installed} (analysis {analysis.__version__})"


def build_parser() -> argparse.ArgumentParser:
    """The parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="i3sa",
        description="Run the I3SA (Increased Step Size Stability Assessment) protocol on a humanoid robot, "
        "record every trial, analyse the recordings and compare robots.",
        epilog="Warnings and faults are logged with a timestamp on stderr; -v/-q go before COMMAND.",
    )
    parser.add_argument("--version", action="version", version=version_text())
    loud = parser.add_mutually_exclusive_group()
    loud.add_argument("-v", "--verbose", action="count", default=0, help="log more (-v info, -vv debug)")
    loud.add_argument("-q", "--quiet", action="store_true", help="log errors only")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(name).add_parser(sub)
    return parser


def _sim_args(argv: list[str]) -> tuple[list[str], list[str]] | None:
    """(global options, simulator options) when the command is `sim`, else None.

    The simulator parses its own options (argparse cannot pass leading options through a subcommand).
    """
    for i, arg in enumerate(argv):
        if not arg.startswith("-"):
            return (argv[:i], argv[i + 1:]) if arg == "sim" else None
    return None


def command_name(args: argparse.Namespace) -> str:
    """The command as typed, with its action when it has one (`db current`, `robots check`)."""
    return " ".join(str(part) for part in (args.command, getattr(args, "action", None)) if part)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status (2 for bad input or any `I3saError`)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    sim = _sim_args(argv)
    args = parser.parse_args(sim[0] + ["sim"] if sim else argv)
    log_setup.configure(-1 if args.quiet else args.verbose)
    if sim:
        from sim.main import build_parser as sim_parser
        from sim.main import main as sim_main

        sim_parser().parse_args(sim[1])  # --help and bad options answered before asking for ROS
        if not require_ros("sim"):
            return 2
        return sim_main(sim[1])
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    with safe_output():  # whatever a command prints, a string from outside cannot steer the terminal
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    """Run the parsed command: an `I3saError` is its message and exit status 2."""
    try:
        return int(args.func(args) or 0)
    except I3saError as exc:
        print(f"i3sa {command_name(args)}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # The reader went away (`i3sa schedule | head`): silence the final flush, exit quietly.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
