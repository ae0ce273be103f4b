"""Damaged recordings are refused naming the file, or flagged; they are never averaged silently.

CSV cases start from the real REEM-C run (shared data, copied into tmp_path and edited there); bag cases from the
synthetic walking bag of `testkit.synthetic_trial`, whose stamps and values are damaged before writing (a
shifted clock, a stream cut short, gaps, zero forces), as a broken driver or recorder would leave them. Every
case runs `i3sa analyze` in-process through the CLI entry point. The undamaged controls must give no warning.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from conductor.cli import main
from testkit.synthetic_trial import write_bag, write_config

RUN = Path("tests/input/2021_02_19/14/1")
T0 = 1_700_000_000 * 10**9
WRENCHES = ("/left_ankle_ft", "/right_ankle_ft")


def analyze(argv: list[str], capsys) -> tuple[int, dict | None, str]:
    """(exit status, the --json output or None, stderr) of `i3sa analyze ARGV --json`."""
    code = main(["analyze", *argv, "--json", "--workers", "1"])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, (json.loads(out) if code == 0 else None), err


# ------------------------------------------------------------------ CSV trials (real REEM-C data)

def _table(path: Path) -> tuple[str, np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0], np.array([[float(c) for c in line.split(";")] for line in lines[1:] if line.strip()])


@pytest.fixture
def reemc_csv(shared_data, tmp_path):
    """Make an edited copy of the REEM-C run 14/1: `make(edit)` with `edit(tables)` on {stem: (header, rows)}."""
    made = []

    def make(edit=None) -> list[str]:
        folder = tmp_path / f"run{len(made)}"
        made.append(folder)
        shutil.copytree(shared_data / RUN, folder)
        (folder / "gaitEvents.yaml").unlink()
        for f in folder.iterdir():
            f.chmod(0o644)
        if edit is not None:
            tables = {f.stem: _table(f) for f in folder.glob("*.csv")}
            edit(tables)
            for stem, (header, rows) in tables.items():
                (folder / f"{stem}.csv").write_text(header + "\n" + "\n".join(";".join(repr(float(x)) for x in row)
                                                                              for row in rows) + "\n")
        conf = shared_data / "tests/reemc_conf"
        return [str(folder), "--robot", "reemc", "--model", str(conf / "reemc.lua"), "--ratio", "0.35"]
    return make


KINEMATICS = ("pos", "vel", "acc", "trq")


def _shift(stems, dt):
    def edit(t):
        for s in stems:
            t[s][1][:, 0] += dt
    return edit


def _keep(stem, fraction):
    def edit(t):
        header, rows = t[stem]
        t[stem] = (header, rows[: int(len(rows) * fraction)])
    return edit


def _scale_time(stems, k):
    def edit(t):
        for s in stems:
            t[s][1][:, 0] *= k
    return edit


def _forces(stems, change):
    def edit(t):
        for s in stems:
            t[s][1][:, 1:] = change(t[s][1][:, 1:])
    return edit


def _drop(stems, a, b):
    def edit(t):
        for s in stems:
            header, rows = t[s]
            t[s] = (header, rows[(rows[:, 0] < a) | (rows[:, 0] >= b)])
    return edit


def _first_seconds(seconds):
    def edit(t):
        for s in list(t):
            header, rows = t[s]
            t[s] = (header, rows[rows[:, 0] < seconds])
    return edit


def test_undamaged_reemc_run_gives_no_warning(reemc_csv, capsys):
    code, result, err = analyze(reemc_csv(), capsys)
    assert code == 0 and err == ""
    assert result["trials"][0]["warnings"] == [] and result["trials"][0]["cycles"] == 7


@pytest.mark.parametrize("edit, named, expected", [
    (_shift(KINEMATICS, 5.0), ("ftl.csv", "pos.csv"), "out of step"),
    (_keep("ftl", 0.5), ("ftl.csv", "pos.csv"), "covers 0.00..8.78 s"),
    (_scale_time(("ftl", "ftr"), 1000.0), ("ftl.csv",), "milliseconds"),
    (_scale_time(KINEMATICS, 1000.0), ("pos.csv",), "milliseconds"),
    (_forces(("ftl", "ftr"), lambda w: 0 * w), ("no contact ever",), "neither foot"),
    (_forces(("ftl", "ftr"), lambda w: -w), ("negative",), "inverted"),
], ids=["kinematics 5 s out of step", "ftl covers half", "wrench time in ms", "pos time in ms", "all-zero forces",
        "inverted force sensors"])
def test_damaged_csv_trial_is_refused_naming_the_files(reemc_csv, capsys, edit, named, expected):
    code, _, err = analyze(reemc_csv(edit), capsys)
    assert code == 2
    assert expected in err and all(name in err for name in named), err


def test_gap_in_every_file_is_a_warning_and_no_cycle_spans_it(reemc_csv, capsys):
    code, result, err = analyze(reemc_csv(_drop(("pos", "vel", "acc", "trq", "ftl", "ftr"), 6.0, 9.0)), capsys)
    assert code == 0
    trial = result["trials"][0]
    assert any(w.startswith("gap of 3.0") and "6.00.." in w for w in trial["warnings"]), trial["warnings"]
    assert "warning" in err and "gap of 3.0" in err
    assert trial["cycles"] >= 1
    for start, stop in trial["cycle_times"]:
        assert stop <= 6.0 or start >= 9.0


def test_quiet_silences_the_warnings_not_the_json(reemc_csv, capsys):
    """`i3sa -q analyze`: the gap's warning is in --json as always, and nothing is said on stderr."""
    folder = reemc_csv(_drop(("pos", "vel", "acc", "trq", "ftl", "ftr"), 6.0, 9.0))
    code = main(["-q", "analyze", *folder, "--json", "--workers", "1"])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    assert any(w.startswith("gap of 3.0") for w in json.loads(out)["trials"][0]["warnings"])


