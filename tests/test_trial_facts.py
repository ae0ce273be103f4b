"""`TrialFacts`: what a recording states about itself, and facts given from outside winning over it."""

from __future__ import annotations

import json

from analysis.outcomes import SOURCE_CUSTOM_DATA, SOURCE_DATABASE, SOURCE_EVENTS, StatedOutcome
from analysis.trial_facts import TrialFacts, recording_facts


def test_a_recording_states_its_level_steps_and_outcome():
    facts, notes = recording_facts({"ratio": "0.25", "step_length": "0.2146", "step_count": "19",
                                    "step_time": "1.0", "outcome": "success"})
    assert facts == TrialFacts(0.25, 0.2146, 19, 1.0, StatedOutcome("success", SOURCE_CUSTOM_DATA))
    assert notes == ()


def test_what_is_not_a_fact_is_left_out():
    facts, _ = recording_facts({"ratio": "nan", "step_length": "", "step_count": "2.5", "step_time": "0",
                                "outcome": "maybe"})
    assert facts == TrialFacts()


def test_the_outcome_event_wins_over_edited_metadata_with_a_warning():
    events = json.dumps([[1.0, json.dumps({"kind": "outcome", "outcome": "fall"})]])
    facts, notes = recording_facts({"outcome": "success", "/i3sa/events": events})
    assert facts.outcome == StatedOutcome("fall", SOURCE_EVENTS)
    assert len(notes) == 1 and "the event wins" in notes[0]


def test_given_facts_win_and_the_level_goes_as_a_whole():
    recorded = TrialFacts(0.20, 0.17, 24, 1.0, StatedOutcome("success", SOURCE_CUSTOM_DATA))
    stored = StatedOutcome("fall", SOURCE_DATABASE)
    assert TrialFacts(0.25, None, outcome=stored).over(recorded) == TrialFacts(0.25, None, 24, 1.0, stored)
    assert TrialFacts().over(recorded) == recorded
    assert TrialFacts(step_time=1.2).over(recorded).step_time == 1.2
