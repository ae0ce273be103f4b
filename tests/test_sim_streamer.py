"""The streamer's choice of samples per cycle: bounded backlog, a clock that slips, a stop barrier, and
contiguous grid indices across trial boundaries (no ROS: the stretches are checked, not published)."""

from __future__ import annotations

import threading

from sim.params import SimParams
from sim.stream import SimClock
from sim.streamer import MAX_MESSAGES_PER_S, Barrier, Segment, Streamer, messages_per_sample


class _Trial:
    """Stands in for a Trial: only its length matters to the choice of samples."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __len__(self) -> int:
        return self.n


def _streamer(first: Segment, speed: float = 1.0) -> tuple[Streamer, list[Segment]]:
    ended: list[Segment] = []

    def finished(seg: Segment) -> Segment:
        ended.append(seg)
        return Segment(_Trial(1), seg.g0 + len(seg.trial))

    clock = SimClock(1000.0, speed, epoch_ns=0, wall=0.0)
    st = Streamer(None, SimParams(), clock, threading.Lock(), first, finished, lambda: None,
                  lambda a, r: None, lambda m: None, seed=0)
    return st, ended


def test_a_long_stall_publishes_one_bounded_batch_and_slips_the_clock():
    st, _ = _streamer(Segment(_Trial(1), 0))
    pieces = st._pick(st.clock.index_at(5.0))
    assert [(p.first, p.last) for p in pieces] == [(0, 99)]
    assert st.slipped == 4901
    assert st.clock.index_at(5.0) == 99
    pieces = st._pick(st.clock.index_at(5.01))
    assert [(p.first, p.last) for p in pieces] == [(100, 109)]


def test_the_stream_holds_at_a_stop_barrier_and_goes_on_from_it():
    walk = Segment(_Trial(1000), 0)
    st, _ = _streamer(walk)
    st.barrier = Barrier(walk, 50)
    assert [(p.first, p.last) for p in st._pick(80)] == [(0, 49)]
    assert st._pick(st.clock.index_at(0.09)) == []
    assert st.clock.index_at(0.09) == 49
    st.barrier = None
    assert [(p.first, p.last) for p in st._pick(st.clock.index_at(0.1))] == [(50, 59)]


def test_indices_stay_contiguous_across_the_end_of_a_trial():
    walk = Segment(_Trial(30), 0)
    st, ended = _streamer(walk)
    pieces = st._pick(60)
    assert [(p.first, p.last) for p in pieces] == [(0, 29), (30, 60)]
    assert ended == [walk] and pieces[1].segment.g0 == 30


def test_the_message_budget_caps_the_samples_of_a_cycle_and_the_clock_slips_past_it():
    st, _ = _streamer(Segment(_Trial(1), 0), speed=8.0)
    budget = st._budget(10.0)  # the first cycle: one tick's worth
    assert budget == int(0.01 * MAX_MESSAGES_PER_S / messages_per_sample(SimParams())) == 40
    pieces = st._pick(st.clock.index_at(0.01), budget)  # 8x asks for 80 samples in 10 ms
    assert [(p.first, p.last) for p in pieces] == [(0, 39)]
    assert st.slipped == 41
    assert st._budget(10.05) == 200  # 50 ms later: five ticks' worth (the backlog cap still applies)