def test_gap_in_one_wrench_file_drops_the_cycles_over_it(reemc_csv, capsys):
    _, control, _ = analyze(reemc_csv(), capsys)
    code, result, _ = analyze(reemc_csv(_drop(("ftl",), 6.0, 9.0)), capsys)
    trial = result["trials"][0]
    assert code == 0 and any("in ftl.csv" in w for w in trial["warnings"])
    spanning = [c for c in control["trials"][0]["cycle_times"] if c[0] < 9.02 and c[1] > 6.0]
    assert spanning and trial["cycles"] == control["trials"][0]["cycles"] - len(spanning)


@pytest.mark.parametrize("edit, expected", [
    (_first_seconds(1.0), "no complete gait cycle"),
    (_forces(("ftl",), lambda w: 0 * w), "no contact ever on the left foot"),
], ids=["1 s recording", "left foot never loaded"])
def test_recording_without_cycles_says_so(reemc_csv, capsys, edit, expected):
    code, result, err = analyze(reemc_csv(edit), capsys)
    assert code == 0
    trial = result["trials"][0]
    assert trial["cycles"] == 0 and any(expected in w for w in trial["warnings"]) and expected in err
    assert result["levels"][0]["cycles"] == 0


@pytest.mark.parametrize("option, value", [
    ("--contact-threshold", "nan"), ("--contact-threshold", "1e9"), ("--contact-threshold", "-5"),
    ("--ratio", "-1"), ("--ratio", "inf"), ("--rate", "inf"), ("--rate", "nan"), ("--rate", "1e9"),
    ("--workers", "0"),
])
def test_out_of_range_options_exit_2_naming_the_option(tmp_path, capsys, option, value):
    with pytest.raises(SystemExit) as info:
        main(["analyze", str(tmp_path), "--robot", "sim-reemc", option, value])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}" in err and "expected" in err and value in err


# ------------------------------------------------------------------ bags (synthetic walking recording)

