"""`i3sa sim` / `python -m sim`: run the simulated biped as the ROS 2 node `walking_controller`.

Loads the robot config (a path or a name such as sim-reemc), builds the model, makes sure no other
walking_controller is on the ROS domain (exit 3 otherwise) and serves until SIGINT or SIGTERM (or, with
--exit-with-parent, until its parent process dies), then shuts its own rclpy context down cleanly and returns 0.
"""

from __future__ import annotations

import argparse
import gc
import os
import signal
import sys
import threading
from typing import TYPE_CHECKING

from robot_config.paths import DEFAULT_ROBOT
from sim.parent import ParentWatch

if TYPE_CHECKING:
    from sim.params import SimParams

EXIT_DUPLICATE = 3
DESCRIPTION = """Run the simulated biped (ROS 2 node walking_controller).

Sim time runs --speed times faster than the wall clock. When the CPU cannot keep that speed, or keeping it
would mean more than 20,000 messages a second (what a recording conductor on a small machine takes; 4x at
the default rates), the sim clock slips: stamps stay continuous on the sensor grid, sim time falls behind,
and the achieved real-time factor is published about once a second on /walking_controller/real_time_factor
(std_msgs/Float64MultiArray, [achieved, requested]) and warned about in the log. Exits with 3 when
another walking_controller is running on the ROS domain (ROS_DOMAIN_ID). It sends at the rate it promises
whatever a listener's lag, as a robot does; --pace-to-listener makes it slow down for a late recorder instead."""


def build_parser() -> argparse.ArgumentParser:
    """The command line of `i3sa sim`."""
    p = argparse.ArgumentParser(prog="i3sa sim", description=DESCRIPTION,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--robot", default=DEFAULT_ROBOT, help="robot config file or name (default %(default)s)")
    p.add_argument("--speed", type=float, default=1.0, help="sim seconds per wall-clock second (default 1)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default: the config's sim.seed)")
    p.add_argument("--pace-to-listener", action="store_true",
                   help="slow the sim clock (never below real time) while a recording conductor reports it is"
                        " behind on /i3sa/intake_lag; off by default: a real robot never slows down for a listener")
    p.add_argument("--exit-with-parent", action="store_true",
                   help="exit cleanly within about a second when the parent process dies (for child sims)")
    return p


def load(robot: str) -> tuple[object, SimParams]:
    """The sim model and parameters of a robot config; raises ConfigError/SimConfigError/SimModelError."""
    from robot_config.loader import load_robot_config
    from sim.model import load_sim_model
    from sim.params import SimConfigError, params_from_config

    loaded = load_robot_config(robot)
    params = params_from_config(loaded)
    sm = load_sim_model(loaded.model_path)
    if abs(sm.sensor_height - params.wrench_sensor_height) > 1e-6:
        raise SimConfigError(
            f"{loaded.path}: sim.wrench_sensor_height = {params.wrench_sensor_height} m, but the model"
            f" {loaded.model_path} has its ankle F/T frames {sm.sensor_height:.4f} m above the soles"
        )
    for key, frame in (("topics.left_wrench.sensor_frame", params.topics.left_sensor_frame),
                       ("topics.right_wrench.sensor_frame", params.topics.right_sensor_frame)):
        if not sm.model.existFrame(frame):
            raise SimConfigError(f"{loaded.path}: {key}: frame {frame!r} is not in the model {loaded.model_path}")
    if abs(sm.leg_length - params.leg_length) > 0.01:
        raise SimConfigError(
            f"{loaded.path}: leg_length = {params.leg_length} m, but the model {loaded.model_path} has"
            f" {sm.leg_length:.4f} m from sole to base_link"
        )
    return sm, params


def main(argv: list[str] | None = None) -> int:
    """Run the sim until SIGINT/SIGTERM; 0 on a clean stop, 2 on a bad config or argument, 3 on a duplicate."""
    args = build_parser().parse_args(argv)
    from robot_config.loader import ConfigError
    from sim.model import SimModelError
    from sim.params import SimConfigError

    parent = ParentWatch(args.exit_with_parent)
    if not 0 < args.speed < float("inf"):  # NaN fails too
        print(f"i3sa sim: --speed must be a positive number, got {args.speed:g}", file=sys.stderr)
        return 2
    try:
        sm, params = load(args.robot)
    except (ConfigError, SimConfigError, SimModelError) as exc:
        print(f"i3sa sim: {exc}", file=sys.stderr)
        return 2
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from sim.node import WalkingController
    from sim.probe import find_other

    seed = params.seed if args.seed is None else args.seed
    sys.setswitchinterval(0.001)  # let the streaming thread in while a trial is being generated
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    other = find_other(context)
    if other is not None:  # the line must not contain "ready" (conductor/run/sim_process.py waits for that word)
        domain = os.environ.get("ROS_DOMAIN_ID", "0")
        print(f"i3sa sim: another walking_controller is running on ROS_DOMAIN_ID={domain}"
              f" ({other.describe()}) — stop it or use another domain", file=sys.stderr, flush=True)
        context.try_shutdown()
        return EXIT_DUPLICATE
    stop = threading.Event()
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    executor = SingleThreadedExecutor(context=context)
    controller = WalkingController(context, sm, params, args.speed, seed, pace_to_listener=args.pace_to_listener)
    executor.add_node(controller.node)
    # Everything made so far (the model, rclpy, numpy) lives as long as the sim: out of the collector's sight,
    # a full collection no longer walks it while holding the GIL (~38 ms every ~13 s of streaming, measured,
    # in which neither a sample nor a command answer went out).
    gc.freeze()
    controller.start()
    print(f"i3sa sim: walking_controller ready ({args.robot}, {params.base_rate:g} Hz grid, speed {args.speed:g},"
          f" seed {seed})", flush=True)
    try:
        while not stop.is_set() and not parent.gone():
            executor.spin_once(timeout_sec=0.05)
        if parent.gone():
            print("i3sa sim: parent process gone, stopping", flush=True)
    finally:
        controller.quiesce()
        executor.shutdown(timeout_sec=5.0)
        controller.destroy()
        context.try_shutdown()
        for s, handler in previous.items():
            signal.signal(s, handler)
    print("i3sa sim: stopped", flush=True)
    return 0
