"""Commands that start at once: each parses its arguments before importing what only its work needs.

Asserted on the import graph, not on time: a fresh interpreter runs `conductor.cli.main(ARGS)` and reports which
heavy packages ended up in `sys.modules` (and, for `sim --help`, with `import rclpy` failing as without ROS 2).
What each command may load, by design:
- `--version`, `analyze --help`, `sim --help`: none of them;
- `robots`, `schedule`, `robots check BAD`: the config's YAML and pydantic schema, but not rosbags (a topic's
  type is checked against the names of its ROS 2 Jazzy store, read without building it), a database, numpy or
  Pinocchio (a bad file is refused before its model is looked at); `robots check GOOD` loads Pinocchio and
  numpy, since it checks the model;
- `sessions --json`: SQLAlchemy, but not alembic (the schema revisions are read without it), numpy, rosbags or
  pydantic.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("alembic", "sqlalchemy", "numpy", "scipy", "pinocchio", "textual", "rclpy", "matplotlib", "rosbags",
         "pydantic", "yaml")
CONFIG = ("pydantic", "yaml")
DATABASE = ("sqlalchemy",)

PROBE = """
import json, sys
if {no_ros}:
    sys.modules["rclpy"] = None  # `import rclpy` raises ImportError, as without ROS 2
from conductor.cli import main
try:
    status = main({argv!r})
except SystemExit as exc:
    status = exc.code
print(json.dumps({{"status": status, "loaded": [m for m in {heavy!r} if sys.modules.get(m) is not None]}}),
      file=sys.stderr)
"""


def loaded_by(argv: list[str], data_dir: Path, *, no_ros: bool = False) -> tuple[int, set[str], str]:
    """(exit status, heavy packages imported, stdout) of `i3sa ARGV` in a fresh interpreter."""
    code = PROBE.format(argv=argv, heavy=HEAVY, no_ros=no_ros)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600,
                            env={**os.environ, "I3SA_DATA_DIR": str(data_dir)})
    report = json.loads(result.stderr.strip().splitlines()[-1])
    return int(report["status"] or 0), set(report["loaded"]), result.stdout


@pytest.mark.parametrize(("argv", "allowed"), [
    (["--version"], ()),
    (["analyze", "--help"], ()),
    (["robots"], CONFIG),
    (["schedule"], CONFIG),
    (["sessions", "--json"], DATABASE),
])
@pytest.mark.slow
def test_a_command_imports_only_what_it_needs(argv, allowed, data_dir: Path):
    from db.store import Store

    Store.open().close()  # the database exists, as on every day but the first (which migrates it with alembic)
    status, loaded, _ = loaded_by(argv, data_dir)
    assert status == 0
    assert loaded <= set(allowed), f"i3sa {' '.join(argv)} imported {sorted(loaded - set(allowed))}"


def test_sim_help_works_without_ros(data_dir: Path):
    status, loaded, out = loaded_by(["sim", "--help"], data_dir, no_ros=True)
    assert status == 0 and out.startswith("usage: i3sa sim")
    assert loaded == set()


def test_robots_check_refuses_a_bad_file_before_its_model(tmp_path: Path, data_dir: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    status, loaded, _ = loaded_by(["robots", "check", str(bad)], data_dir)
    assert status == 2
    assert loaded <= set(CONFIG), sorted(loaded - set(CONFIG))


@pytest.mark.slow
def test_robots_check_of_a_good_file_loads_the_model(data_dir: Path):
    status, loaded, out = loaded_by(["robots", "check", "sim-small"], data_dir)
    assert status == 0 and ": ok (" in out
    assert {"pinocchio", "numpy"} <= loaded and not loaded & {"sqlalchemy", "alembic", "textual", "rclpy"}