@pytest.fixture
def synthetic(tmp_path):
    """Write a synthetic trial bag: `make(name, **write_bag kwargs)` -> `i3sa analyze` arguments."""
    (tmp_path / "robot").mkdir()
    config = write_config(tmp_path / "robot")

    def make(name: str = "bag", post=None, **kwargs) -> list[str]:
        path = tmp_path / name
        write_bag(path, **kwargs)
        if post is not None:
            post(path)
        return [str(path), "--robot", str(config)]
    return make


def _gap(topics, a, b):
    def mutate(name, stamps, rows):
        if topics is None or name in topics:
            keep = ((stamps - T0) < a * 1e9) | ((stamps - T0) >= b * 1e9)
            return stamps[keep], rows[keep]
        return stamps, rows
    return mutate


def _stamps(topics, change):
    def mutate(name, stamps, rows):
        return (change(stamps), rows) if name in topics else (stamps, rows)
    return mutate


def _half(topic):
    def mutate(name, stamps, rows):
        n = len(stamps) // 2
        return (stamps[:n], rows[:n]) if name == topic else (stamps, rows)
    return mutate


def _zero(topics):
    def mutate(name, stamps, rows):
        return (stamps, 0 * rows) if name in topics else (stamps, rows)
    return mutate


@pytest.mark.slow
def test_undamaged_bag_gives_no_warning(synthetic, capsys):
    code, result, err = analyze(synthetic(), capsys)
    assert code == 0 and err == "" and result["trials"][0]["warnings"] == []
    assert result["trials"][0]["cycles"] > 5


@pytest.mark.parametrize("mutate, expected", [
    (_stamps(WRENCHES, lambda s: s + 5 * 10**9), "/left_ankle_ft is +5.00 s out of step with /joint_states"),
    (_stamps(("/joint_states",), lambda s: s - 5 * 10**9), "out of step with /joint_states"),
    (_stamps(WRENCHES, lambda s: s + 1 * 10**9), "/left_ankle_ft is +1.00 s out of step with /joint_states"),
    (_half("/left_ankle_ft"), "/left_ankle_ft covers 0.00..12.50 s but /joint_states 0.00..25.00 s"),
    (_stamps(WRENCHES, lambda s: T0 + (s - T0) * 1000), "/left_ankle_ft: its time spans 1000 times the other"),
    (_stamps(WRENCHES, lambda s: s - T0 + 10**9), "their header stamps do not overlap"),
    (_zero(WRENCHES), "no contact ever"),
], ids=["wrench stamps 5 s ahead", "joint states 5 s behind", "wrench stamps 1 s ahead", "left wrench covers half",
        "wrench stamps in ms", "wrenches on another clock", "all-zero forces"])
@pytest.mark.slow
def test_damaged_bag_is_refused_naming_the_topic(synthetic, capsys, mutate, expected):
    code, _, err = analyze(synthetic(mutate=mutate), capsys)
    assert code == 2 and expected in err, err


@pytest.mark.parametrize("topics, a, b", [(None, 10.0, 13.0), (WRENCHES, 8.0, 13.0), (("/joint_states",), 12.0, 16.0)],
                         ids=["3 s in every topic", "5 s in the wrenches", "4 s in the joint states"])
@pytest.mark.slow
def test_bag_gaps_are_listed_and_no_cycle_spans_them(synthetic, capsys, topics, a, b):
    code, result, err = analyze(synthetic(mutate=_gap(topics, a, b)), capsys)
    assert code == 0
    trial = result["trials"][0]
    assert any(w.startswith(f"gap of {b - a:.2f} s at") for w in trial["warnings"]), trial["warnings"]
    assert trial["cycles"] >= 1
    for start, stop in trial["cycle_times"]:
        assert stop <= a + 0.01 or start >= b - 0.01


