"""EUROBENCH PI documents and the `;` curve CSV."""

import numpy as np
import yaml

from analysis.pi_export import level_name, pi_scalar, pi_vector, trial_name, write_csv, write_pi


def test_pi_documents_follow_the_eurobench_layout(tmp_path):
    write_pi(tmp_path / "x.yaml", pi_vector([0.5, float("nan")], ["mean", "sd"]))
    doc = yaml.safe_load((tmp_path / "x.yaml").read_text())
    assert doc["type"] == "vector" and doc["label"] == ["mean", "sd"] and doc["value"][0] == 0.5
    assert np.isnan(doc["value"][1])
    assert pi_scalar(3) == {"type": "scalar", "value": 3.0}


def test_csv_is_semicolon_separated_with_empty_nan(tmp_path):
    write_csv(tmp_path / "c.csv", ["s", "a"], [np.array([0.0, 1.0]), np.array([np.nan, 2.5])])
    assert (tmp_path / "c.csv").read_text().splitlines() == ["s;a", "0;", "1;2.5"]  # 9 significant digits, %g style


def test_names():
    assert trial_name(3, "/data/input/14/1") == "trial_03_14_1"
    assert level_name(0.35) == "ratio_0.35" and level_name(None) == "ratio_unknown"
