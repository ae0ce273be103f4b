"""The PI image: the Dockerfile's `pip install .` and entry point run the reference's Docker call unchanged.

The call is eb_hum_bench's test plan (`tests/test_plan.xml`): `docker run --rm -v IN:/in -v OUT:/out IMAGE
run_i3sa.py --conf /in/reemc_conf/robot.yaml … --out /out`, IN being the reference's `tests/` folder. Where a
container engine answers, the image is built and run so. Elsewhere (this project's machines have none) the same
entry point runs from a clean, non-editable install of exactly the files the Dockerfile copies, into a fresh
virtual environment, with the same arguments (/in and /out mapped to the data and a temporary folder). Either way
the files must equal those of `run_i3sa` run from the checkout (which the parity test holds to the reference).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.eurobench_pi.cli import main
from testkit.shared_data import REPO, SHARED_DATA

DATA = SHARED_DATA / "tests"
TEST_PLAN_CALL = (
    "run_i3sa.py --conf /in/reemc_conf/robot.yaml --model /in/reemc_conf/reemc.lua "
    "--pos /in/input/2021_02_19/14/1/pos.csv --vel /in/input/2021_02_19/14/1/vel.csv "
    "--acc /in/input/2021_02_19/14/1/acc.csv --trq /in/input/2021_02_19/14/1/trq.csv "
    "--ftl /in/input/2021_02_19/14/1/ftl.csv --ftr /in/input/2021_02_19/14/1/ftr.csv "
    "--gait /in/input/2021_02_19/14/1/gaitEvents.yaml --out /out"
)
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not (DATA / "input/2021_02_19/14/1/gaitEvents.yaml").is_file(),
                       reason="eb_hum_bench data not present"),
]


def dockerfile_sources() -> list[str]:
    """The paths the Dockerfile COPYs into the image (every argument of a COPY line but the destination)."""
    sources = []
    for line in (REPO / "Dockerfile").read_text().splitlines():
        if line.startswith("COPY "):
            sources += line.split()[1:-1]
    return sources


def container_engine() -> str | None:
    """`docker` or `podman` if one is installed and its daemon answers."""
    for engine in ("docker", "podman"):
        if shutil.which(engine) and subprocess.run([engine, "info"], capture_output=True, timeout=60).returncode == 0:
            return engine
    return None


def uv() -> str | None:
    """The uv of the project's .venv (make venv installs it), else one on PATH."""
    local = REPO / ".venv" / ".uv" / "bin" / "uv"
    return str(local) if local.is_file() else shutil.which("uv")


def clean_install(work: Path) -> Path:
    """A fresh venv with i3sa installed, not editable, from a copy of the Dockerfile's sources; its bin folder."""
    source = work / "src"
    source.mkdir()
    for name in dockerfile_sources():
        path = REPO / name
        if path.is_dir():
            shutil.copytree(path, source / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            shutil.copy2(path, source / name)
    venv = work / "venv"
    tool = uv()
    if tool is None:
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(venv / "bin/python"), "-m", "pip", "install", "-q", str(source)], check=True)
        return venv / "bin"
    subprocess.run([tool, "venv", "-q", "--python", sys.executable, str(venv)], check=True)
    install = [tool, "pip", "install", "-q", "--python", str(venv / "bin/python"), str(source)]
    if subprocess.run([*install, "--offline"], capture_output=True).returncode != 0:  # cache first, then PyPI
        subprocess.run(install, check=True)
    return venv / "bin"


def in_checkout(out: Path) -> Path:
    args = [a.replace("/in/", f"{DATA}/") for a in TEST_PLAN_CALL.split()]
    assert main([*args[:-1], str(out)]) == 0
    return out


def assert_same_files(got: Path, expected: Path) -> None:
    names = sorted(p.name for p in expected.glob("*.yaml"))
    assert len(names) == 106 and sorted(p.name for p in got.glob("*.yaml")) == names
    for name in names:
        assert (got / name).read_text() == (expected / name).read_text(), name


def test_the_image_entry_point_runs_the_reference_docker_call(tmp_path):
    engine = container_engine()
    out = tmp_path / "out"
    out.mkdir()
    if engine is not None:
        image = "i3sa-pi-test"
        subprocess.run([engine, "build", "-q", "-t", image, str(REPO)], check=True, timeout=3600)
        os.chmod(out, 0o777)  # the image runs as an unprivileged user, as the reference's
        call = [engine, "run", "--rm", "-v", f"{DATA}:/in:ro", "-v", f"{out}:/out", image, *TEST_PLAN_CALL.split()]
    else:
        bin_dir = clean_install(tmp_path)
        where = subprocess.run([str(bin_dir / "python"), "-c", "import analysis; print(analysis.__file__)"],
                               capture_output=True, text=True, check=True, cwd=tmp_path).stdout.strip()
        assert Path(where).is_relative_to(bin_dir.parent), f"not a clean install: analysis from {where}"
        args = [a.replace("/in/", f"{DATA}/") for a in TEST_PLAN_CALL.split()[:-1]]
        call = [str(bin_dir / "run_i3sa"), *args, str(out)]
    done = subprocess.run(call, capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "wrote 106 PI files" in done.stdout
    assert_same_files(out, in_checkout(tmp_path / "checkout"))