def _late_conductor(topic: str, duration: float, lag_s: tuple[float, float]):
    """(mutate, receive) of a bag whose conductor took `topic` late: its receive times trail its header stamps by
    `lag_s[0]` rising to `lag_s[1]` over the trial, and what it would have received after the bag closed (at
    `duration`) is not in the bag, so the topic's header stamps end early by about the last lag."""
    def lag_ns(stamps):
        return (lag_s[0] + (lag_s[1] - lag_s[0]) * (stamps - T0) / (duration * 1e9)) * 1e9

    def mutate(name, stamps, rows):
        if name != topic:
            return stamps, rows
        keep = stamps + lag_ns(stamps) <= T0 + duration * 1e9
        return stamps[keep], rows[keep]

    def receive(name, log):
        return (log + lag_ns(log)).astype(np.int64) if name == topic else log
    return mutate, receive


def _both(*mutations):
    def mutate(name, stamps, rows):
        for m in mutations:
            stamps, rows = m(name, stamps, rows)
        return stamps, rows
    return mutate


def _same_cycles(result: dict, control: dict, before: float, later: float = 0.0) -> int:
    """Assert the per-cycle Table II figures of the cycles both have that end before `before` s agree; how many.
    (`later`: how much later the result's time origin is, its analysis starting there.)"""
    ours = {round(start + later, 3): k for k, (start, stop) in enumerate(result["cycle_times"]) if stop < before}
    theirs = {round(start, 3): k for k, (start, _) in enumerate(control["cycle_times"])}
    assert ours and set(ours) <= set(theirs)
    for key, values in result["per_cycle"].items():
        for start, k in ours.items():
            assert values[k] == pytest.approx(control["per_cycle"][key][theirs[start]], rel=1e-6, abs=1e-9), key
    return len(ours)


HOLES = _both(_gap(None, 6.0, 6.15), _gap(None, 14.0, 14.15))
"""Holes of 150 ms in every topic, as a busy machine left them."""


@pytest.mark.slow
def test_a_late_conductor_is_a_note_and_its_truncated_topic_is_trimmed(synthetic, capsys):
    """The joint states received 1 s late rising to 2 s (the receive times only): analysed on the header stamps,
    with a note of the lag; the 1.9 s the conductor had not received when the bag closed trims the trial; the cycles
    over the holes are left out and the others equal the on-time recording's. (Cut mid-walk, it no longer ends at
    rest, so its outcome is stated, as the database would.)"""
    mutate, receive = _late_conductor("/joint_states", 25.0, (1.0, 2.0))
    late = synthetic("late", mutate=_both(HOLES, mutate), receive=receive)
    code, result, err = analyze([*late, "--outcome", f"{late[0]}=success"], capsys)
    _, control, _ = analyze(synthetic("on-time", mutate=HOLES), capsys)
    assert code == 0, err
    trial = result["trials"][0]
    assert len(trial["notes"]) == 1 and trial["notes"][0].startswith("conductor lag: up to 1.92 s (/joint_states 1.92 s")
    assert "i3sa analyze: note: " in err and "conductor lag" not in " ".join(trial["warnings"])
    ends = [w for w in trial["warnings"] if w.startswith("/joint_states ends 1.9")]
    assert len(ends) == 1 and "trimmed to the span all topics cover, 0.00..23.08 s" in ends[0], trial["warnings"]
    assert sum(w.startswith("gap of 0.15 s") for w in trial["warnings"]) == 2
    assert trial["duration"] == pytest.approx(23.08, abs=0.01) and control["trials"][0]["duration"] > 24.9
    for start, stop in trial["cycle_times"]:
        assert not (start < 6.15 and stop > 6.0) and not (start < 14.15 and stop > 14.0) and stop <= 23.08
    assert _same_cycles(trial, control["trials"][0], before=21.0) >= 5
    assert result["levels"][0]["cycles"] == trial["cycles"] >= 5


