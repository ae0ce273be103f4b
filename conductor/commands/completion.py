"""`i3sa completion bash|zsh` prints the shell completion script, generated from the command line itself."""

from __future__ import annotations

import argparse

SHELLS = ("bash", "zsh")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `completion`."""
    parser = sub.add_parser("completion", help="print the shell completion script (bash or zsh)",
                            description="Print the completion script of i3sa for SHELL. bash: "
                            "`source <(i3sa completion bash)` (e.g. in ~/.bashrc); zsh: after compinit, "
                            "`source <(i3sa completion zsh)`, or save it as _i3sa in a directory of $fpath.")
    parser.add_argument("shell", choices=SHELLS, help="the shell")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the script for `args.shell`."""
    from conductor.cli import build_parser
    from conductor.completion import SCRIPTS, command_tree
    from sim.main import build_parser as sim_parser

    print(SCRIPTS[args.shell](command_tree(build_parser(), {"sim": sim_parser()})), end="")
    return 0
