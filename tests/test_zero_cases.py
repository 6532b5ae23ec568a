"""Zero where the physics allows it: g = 0, no damping, a point mass (I = 0), a massless link.

Each case is checked against something known without robodyn: the textbook equations of
the point-mass double pendulum, Newton–Euler, the conservation of energy and of angular
momentum of a free arm. A singular M and negative or non-finite values stay errors.
"""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import robodyn as rd
from robodyn import newton_euler

ARM = {"m1": 1.3, "l1": 0.9, "r1": 0.4, "I1": 0.05, "m2": 0.7, "l2": 0.6, "r2": 0.35,
       "I2": 0.02, "g": 9.81}


def point_masses(m1, m2, l1, l2, g):
    """planar_arm's parameters for two point masses at the ends of massless rods."""
    return {"m1": m1, "l1": l1, "r1": l1, "I1": 0.0, "m2": m2, "l2": l2, "r2": l2, "I2": 0.0,
            "g": g}


def textbook_double_pendulum(phi, phid, m1, m2, l1, l2, g):
    """φ̈ of the point-mass double pendulum, angles from the downward vertical (absolute):

        (m1 + m2) l1 φ̈1 + m2 l2 φ̈2 cos(φ1 - φ2) + m2 l2 φ̇2² sin(φ1 - φ2) + (m1 + m2) g sin φ1 = 0
        l2 φ̈2 + l1 φ̈1 cos(φ1 - φ2) - l1 φ̇1² sin(φ1 - φ2) + g sin φ2 = 0
    """
    d = phi[0] - phi[1]
    A = np.array([[(m1 + m2) * l1, m2 * l2 * np.cos(d)], [l1 * np.cos(d), l2]])
    b = -np.array([m2 * l2 * phid[1] ** 2 * np.sin(d) + (m1 + m2) * g * np.sin(phi[0]),
                   -l1 * phid[0] ** 2 * np.sin(d) + g * np.sin(phi[1])])
    return np.linalg.solve(A, b)


def test_point_mass_double_pendulum_equals_the_textbook_equations(rng):
    arm = rd.models.planar_arm(2)
    for _ in range(5):
        m1, m2, l1, l2 = rng.uniform(0.3, 2.0, 4)
        num = arm.numeric(point_masses(m1, m2, l1, l2, 9.81))  # I = 0 is accepted
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-2, 2, 2)
        qdd = num.forward_dynamics(q, qd)
        # θ1 from +x, θ2 relative  ->  φ from the downward vertical, absolute
        phi = np.array([q[0] + np.pi / 2, q[0] + q[1] + np.pi / 2])
        phid = np.array([qd[0], qd[0] + qd[1]])
        expected = textbook_double_pendulum(phi, phid, m1, m2, l1, l2, 9.81)
        assert_allclose([qdd[0], qdd[0] + qdd[1]], expected, rtol=1e-10, atol=1e-10)


def test_point_mass_double_pendulum_mass_matrix_in_closed_form():
    arm = rd.models.planar_arm(2)
    p = arm.parameters
    m1, m2, l1, l2 = p["m1"], p["m2"], p["l1"], p["l2"]
    c2 = sp.cos(arm.coordinates[1])
    M = arm.mass_matrix.subs({p["I1"]: 0, p["I2"]: 0, p["r1"]: l1, p["r2"]: l2})
    textbook = sp.Matrix([[(m1 + m2) * l1 ** 2 + m2 * l2 ** 2 + 2 * m2 * l1 * l2 * c2,
                           m2 * l2 ** 2 + m2 * l1 * l2 * c2],
                          [m2 * l2 ** 2 + m2 * l1 * l2 * c2, m2 * l2 ** 2]])
    assert (M - textbook).expand() == sp.zeros(2, 2)


def test_point_mass_double_pendulum_simulates_and_conserves_energy():
    tr = rd.simulate(rd.models.planar_arm(2), [-0.5, 1.0], [0.0, 0.0], (0, 3),
                     params=point_masses(1.0, 1.0, 1.0, 1.0, 9.81))
    assert np.ptp(tr.q[:, 1]) > 0.5  # it really moves
    assert np.max(np.abs(tr.energy - tr.energy[0])) < 1e-8


def test_rigid_body_pendulum_with_no_inertia_is_the_point_mass_pendulum(rng):
    body = rd.models.pendulum(rigid_body=True).numeric({"m": 1.5, "r": 0.8, "I": 0, "g": 9.81})
    point = rd.models.pendulum().numeric({"m": 1.5, "l": 0.8, "g": 9.81})
    q, qd = rng.uniform(-3, 3, (20, 1)), rng.uniform(-2, 2, (20, 1))
    assert_allclose(body.forward_dynamics(q, qd), point.forward_dynamics(q, qd), rtol=1e-13)
    assert_allclose(body.forward_dynamics([np.pi / 2], [0.0]), [-9.81 / 0.8], rtol=1e-13)


def test_zero_damping_is_the_undamped_pendulum(rng):
    damped = rd.models.pendulum(damping=True).numeric({"m": 1, "l": 0.5, "g": 9.81, "c": 0})
    plain = rd.models.pendulum().numeric({"m": 1, "l": 0.5, "g": 9.81})
    q, qd = rng.uniform(-3, 3, (20, 1)), rng.uniform(-2, 2, (20, 1))
    assert_allclose(damped.forward_dynamics(q, qd), plain.forward_dynamics(q, qd), rtol=1e-14)


def test_zero_gravity_gives_no_gravity_vector(rng):
    num = rd.models.planar_arm(3).numeric(
        {**{f"{k}{i}": v for i in (1, 2, 3) for k, v in
            (("m", 1.0), ("l", 0.7), ("r", 0.3), ("I", 0.04))}, "g": 0.0})
    q = rng.uniform(-3, 3, (50, 3))
    assert np.array_equal(num.gravity_vector(q), np.zeros((50, 3)))


