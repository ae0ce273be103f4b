"""The whole reference-PI computation of one run: every family whose inputs were given, then the files.

The families run in the reference's order; one whose file is missing (e.g. no acc.csv for the ZMP) is skipped
with a note, as the reference skips it, and the others are written. `pi_documents` is pure; `run_i3sa` writes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from analysis.eurobench_pi import (
    base_orientation,
    capture_point,
    com,
    cop,
    distance,
    foot_velocity,
    fpe,
    ground_reaction_forces,
    residual_forces,
    vertical_impact,
    zmp,
)
from analysis.eurobench_pi.documents import PiDocument, write_documents
from analysis.eurobench_pi.run_inputs import RunFiles, RunInputs, load_run

FAMILIES = (cop, capture_point, fpe, zmp, com, base_orientation, vertical_impact, distance, foot_velocity,
            ground_reaction_forces, residual_forces)


@dataclass(frozen=True)
class PiRun:
    """The documents of a run, by file name (without `.yaml`), and a note per family skipped."""

    documents: dict[str, PiDocument]
    skipped: tuple[str, ...]


def pi_documents(run: RunInputs) -> PiRun:
    """Every family's documents whose inputs `run` has."""
    documents: dict[str, PiDocument] = {}
    skipped = []
    for family in FAMILIES:
        missing = [kind for kind in family.NEEDS if kind not in run.provided]
        if missing:
            skipped.append(f"{family.NAME}: no {', '.join(missing)} file given")
            continue
        documents.update(family.documents(run))
    return PiRun(documents, tuple(skipped))


def run_i3sa(files: RunFiles, out: str | Path) -> tuple[list[Path], tuple[str, ...]]:
    """Compute and write the run's PI files under `out`; returns the paths written and the skip notes."""
    result = pi_documents(load_run(files))
    return write_documents(out, result.documents), result.skipped
