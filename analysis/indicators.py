"""All per-sample I3SA stability indicators of one trial (indicators.md §3–§9), in one call.

`compute_indicators(robot, trial, contact_left, contact_right, config)` is the single entry point used by the
pipeline: it runs the Pinocchio quantities once per sample (CoM, centroidal momentum and inertia, foot poses
and velocities), then evaluates every indicator vectorised over the samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from analysis.model import RobotModel
from analysis.trial_data import TrialData


@dataclass(frozen=True)
class WrenchConvention:
    """Where a foot's measured wrench is expressed: about `frame` + `offset` (m, in that frame's axes).

    `world_aligned` True means the force/torque components are in world axes (the eb_hum_bench CSV convention of
    the reference code); False means they are in the axes of `frame`.
    """

    left_frame: str = "left_sole_link"
    right_frame: str = "right_sole_link"
    left_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    right_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    world_aligned: bool = False


@dataclass(frozen=True)
class IndicatorConfig:
    """Choices of the indicator computation; defaults are the project's decisions (see each module's docstring).

    `leg_length` (m) and `norm_mass` (kg, None = model mass) normalise the angular momentum (§8).
    `cp_variant` "V1" textbook ICP or "V2" I3SA's FPE-direction CP (§5). `fpe_solver` "bracketed" (grid scan +
    bracketed refinement), "brentq" (scipy per sample) or "pattern15" (RBDL's 15-step search, to reproduce I3SA).
    `smoothing_lam` is the smoothing-spline λ for d/dt d_BF (None = GCV).
    """

    leg_length: float
    norm_mass: float | None = None
    cp_variant: str = "V2"
    fpe_solver: str = "bracketed"
    omega_small: float = 1e-6
    wrench: WrenchConvention = field(default_factory=WrenchConvention)
    smoothing_lam: float | None = None
    min_phase_samples: int = 5


@dataclass(frozen=True)
class Indicators:
    """Per-sample indicator arrays of one trial (n samples, SI units, world frame, z up). NaN where undefined.

    phase: `analysis.phases.Phase` codes; stance: 0 left, 1 right, -1 none. Distances d_* are signed distances to
    the base-of-support edge, positive inside. am is H_C / (m_n l^2) (1/s). orbital_energy is (n, 2) for x, y (m²/s²).
    """

    t: np.ndarray
    phase: np.ndarray
    stance: np.ndarray
    com: np.ndarray
    vcom: np.ndarray
    cop: np.ndarray
    d_bp: np.ndarray
    cp: np.ndarray
    d_bc: np.ndarray
    fpe: np.ndarray
    d_bf: np.ndarray
    fpe_projection_error: np.ndarray
    dd_bf: np.ndarray
    am: np.ndarray
    foot_angular_velocity: np.ndarray
    orbital_energy: np.ndarray


def compute_indicators(
    robot: RobotModel,
    trial: TrialData,
    contact_left: np.ndarray,
    contact_right: np.ndarray,
    config: IndicatorConfig,
) -> Indicators:
    """Compute every per-sample indicator of `trial` (q and v required) given per-sample contact masks."""
    raise NotImplementedError("analysis.indicators.compute_indicators: implementation in progress")
