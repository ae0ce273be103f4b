"""A curve's band over gait cycles: its pointwise mean and the 95 % confidence band of that mean.

`analysis.aggregate.band` computes one from the cycles; the database glue keeps and reads back its mean and band.
Free of numpy at import, so the results browser and the command line can hold stored bands cheaply.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Band:
    """Pointwise statistics over cycles at the 101 normalised times: mean, 95 % CI of the mean (`low`, `high`),
    and where known the SD and cycle count (a band read back from the store keeps only mean and CI)."""

    mean: np.ndarray | tuple[float, ...]
    low: np.ndarray | tuple[float, ...]
    high: np.ndarray | tuple[float, ...]
    sd: np.ndarray | None = None
    n: np.ndarray | None = None
