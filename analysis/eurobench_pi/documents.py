"""A reference PI file: `type: 'vector'` or `'scalar'` and its value, written as the reference writes it.

The text is the reference's: `type: 'vector'` then `value: ` and the value printed by numpy's array printer on
one line (8 digits, `, ` separators) — also when the value is a 2×2 or 3×2 nesting, or a single number (its
`*_integrate_bos_dist_all` files); `type: 'scalar'` holds a Python float. Both read as YAML; an undefined
figure (where the reference stops, `statistics`) is written `.nan`, YAML's NaN.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.sources.errors import SourceError


@dataclass(frozen=True)
class PiDocument:
    """One PI file's content: `kind` 'vector' or 'scalar', `value` a number or nested lists of numbers."""

    kind: str
    value: object


def vector(value: object) -> PiDocument:
    """A `type: 'vector'` document (whatever the value's nesting, as the reference labels them all)."""
    return PiDocument("vector", value)


def scalar(value: float) -> PiDocument:
    """A `type: 'scalar'` document."""
    return PiDocument("scalar", float(value))


def text(doc: PiDocument) -> str:
    """The file's text."""
    if doc.kind == "scalar":
        return f"type: 'scalar'\nvalue: {doc.value}\n"
    with np.printoptions(nanstr=".nan", infstr=".inf"):
        printed = np.array2string(np.asarray(doc.value, dtype=float), threshold=sys.maxsize,
                                  max_line_width=sys.maxsize, separator=", ").replace("\n", "")
    return f"type: '{doc.kind}'\nvalue: {printed}\n"


def write_documents(out: str | Path, documents: Mapping[str, PiDocument]) -> list[Path]:
    """Write `<out>/<name>.yaml` for every document (the folder is created); returns the paths."""
    out = Path(out)
    paths = []
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, doc in documents.items():
            path = out / f"{name}.yaml"
            path.write_text(text(doc), encoding="utf-8")
            paths.append(path)
    except OSError as exc:
        raise SourceError(out, f"cannot write the PI files ({exc.strerror or exc})") from exc
    return paths
