"""ROS 2 domain ids for the tests: one per pytest-xdist worker for the run, and fresh private ones per sim.

Under pytest-xdist every worker is a process with its own conductors, stand-in robots and sims, and two workers
on one domain would hear each other (a conductor refuses to start beside another, a sim beside another
controller). So worker N takes the run's base domain + N (the base is `ROS_DOMAIN_ID` as given, else a free id
drawn once by the controlling process, which the workers inherit), and the private domains 102..166 are dealt
out by worker index. Ids that some process on this machine already uses (another engineer's run) are skipped:
Fast DDS binds UDP ports 7400 + 250 * domain + 0..249 (the RTPS port mapping) for every participant.
"""

from __future__ import annotations

import os
import random
import time
from collections import deque
from pathlib import Path

RUN_DOMAINS = range(1, 101)
"""Where a run's base domain is drawn when `ROS_DOMAIN_ID` is not given (ids 1..100, one per worker upwards)."""
PRIVATE_DOMAINS = range(102, 167)
"""Where one sim and its listener get a domain of their own: above the run domains, below the 232 ids that
Fast DDS can map to ports."""
WORKER_DOMAINS = 8
"""Run domains one run takes from its base upwards: the controlling process cannot know `-n` when conftest is
imported, so a drawn base leaves room for 8 workers (worker 8 shares worker 0's domain, and so on)."""
BASE_ENV = "I3SA_TEST_BASE_DOMAIN"
"""The run's base domain, set by the first process that imports conftest and inherited by the xdist workers."""

_recent: deque[int] = deque(maxlen=8)


def worker_index() -> int:
    """This pytest-xdist worker's index (`gw3` -> 3); 0 outside xdist and in the controlling process."""
    name = os.environ.get("PYTEST_XDIST_WORKER", "")
    return int(name[2:]) if name.startswith("gw") and name[2:].isdigit() else 0


def worker_count() -> int:
    """How many xdist workers this run has (1 without xdist)."""
    count = os.environ.get("PYTEST_XDIST_WORKER_COUNT", "")
    return max(1, int(count)) if count.isdigit() else 1


def domains_in_use() -> set[int]:
    """Domains on which some process on this machine has a DDS participant, from its bound UDP ports."""
    ports: set[int] = set()
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local = line.split()[1]
            ports.add(int(local.rsplit(":", 1)[1], 16))
    return {(port - 7400) // 250 for port in ports if 7400 <= port < 7400 + 250 * 233}


def run_domain() -> int:
    """This process's domain for the run: the base (chosen once per run, see `BASE_ENV`) + the worker index."""
    base = os.environ.get(BASE_ENV)
    if base is None:
        base = os.environ.get("ROS_DOMAIN_ID") or str(_free_base())
        os.environ[BASE_ENV] = base
    return int(base) + worker_index() % WORKER_DOMAINS


def _free_base() -> int:
    """A base id whose `WORKER_DOMAINS` ids upwards no process on this machine uses (any base when none is free)."""
    used = domains_in_use()
    bases = range(RUN_DOMAINS.start, RUN_DOMAINS.stop - WORKER_DOMAINS + 1)
    free = [b for b in bases if not used & set(range(b, b + WORKER_DOMAINS))]
    return random.Random(time.time_ns() ^ os.getpid()).choice(free or bases)


def private_domain() -> int:
    """A fresh domain for one sim and its listener: one of this worker's share of `PRIVATE_DOMAINS` that no
    process uses and this worker has not used lately (what a killed process left in DDS stays out of it)."""
    share = PRIVATE_DOMAINS[worker_index() % worker_count()::worker_count()]
    used = domains_in_use()
    rng = random.Random(time.time_ns() ^ os.getpid())
    fresh = [d for d in share if d not in used and d not in _recent]
    free = fresh or [d for d in share if d not in used] or list(share)
    domain = rng.choice(free)
    _recent.append(domain)
    return domain
