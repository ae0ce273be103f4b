"""The runner's trial state machine on its own (no ROS, no database): the moves it allows, the steps each phase
allows, and the words of a refusal."""

from __future__ import annotations

import pytest

from conductor.run.trial_machine import ALLOWED, MOVES, Phase, RunnerError, Step, TrialMachine


def walk(*phases: Phase) -> TrialMachine:
    machine = TrialMachine()
    for phase in phases:
        machine.move(phase)
    return machine


def test_a_trial_goes_round_and_a_session_ends_concluded() -> None:
    machine = walk(Phase.RECORDING, Phase.ENDED, Phase.AWAITING_RESET, Phase.READY, Phase.RECORDING, Phase.ENDED,
                   Phase.CONCLUDED)
    assert machine.phase is Phase.CONCLUDED
    assert walk(Phase.RECORDING, Phase.ENDED, Phase.READY).phase is Phase.READY  # the robot never moved


@pytest.mark.parametrize(("start", "to"), [(Phase.READY, Phase.ENDED), (Phase.RECORDING, Phase.READY),
                                           (Phase.ENDED, Phase.RECORDING), (Phase.AWAITING_RESET, Phase.ENDED),
                                           (Phase.CONCLUDED, Phase.READY), (Phase.HALTED, Phase.READY)])
def test_a_move_off_the_map_is_refused_and_the_phase_stays(start: Phase, to: Phase) -> None:
    machine = TrialMachine(start)
    with pytest.raises(RunnerError, match=f"from {start.value} to {to.value}"):
        machine.move(to)
    assert machine.phase is start


@pytest.mark.parametrize("start", list(Phase))
def test_a_failed_write_halts_and_a_close_closes_from_any_phase(start: Phase) -> None:
    for to in (Phase.HALTED, Phase.CLOSED):
        machine = TrialMachine(start)
        machine.move(to)
        assert machine.phase is to


def test_every_phase_is_on_the_map() -> None:
    assert set(MOVES) == set(Phase)


@pytest.mark.parametrize("step", list(Step))
def test_each_step_runs_in_its_one_phase_only(step: Step) -> None:
    for phase in Phase:
        machine = TrialMachine(phase)
        assert machine.allows(step) is (phase is ALLOWED[step])
        if phase is ALLOWED[step]:
            machine.require(step)
        else:
            with pytest.raises(RunnerError) as refused:
                machine.require(step)
            assert str(refused.value) == (f"cannot {step.value}: the runner is {phase.value}, expected "
                                          f"{ALLOWED[step].value}")


def test_a_resumed_session_is_placed_where_its_trials_left_it() -> None:
    machine = TrialMachine()
    machine.place(Phase.ENDED)
    assert machine.allows(Step.ENTER_OUTCOME) and not machine.allows(Step.START_TRIAL)
