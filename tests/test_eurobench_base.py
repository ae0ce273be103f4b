"""The export's free-flyer -> RBDL base conversion inverts the reader's conversion (analysis.base_coordinates)."""

from __future__ import annotations

import numpy as np

from analysis import base_coordinates as bc
from conductor.results.eurobench import base_coordinates as inv


def test_round_trip_through_rbdl_coordinates():
    rng = np.random.default_rng(4)
    n = 50
    coords = np.hstack([rng.normal(size=(n, 3)), rng.uniform(-0.6, 0.6, size=(n, 3))])
    coords[:, 3] += np.linspace(0, 4.0, n)  # yaw past pi: unwrapping must keep it continuous
    coord_rates, coord_acc, forces = rng.normal(size=(n, 6)), rng.normal(size=(n, 6)), rng.normal(size=(n, 6))
    q = bc.base_configuration(coords)
    v = bc.base_velocity(coords, coord_rates)
    a = bc.base_acceleration(coords, coord_rates, coord_acc)
    tau = bc.base_generalized_force(coords, forces)
    back = inv.coordinates(q)
    np.testing.assert_allclose(back, coords, atol=1e-12)
    np.testing.assert_allclose(inv.rates(back, v), coord_rates, atol=1e-10)
    np.testing.assert_allclose(inv.accelerations(back, coord_rates, v, a), coord_acc, atol=1e-10)
    np.testing.assert_allclose(inv.generalized_forces(back, tau), forces, atol=1e-10)
