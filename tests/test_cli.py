"""`i3sa analyze` through `analysis.cli.main`: JSON shape and values, EUROBENCH files, errors, no bar off a tty."""

import json
import re

import numpy as np
import pytest
import yaml

from analysis.cli import main
from analysis.names import TABLE2_KEYS
from analysis.progress import Progress
from testkit import synthetic_trial as st
from tests.cli_run import i3sa


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    config = st.write_config(folder)
    st.write_bag(folder / "a", duration=12.0, custom={"ratio": "0.25", "outcome": "success"})
    st.write_bag(folder / "b", duration=12.0, storage="sqlite3", custom={"ratio": "0.25", "outcome": "success"})
    return folder, config


def test_json_output(recordings, capsys):
    folder, config = recordings
    assert main([str(folder / "a"), str(folder / "b"), "--robot", str(config), "--json", "--workers", "1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"trials", "levels", "refused", "warnings"} and doc["warnings"] == [] == doc["refused"]
    assert [t["cycles"] for t in doc["trials"]] == [3, 3]
    assert [(t["outcome"], t["outcome_source"], t["detected"], t["pooled"]) for t in doc["trials"]] == [
        ("success", "custom_data", False, True)] * 2
    assert set(doc["trials"][0]["events"]) == {"l_heel_strike", "l_toe_off", "r_heel_strike", "r_toe_off"}
    (level,) = doc["levels"]
    assert level["ratio"] == 0.25 and level["cycles"] == 6
    assert np.isclose(level["step_length"], 0.25 * (st.THIGH + st.SHANK + st.ANKLE_HEIGHT))
    assert set(level["table2"]) == set(TABLE2_KEYS)
    # the CoP of the synthetic walk never leaves the soles, and stays < 7 cm (half sole width) from the edge
    assert 0.0 < level["table2"]["min_d_bp"]["mean"] <= 0.07
    per_cycle = doc["trials"][0]["per_cycle"]["min_d_bp"] + doc["trials"][1]["per_cycle"]["min_d_bp"]
    assert np.isclose(level["table2"]["min_d_bp"]["mean"], np.mean(per_cycle))


def test_out_writes_eurobench_files(recordings, tmp_path, capsys):
    folder, config = recordings
    out = tmp_path / "out"
    assert main([str(folder / "a"), "--robot", str(config), "--out", str(out)]) == 0
    assert "min d_BP [cm]" in capsys.readouterr().out
    level = out / "levels" / "ratio_0.25"
    doc = yaml.safe_load((level / "min_d_bf.yaml").read_text())
    assert doc["type"] == "vector" and doc["label"] == ["mean", "sd"] and len(doc["value"]) == 2
    trial = next((out / "trials").iterdir())
    per_cycle = yaml.safe_load((trial / "max_abs_am_y.yaml").read_text())
    assert per_cycle["label"] == ["cycle_1", "cycle_2", "cycle_3"]
    header = (level / "curves.csv").read_text().splitlines()[0].split(";")
    assert header[:3] == ["s", "d_bp_mean", "d_bp_sd"] and len((level / "curves.csv").read_text().splitlines()) == 102
    assert set(yaml.safe_load((trial / "gaitEvents.yaml").read_text())) == {"l_heel_strike", "l_toe_off", "r_heel_strike", "r_toe_off"}


def test_bad_input_exit_codes(recordings, tmp_path, capsys):
    folder, config = recordings
    assert main([str(tmp_path / "missing"), "--robot", str(config)]) == 2
    assert "no such recording" in capsys.readouterr().err
    (tmp_path / "junk.bag").write_bytes(b"junk")
    assert main([str(tmp_path / "junk.bag"), "--robot", str(config)]) == 2
    assert "junk.bag" in capsys.readouterr().err


PYTHON_NAMES = re.compile(r"Traceback|BrokenProcessPool|[A-Z][a-z]+(Error|Exception)\b")
"""What never reaches the user of a refusal: a traceback, a Python exception class name."""


@pytest.mark.slow
def test_one_bad_recording_among_three_is_refused_and_the_others_analysed(recordings, tmp_path):
    """Two workers, as in the field: the refused bag is named with why on stderr and in --json, exit status 1."""
    folder, config = recordings
    half = tmp_path / "half"
    st.write_bag(half, duration=12.0, mutate=lambda name, stamps, rows:
                 (stamps[: len(stamps) // 2], rows[: len(rows) // 2]) if name == "/left_ankle_ft" else (stamps, rows))
    done = i3sa("analyze", str(folder / "a"), str(half), str(folder / "b"), "--robot", str(config), "--json",
                "--workers", "2")
    assert done.returncode == 1, done.stderr
    assert not PYTHON_NAMES.search(done.stderr), done.stderr
    refusals = [line for line in done.stderr.splitlines() if line.startswith("i3sa analyze: refused: ")]
    assert refusals == [f"i3sa analyze: refused: {half}: /left_ankle_ft covers 0.00..6.00 s but /joint_states "
                        "0.00..12.00 s: the streams are out of step or of different lengths (tolerance 3.0 s)"]
    doc = json.loads(done.stdout)
    assert [t["source"] for t in doc["trials"]] == [str(folder / "a"), str(folder / "b")]
    assert doc["refused"] == [{"source": str(half), "reason": refusals[0].removeprefix("i3sa analyze: refused: ")}]
    assert doc["levels"][0]["cycles"] == 6


def test_every_recording_refused_exits_2_naming_each(recordings, tmp_path, capsys):
    folder, config = recordings
    (tmp_path / "junk.bag").write_bytes(b"junk")
    (tmp_path / "trash.bag").write_bytes(b"trash")
    assert main([str(tmp_path / "junk.bag"), str(tmp_path / "trash.bag"), "--robot", str(config), "--json"]) == 2
    out, err = capsys.readouterr()
    assert [line.split(":")[1].strip() for line in err.splitlines()] == ["refused"] * 2
    assert "junk.bag" in err and "trash.bag" in err and not PYTHON_NAMES.search(err)
    doc = json.loads(out)
    assert doc["trials"] == [] and [r["source"] for r in doc["refused"]] == [str(tmp_path / n) for n in ("junk.bag", "trash.bag")]


def test_progress_bar_only_on_a_terminal():
    class Stream:
        def __init__(self, tty):
            self.tty, self.text = tty, ""

        def isatty(self):
            return self.tty

        def write(self, s):
            self.text += s

        def flush(self):
            pass

    off, on = Stream(False), Stream(True)
    Progress(off)(1, 2)
    Progress(on)(2, 2)
    assert off.text == "" and "2/2" in on.text


def test_contact_threshold_option(recordings, capsys):
    """A threshold above the full body weight (52 kg x g = 510 N) leaves no contact at all: refused, saying so."""
    folder, config = recordings
    assert main([str(folder / "a"), "--robot", str(config), "--json", "--contact-threshold", "600"]) == 2
    err = capsys.readouterr().err
    assert "no contact ever" in err and "contact threshold 600 N" in err


@pytest.mark.slow
def test_reemc_analyses_with_the_shipped_pal_model(shared_data, capsys):
    """`--robot reemc` without `--model` uses the shipped copy of eb_hum_bench's REEM-C Lua model: the same Table II as
    `--model` with the reference's file; its licence file attributes it as it came."""
    from robot_config import load_robot_config

    pal = shared_data / "tests" / "reemc_conf" / "reemc.lua"
    loaded = load_robot_config("reemc")
    assert loaded.model_path.read_bytes() == pal.read_bytes()
    licence = loaded.model_path.with_name("reemc.lua.LICENSE").read_text()
    assert "Copyright (c) 2020, Felix Aller" in licence and "eb_hum_bench" in licence
    assert "derived from PAL Robotics' REEM-C robot description" in licence
    run = str(shared_data / "tests" / "input" / "2021_02_19" / "14" / "1")
    common = [run, "--robot", "reemc", "--ratio", "0.35", "--json", "--workers", "1"]
    assert main(common) == 0
    shipped = json.loads(capsys.readouterr().out)["levels"]
    assert main([*common, "--model", str(pal)]) == 0
    given = json.loads(capsys.readouterr().out)["levels"]
    assert shipped == given
    assert shipped[0]["cycles"] >= 5 and -0.2 < shipped[0]["table2"]["min_d_bc"]["mean"] < 0.0
