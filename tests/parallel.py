"""How the suite shares a machine between pytest-xdist workers (`make test` runs it with `-n N --dist loadgroup`).

- A test marked `alone` loads the machine itself or measures timing that other tests' load would change (CPU
  hogs, a sim that wants a core to itself, a freeze whose detection latency is bounded): no other worker's test
  runs beside it. Every other test holds the machine shared. Across the workers this is a readers-writer lock on
  two files of the run's directory (fcntl.flock); the turnstile makes new tests queue behind an `alone` test that
  waits, so back-to-back tests of the other workers cannot starve it.
- The tests of a module that share a module-scoped fixture (a recorded session, an analysed export) are one xdist
  group, so that one worker makes the fixture once instead of every worker making its own.
- Modules with `ros` or `alone` tests (minutes of sims and conductors) are scheduled first, then those with `slow`
  tests, then the rest: the long ones start early instead of forming the tail.
"""

from __future__ import annotations

import fcntl
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

TIERS = (("ros", "alone"), ("slow",))
"""Markers of the tests that take minutes, then seconds: their modules go first, in this order."""


@contextmanager
def machine_hold(directory: Path, alone: bool) -> Iterator[None]:
    """Hold the machine for one test: exclusively for an `alone` test, else shared with the other workers' tests."""
    directory.mkdir(parents=True, exist_ok=True)
    with open(directory / "turnstile.lock", "a") as turnstile, open(directory / "machine.lock", "a") as machine:
        fcntl.flock(turnstile, fcntl.LOCK_EX)
        try:
            fcntl.flock(machine, fcntl.LOCK_EX if alone else fcntl.LOCK_SH)
        finally:
            if not alone:
                fcntl.flock(turnstile, fcntl.LOCK_UN)
        try:
            yield
        finally:
            fcntl.flock(machine, fcntl.LOCK_UN)
            if alone:
                fcntl.flock(turnstile, fcntl.LOCK_UN)


def shares_a_module_fixture(item: pytest.Item) -> bool:
    """Whether the test uses a module-scoped fixture defined in its own module."""
    info, module = getattr(item, "_fixtureinfo", None), item.getparent(pytest.Module)
    if info is None or module is None:
        return False
    return any(d.scope == "module" and d.baseid == module.nodeid for defs in info.name2fixturedefs.values()
               for d in defs)


def group_module_fixtures(items: list[pytest.Item]) -> None:
    """Put each module whose tests share a module-scoped fixture in an xdist group of its own."""
    grouped = {item.getparent(pytest.Module).nodeid for item in items if shares_a_module_fixture(item)}
    for item in items:
        module = item.getparent(pytest.Module)
        if module is not None and module.nodeid in grouped and not item.get_closest_marker("xdist_group"):
            item.add_marker(pytest.mark.xdist_group(module.nodeid))


def heavy_modules_first(items: list[pytest.Item]) -> None:
    """Reorder `items` in place: modules by their heaviest tier of `TIERS` (those with none last), each module's
    tests in their order."""
    def module(item: pytest.Item) -> str | None:
        node = item.getparent(pytest.Module)
        return None if node is None else node.nodeid

    tier: dict[str | None, int] = {}
    for item in items:
        mine = next((k for k, names in enumerate(TIERS) if any(item.get_closest_marker(n) for n in names)), len(TIERS))
        tier[module(item)] = min(tier.get(module(item), len(TIERS)), mine)
    items.sort(key=lambda item: tier[module(item)])