def angular_momentum(q, qd, p, n):
    """L_z about the base, Σ m_i (p_i × v_i)_z + I_i φ̇_i, from the centres of mass directly."""
    phi, phid = np.cumsum(q, axis=1), np.cumsum(qd, axis=1)
    total = np.zeros(len(q))
    px = py = vx = vy = 0.0
    for i in range(n):
        l, r, m, inertia = (p[f"{k}{i + 1}"] for k in ("l", "r", "m", "I"))
        c, s = np.cos(phi[:, i]), np.sin(phi[:, i])
        cx, cy = px + r * c, py + r * s  # centre of mass of link i and its velocity
        cvx, cvy = vx - r * s * phid[:, i], vy + r * c * phid[:, i]
        total += m * (cx * cvy - cy * cvx) + inertia * phid[:, i]
        px, py = px + l * c, py + l * s
        vx, vy = vx - l * s * phid[:, i], vy + l * c * phid[:, i]
    return total


@pytest.mark.parametrize("n", [2, 3])
def test_a_free_arm_without_gravity_conserves_energy_and_angular_momentum(n):
    p = {"m1": 1.2, "l1": 0.8, "r1": 0.3, "I1": 0.05, "m2": 0.6, "l2": 0.7, "r2": 0.3,
         "I2": 0.02, "m3": 0.4, "l3": 0.5, "r3": 0.2, "I3": 0.01}
    p = {k: v for k, v in p.items() if int(k[-1]) <= n}
    arm = rd.models.planar_arm(n)
    qd0 = [1.0, -2.0, 3.0][:n]
    free = rd.simulate(arm, [0.3] * n, qd0, (0, 4), params={**p, "g": 0.0})
    assert np.ptp(free.q[:, 1]) > 1.0  # the links swing relative to each other
    L = angular_momentum(free.q, free.qd, p, n)
    assert abs(L[0]) > 0.1
    assert np.max(np.abs(L - L[0])) < 1e-8 * (1 + abs(L[0]))
    assert np.max(np.abs(free.energy - free.energy[0])) < 1e-8 * free.energy[0]
    # the same motion under gravity does not keep L: the check can fail
    heavy = rd.simulate(arm, [0.3] * n, qd0, (0, 4), params={**p, "g": 9.81})
    L = angular_momentum(heavy.q, heavy.qd, p, n)
    assert np.max(np.abs(L - L[0])) > 0.1


def test_a_massless_link_agrees_with_newton_euler(rng):
    # link 1 massless (m1 = I1 = 0), link 2 a rigid body: M stays positive definite
    p = {**ARM, "m1": 0.0, "I1": 0.0}
    num = rd.models.planar_arm(2).numeric(p)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-3, 3, 2), rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        assert_allclose(num.inverse_dynamics(q, qd, qdd),
                        newton_euler.inverse_dynamics(q, qd, qdd, p), rtol=1e-12, atol=1e-12)
    tr = rd.simulate(rd.models.planar_arm(2), [0.2, 0.5], [0.0, 0.0], (0, 2), params=p)
    assert np.max(np.abs(tr.energy - tr.energy[0])) < 1e-8


def test_all_masses_zero_is_a_clear_error_where_m_is_used():
    p = {**ARM, "m1": 0.0, "I1": 0.0, "m2": 0.0, "I2": 0.0}
    with pytest.raises(ValueError, match=r"^M\(q0\) of the planar 2-link arm is not positive "
                                         r"definite \(its eigenvalues are \[0.0, 0.0\]\)"):
        rd.simulate(rd.models.planar_arm(2), [0.2, 0.5], [0.0, 0.0], (0, 1), params=p)
    with pytest.raises(ValueError, match=r"^the mass matrix M\(q\) of the planar 2-link arm is "
                                         r"singular at q = \[0.2, 0.5\]"):
        rd.models.planar_arm(2).numeric(p).forward_dynamics([0.2, 0.5], [0.0, 0.0])


@pytest.mark.parametrize("name, value, message", [
    ("m1", -1.0, r"^params\['m1'\] must not be negative, got -1.0"),
    ("I2", -0.01, r"^params\['I2'\] must not be negative, got -0.01"),
    ("g", -9.81, r"^params\['g'\] must not be negative, got -9.81"),
    ("g", np.nan, r"^params\['g'\] must be finite, got nan"),
    ("m2", np.inf, r"^params\['m2'\] must be finite, got inf"),
])
def test_negative_and_non_finite_values_stay_refused(name, value, message):
    with pytest.raises(ValueError, match=message):
        rd.models.planar_arm(2).numeric({**ARM, name: value})


def test_negative_damping_stays_refused():
    with pytest.raises(ValueError, match=r"^params\['c'\] must not be negative, got -0.5"):
        rd.models.pendulum(damping=True).numeric({"m": 1, "l": 1, "g": 9.81, "c": -0.5})


def test_zero_is_refused_for_a_parameter_the_system_divides_by():
    x = rd.dynamicsymbols("x")
    m, k = sp.symbols("m k", positive=True)
    spring = rd.LagrangianSystem([x], m * x.diff(rd.t) ** 2 / 2, x ** 2 / (2 * k),
                                 name="the soft spring")
    assert spring.numeric({"m": 1, "k": 2}).forward_dynamics([1.0], [0.0])[0] == -0.5
    with pytest.raises(ValueError, match=r"^params\['k'\] must be positive: the soft spring "
                                         r"divides by it \(in the potential\), got 0.0"):
        spring.numeric({"m": 1, "k": 0})
    assert spring.numeric({"m": 0, "k": 2}).params["m"] == 0.0  # m only multiplies
