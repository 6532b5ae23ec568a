"""The generated numeric code: equal to plain sympy evaluation, shared across parameter sets."""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd


def random_params(system, rng):
    return {k: float(rng.uniform(0.3, 1.5)) for k in system.parameters} | {"g": 9.81}


def plain(system, params, q, qd):
    """M and h = C q̇ + G - Q by substituting numbers into the sympy expressions."""
    subs = {**dict(zip(system.velocities, qd)), **dict(zip(system.coordinates, q))}
    values = {system.parameters[k]: v for k, v in params.items()}
    M = np.array(system.mass_matrix.xreplace(subs).xreplace(values).evalf(30), dtype=float)
    C = np.array(system.coriolis_matrix.xreplace(subs).xreplace(values).evalf(30), dtype=float)
    G = np.array(system.gravity_vector.xreplace(subs).xreplace(values).evalf(30), dtype=float)
    return M, C @ np.asarray(qd) + G[:, 0]


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_right_hand_side_equals_plain_evaluation(n):
    arm = rd.models.planar_arm(n)
    rng = np.random.default_rng(n)
    params = random_params(arm, rng)
    rhs = arm.numeric(params).ode_rhs()
    for _ in range(3):
        q, qd, tau = rng.uniform(-2, 2, (3, n))
        M, h = plain(arm, params, q, qd)
        expected = np.linalg.solve(M, tau - h)
        forced = arm.numeric(params).ode_rhs(lambda t, q_, v_, tau=tau: tau)
        got = np.array(forced(0.0, np.r_[q, qd]))
        np.testing.assert_allclose(got[:n], qd, rtol=0, atol=0)
        np.testing.assert_allclose(got[n:], expected, rtol=1e-12, atol=1e-12)
        free = np.array(rhs(0.0, np.r_[q, qd]))[n:]
        np.testing.assert_allclose(free, np.linalg.solve(M, -h), rtol=1e-12, atol=1e-12)


def test_batched_inverse_dynamics_over_several_blocks_equals_plain():
    arm = rd.models.planar_arm(3)
    rng = np.random.default_rng(7)
    params = random_params(arm, rng)
    num = arm.numeric(params)
    N = 10_000  # more than one block of samples
    q, qd, qdd = rng.uniform(-2, 2, (3, N, 3))
    tau = num.inverse_dynamics(q, qd, qdd)
    for i in (0, 4095, 4096, 9999):
        M, h = plain(arm, params, q[i], qd[i])
        np.testing.assert_allclose(tau[i], M @ qdd[i] + h, rtol=1e-12, atol=1e-12)
    M = num.mass_matrix(q)
    h = num.bias(q, qd)
    np.testing.assert_allclose(tau, np.einsum("sij,sj->si", M, qdd) + h, rtol=1e-12, atol=1e-12)


def test_time_dependent_forces_per_block():
    sm = rd.models.spring_mass(forcing=True)
    num = sm.numeric({"m": 1.0, "k": 2.0, "F0": 0.5, "w": 3.0})
    t = np.linspace(0, 10, 9000)
    x = np.zeros((9000, 1))
    tau = num.inverse_dynamics(x, x, x, t=t)
    np.testing.assert_allclose(tau[:, 0], -0.5 * np.cos(3.0 * t), atol=1e-15)


def test_parameter_sets_share_the_generated_code():
    arm = rd.models.planar_arm(2)
    rng = np.random.default_rng(1)
    a, b = random_params(arm, rng), random_params(arm, rng)
    num_a, num_b = arm.numeric(a), arm.numeric(b)
    assert num_a._code is num_b._code  # generated once for the system
    q = np.array([0.4, -0.3])
    for params, num in ((a, num_a), (b, num_b)):
        M, _ = plain(arm, params, q, [0.0, 0.0])
        np.testing.assert_allclose(num.mass_matrix(q), M, rtol=1e-13)


def test_generated_source_has_no_parameter_values_baked_in():
    arm = rd.models.planar_arm(2)
    source = arm.numeric(random_params(arm, np.random.default_rng(0)))._code.rhs_source
    assert "9.81" not in source and "def rhs(time, y, tau=None):" in source
    assert sp.Symbol("p8").name in source  # g, read as a global
