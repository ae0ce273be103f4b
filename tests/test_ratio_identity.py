"""Levels 0.200 and 0.205 (a protocol with a 0.005 increment, which the schema allows) stay two levels wherever
a ratio is written and read back: the bag directory, the bag's custom data and annotations, the stored events,
the analysis output's level directories and the percentages printed."""

from __future__ import annotations

import json
from pathlib import Path

from analysis.outcomes import EVENTS_TOPIC
from analysis.pi_export import level_name
from analysis.ratios import percent, percent_text, ratio_text
from analysis.sources.bag import annotated_meta, recording_meta
from analysis.trial_facts import recording_facts
from conductor.run.autopilot import Autopilot
from conductor.run.protocol import schedule_for
from conductor.run.recorder import trial_bag_path
from conductor.run.session import SessionRunner
from db.store import Store
from i3sa_records.event_kinds import EventKind
from i3sa_records.events import message_events, readable_events
from robot_config.loader import parse_robot_config
from tests.fake_link import FakeLink

REPO = Path(__file__).resolve().parent.parent


def fine_config(tmp_path: Path):
    """sim-reemc with a 0.6 m walk and two levels 0.005 apart: 0.200 and 0.205."""
    text = (REPO / "configs" / "robots" / "sim-reemc.yaml").read_text()
    text = text.replace("file: models/sim_biped.urdf", f"file: {REPO / 'configs/robots/models/sim_biped.urdf'}")
    text = text.replace("  max_ratio: 0.60", "  max_ratio: 0.205\n  ratio_increment: 0.005\n  distance: 0.6")
    path = tmp_path / "fine.yaml"
    path.write_text(text)
    return parse_robot_config(text, path)


def test_the_texts_of_two_close_levels_differ() -> None:
    assert (ratio_text(0.2), ratio_text(0.205), ratio_text(0.35000000001)) == ("0.20", "0.205", "0.35")
    assert (ratio_text(0.2, 3), ratio_text(0.2 + 3 * 0.05, 3)) == ("0.200", "0.350")
    assert (percent(0.2), percent(0.205), percent(0.2 + 3 * 0.05)) == (20, 20.5, 35)
    assert percent_text(0.205) == "20.5" and percent(None) is None
    assert level_name(0.2) != level_name(0.205)
    assert trial_bag_path(Path("/d"), "s", 0.2, 1).parent.name == "0.200"
    assert trial_bag_path(Path("/d"), "s", 0.205, 1).parent.name == "0.205"


def test_a_session_keeps_levels_0_200_and_0_205_apart(tmp_path: Path, data_dir: Path) -> None:
    loaded = fine_config(tmp_path)
    levels = schedule_for(loaded.config)
    assert [lv.ratio for lv in levels] == [0.2, 0.205]
    assert [lv.percent for lv in levels] == [20, 20.5]
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["success"] * 6))
    runner.open()
    assert Autopilot(runner, out=lambda _line: None).run()
    store = Store.open()
    trials = store.trials(runner.session_id)
    events = readable_events(store.events(runner.session_id))
    runner.close()
    assert [t.ratio for t in trials] == [0.2] * 3 + [0.205] * 3
    assert {Path(t.bag_path).parent.name for t in trials} == {"0.200", "0.205"}
    started = [e.payload["ratio"] for e in events if e.is_(EventKind.TRIAL_STARTED)]
    assert started == [0.2] * 3 + [0.205] * 3
    for trial in trials:
        meta = recording_meta(trial.bag_path)
        facts, _ = recording_facts(meta)
        assert facts.ratio == trial.ratio  # the custom data: the number, not `0.20` for both
        annotations = message_events(text for _, text in json.loads(meta[EVENTS_TOPIC]))
        opened = next(e for e in annotations if e.is_(EventKind.RECORDING_STARTED))
        assert float(opened.payload["custom_data"]["ratio"]) == trial.ratio  # what a recovery rebuilds from
    store.close()


def test_a_bag_of_an_earlier_version_with_a_two_decimal_ratio_still_reads() -> None:
    facts, notes = recording_facts({"ratio": "0.20", "step_length": "0.171700"})
    assert facts.ratio == 0.2 and notes == ()
    _, warnings = annotated_meta({"ratio": "0.20"}, ['{"kind": "recording_started", "custom_data": {"ratio": "0.2"}}'])
    assert warnings == []
