"""Loss measured from header stamps: holes found by the stream's own period, never from receive times."""

from __future__ import annotations

from analysis.message_loss import LossReport, StreamTally, report_of

MS = 1_000_000


def tally_of(stamps) -> StreamTally:
    tally = StreamTally()
    for stamp in stamps:
        tally.add(stamp)
    tally.finish()
    return tally


def test_a_whole_stream_expects_what_it_recorded() -> None:
    tally = tally_of(i * 2 * MS for i in range(1000))
    assert (tally.recorded, tally.expected, tally.missing, tally.hole_count) == (1000, 1000, 0, 0)
    assert tally.summary()["rate_hz"] == 500.0


def test_holes_in_the_warm_up_and_later_are_both_counted() -> None:
    kept = [i for i in range(2000) if not (10 <= i < 13 or 500 <= i < 700)]
    tally = tally_of(i * MS for i in kept)
    assert tally.missing == 203 and tally.hole_count == 2 and tally.expected == 2000
    assert [(h.after_s, h.before_s, h.missing) for h in tally.holes] == [(0.009, 0.013, 3), (0.499, 0.7, 200)]


def test_jitter_is_not_loss() -> None:
    stamps = [i * MS + (150_000 if i % 3 == 0 else -100_000) for i in range(3000)]
    assert tally_of(stamps).missing == 0


def test_a_repeated_or_backward_stamp_is_counted_as_recorded_not_as_a_hole() -> None:
    stamps = [i * MS for i in range(100)] + [50 * MS] + [i * MS for i in range(100, 200)]
    tally = tally_of(stamps)
    assert tally.out_of_order == 1 and tally.missing == 0 and tally.expected == tally.recorded == 201


def test_a_short_stream_is_judged_at_its_end() -> None:
    tally = tally_of([0, 10 * MS, 20 * MS, 50 * MS, 60 * MS])
    assert tally.missing == 2


def test_the_report_names_the_lossy_topics_only_above_the_threshold() -> None:
    whole = tally_of(i * MS for i in range(10_000))
    nearly = tally_of(i * MS for i in range(10_000) if i != 5000)  # 0.01 %: said as a count, not as a loss
    lossy = tally_of(i * MS for i in range(10_000) if not 2000 <= i < 2500)
    report = report_of({"/a": whole, "/b": nearly}, {"/tf": 7}, final=True)
    assert report.lossy() == {} and report.missing == 1 and report.recorded == 19_999 + 7
    assert report.describe() == "1 of 20007 messages missing (under 0.1% on every topic)"
    report = report_of({"/a": whole, "/c": lossy}, final=True)
    assert list(report.lossy()) == ["/c"]
    assert report.describe() == "messages lost: /c 500 of 10000 missing (5.0%, 1 holes)"
    assert LossReport.from_json(report.to_json()).topics == report.topics


def test_the_headless_trial_line_says_what_the_bag_lost() -> None:
    from pathlib import Path

    from conductor.run.autopilot import trial_line
    from conductor.run.protocol import Level, Outcome
    from conductor.run.session_events import OutcomeRecorded, TrialInfo

    info = TrialInfo(7, Level(0, 0.2, 0.17, 24, 1.0), 1, 1, Path("/bags/0.20/1"))
    lossy = report_of({"/left_ankle_ft": tally_of(i * MS for i in range(10_000) if not 2000 <= i < 2500)}, final=True)
    whole = report_of({"/left_ankle_ft": tally_of(i * MS for i in range(10_000))}, final=True)
    line = trial_line(OutcomeRecorded(info, Outcome.SUCCESS, "", "", 0, 2, False, True, lossy), Outcome.SUCCESS)
    assert "messages lost: /left_ankle_ft 500 of 10000 missing (5.0%, 1 holes)" in line
    line = trial_line(OutcomeRecorded(info, Outcome.SUCCESS, "", "", 0, 2, False, True, whole), Outcome.SUCCESS)
    assert "missing" not in line and line.endswith("[/bags/0.20/1]")
