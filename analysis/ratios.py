"""Step-length ratios compared and grouped alike everywhere: two ratios are one level when they agree to 1e-6.

Ratios are floats the protocol computes (`0.2 + 3 * 0.05`) or a recording states, so they are never compared
with `==`: `ratio_key` is the dict key that groups them and `same_ratio` the test that matches them.
"""

from __future__ import annotations

DECIMALS = 6


def ratio_key(ratio: float) -> float:
    """The key that groups ratios of one level: the ratio rounded to six decimals."""
    return round(ratio, DECIMALS)


def same_ratio(a: float, b: float) -> bool:
    """Whether two ratios name the same level (their keys are equal)."""
    return ratio_key(a) == ratio_key(b)


def percent(ratio: float | None) -> int | None:
    """A ratio as a whole percentage of the leg length (None stays None)."""
    return None if ratio is None else round(ratio * 100)
