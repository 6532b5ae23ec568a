"""Recursive Newton–Euler against textbook closed forms and an energy-based derivation."""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn import newton_euler as ne

# deliberately unequal: r != l/2 and I != m l²/12, so that swapped terms show
P2 = dict(m1=1.3, l1=0.9, r1=0.35, I1=0.07, m2=0.8, l2=0.7, r2=0.41, I2=0.03, g=9.81)


def spong_2r(q, qd, qdd, p):
    """Spong, Hutchinson & Vidyasagar, Robot Modeling and Control, ch. 7 (2R planar arm)."""
    m1, l1, r1, I1, m2, r2, I2, g = (p[k] for k in "m1 l1 r1 I1 m2 r2 I2 g".split())
    c2, s2 = np.cos(q[:, 1]), np.sin(q[:, 1])
    d11 = m1 * r1**2 + m2 * (l1**2 + r2**2 + 2 * l1 * r2 * c2) + I1 + I2
    d12 = m2 * (r2**2 + l1 * r2 * c2) + I2
    d22 = m2 * r2**2 + I2
    h = -m2 * l1 * r2 * s2
    g1 = (m1 * r1 + m2 * l1) * g * np.cos(q[:, 0]) + m2 * r2 * g * np.cos(q[:, 0] + q[:, 1])
    g2 = m2 * r2 * g * np.cos(q[:, 0] + q[:, 1])
    t1 = d11 * qdd[:, 0] + d12 * qdd[:, 1] + 2 * h * qd[:, 0] * qd[:, 1] + h * qd[:, 1]**2 + g1
    t2 = d12 * qdd[:, 0] + d22 * qdd[:, 1] - h * qd[:, 0]**2 + g2
    return np.stack([t1, t2], axis=1)


def test_two_link_matches_spong_closed_form():
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 40, 2))
    np.testing.assert_allclose(ne.inverse_dynamics(q, qd, qdd, P2), spong_2r(q, qd, qdd, P2),
                               rtol=1e-12, atol=1e-12)


def test_single_state_and_batch_agree():
    rng = np.random.default_rng(2)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 7, 2))
    batch = ne.inverse_dynamics(q, qd, qdd, P2)
    for k in range(7):
        np.testing.assert_allclose(ne.inverse_dynamics(q[k], qd[k], qdd[k], P2), batch[k])


def energies_n_link(n):
    """T and V of an n-link planar arm written out from the COM velocities, by hand."""
    th = rd.dynamicsymbols(f"theta1:{n + 1}")
    p = {k: sp.Symbol(k, positive=True) for k in ne.link_parameters(n)}
    T = V = 0
    x0 = y0 = phi = 0
    for i in range(1, n + 1):
        phi = phi + th[i - 1]
        xc = x0 + p[f"r{i}"] * sp.cos(phi)
        yc = y0 + p[f"r{i}"] * sp.sin(phi)
        T += p[f"m{i}"] * (xc.diff(rd.t)**2 + yc.diff(rd.t)**2) / 2 \
            + p[f"I{i}"] * phi.diff(rd.t)**2 / 2
        V += p[f"m{i}"] * p["g"] * yc
        x0, y0 = x0 + p[f"l{i}"] * sp.cos(phi), y0 + p[f"l{i}"] * sp.sin(phi)
    return th, p, T, V


@pytest.mark.parametrize("n", [3])
def test_matches_lagrange_for_longer_chains(n):
    th, p, T, V = energies_n_link(n)
    system = rd.LagrangianSystem(th, T, V, parameters=p)
    rng = np.random.default_rng(n)
    values = {k: float(rng.uniform(0.3, 1.5)) for k in p}
    values["g"] = 9.81
    num = system.numeric(values)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 10, n))
    np.testing.assert_allclose(ne.inverse_dynamics(q, qd, qdd, values),
                               num.inverse_dynamics(q, qd, qdd), rtol=1e-10, atol=1e-10)


def test_symbolic_recursion_equals_numeric():
    th = rd.dynamicsymbols("theta1:3")
    p = {k: sp.Symbol(k) for k in ne.link_parameters(2)}
    tau = ne.inverse_dynamics_symbolic(th, p)
    q, qd, qdd = np.array([[0.4, -1.1]]), np.array([[0.7, 0.2]]), np.array([[-0.3, 1.9]])
    subs = {}
    for i in range(2):
        subs[th[i].diff(rd.t, 2)] = qdd[0, i]
        subs[th[i].diff(rd.t)] = qd[0, i]
    values = [tau[i].subs(subs).subs({th[0]: q[0, 0], th[1]: q[0, 1]})
              .subs({p[k]: v for k, v in P2.items()}) for i in range(2)]
    np.testing.assert_allclose(np.array(values, dtype=float), spong_2r(q, qd, qdd, P2)[0],
                               rtol=1e-12)


def test_static_tip_force_by_virtual_work():
    # holding still against a tip force F needs τ = Jᵀ F (here with g = 0)
    p = dict(P2, g=0.0)
    q = np.array([0.3, 0.9])
    F = np.array([1.5, -2.0])
    l1, l2 = p["l1"], p["l2"]
    J = np.array([[-l1 * np.sin(q[0]) - l2 * np.sin(q[0] + q[1]), -l2 * np.sin(q[0] + q[1])],
                  [l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]), l2 * np.cos(q[0] + q[1])]])
    tau = ne.inverse_dynamics(q, np.zeros(2), np.zeros(2), p, tip_force=F)
    np.testing.assert_allclose(tau, J.T @ F, rtol=1e-12)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="missing I2"):
        ne.inverse_dynamics([0, 0], [0, 0], [0, 0], {k: 1.0 for k in ne.link_parameters(2)
                                                     if k != "I2"})
    with pytest.raises(ValueError, match="same shape"):
        ne.inverse_dynamics([0, 0], [0, 0], [0], P2)
    with pytest.raises(TypeError, match="params"):
        ne.inverse_dynamics([0, 0], [0, 0], [0, 0], [1, 2])
