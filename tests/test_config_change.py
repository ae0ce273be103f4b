"""Resuming a session with an edited config: refused with the changed keys listed, or continued and recorded."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conductor.cli import main
from conductor.run.config_change import ConfigChangeRefused
from conductor.run.session import Phase, SessionRunner
from db.store import Store
from robot_config.config_diff import WHOLE_FILE, changed_keys
from robot_config.loader import parse_robot_config
from robot_config.paths import SHIPPED_CONFIGS
from tests.fake_link import FakeLink
from tests.test_session import short_config
from tests.waiting import wait_until


def test_changed_keys_compares_values_not_text():
    text = (SHIPPED_CONFIGS / "reemc.yaml").read_text()
    assert changed_keys(text, text + "\n# a comment\n") == []
    edited = text.replace("leg_length: 0.8585", "leg_length: 0.86").replace("0.40: 1.15", "0.40: 1.2")
    assert changed_keys(text, edited) == ["leg_length", "step_times.0.4"]
    assert changed_keys(text, text + "gravity: 9.8\n") == ["gravity"]
    assert changed_keys("name: [", text) == [WHOLE_FILE]


def _recorded_session(tmp_path: Path, store: Store):
    """A session opened and closed once with the short sim-reemc config; returns (loaded config, session id)."""
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", store=store, link=FakeLink(loaded.config, []))
    runner.open()
    runner.close()
    return loaded, runner.session_id


def _edited(loaded, old: str, new: str):
    text = loaded.text.replace(old, new)
    assert text != loaded.text
    loaded.path.write_text(text)
    return parse_robot_config(text, loaded.path)


def test_resume_with_a_changed_config_is_refused_naming_the_keys(tmp_path, data_dir):
    store = Store.open()
    try:
        loaded, session_id = _recorded_session(tmp_path, store)
        edited = _edited(loaded, "tilt_threshold_deg: 45", "tilt_threshold_deg: 30")
        runner = SessionRunner(edited, "op", session_id=session_id, store=store, link=FakeLink(edited.config, []))
        with pytest.raises(ConfigChangeRefused, match=r"changed: fall_detection\.tilt_threshold_deg.*--accept-config-change"):
            runner.open()
        assert [e.kind for e in store.events(session_id)].count("config_changed") == 0
    finally:
        store.close()


def test_accepted_config_change_continues_and_records_the_new_snapshot(tmp_path, data_dir):
    store = Store.open()
    try:
        loaded, session_id = _recorded_session(tmp_path, store)
        edited = _edited(loaded, "tilt_threshold_deg: 45", "tilt_threshold_deg: 30")
        runner = SessionRunner(edited, "op", session_id=session_id, store=store, link=FakeLink(edited.config, []),
                               accept_config_change=True)
        opened = runner.open()
        runner.close()
        assert opened.resumed
        session = store.get_session(session_id)
        assert session.robot.config_snapshot == edited.text
        change = [e for e in store.events(session_id) if e.kind == "config_changed"]
        assert len(change) == 1
        assert json.loads(change[0].payload)["changed"] == ["fall_detection.tilt_threshold_deg"]
        again = SessionRunner(edited, "op", session_id=session_id, store=store, link=FakeLink(edited.config, []))
        again.open()  # the recorded snapshot is the new config now: no refusal
        again.close()
    finally:
        store.close()


def test_a_change_that_drops_a_level_the_session_reached_is_refused_even_when_accepted(tmp_path, data_dir):
    store = Store.open()
    try:
        loaded = short_config(tmp_path)
        runner = SessionRunner(loaded, "op", store=store, link=FakeLink(loaded.config, ["success"] * 3))
        runner.open()
        for _ in range(3):
            runner.wait_until_ready(5)
            runner.start_trial().result(5)
            wait_until(lambda: runner.phase is Phase.ENDED)
            runner.enter_outcome("success").result(5)
            runner.confirm_reset().result(5)
        assert runner.current.level.index == 1
        runner.close()
        edited = _edited(loaded, "  max_ratio: 0.3", "  max_ratio: 0.2")
        resumed = SessionRunner(edited, "op", session_id=runner.session_id, store=store,
                                link=FakeLink(edited.config, []), accept_config_change=True)
        with pytest.raises(ConfigChangeRefused, match="has 1 levels, but the session already reached level 2"):
            resumed.open()
    finally:
        store.close()


def test_cli_resume_with_a_changed_config_exits_2_listing_the_keys(tmp_path, data_dir, capsys):
    store = Store.open()
    try:
        loaded, session_id = _recorded_session(tmp_path, store)
    finally:
        store.close()
    _edited(loaded, "tilt_threshold_deg: 45", "tilt_threshold_deg: 30")
    code = main(["run", "--robot", str(loaded.path), "--session", session_id, "--headless", "--auto",
                 "--operator", "op", "--no-analysis"])
    err = capsys.readouterr().err
    assert code == 2
    assert "changed: fall_detection.tilt_threshold_deg" in err and "--accept-config-change" in err
