"""`i3sa run`: conduct the protocol on whatever robot answers on the ROS graph (the TUI, or --headless --auto)."""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
import threading
from collections.abc import Callable

from conductor.commands.extras import require_ros
from conductor.run.preflight_wait import DUPLICATE_GRACE_S, REPORT_EVERY_S, WAIT_S
from robot_config.paths import DEFAULT_ROBOT, data_dir

log = logging.getLogger("i3sa.run")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `i3sa run`."""
    parser = sub.add_parser("run", help="conduct an I3SA session (operator UI, or headless)",
                            description="Conduct an I3SA session: record every trial, keep the records.")
    parser.add_argument("--robot", default=DEFAULT_ROBOT, help="robot config name or path (default %(default)s)")
    parser.add_argument("--operator", default=os.environ.get("USER", ""), help="who runs the session")
    parser.add_argument("--with-sim", action="store_true", help="start `i3sa sim` for this robot as a child")
    parser.add_argument("--sim-speed", type=float, default=1.0, help="speed factor of the simulator")
    parser.add_argument("--headless", action="store_true", help="no UI (needs --auto)")
    parser.add_argument("--auto", action="store_true", help="accept detected outcomes and confirm resets")
    parser.add_argument("--wait", type=float, default=WAIT_S, metavar="SECONDS",
                        help="headless: before each trial, how long to wait for a robot that is not ready (topics "
                        f"silent, services not offered yet), saying every {REPORT_EVERY_S:g} s what is missing, "
                        "before ending with exit status 1 (default %(default)g). What waiting will not fix (too "
                        "little free disk for the trial's bag, a topic of the wrong type) ends the run at once, a "
                        f"second robot or conductor on the ROS domain after {DUPLICATE_GRACE_S:g} s (a robot killed "
                        "a moment ago stays visible that long)")
    parser.add_argument("--session", default=None, help="resume this session id")
    parser.add_argument("--bag-compression", choices=("zstd", "none"),
                        help="MCAP chunk compression of the trial bags (default zstd, or $I3SA_BAG_COMPRESSION)")
    parser.add_argument("--no-analysis", action="store_true",
                        help="do not start `i3sa analyze --session` when the protocol concludes")
    parser.add_argument("--accept-config-change", action="store_true",
                        help="with --session: continue although the robot config changed since the session was "
                        "recorded (the changed keys and the new config are recorded in the session)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the session the arguments ask for; returns the exit status (0 when the protocol concluded)."""
    from robot_config import load_robot_config

    if not require_ros("run"):
        return 2
    if args.bag_compression:
        os.environ["I3SA_BAG_COMPRESSION"] = args.bag_compression  # read by every TrialRecorder of this run
    loaded = load_robot_config(args.robot)
    refuse_before_session(args, loaded)
    if not args.headless:
        return _run_tui(args, loaded)
    if not args.auto:
        print("i3sa run: --headless needs --auto (there is no other operator without the UI)", file=sys.stderr)
        return 2
    if args.wait <= 0:
        print(f"i3sa run: --wait must be positive, got {args.wait:g}", file=sys.stderr)
        return 2
    if args.with_sim and not 0 < args.sim_speed < float("inf"):  # NaN fails too
        print(f"i3sa run: --sim-speed must be positive, got {args.sim_speed}", file=sys.stderr)
        return 2
    if not args.operator:
        print("i3sa run: give --operator", file=sys.stderr)
        return 2
    return _run_headless(args, loaded)


def refuse_before_session(args: argparse.Namespace, loaded) -> None:
    """Raise now, as a one-line `I3saError` (exit status 2), what would fail later: a model that does not fit the
    config, a database or data directory that cannot take records, a resume with a changed config not accepted."""
    from analysis.model_check import check_model
    from conductor.run.config_change import check_resume_config
    from db.engine import not_writable
    from db.errors import ReadOnlyDatabase
    from db.store import Store

    check_model(loaded)
    why = not_writable(data_dir() / "sessions")
    if why:
        raise ReadOnlyDatabase(f"the data directory {data_dir()} is read-only ({why}): `i3sa run` records there; the "
                               "query commands (sessions, trials, show, rank, report, export) still work")
    store = Store.open()
    try:
        store.check_writable()
        if args.session and not args.accept_config_change:
            check_resume_config(store, args.session, loaded, accept=False)
    finally:
        store.close()


