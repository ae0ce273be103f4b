"""`i3sa sim` runs the simulated biped (a real ROS 2 node) in this process; options are the simulator's."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("sim", help="run the simulated robot (a ROS 2 walking_controller node)",
                            add_help=False, description="Run the simulated biped; see `i3sa sim --help`.")
    parser.add_argument("args", nargs=argparse.REMAINDER)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sim.main import main

    return main(args.args)
