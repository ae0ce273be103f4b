"""The built wheel, installed non-editable into a fresh venv, is the whole app when run from an unrelated directory.

Only i3sa itself comes from the wheel: it is built with this venv's setuptools (`pip wheel --no-deps
--no-build-isolation`) and installed with `--no-deps`; the dependencies are this venv's site-packages, put on the
fresh venv's path by a `.pth` file, so the test downloads nothing.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


def _run(cmd: list[str], **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run(cmd, capture_output=True, text=True, **kwargs)
    assert result.returncode == 0, f"{' '.join(map(str, cmd))}\n{result.stdout}\n{result.stderr}"
    return result


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, dict[str, str], Path]:
    """(the fresh venv's i3sa script, its environment, an unrelated working directory)."""
    root = tmp_path_factory.mktemp("wheel")
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(root / "dist"),
          str(REPO)])
    [wheel] = (root / "dist").glob("i3sa-*.whl")
    env_dir = root / "venv"
    venv.create(env_dir, with_pip=False)
    python = env_dir / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "-q", str(wheel)])
    site = Path(_run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip())
    ours = Path(sysconfig.get_paths()["purelib"])
    (site / "00-i3sa-test-deps.pth").write_text(f"{ours}\n")
    for pth in ours.glob("*.pth"):  # e.g. pinocchio's cmeel.pth; not the editable install of this checkout
        if not pth.name.startswith("__editable__"):
            (site / pth.name).write_text(pth.read_text())
    home = root / "home"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("I3SA_", "XDG_", "PYTHON"))}
    env.update(HOME=str(home), I3SA_DATA_DIR=str(root / "data"), PATH=f"{env_dir / 'bin'}:{env.get('PATH', '')}")
    work = root / "elsewhere"
    work.mkdir()
    return env_dir / "bin" / "i3sa", env, work


def i3sa(installed, *args: str) -> subprocess.CompletedProcess:
    script, env, work = installed
    return _run([str(script), *args], env=env, cwd=work)


def test_the_code_runs_from_the_wheel_not_the_checkout(installed):
    script, env, work = installed
    where = _run([str(script.parent / "python"), "-c", "import conductor, configs; print(conductor.__file__); "
                  "print(configs.__file__)"], env=env, cwd=work).stdout.split()
    assert all(str(script.parent.parent) in path and str(REPO) not in path for path in where)
    assert i3sa(installed, "--version").stdout.startswith("i3sa 0.")


def test_robots_and_schedule_from_the_shipped_configs(installed):
    robots = {r["name"]: r for r in json.loads(i3sa(installed, "robots", "--json").stdout)}
    assert {"reemc", "sim-reemc", "sim-small"} <= set(robots)
    assert all(r["error"] is None for r in robots.values())
    levels = json.loads(i3sa(installed, "schedule", "--robot", "reemc", "--json").stdout)["levels"]
    assert [lv["step_count"] for lv in levels[:5]] == [24, 19, 16, 14, 12]


def test_user_configs_from_xdg_config_home(installed, tmp_path):
    script, env, work = installed
    mine = tmp_path / "xdg" / "i3sa" / "robots"
    mine.mkdir(parents=True)
    shipped = json.loads(i3sa(installed, "robots", "--json").stdout)
    small = Path(next(r["path"] for r in shipped if r["name"] == "sim-small"))
    text = small.read_text().replace("name: sim-small", "name: lab-biped", 1)
    (mine / "lab-biped.yaml").write_text(text.replace("file: models/", f"file: {small.parent / 'models'}/", 1))
    listed = _run([str(script), "robots", "--json"], env={**env, "XDG_CONFIG_HOME": str(tmp_path / "xdg")}, cwd=work)
    assert "lab-biped" in {r["name"] for r in json.loads(listed.stdout)}


def test_db_upgrade_creates_the_database_in_the_data_dir(installed):
    _script, env, _work = installed
    i3sa(installed, "db", "upgrade")
    assert (Path(env["I3SA_DATA_DIR"]) / "i3sa.db").is_file()
    doc = json.loads(i3sa(installed, "db", "current", "--json").stdout)
    assert doc["up_to_date"] is True


def test_analyze_a_csv_trial_with_the_shipped_reemc_model(installed, shared_data):
    run = shared_data / "tests" / "input" / "2021_02_19" / "14" / "1"
    doc = json.loads(i3sa(installed, "analyze", str(run), "--robot", "reemc", "--ratio", "0.35", "--json",
                          "--workers", "1").stdout)
    [level] = doc["levels"]
    assert level["cycles"] >= 5 and abs(level["step_length"] - 0.35 * 0.8585) < 1e-9
    assert -0.2 < level["table2"]["min_d_bc"]["mean"] < 0.0


def test_analyze_a_csv_trial_folder(installed, tmp_path):
    """An eb_hum_bench CSV folder (written from a synthetic walk by the export code) analyses from the wheel."""
    from analysis.gait_events import write_gait_events
    from analysis.pipeline import AnalysisSettings, load_model
    from conductor.results.eurobench.csv_files import reference_tables
    from conductor.results.eurobench.trial_series import trial_series
    from robot_config import load_robot_config
    from testkit import synthetic_trial as st

    config = st.write_config(tmp_path)
    st.write_bag(tmp_path / "bag", duration=12.0, custom={"ratio": "0.25", "outcome": "success"})
    loaded = load_robot_config(config)
    series = trial_series(loaded, load_model(loaded), tmp_path / "bag", AnalysisSettings())
    folder = tmp_path / "cond_1_run_1"
    folder.mkdir()
    for name, text in reference_tables(series).items():
        (folder / name).write_text(text)
    write_gait_events(series.gait_events, folder / "gaitEvents.yaml")
    doc = json.loads(i3sa(installed, "analyze", str(folder), "--robot", str(config), "--ratio", "0.25", "--json",
                          "--workers", "1").stdout)
    [trial] = doc["trials"]
    assert trial["cycles"] == 3 and 0.0 < doc["levels"][0]["table2"]["min_d_bp"]["mean"] <= 0.07