def test_a_conductor_clock_off_the_robots_is_neither_a_note_nor_a_refusal(synthetic, capsys):
    code, result, err = analyze(synthetic(receive=lambda name, log: log - 30 * 10**9), capsys)
    assert code == 0 and err == "" and result["trials"][0]["notes"] == [] == result["trials"][0]["warnings"]


@pytest.mark.parametrize("mutate, expected, later", [
    (_gap(("/left_ankle_ft",), 24.6, 99.0), "/left_ankle_ft ends 0.40 s before", 0.0),
    (_gap(("/right_ankle_ft",), -1.0, 0.5), "/right_ankle_ft starts 0.50 s after", 0.5),
], ids=["left wrench ends 0.4 s early", "right wrench starts 0.5 s late"])
@pytest.mark.slow
def test_a_topic_a_little_short_is_trimmed_with_a_warning(synthetic, capsys, mutate, expected, later):
    code, result, err = analyze(synthetic(mutate=mutate), capsys)
    _, control, _ = analyze(synthetic("control"), capsys)
    assert code == 0, err
    trial = result["trials"][0]
    assert [w for w in trial["warnings"] if expected in w] and f"warning: {result['trials'][0]['source']}" in err
    assert err.count(expected) == 1  # said once, not again among its level's warnings
    assert trial["notes"] == [] and "note:" not in err
    assert _same_cycles(trial, control["trials"][0], 25.0, later) == trial["cycles"] == control["trials"][0]["cycles"]


def test_one_second_bag_says_it_has_no_complete_gait_cycle(synthetic, capsys):
    code, result, err = analyze(synthetic(duration=1.0), capsys)
    assert code == 0 and result["trials"][0]["cycles"] == 0
    assert "no complete gait cycle" in err


def _annotate(custom: dict[str, str], outcome: str):
    """Rewrite the bag with the conductor's annotations (recording_started with `custom`, the outcome) inside."""
    def post(bag: Path) -> None:
        store = get_typestore(Stores.ROS2_JAZZY)
        original = bag.with_name(bag.name + ".orig")
        bag.rename(original)
        with Reader(original) as reader:
            writer = Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
            for key, value in reader.storage.metadata.custom.items():
                writer.set_custom_data(key, value)
            writer.open()
            conns = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=store) for c in reader.connections}
            events = writer.add_connection("/i3sa/events", "std_msgs/msg/String", typestore=store)

            def text(payload):
                msg = store.types["std_msgs/msg/String"](data=json.dumps(payload))
                return store.serialize_cdr(msg, "std_msgs/msg/String")

            writer.write(events, reader.start_time, text({"kind": "recording_started", "custom_data": custom}))
            for conn, t, data in reader.messages():
                writer.write(conns[conn.id], t, data)
            writer.write(events, reader.end_time, text({"kind": "outcome", "outcome": outcome}))
            writer.close()
    return post


@pytest.mark.slow
def test_annotation_inside_the_bag_wins_over_an_edited_metadata_yaml(synthetic, capsys):
    custom = {"ratio": "0.20", "outcome": "success"}

    def tamper(bag: Path) -> None:
        _annotate(custom, "success")(bag)
        meta = bag / "metadata.yaml"
        text = meta.read_text()
        assert "ratio: '0.20'" in text
        meta.write_text(text.replace("ratio: '0.20'", "ratio: '0.40'"))

    code, result, err = analyze(synthetic(custom=custom, post=tamper), capsys)
    assert code == 0
    assert result["trials"][0]["ratio"] == pytest.approx(0.20)
    assert "metadata.yaml says ratio = '0.40'" in err and "using '0.20'" in err


@pytest.mark.slow
def test_outcome_annotation_wins_over_metadata_outcome(synthetic, capsys):
    code, result, err = analyze(synthetic(custom={"outcome": "success"}, post=_annotate({}, "fall")), capsys)
    assert code == 0 and result["trials"][0]["outcome"] == "fall"
    assert "metadata.yaml says outcome = 'success'" in err
