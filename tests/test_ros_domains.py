"""The tests' ROS domain ids: one per xdist worker, private ones dealt out by worker, ids in use skipped."""

from __future__ import annotations

import os
import socket

import pytest

from testkit import ros_domains
from testkit.ros_domains import PRIVATE_DOMAINS, domains_in_use, private_domain, run_domain


def test_this_process_is_on_its_workers_run_domain():
    base = int(os.environ[ros_domains.BASE_ENV])
    assert os.environ["ROS_DOMAIN_ID"] == str(base + ros_domains.worker_index())


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_each_worker_has_a_run_domain_and_private_domains_of_its_own(monkeypatch, workers):
    monkeypatch.setenv(ros_domains.BASE_ENV, "42")
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", str(workers))
    runs, privates = [], []
    for index in range(workers):
        monkeypatch.setenv("PYTEST_XDIST_WORKER", f"gw{index}")
        runs.append(run_domain())
        privates.append({private_domain() for _ in range(40)})
    assert runs == list(range(42, 42 + workers))
    for index, mine in enumerate(privates):
        assert mine <= set(PRIVATE_DOMAINS)
        assert not mine & set().union(*privates[:index], *privates[index + 1:]), "two workers share a domain"


def test_consecutive_private_domains_differ(monkeypatch):
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", "2")
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw1")
    picks = [private_domain() for _ in range(8)]
    assert len(set(picks)) == len(picks), picks


def test_a_domain_with_a_bound_rtps_port_is_in_use_and_not_handed_out(monkeypatch):
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", str(len(PRIVATE_DOMAINS) - 1))
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw0")  # a share of two ids: the first and the last
    taken, other = PRIVATE_DOMAINS[0], PRIVATE_DOMAINS[-1]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            sock.bind(("127.0.0.1", 7400 + 250 * taken + 10))  # a participant's unicast metatraffic port
        except OSError:
            pytest.skip(f"a port of domain {taken} is bound by another process")
        used = domains_in_use()
        assert taken in used
        if other in used:
            pytest.skip(f"domain {other} is in use by another process")
        assert {private_domain() for _ in range(6)} == {other}
