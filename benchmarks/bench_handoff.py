"""Planner handoff: receiving a planned trial through the pipe (the baseline) vs `sim.handoff`, beside a busy thread.

The sim's planning thread receives each planned trial (~15 MB of arrays) from the worker process while the
streaming thread keeps the GIL busy. Measured in this process, for both ways alternately: the time from asking
the worker for a trial to holding it, and the longest a third thread that wakes every millisecond was kept
from running. Target: the handoff receives at least 3x faster than the pipe.
"""

from __future__ import annotations

import sys
import threading
import time
from multiprocessing import get_context

import numpy as np

from sim import handoff

ROUNDS = 15
SAMPLES = 24_000  # a 24 s trial at 1 kHz: the paper's 20 % level of sim-reemc


def _trial() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    return {"q": rng.random((SAMPLES, 36)), "joint_vel": rng.random((SAMPLES, 30)),
            "wrench": rng.random((2, SAMPLES, 6)), "t": rng.random(SAMPLES)}


def _worker(conn, way: str) -> None:
    trial = _trial()
    while conn.recv() == "go":
        conn.send(trial) if way == "pipe" else handoff.send(conn, trial)


def receive(way: str) -> tuple[float, float]:
    """(median ms to receive a trial, worst ms a 1 ms sleeper waited) with a busy thread beside."""
    ctx = get_context("fork")
    ours, theirs = ctx.Pipe(duplex=True)
    proc = ctx.Process(target=_worker, args=(theirs, way), daemon=True)
    proc.start()
    stop = threading.Event()
    worst = [0.0]

    def busy() -> None:
        while not stop.is_set():
            sum(range(2000))

    def sleeper() -> None:
        last = time.perf_counter()
        while not stop.is_set():
            time.sleep(0.001)
            now = time.perf_counter()
            worst[0], last = max(worst[0], now - last), now

    threads = [threading.Thread(target=busy), threading.Thread(target=sleeper)]
    for t in threads:
        t.start()
    took = []
    try:
        for _ in range(ROUNDS):
            t0 = time.perf_counter()
            ours.send("go")
            trial = ours.recv() if way == "pipe" else handoff.recv(ours)
            float(trial["q"][::100, 0].sum())
            took.append(time.perf_counter() - t0)
            del trial
    finally:
        stop.set()
        for t in threads:
            t.join()
        ours.send("stop")
        proc.join(timeout=10)
    return 1000 * float(np.median(took)), 1000 * worst[0]


def main() -> int:
    """Print both ways twice, alternately; fail when the handoff is not at least 3x faster."""
    switch = sys.getswitchinterval()
    sys.setswitchinterval(0.001)  # as the sim runs (sim.main)
    try:
        runs = {"pipe": [], "handoff": []}
        for _ in range(2):
            for way in runs:
                runs[way].append(receive(way))
    finally:
        sys.setswitchinterval(switch)
    mb = sum(a.nbytes for a in _trial().values()) / 1e6
    for way, results in runs.items():
        print(f"{way:8s}: {mb:.0f} MB trial received in {min(r[0] for r in results):6.1f} ms (median of"
              f" {ROUNDS}, best run); a 1 ms sleeper waited at most {max(r[1] for r in results):5.1f} ms")
    ratio = min(r[0] for r in runs["pipe"]) / min(r[0] for r in runs["handoff"])
    print(f"handoff {ratio:.1f}x faster than the pipe (target >= 3x: {'met' if ratio >= 3 else 'MISSED'})")
    return 0 if ratio >= 3 else 1


if __name__ == "__main__":
    sys.exit(main())
