"""TUI responsiveness: key press -> screen answer latency while a trial records 4 topics at 1 kHz.

The real app (headless Textual, 80x24) runs a session against the fake robot of tests/fake_robot.py publishing
joint states, both foot wrenches and the IMU at 1 kHz each; during a long trial `?` is pressed repeatedly and
the time from the key event (delivered as the terminal driver delivers it) to the first screen refresh that
shows the help screen is measured (then escape).
The same is measured with the robot connected but idle (no recording), and the ratio is reported.
Target (issue 5): median < 100 ms while recording.
"""

from __future__ import annotations

import asyncio
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
PRESSES = 40
RATE_HZ = 1000.0


def bench_config(directory: Path) -> Path:
    """sim-reemc with only the 4 fake-robot topics and a long walk (59 steps of 1 s); link-loss after 2 s."""
    configs = ROOT / "configs" / "robots"
    data = yaml.safe_load((configs / "sim-reemc.yaml").read_text())
    data["name"] = "bench-tui"
    data["model"]["file"] = str(configs / "models" / "sim_biped.urdf")
    data["topics"]["extra"] = []
    data["protocol"]["distance"] = 10.0  # 59 steps of 1 s: the trial outlasts the measurement
    for role in ("joint_states", "left_wrench", "right_wrench", "imu"):
        data["topics"][role]["max_silence"] = 2.0  # other jobs on a shared machine must not end the trial
    path = directory / "bench-tui.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


async def until(pilot, condition, timeout: float, what: str) -> None:
    """Let the app run until `condition()` holds (pilot-driven set-up steps only)."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            stack = [type(s).__name__ for s in pilot.app.screen_stack]
            notes = [n.message for n in pilot.app._notifications]
            notes += [f"{s.detected}: {s.detail}" for s in pilot.app.screen_stack if hasattr(s, "detected")]
            raise TimeoutError(f"timed out waiting for {what} (screens {stack}, notifications {notes})")
        await pilot.pause(0.01)


def send_key(app, key: str, char: str | None) -> None:
    """Deliver a key the way the terminal driver does (Pilot.press would also wait for an idle CPU)."""
    from textual import events

    event = events.Key(key, char)
    event.set_sender(app)
    app._driver.send_message(event)


async def poll(condition, timeout: float, what: str) -> None:
    """Wait on `condition()` with 1 ms resolution, without waiting for an idle CPU."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out waiting for {what}")
        await asyncio.sleep(0.001)


async def key_latencies(app, n: int) -> list[float]:
    """Seconds from the `?` key event to the first refresh of the help screen it opens, `n` times."""
    from conductor.tui.screens.help import HelpScreen

    out = []
    for _ in range(n):
        painted = asyncio.Event()
        t_paint = [0.0]

        def mark(t_paint: list[float] = t_paint, painted: asyncio.Event = painted) -> None:  # bound per key press
            t_paint[0] = time.perf_counter()
            painted.set()

        t0 = time.perf_counter()
        send_key(app, "question_mark", "?")
        await poll(lambda: isinstance(app.screen, HelpScreen), 5, "the help screen")
        app.screen.call_after_refresh(mark)
        await asyncio.wait_for(painted.wait(), 5)
        out.append(t_paint[0] - t0)
        send_key(app, "escape", "\x1b")
        await poll(lambda: not isinstance(app.screen, HelpScreen), 5, "the help screen closed")
        await asyncio.sleep(random.uniform(0.05, 0.15))
    return out


async def session(config: Path) -> tuple[list[float], list[float], int]:
    """(idle latencies, recording latencies, messages recorded) for one app session."""
    from conductor.tui.app import I3saApp
    from conductor.tui.screens.preflight import PreflightScreen
    from conductor.tui.screens.start import StartScreen
    from conductor.tui.screens.trial import TrialScreen
    from db.store import Store

    store = Store.open()
    app = I3saApp(store=store, robot="bench-tui", operator="bench")
    try:
        async with app.run_test(size=(80, 24)) as pilot:
            await until(pilot, lambda: isinstance(app.screen, StartScreen), 20, "the start screen")
            assert app.screen.selected_robot().name == "bench-tui"
            await pilot.press("ctrl+n")
            await until(pilot, lambda: isinstance(app.screen, PreflightScreen) and app.screen.view.ready, 60,
                        "a passing pre-flight")
            await pilot.press("enter")
            await until(pilot, lambda: isinstance(app.screen, TrialScreen) and app.screen.phase == "ready", 20,
                        "the trial screen")
            idle = await key_latencies(app, PRESSES // 2)
            for key in ("1", "2", "3"):
                send_key(app, key, key)
            send_key(app, "enter", "\r")
            await until(pilot, lambda: app.trial_screen.phase == "recording", 20, "the recording")
            t_rec = time.perf_counter()
            recording = await key_latencies(app, PRESSES)
            assert app.trial_screen.phase == "recording", (
                f"the trial ended before the measurement did ({time.perf_counter() - t_rec:.1f} s)")
            running = app.session.runner._running
            recorded = sum(running.recorder.counts.values()) if running else 0
            await pilot.press("ctrl+q")
            await until(pilot, lambda: app.screen.__class__.__name__ == "OutcomeModal", 20, "the outcome")
            await pilot.press("enter")
            await until(pilot, lambda: not app.is_running, 30, "the app to quit")
    finally:
        store.close()
    return idle, recording, recorded


def main() -> int:
    """Run the measurement and print the figures."""
    work = Path(tempfile.mkdtemp(prefix="i3sa-bench-tui-"))
    env = dict(os.environ, ROS_DOMAIN_ID=os.environ.get("ROS_DOMAIN_ID", str(random.randint(60, 100))),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_STATIC_PEERS="127.0.0.1",
               I3SA_DATA_DIR=str(work / "data"), I3SA_CONFIG_DIR=str(work), PYTHONUNBUFFERED="1")
    env.pop("ROS_LOCALHOST_ONLY", None)
    os.environ.update(env)
    config = bench_config(work)
    robot = subprocess.Popen([sys.executable, str(ROOT / "tests" / "fake_robot.py"), "--rate", f"{RATE_HZ:g}"],
                             env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    try:
        idle, recording, recorded = asyncio.run(session(config))
    finally:
        robot.terminate()
        robot.wait(timeout=10)
    med_idle, med_rec = statistics.median(idle), statistics.median(recording)
    p90 = sorted(recording)[int(0.9 * (len(recording) - 1))]
    print(f"key -> screen latency, robot idle:        median {med_idle * 1e3:6.1f} ms over {len(idle)} presses")
    print(f"key -> screen latency, recording 4x1 kHz: median {med_rec * 1e3:6.1f} ms, p90 {p90 * 1e3:6.1f} ms "
          f"over {len(recording)} presses ({recorded} messages recorded meanwhile)")
    print(f"ratio recording / idle: {med_rec / med_idle:.2f}; target median < 100 ms: "
          f"{'met' if med_rec < 0.1 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
