"""Every `I3saError` crosses a process boundary intact: raised in a real `ProcessPoolExecutor` worker, it arrives
in the parent as the same class with the same message and attributes (not as `BrokenProcessPool`).

The subclasses are discovered, not listed: every module of the project's packages is imported and
`I3saError.__subclasses__()` walked recursively, so a new error is covered the day it is written. One whose
constructor takes more than its message needs its arguments in `ARGUMENTS` (the test says so when one lacks them).
"""

from __future__ import annotations

import importlib
import pkgutil
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from i3sa_errors import I3saError, user_message
from robot_config.loader import ConfigProblem

PACKAGES = ("i3sa_errors", "analysis", "db", "robot_config", "conductor", "sim")

ARGUMENTS = {
    "analysis.sources.errors.SourceError": (Path("/bags/20.0/1"), "topic /left_ankle_ft has 1 message(s)"),
    "robot_config.loader.ConfigError": (Path("configs/robots/x.yaml"), [
        ConfigProblem("leg_length", 4, "expected a positive number"), ConfigProblem("", None, "not a mapping")]),
}
"""Constructor arguments of the errors built from more than a message, by `module.QualName`."""


def _name(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def _subclasses(cls: type) -> list[type]:
    found = []
    for sub in cls.__subclasses__():
        found += [sub, *_subclasses(sub)]
    return found


def every_error_class() -> list[type[I3saError]]:
    """`I3saError` and each of its subclasses, after importing every module of the project's packages."""
    for package in PACKAGES:
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, f"{package}."):
            if not info.name.endswith(".__main__"):
                importlib.import_module(info.name)
    classes = {_name(c): c for c in [I3saError, *_subclasses(I3saError)] if not c.__module__.startswith("tests")}
    return [classes[name] for name in sorted(classes)]


def arguments(cls: type) -> tuple:
    """The arguments to build `cls` with: its entry in `ARGUMENTS`, else one message naming it."""
    if _name(cls) in ARGUMENTS:
        return ARGUMENTS[_name(cls)]
    assert "__init__" not in cls.__dict__, f"{_name(cls)} has its own __init__: add its arguments to ARGUMENTS"
    return (f"{cls.__name__}: something at /a/path went wrong",)


def raise_error(module: str, qualname: str, args: tuple) -> None:
    """Raise the error `module.qualname(*args)` (a worker's task)."""
    cls = importlib.import_module(module)
    for part in qualname.split("."):
        cls = getattr(cls, part)
    raise cls(*args)


CLASSES = every_error_class()


def test_the_project_errors_are_found():
    names = {_name(c) for c in CLASSES}
    assert {"analysis.sources.errors.SourceError", "robot_config.loader.ConfigError", "db.errors.DatabaseBusy",
            "conductor.results.eurobench.dataset.ExportError", "conductor.run.recovery.RecoveryError"} <= names
    assert set(ARGUMENTS) <= names


def test_every_error_raised_in_a_worker_arrives_whole():
    with ProcessPoolExecutor(max_workers=2) as pool:
        futures = {cls: pool.submit(raise_error, cls.__module__, cls.__qualname__, arguments(cls)) for cls in CLASSES}
        for cls, future in futures.items():
            sent = cls(*arguments(cls))
            with pytest.raises(cls) as info:
                future.result(timeout=60)
            got = info.value
            assert type(got) is cls
            assert str(got) == str(sent) and got.args == sent.args, _name(cls)
            assert vars(got) == vars(sent), _name(cls)
            assert user_message(got) == str(sent)


def test_source_and_config_errors_keep_their_parts():
    with ProcessPoolExecutor(max_workers=1) as pool:
        source = pool.submit(raise_error, "analysis.sources.errors", "SourceError", ARGUMENTS[
            "analysis.sources.errors.SourceError"]).exception(timeout=60)
        config = pool.submit(raise_error, "robot_config.loader", "ConfigError", ARGUMENTS[
            "robot_config.loader.ConfigError"]).exception(timeout=60)
    assert (source.where, source.problem) == ("/bags/20.0/1", "topic /left_ankle_ft has 1 message(s)")
    assert str(source) == "/bags/20.0/1: topic /left_ankle_ft has 1 message(s)"
    assert config.path == Path("configs/robots/x.yaml") and config.problems[0].key == "leg_length"
    assert str(config).splitlines() == ["configs/robots/x.yaml:4: leg_length: expected a positive number",
                                        "configs/robots/x.yaml: not a mapping"]


def test_an_unexpected_error_is_shown_without_its_class_name():
    assert user_message(KeyError("left")) == "internal error: 'left'"
    assert "Error" not in user_message(RuntimeError())
