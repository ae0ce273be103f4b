"""Protocol rules: Table I of the paper, advancement, conclusion, invalid trials, score; properties over random runs."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conductor.run.protocol import Outcome, Rules, record, replay, schedule, score, start

S, F, I = Outcome.SUCCESS, Outcome.FALL, Outcome.INVALID
REEMC_TIMES = {0.20: 1.00, 0.25: 1.00, 0.30: 1.00, 0.35: 1.04, 0.40: 1.15}


def reemc_levels(max_ratio=0.40):
    return schedule(Rules(max_ratio=max_ratio), 0.8585, lambda r: REEMC_TIMES.get(round(r, 2), 1.15))


def test_table_one():
    levels = reemc_levels()
    assert [lv.percent for lv in levels] == [20, 25, 30, 35, 40]
    assert [lv.step_length_cm for lv in levels] == [17.17, 21.46, 25.75, 30.04, 34.34]
    assert [lv.step_count for lv in levels] == [24, 19, 16, 14, 12]
    assert [round(lv.covered, 2) for lv in levels] == [4.12, 4.08, 4.12, 4.21, 4.12]
    assert [lv.step_time for lv in levels] == [1.00, 1.00, 1.00, 1.04, 1.15]


def test_schedule_reaches_max_ratio_exactly():
    levels = schedule(Rules(max_ratio=0.60), 0.8585, lambda r: 1.0)
    assert levels[-1].ratio == 0.60
    assert len(levels) == 9
    for lv in levels:
        assert lv.step_count == math.ceil(4.0 / lv.step_length - 1e-9)
        assert lv.covered >= 4.0


def test_paper_run():
    """REEM-C in the paper: 20..35 % passed, at 40 % two successes then a fall."""
    state = replay(Rules(max_ratio=0.60), 9, [S] * 12 + [S, S, F])
    assert state.concluded and state.reason == "level failed"
    result = score(state)
    assert result.highest_ratio == pytest.approx(0.35)
    assert result.ended_ratio == pytest.approx(0.40)
    assert result.ended_attempt == 3
    assert result.successes_at_end == 2


def test_first_trial_fall_ends_at_start():
    result = score(replay(Rules(), 17, [F]))
    assert result.highest_ratio is None
    assert result.ended_ratio == pytest.approx(0.20) and result.ended_attempt == 1


def test_invalid_does_not_count():
    state = replay(Rules(), 17, [S, I, I, S])
    assert state.level_index == 0 and state.tally.successes == 2 and state.attempt == 3
    assert state.trial_number == 5
    state = record(state, S)
    assert state.level_index == 1 and state.attempt == 1 and state.trial_number == 1


def test_more_attempts_allow_a_fall():
    rules = Rules(attempts_per_level=4)
    state = replay(rules, 17, [S, F, S, S])
    assert state.level_index == 1 and not state.concluded
    state = replay(rules, 17, [F, S, F])
    assert state.concluded


def test_all_levels_completed():
    state = replay(Rules(max_ratio=0.25), 2, [S] * 6)
    assert state.concluded and state.reason == "all levels completed"
    assert score(state).highest_ratio == pytest.approx(0.25)


def test_no_trial_after_conclusion():
    state = replay(Rules(), 17, [F])
    with pytest.raises(ValueError, match="concluded"):
        record(state, S)


outcomes = st.lists(st.sampled_from(list(Outcome)), max_size=400)
rules_st = st.builds(Rules, successes_to_advance=st.integers(1, 4), attempts_per_level=st.integers(4, 6),
                     max_ratio=st.sampled_from([0.2, 0.4, 0.6, 1.0]))


@settings(max_examples=300, deadline=None)
@given(rules=rules_st, seq=outcomes)
def test_properties_over_random_runs(rules, seq):
    n_levels = len(schedule(rules, 0.86, lambda r: 1.0))
    state = start(rules, n_levels)
    counted = 0
    for outcome in seq:
        if state.concluded:
            break
        before = state
        state = record(state, outcome)
        if not outcome.counts:
            assert state.level_index == before.level_index
            assert state.tally.attempts == before.tally.attempts
            continue
        counted += 1
        if state.level_index > before.level_index:
            assert before.tally.successes + 1 == rules.successes_to_advance
            assert outcome is Outcome.SUCCESS
        assert state.tally.attempts <= rules.attempts_per_level
    # The protocol always terminates: with counted trials only, it concludes within levels x attempts.
    bound = n_levels * rules.attempts_per_level
    while not state.concluded:
        state = record(state, Outcome.FALL)
        counted += 1
    assert counted <= bound + len(seq)
    assert state.concluded


@settings(max_examples=200, deadline=None)
@given(seq=outcomes)
def test_terminates_within_bound_on_counted_outcomes(seq):
    rules = Rules()
    n_levels = 17
    state = start(rules, n_levels)
    counted = 0
    for outcome in seq + [Outcome.SUCCESS] * (n_levels * 3):
        if state.concluded:
            break
        state = record(state, outcome)
        counted += outcome.counts
    assert state.concluded
    assert counted <= n_levels * rules.attempts_per_level
