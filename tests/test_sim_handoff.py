"""The planner's handoff: arrays cross between processes through a memory file, intact, with no descriptor left."""

from __future__ import annotations

import gc
import os
import threading
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np

from sim import handoff
from sim.planner import Planner


@dataclass(frozen=True)
class Plan:
    name: str
    q: np.ndarray
    wrench: np.ndarray
    strided: np.ndarray


def _plan(context: str, scale: float, n: int) -> Plan:
    q = np.arange(n * 7, dtype=float).reshape(n, 7) * scale
    return Plan(f"plan x{scale:g}", q, np.full((2, n, 6), scale), q[::3, 1])


def _fails(context: str) -> None:
    raise ValueError(f"cannot plan ({context})")


def _open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def test_a_plan_survives_the_handoff_between_processes_and_is_writable() -> None:
    a, b = get_context("fork").Pipe(duplex=True)
    plan = _plan("", 0.5, 2000)
    child = get_context("fork").Process(target=lambda: handoff.send(b, handoff.recv(b)), daemon=True)
    child.start()
    before = _open_fds()
    handoff.send(a, plan)
    back = handoff.recv(a)
    child.join(timeout=30)
    assert back.name == plan.name
    for field in ("q", "wrench", "strided"):
        np.testing.assert_array_equal(getattr(back, field), getattr(plan, field))
    back.q[0, 0] = -1.0  # a private mapping: writable, and the sender's array is untouched
    assert plan.q[0, 0] == 0.0
    del back
    gc.collect()
    assert _open_fds() == before, "every descriptor of the handoff is closed once its arrays are gone"


def test_the_planner_hands_back_results_and_errors() -> None:
    planner = Planner(("ctx",), "test-planner")
    results: list[tuple[int, object, str | None]] = []
    done = threading.Event()

    def keep(token, result, error) -> None:
        results.append((token, result, error))
        done.set()

    token = planner.submit(_plan, (2.0, 500), keep)
    assert done.wait(60), "the plan came back"
    [(got, plan, error)] = results
    assert (got, error, plan.name) == (token, None, "plan x2")
    np.testing.assert_array_equal(plan.q, _plan("", 2.0, 500).q)
    done.clear()
    token = planner.submit(_fails, (), keep)
    assert done.wait(60), "the failure came back"
    assert results[1] == (token, None, "ValueError: cannot plan (ctx)")
