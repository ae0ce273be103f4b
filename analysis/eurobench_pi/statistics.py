"""The reference's figures of a per-sample signal: per step (mean, integral, min, max, share ≥ 0), then [mean, SD].

As eb_hum_bench `performance_indicator.py` computes them: a step is a run of consecutive samples of one phase
(`gait_split`); the integral is Simpson's rule over the samples with unit spacing — no time step, so it scales
with the sample rate — and, for an even number of samples, the average of the two one-trapezoid variants (the
`even='avg'` rule of the scipy releases the reference ran on); the share is the percentage of samples ≥ 0; the
aggregate over steps is [mean, sample SD], [0, 0] when every value is exactly 0. Where the reference stops
(one step: `statistics.stdev` fails; no step in a phase) the undefined figure is NaN here.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import SupportsFloat

import numpy as np

Steps = Sequence[np.ndarray]


def simpson(y: np.ndarray) -> float:
    """Simpson's rule over samples 1 apart; an even count averages 'Simpson then a trapezoid' and the reverse."""
    y = np.asarray(y, dtype=float)
    n = y.size

    def odd(part: np.ndarray) -> float:
        return float((part[:-2:2] + 4.0 * part[1:-1:2] + part[2::2]).sum() / 3.0) if part.size > 2 else 0.0

    if n % 2 == 1:
        return odd(y)
    if n == 0:
        return float("nan")
    first = odd(y[:-1]) + 0.5 * (y[-2] + y[-1])
    last = odd(y[1:]) + 0.5 * (y[0] + y[1])
    return 0.5 * float(first + last)


def mean_sd(values: Sequence[float] | np.ndarray) -> list[float]:
    """[mean, sample SD] of per-step figures; [0, 0] if all are 0; SD NaN for one value, both NaN for none."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return [float("nan"), float("nan")]
    if np.all(v == 0.0):
        return [0.0, 0.0]
    return [float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else float("nan")]


def per_step(x: np.ndarray, steps: Steps, figure: Callable[[np.ndarray], SupportsFloat]) -> list[float]:
    """`figure(x[step])` for every step (positional sample indices into x)."""
    return [float(figure(x[s])) for s in steps]


def positive_share(x: np.ndarray) -> float:
    """Percentage of samples ≥ 0 (inside or on the edge of the base of support)."""
    return float(np.count_nonzero(x >= 0.0) / x.size * 100.0)


def step_mean(x: np.ndarray, steps: Steps) -> list[float]:
    """[mean, SD] over steps of the per-step mean."""
    return mean_sd(per_step(x, steps, np.mean))


def step_integral(x: np.ndarray, steps: Steps) -> list[float]:
    """[mean, SD] over steps of the per-step Simpson integral."""
    return mean_sd(per_step(x, steps, simpson))


def step_min_max(x: np.ndarray, steps: Steps) -> list[list[float]]:
    """[[mean, SD] of the per-step minima, [mean, SD] of the per-step maxima]."""
    return [mean_sd(per_step(x, steps, np.min)), mean_sd(per_step(x, steps, np.max))]


def step_max(x: np.ndarray, steps: Steps) -> list[float]:
    """[mean, SD] over steps of the per-step maximum."""
    return mean_sd(per_step(x, steps, np.max))


def step_percentage(x: np.ndarray, steps: Steps) -> list[list[float]]:
    """[[mean, SD] of the per-step share ≥ 0, [mean, SD] of the share < 0] (percent)."""
    shares = per_step(x, steps, positive_share)
    return [mean_sd(shares), mean_sd([100.0 - s for s in shares])]


def whole(x: np.ndarray) -> list[float]:
    """[mean, sample SD] over every kept sample (the reference's `all` figures)."""
    return [float(np.mean(x)), float(np.std(x, ddof=1)) if x.size > 1 else float("nan")]
