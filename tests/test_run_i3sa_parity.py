"""`run_i3sa` on the shared REEM-C run 14/1 writes the reference PI's 106 files, each matching its own.

Every file of eb_hum_bench's `tests/output/2021_02_19/14/1/` must come out with the same name, the same `type`
and the same value shape, and every value within 1 % or 1e-3 in the file's unit. `ALLOWED` would list a file
that cannot match, with its reason (each entry explained in docs/eurobench-pi.md); it is empty: all 106 match.
Both call forms (the protocol's positional one, the test plan's `run_i3sa.py --conf …`) write the same files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from analysis.eurobench_pi.cli import main
from testkit.shared_data import REPO, SHARED_DATA

DATA = SHARED_DATA / "tests"
RUN = DATA / "input/2021_02_19/14/1"
REFERENCE = DATA / "output/2021_02_19/14/1"
pytestmark = pytest.mark.skipif(not (RUN / "gaitEvents.yaml").is_file() or not REFERENCE.is_dir(),
                                reason="eb_hum_bench data not present")
REL, ABS = 0.01, 1e-3
ALLOWED: dict[str, str] = {}  # file name -> why it cannot match (docs/eurobench-pi.md, "Allow-list")
INPUTS = (DATA / "reemc_conf/robot.yaml", DATA / "reemc_conf/reemc.lua", *(RUN / f"{k}.csv" for k in
          ("pos", "vel", "acc", "trq", "ftl", "ftr")), RUN / "gaitEvents.yaml")


def read(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


@pytest.fixture(scope="module")
def positional(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run_i3sa") / "out"
    assert main([*map(str, INPUTS), str(out)]) == 0
    return out


def test_every_reference_file_is_written_and_no_other(positional):
    assert sorted(p.name for p in positional.glob("*.yaml")) == sorted(p.name for p in REFERENCE.glob("*.yaml"))
    assert len(list(REFERENCE.glob("*.yaml"))) == 106


@pytest.mark.parametrize("name", sorted(p.name for p in REFERENCE.glob("*.yaml")) if REFERENCE.is_dir() else [])
def test_file_matches_the_reference(positional, name):
    ref, ours = read(REFERENCE / name), read(positional / name)
    assert ours["type"] == ref["type"]
    expected, got = np.asarray(ref["value"], dtype=float), np.asarray(ours["value"], dtype=float)
    assert got.shape == expected.shape
    if name in ALLOWED:
        pytest.skip(ALLOWED[name])
    bound = np.maximum(REL * np.abs(expected), ABS)
    assert np.all(np.abs(got - expected) <= bound), f"{name}: {got.tolist()} vs reference {expected.tolist()}"


def test_the_test_plans_call_form_writes_the_same_files(positional, tmp_path):
    conf, model, pos, vel, acc, trq, ftl, ftr, gait = map(str, INPUTS)
    out = tmp_path / "out"
    argv = ["run_i3sa.py", "--conf", conf, "--model", model, "--pos", pos, "--vel", vel, "--acc", acc, "--trq", trq,
            "--ftl", ftl, "--ftr", ftr, "--gait", gait, "--out", str(out)]
    assert main(argv) == 0
    for path in positional.glob("*.yaml"):
        assert (out / path.name).read_text() == path.read_text()


def test_every_allowed_file_is_explained_in_the_doc():
    doc = (REPO / "docs/eurobench-pi.md").read_text()
    assert all(name in doc for name in ALLOWED)
