"""How the reports print numbers: fixed decimals without negative zeros, a value on its axis' scale, mean ± SD.

A value that rounds to zero prints as `0.00`, never `-0.00`; an SD keeps at least two significant figures and
its mean is printed to the same decimal place, so a small SD never reads `± 0.000`.
"""

from __future__ import annotations

import math

MINUS = "\u2212"  # the typographic minus matplotlib uses in tick labels


def fixed(value: float, digits: int) -> str:
    """`value` with `digits` decimals; a value that rounds to zero has no sign."""
    text = f"{value:.{max(digits, 0)}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def decimals_for(value: float, figures: int) -> int:
    """Decimals that show `figures` significant figures of `value` (0 for large values, `figures - 1` for zero)."""
    if value == 0.0 or not math.isfinite(value):
        return figures - 1
    return max(0, figures - 1 - math.floor(math.log10(abs(value))))


def on_scale(value: float, span: float, figures: int = 3) -> str:
    """`value` to `figures` significant figures, but no finer than its axis (`span`) resolves to `figures` figures;
    typographic minus (as on the axes). On a 16 cm axis -8.437 prints `−8.4` and -1e-6 `0.0`; on a 0.4 °/s axis
    an off-scale -34.171 prints `−34.2`."""
    return fixed(value, min(decimals_for(span, figures), decimals_for(value, figures))).replace("-", MINUS)


def mean_sd(mean: float, sd: float | None, digits: int, sd_figures: int = 2) -> str:
    """`mean ± sd` with at least `digits` decimals, more when needed to show `sd_figures` significant figures of SD."""
    if sd is None or not math.isfinite(sd):
        return fixed(mean, digits)
    places = max(digits, decimals_for(sd, sd_figures)) if sd > 0 else digits
    return f"{fixed(mean, places)} ± {fixed(sd, places)}"


def step_cm(step_length: float) -> str:
    """Step length in cm truncated to two decimals, as the paper prints it (30.0475 -> 30.04)."""
    return f"{math.floor(step_length * 1e4 + 1e-6) / 100:.2f}"
