"""`i3sa sim` runs the simulated biped (a real ROS 2 node) in this process; the options are the simulator's own."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Listed for `i3sa --help`; `conductor.cli.main` hands `i3sa sim ...` to `sim.main.main` unparsed."""
    sub.add_parser("sim", help="run the simulated robot (a ROS 2 walking_controller node); see `i3sa sim --help`",
                   add_help=False)
