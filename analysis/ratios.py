"""Step-length ratios compared and grouped alike everywhere: two ratios are one level when they agree to 1e-6.

Ratios are floats the protocol computes (`0.2 + 3 * 0.05`) or a recording states, so they are never compared
with `==`: `ratio_key` is the dict key that groups them and `same_ratio` the test that matches them. `ratio_text` writes one
as text that keeps two levels apart (0.20 and 0.205), for names and messages; data stores the float itself.
"""

from __future__ import annotations

from typing import overload

DECIMALS = 6


def ratio_key(ratio: float) -> float:
    """The key that groups ratios of one level: the ratio rounded to six decimals."""
    return round(ratio, DECIMALS)


def same_ratio(a: float, b: float) -> bool:
    """Whether two ratios name the same level (their keys are equal)."""
    return ratio_key(a) == ratio_key(b)


@overload
def percent(ratio: float) -> int | float: ...
@overload
def percent(ratio: None) -> None: ...
def percent(ratio: float | None) -> int | float | None:
    """A ratio as a percentage of the leg length: whole (20) unless its level needs decimals (20.5 for 0.205);
    None stays None."""
    if ratio is None:
        return None
    value = round(ratio * 100, DECIMALS - 2)
    return int(value) if value.is_integer() else value


def ratio_text(ratio: float, decimals: int = 2) -> str:
    """A ratio with at least `decimals` decimals and as many more as its level needs (0.2 -> `0.20`,
    0.205 -> `0.205`, 0.35000000001 -> `0.35`): two ratios that are different levels never give one text."""
    key = ratio_key(ratio)
    for places in range(decimals, DECIMALS):
        text = f"{key:.{places}f}"
        if float(text) == key:
            return text
    return f"{key:.{max(decimals, DECIMALS)}f}"


def percent_text(ratio: float) -> str:
    """`percent` as text: `20`, `20.5`."""
    return str(percent(ratio))
