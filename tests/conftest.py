"""Shared fixtures: an isolated data directory and database per test, and a private ROS 2 domain per run."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import pytest

# tests/ is on sys.path for its conftest, also under a bare `pytest`
from parallel import group_module_fixtures, heavy_modules_first, machine_hold

from testkit.ros_domains import run_domain, worker_count
from testkit.shared_data import SHARED_DATA

# One DDS domain per test process (each xdist worker its own), localhost only, so parallel runs, the workers of
# one run and other machines never cross-talk.
os.environ["ROS_DOMAIN_ID"] = str(run_domain())
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_STATIC_PEERS", "127.0.0.1")
os.environ.pop("ROS_LOCALHOST_ONLY", None)
# A test without the data_dir fixture still never writes into the user's data directory (e.g. the trial cache),
# nor into another xdist worker's: one directory per run (inherited by the workers), one folder in it per worker.
_DATA_ROOT = os.environ.setdefault("I3SA_TEST_DATA_ROOT", tempfile.mkdtemp(prefix="i3sa-test-data-"))
os.environ["I3SA_DATA_DIR"] = os.path.join(_DATA_ROOT, os.environ.get("PYTEST_XDIST_WORKER", "main"))
os.makedirs(os.environ["I3SA_DATA_DIR"], exist_ok=True)


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the groups
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under pytest-xdist: module-fixture groups, and the modules of long tests first (see tests/parallel.py)."""
    if worker_count() > 1:
        group_module_fixtures(items)
        heavy_modules_first(items)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None):
    """Under pytest-xdist an `alone` test has the machine to itself, the others share it (tests/parallel.py)."""
    if worker_count() == 1:
        return (yield)
    with machine_hold(Path(_DATA_ROOT) / "machine", alone=item.get_closest_marker("alone") is not None):
        return (yield)


@pytest.fixture(autouse=True)
def _no_fake_link_left_publishing():
    """Close the fake links a test left open: a runner does not close a link it was given, and each one left
    would keep a thread publishing at 200 Hz for the rest of the run (load that later tests under load feel)."""
    yield
    module = sys.modules.get("tests.fake_link")
    if module is not None:
        module.close_all()


@pytest.fixture
def data_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh I3SA_DATA_DIR (and so a fresh SQLite database) for one test."""
    path = tmp_path / "i3sa-data"
    path.mkdir()
    monkeypatch.setenv("I3SA_DATA_DIR", str(path))
    monkeypatch.delenv("I3SA_DATABASE_URL", raising=False)
    return path


@pytest.fixture
def ros_env() -> dict[str, str]:
    """Environment for child processes that must share this run's ROS 2 domain."""
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    return env


@pytest.fixture
def shared_data() -> Path:
    """The real REEM-C recordings (`SHARED_DATA`); the test is skipped where they are absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared REEM-C data not found at {SHARED_DATA}")
    return SHARED_DATA


@pytest.fixture(params=["sqlite", "postgresql"])
def db_url(request, tmp_path: Path):
    """Each store test runs on SQLite and, where a server answers, on PostgreSQL."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'store.db'}"
        return
    from db_urls import postgres_database

    with postgres_database() as url:
        yield url
