"""models.planar_arm: compact closed forms checked against Spong's 2R arm and Newton–Euler."""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn import newton_euler as ne

from .test_newton_euler import P2, spong_2r


def random_params(arm, rng):
    p = {k: float(rng.uniform(0.3, 1.5)) for k in arm.parameters}
    p["g"] = 9.81
    return p


def test_two_link_matches_spong():
    arm = rd.models.planar_arm(2)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 30, 2))
    tau = arm.numeric(P2).inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(tau, spong_2r(q, qd, qdd, P2), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [1, 3, 4])
def test_matches_newton_euler(n):
    arm = rd.models.planar_arm(n)
    rng = np.random.default_rng(n)
    p = random_params(arm, rng)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 20, n))
    np.testing.assert_allclose(arm.numeric(p).inverse_dynamics(q, qd, qdd),
                               ne.inverse_dynamics(q, qd, qdd, p), rtol=1e-10, atol=1e-10)


def test_closed_forms_agree_with_the_energies():
    # M is the Hessian of T in q̇ and G the gradient of V: check the given closed forms
    arm = rd.models.planar_arm(3)
    v = arm.velocities
    rng = np.random.default_rng(0)
    hessian = sp.hessian(arm.kinetic, v)
    grad = sp.Matrix([arm.potential.diff(q) for q in arm.coordinates])
    point = {s: float(rng.uniform(0.3, 1.5)) for s in arm.parameters.values()}
    point.update({q: float(rng.uniform(-2, 2)) for q in arm.coordinates})
    for given, derived in ((arm.mass_matrix, hessian), (arm.gravity_vector, grad)):
        diff = (given - derived).xreplace(point)
        assert max(abs(float(x)) for x in diff) < 1e-12


def test_mdot_minus_2c_is_skew_for_three_links():
    arm = rd.models.planar_arm(3)
    M, C = arm.mass_matrix, arm.coriolis_matrix
    N = M.diff(rd.t) - 2 * C
    rng = np.random.default_rng(3)
    point = {s: float(rng.uniform(0.3, 1.5)) for s in arm.parameters.values()}
    for v in arm.velocities:
        point[v] = float(rng.uniform(-2, 2))
    vals = (N.xreplace({v: point[v] for v in arm.velocities})
            .xreplace({q: float(rng.uniform(-2, 2)) for q in arm.coordinates})
            .xreplace(point))
    A = np.array(vals.tolist(), dtype=float)
    assert np.max(np.abs(A)) > 1e-3  # not trivially zero
    np.testing.assert_allclose(A + A.T, 0, atol=1e-12)


def test_sums_of_angles_stay_together():
    M = rd.models.planar_arm(3).mass_matrix
    th = rd.models.planar_arm(3).coordinates
    assert M[0, 0].has(sp.cos(th[1] + th[2]))
    assert not M[0, 0].has(sp.sin(th[1]))  # no expanded products of sines and cosines


def test_energy_conserved_in_a_free_swing():
    arm = rd.models.planar_arm(2)
    tr = rd.simulate(arm, [0.3, -0.8], [0.0, 0.0], (0, 10), params=P2)
    assert np.ptp(tr.energy) / abs(tr.energy[0]) < 1e-8


@pytest.mark.parametrize("bad", [0, -1, 2.0, "2", True, None])
def test_n_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="n must be a positive integer"):
        rd.models.planar_arm(bad)