def _sim(args, loaded):
    from conductor.run.sim_process import SimProcess

    log = data_dir() / "logs" / "sim.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    return SimProcess(loaded.path, args.sim_speed, log_path=log)


def _start_sim(args, loaded):
    """Start the simulator child and wait for its ready line; False (after saying why) when it does not start."""
    sim = _sim(args, loaded).start()
    try:
        problem = sim.wait_ready()
    except BaseException:
        sim.stop()
        raise
    if problem is None:
        return sim
    sim.stop()
    print(f"i3sa run: the simulator did not start: {problem}", file=sys.stderr)
    return False


def _run_tui(args: argparse.Namespace, loaded) -> int:
    from conductor.tui.app import run_app

    sim = _start_sim(args, loaded) if args.with_sim else None
    if sim is False:
        return 2
    try:
        return run_app(args)  # it logs to <data dir>/logs/run.log: the UI owns the terminal
    finally:
        if sim:
            sim.stop()


def _run_headless(args: argparse.Namespace, loaded) -> int:
    from conductor.run.autopilot import Autopilot, summary_lines
    from conductor.run.session import SessionRunner

    stop = threading.Event()
    runner = SessionRunner(loaded, args.operator, session_id=args.session,
                           accept_config_change=args.accept_config_change)
    if not args.no_analysis:
        analyze_when_concluded(runner)

    def on_signal(signum, _frame) -> None:
        if not stop.is_set():
            log.warning("signal %s: stopping", signal.Signals(signum).name)
            stop.set()
            runner.stop("signal")

    sim = _start_sim(args, loaded) if args.with_sim else None
    if sim is False:
        return 2
    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    if sim:
        threading.Thread(target=_watch_sim, args=(sim, stop, runner), daemon=True).start()
    concluded = False
    pilot = None
    try:
        pilot = Autopilot(runner, out=lambda line: print(line, flush=True), stop=stop, warn=log.warning,
                          fail=log.error, wait_s=args.wait)
        runner.open()  # a RunnerError (a session that cannot open) is exit status 2, after the cleanup below
        concluded = pilot.run()
        for line in summary_lines(runner):
            print(line, flush=True)
    finally:
        runner.close()
        if sim:
            sim.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if concluded:
        return 0
    return 1 if sim_failed(sim) or (pilot is not None and pilot.gave_up) or not stop.is_set() else 130


def sim_failed(sim) -> bool:
    """Whether the simulator child exited on its own before the end."""
    return sim is not None and getattr(sim, "exited_early", False)


def _watch_sim(sim, stop: threading.Event, runner) -> None:
    """End the headless run if the simulator child dies (a bad config would otherwise make us wait forever).

    An exit that the conductor asked for (`SimProcess.stop`, at the end of the run) is not a death: it is
    neither logged as an error nor followed by a stop the sim can no longer confirm.
    """
    while not stop.is_set():
        code = sim.process.poll()
        if code is not None and sim.stopping:
            return
        if code is not None:
            sim.exited_early = True
            log.error("the simulator exited with status %s (log: %s)", code, sim.log_path)
            stop.set()
            runner.stop("simulator exited")
            return
        stop.wait(0.5)


def analyze_when_concluded(runner, start: Callable[[str], object] | None = None) -> Callable:
    """Subscribe to a `conductor.run.session.SessionRunner`: when its protocol concludes, start the session's analysis.

    The headless runner's glue between the two rooms; returns the callback (to unsubscribe). `start` is injectable for tests.
    """
    from conductor.results.analysis_service import start_background_analysis
    from conductor.run.session_events import ProtocolConcluded

    start = start or start_background_analysis

    def on_event(event) -> None:
        if isinstance(event, ProtocolConcluded):
            start(runner.session_id)

    runner.subscribe(on_event)
    return on_event
