"""Constraints and energies that change with time (rheonomic systems), and a singular M.

Independent references: the closed-form equation of the 1-DoF pendulum whose rod length l(t)
is substituted (θ̈ = -(2 l̇ θ̇ + g sin θ)/l), the rod tension by Newton's radial equation
(T = m g cos θ + m l θ̇² - m l̈), sympy.physics.mechanics.LagrangesMethod with a
time-dependent hol_coneqs, the closed-form motion of a particle on a plane that moves up and
down (ẍ = -(g + ḧ) sin α cos α) and its normal force m (g + ḧ) cos α, the driven oscillator's
closed-form solution, and the work–energy theorem: a moving constraint does work, and that
work is the change of T + V (so the test fails if the constraint force or the energy is
wrong, and also if the work were zero, as it is for a constraint that does not move).
"""

import warnings

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from scipy.integrate import cumulative_simpson, solve_ivp
from sympy.physics import mechanics as me

import robodyn as rd
from robodyn.constraints import ConstraintWarning, partial_t

t = rd.t
m, g = sp.symbols("m g", positive=True)
l0, v = sp.symbols("l0 v", positive=True)


def sym_accelerations(system):
    """q̈ = M⁻¹ (Q - C q̇ - G - h_t + Ψᵀ λ), symbolic, from the library's pieces."""
    qd = sp.Matrix(system.velocities)
    f = system.forces - system.coriolis_matrix * qd - system.gravity_vector \
        - system.rheonomic_terms
    if system.constraints is not None:
        f += system.constraint_forces
    return system.mass_matrix.LUsolve(f)


# -- a bead on a rod that is pulled in: l(t) = l0 - v t --------------------------------------
P_ROD = {"m": 0.7, "g": 9.81, "l0": 1.5, "v": 0.4}


@pytest.fixture(scope="module")
def rod():
    """The Cartesian pendulum whose rod is pulled in through the pivot: x² + y² = l(t)²."""
    x, y = rd.dynamicsymbols("x y")
    T = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
    return rd.LagrangianSystem([x, y], T, m * g * y,
                               constraints=[x ** 2 + y ** 2 - (l0 - v * t) ** 2],
                               name="the bead on a rod pulled in")


def length(time, p=P_ROD):
    return p["l0"] - p["v"] * time


def rod_start(theta, omega, time=0.0):
    """The Cartesian state at angle theta from the downward vertical, rate omega, time t."""
    L, Ld = length(time), -P_ROD["v"]
    s, c = np.sin(theta), np.cos(theta)
    return [L * s, -L * c], [Ld * s + L * c * omega, -Ld * c + L * s * omega]


@pytest.fixture(scope="module")
def pulled(rod):
    """2 s of a swing while the rod shortens from 1.5 m to 0.7 m."""
    q0, qd0 = rod_start(0.6, 1.0)
    return rd.simulate(rod, q0, qd0, (0, 2), params=P_ROD, t_eval=np.linspace(0, 2, 2001))


def polar(traj):
    """θ (from the downward vertical) and θ̇ of the Cartesian samples."""
    x, y = traj.q.T
    xd, yd = traj.qd.T
    return np.arctan2(x, -y), (x * yd - y * xd) / (x ** 2 + y ** 2)


def test_a_moving_rod_is_a_holonomic_constraint_with_an_offset(rod):
    cs = rod.constraints
    x, y = rod.coordinates
    assert cs.kinds == ["holonomic"] and not cs.scleronomic
    # ∂η/∂t = 2 v (l0 - v t), so that Ψ q̇ + ψ₀ = dη/dt
    assert sp.expand(cs.offsets[0] - 2 * v * (l0 - v * t)) == 0
    assert sp.expand(cs.velocity_constraint[0] - cs.expressions[0].diff(t)) == 0
    # γ = d/dt(Ψ q̇ + ψ₀) - Ψ q̈ = 2 ẋ² + 2 ẏ² - 2 v²
    assert sp.expand(cs.rate_term[0] - 2 * (x.diff(t) ** 2 + y.diff(t) ** 2 - v ** 2)) == 0
    assert rod.parameters.keys() == {"g", "l0", "m", "v"}


def test_rod_multiplier_is_minus_the_newton_tension_over_2l(rod):
    # Newton, radially (e_r from the pivot to the bead): m (l̈ - l θ̇²) = -T + m g cos θ
    th = rd.dynamicsymbols("theta")
    L = l0 - v * t
    x, y = rod.coordinates
    on_rod = {x: L * sp.sin(th), y: -L * sp.cos(th)}
    rates = {x.diff(t): sp.diff(L * sp.sin(th), t), y.diff(t): sp.diff(-L * sp.cos(th), t)}
    lam = rod.multipliers[0].xreplace(rates).xreplace(on_rod)
    tension = m * g * sp.cos(th) + m * L * th.diff(t) ** 2 - m * L.diff(t, 2)
    assert sp.simplify(lam + tension / (2 * L)) == 0


def test_rod_accelerations_agree_with_sympy_lagranges_method(rod, rng):
    x, y = rod.coordinates
    L = l0 - v * t
    lm = me.LagrangesMethod(rod.lagrangian, [x, y], hol_coneqs=[x ** 2 + y ** 2 - L ** 2])
    lm.form_lagranges_equations()
    theirs = lm.rhs()[2:4, :]  # q̈; sympy's λ has the opposite sign (its issue 30215)
    ours = sym_accelerations(rod)
    for _ in range(3):
        point = {s: rng.uniform(0.5, 1.5) for s in rod.parameters.values()}
        point |= {x.diff(t): rng.normal(), y.diff(t): rng.normal(), x: rng.normal(),
                  y: rng.normal(), t: rng.uniform(0, 1)}
        a = [complex(e.xreplace(point)) for e in ours]
        b = [complex(e.xreplace(point)) for e in theirs]
        assert_allclose(a, b, rtol=1e-12)


def test_one_dof_rod_with_length_substituted_has_the_closed_form_equation():
    # the same bead in its angle alone: T and M hold t, T has a term of order 0 (½ m l̇²)
    th = rd.dynamicsymbols("theta")
    L = l0 - v * t
    T = m * (L.diff(t) ** 2 + L ** 2 * th.diff(t) ** 2) / 2
    pend = rd.LagrangianSystem([th], T, -m * g * L * sp.cos(th))
    closed = m * L ** 2 * th.diff(t, 2) + 2 * m * L * L.diff(t) * th.diff(t) \
        + m * g * L * sp.sin(th)
    assert sp.expand(pend.equations_of_motion[0] - closed) == 0
    assert sp.expand(pend.mass_matrix[0] - m * L ** 2) == 0
    assert sp.expand(pend.rheonomic_terms[0] - 2 * m * L * L.diff(t) * th.diff(t)) == 0
    assert pend.coriolis_matrix[0] == 0
    # M q̈ + C q̇ + G + h_t is the equation of motion
    split = pend.mass_matrix * sp.Matrix(pend.accelerations) + pend.gravity_vector \
        + pend.rheonomic_terms
    assert sp.expand(split[0] - pend.equations_of_motion[0]) == 0
    lm = me.LagrangesMethod(pend.lagrangian, [th])
    assert sp.expand(lm.form_lagranges_equations()[0] - closed) == 0


def test_pulled_rod_follows_the_closed_form_angle_equation(pulled):
    def closed(time, y):  # θ̈ = -(2 l̇ θ̇ + g sin θ) / l
        return [y[1], -(2 * -P_ROD["v"] * y[1] + P_ROD["g"] * np.sin(y[0])) / length(time)]
    ref = solve_ivp(closed, (0, 2), [0.6, 1.0], t_eval=pulled.t, rtol=1e-11, atol=1e-12,
                    method="DOP853")
    theta, omega = polar(pulled)
    assert_allclose(theta, ref.y[0], atol=1e-7)
    assert_allclose(omega, ref.y[1], atol=1e-6)
    # the amplitude of the swing grows as the rod shortens (the test would see a rod of
    # fixed length: then θ̇ stays below 3.3 rad/s)
    assert np.max(np.abs(omega)) > 4.0


def test_angle_model_and_cartesian_model_move_alike(pulled):
    th = rd.dynamicsymbols("theta")
    L = l0 - v * t
    T = m * (L.diff(t) ** 2 + L ** 2 * th.diff(t) ** 2) / 2
    pend = rd.LagrangianSystem([th], T, -m * g * L * sp.cos(th))
    tr = rd.simulate(pend, [0.6], [1.0], (0, 2), params=P_ROD, t_eval=pulled.t)
    theta, _ = polar(pulled)
    assert_allclose(tr.q[:, 0], theta, atol=1e-7)


def test_pulled_rod_tension_along_the_simulation(pulled):
    theta, omega = polar(pulled)
    L = length(pulled.t)
    # l̈ = 0 for a rod pulled in at a constant rate
    tension = P_ROD["m"] * (P_ROD["g"] * np.cos(theta) + L * omega ** 2)
    assert_allclose(pulled.multipliers[:, 0], -tension / (2 * L), rtol=1e-6, atol=1e-8)
    # and the constraint force points along the rod, towards the pivot
    radial = pulled.q / L[:, None]
    assert_allclose(pulled.constraint_forces, -tension[:, None] * radial, rtol=1e-6, atol=1e-7)


def test_pulled_rod_stays_on_its_moving_constraint(pulled):
    nc = pulled.model.constraints
    assert np.max(np.abs(nc.residual(pulled.q, t=pulled.t))) < 1e-9
    assert np.max(np.abs(nc.velocity_residual(pulled.q, pulled.qd, t=pulled.t))) < 1e-8
    # the rod had its length at every sample, not its initial one
    assert_allclose(np.hypot(*pulled.q.T), length(pulled.t), atol=1e-9)
    assert np.ptp(np.hypot(*pulled.q.T)) == pytest.approx(0.8, abs=1e-6)


def test_the_work_of_the_moving_rod_is_the_energy_change(pulled):
    power = np.einsum("si,si->s", pulled.constraint_forces, pulled.qd)
    work = cumulative_simpson(power, x=pulled.t, initial=0.0)
    gained = pulled.energy - pulled.energy[0]
    assert_allclose(gained, work, atol=1e-7)
    # pulling the bead in takes work: far from zero (a fixed rod would do none)
    assert gained[-1] > 1.0
    # the power is -λ ψ₀: the moving constraint's own term
    nc = pulled.model.constraints
    assert_allclose(power, -pulled.multipliers[:, 0] * nc.offsets(pulled.q, t=pulled.t)[:, 0],
                    rtol=1e-9, atol=1e-9)


# -- a particle on a plane that moves up and down: z = x tan α + A sin(W t) -------------------
P_PLANE = {"m": 1.3, "g": 9.81, "alpha": 0.5, "A": 0.05, "W": 9.0}


@pytest.fixture(scope="module")
def plane():
    x, y, z = rd.dynamicsymbols("x y z")
    alpha, A, W = sp.symbols("alpha A W", positive=True)
    T = m * (x.diff(t) ** 2 + y.diff(t) ** 2 + z.diff(t) ** 2) / 2
    return rd.LagrangianSystem([x, y, z], T, m * g * z,
                               constraints=[z - x * sp.tan(alpha) - A * sp.sin(W * t)],
                               name="the particle on a moving plane")


def plane_motion(time, x0=0.2, u0=0.5, w0=-0.3, p=P_PLANE):
    """The closed form: ẍ = -sin α cos α (g + ḧ), ḧ = -A W² sin(W t); y uniform."""
    s, c = np.sin(p["alpha"]), np.cos(p["alpha"])
    A, W = p["A"], p["W"]
    x = x0 + u0 * time - s * c * p["g"] * time ** 2 / 2 + s * c * A * (W * time - np.sin(W * time))
    xd = u0 - s * c * p["g"] * time + s * c * A * W * (1 - np.cos(W * time))
    y, yd = 0.1 + w0 * time, np.full_like(time, w0)
    z = x * np.tan(p["alpha"]) + A * np.sin(W * time)
    zd = xd * np.tan(p["alpha"]) + A * W * np.cos(W * time)
    return np.stack([x, y, z], axis=1), np.stack([xd, yd, zd], axis=1)


def normal_force(time, p=P_PLANE):
    return p["m"] * (p["g"] - p["A"] * p["W"] ** 2 * np.sin(p["W"] * time)) * np.cos(p["alpha"])


def test_plane_multiplier_is_the_normal_force_symbolically(plane):
    alpha, A, W = (plane.parameters[k] for k in ("alpha", "A", "W"))
    hdd = sp.diff(A * sp.sin(W * t), t, 2)
    assert sp.simplify(plane.multipliers[0] - m * (g + hdd) * sp.cos(alpha) ** 2) == 0


def test_plane_numeric_functions_take_the_time(plane):
    nc = plane.numeric(P_PLANE).constraints
    times = np.array([0.0, 0.13, 0.71])
    q, qd = plane_motion(times)
    assert np.max(np.abs(nc.residual(q, t=times))) < 1e-14
    assert np.max(np.abs(nc.velocity_residual(q, qd, t=times))) < 1e-14
    # the same states at another time are off the plane, which has moved
    assert np.max(np.abs(nc.residual(q, t=times + 0.05))) > 1e-3
    lam = nc.multipliers(q, qd, t=times)[:, 0]
    assert_allclose(lam, normal_force(times) * np.cos(P_PLANE["alpha"]), rtol=1e-12)
    # one state with a number t gives the same as the batch
    assert nc.multipliers(q[1], qd[1], t=times[1])[0] == pytest.approx(lam[1], rel=1e-13)
    with pytest.raises(ValueError, match=r"^t must be a number or have one entry per sample"):
        nc.residual(q, t=[0.0, 1.0])


def test_particle_on_a_moving_plane_follows_the_closed_form(plane):
    times = np.linspace(0, 1.5, 301)
    q0, qd0 = plane_motion(np.array([0.0]))
    tr = rd.simulate(plane, q0[0], qd0[0], (0, 1.5), params=P_PLANE, t_eval=times)
    q, qd = plane_motion(times)
    assert_allclose(tr.q, q, atol=1e-8)
    assert_allclose(tr.qd, qd, atol=1e-7)
    assert_allclose(tr.multipliers[:, 0], normal_force(times) * np.cos(P_PLANE["alpha"]),
                    rtol=1e-7)
    assert np.max(np.abs(tr.model.constraints.residual(tr.q, t=tr.t))) < 1e-10
    # the plane's work is the energy change; here it is the lift of the shaking plane
    power = np.einsum("si,si->s", tr.constraint_forces, tr.qd)
    work = cumulative_simpson(power, x=tr.t, initial=0.0)
    assert_allclose(tr.energy - tr.energy[0], work, atol=1e-6)
    assert np.max(np.abs(work)) > 0.05


def test_start_off_a_moving_constraint_is_projected_at_t0(plane):
    t0 = 0.3
    q0, qd0 = plane_motion(np.array([t0]))
    # the plane's position at t = 0 is not where it is at t0
    with pytest.raises(ValueError, match=r"^q0 = .* violates the constraints"):
        rd.simulate(plane, q0[0] + [0, 0, 0.01], qd0[0], (t0, 0.5), params=P_PLANE)
    bumped = qd0[0] + [0, 0, 1e-6]
    with pytest.warns(ConstraintWarning, match="qd0 = .* slightly off"):
        tr = rd.simulate(plane, q0[0], bumped, (t0, 0.5), params=P_PLANE)
    assert np.max(np.abs(tr.model.constraints.velocity_residual(tr.q, tr.qd, t=tr.t))) < 1e-7
    # an admissible start at t0 is taken as it is
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rd.simulate(plane, q0[0], qd0[0], (t0, 0.5), params=P_PLANE)
    nc = plane.numeric(P_PLANE).constraints
    q, qd = nc.project(q0[0], bumped, t=t0)
    assert abs(nc.velocity_residual(q, qd, t=t0)[0]) < 1e-14


# -- a velocity constraint that moves: a belt that carries x along, ẋ = V0 cos(W t) ----------
def test_prescribed_velocity_as_a_pfaffian_constraint_with_offset():
    x, y = rd.dynamicsymbols("x y")
    k, V0, W = sp.symbols("k V0 W", positive=True)
    T = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
    belt = rd.LagrangianSystem([x, y], T, k * (x ** 2 + y ** 2) / 2,
                               constraints=[x.diff(t) - V0 * sp.cos(W * t)])
    cs = belt.constraints
    assert cs.kinds == ["pfaffian"] and cs.offsets[0] == -V0 * sp.cos(W * t)
    assert sp.expand(cs.rate_term[0] - V0 * W * sp.sin(W * t)) == 0
    # the belt holds x to its motion: λ = m ẍ + k x with ẍ = -V0 W sin(W t)
    assert sp.expand(belt.multipliers[0] - (-m * V0 * W * sp.sin(W * t) + k * x)) == 0
    p = {"m": 0.5, "k": 2.0, "V0": 0.3, "W": 3.0}
    tr = rd.simulate(belt, [0.1, 0.2], [0.3, 0.0], (0, 2), params=p)
    assert_allclose(tr.q[:, 0], 0.1 + 0.1 * np.sin(3.0 * tr.t), atol=1e-9)
    assert_allclose(tr.q[:, 1], 0.2 * np.cos(2.0 * tr.t), atol=1e-9)  # y: ω = √(k/m)
    assert_allclose(tr.multipliers[:, 0], -0.5 * 0.9 * np.sin(3.0 * tr.t) + 2.0 * tr.q[:, 0],
                    atol=1e-7)


def test_constraint_classification_with_time():
    x, y = rd.dynamicsymbols("x y")
    T = (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
    s = rd.LagrangianSystem([x, y], T, 0, constraints=[x - t])
    assert s.constraints.kinds == ["holonomic"] and s.constraints.offsets[0] == -1
    s = rd.LagrangianSystem([x, y], T, 0, constraints=[x.diff(t) - 1])
    assert s.constraints.kinds == ["pfaffian"] and s.constraints.offsets[0] == -1
    assert not s.constraints.scleronomic
    assert rd.models.cartesian_pendulum().constraints.scleronomic
    assert rd.models.knife_edge().constraints.offsets == sp.zeros(1, 1)
    assert partial_t(x * sp.sin(t) + x.diff(t) * t, [x]) == x * sp.cos(t) + x.diff(t)
    with pytest.raises(ValueError, match=r"not linear in the velocities"):
        rd.LagrangianSystem([x, y], T, 0, constraints=[x.diff(t) ** 2 - t])


# -- energies that hold t --------------------------------------------------------------------
def test_spring_with_a_moving_anchor_is_the_driven_oscillator():
    # V = ½ k (x - A sin W t)²: ẍ + ω² x = ω² A sin W t; from rest at 0,
    # x = ω² A / (ω² - W²) (sin W t - (W/ω) sin ω t)
    x = rd.dynamicsymbols("x")
    k, A, W = sp.symbols("k A W", positive=True)
    s = rd.LagrangianSystem([x], m * x.diff(t) ** 2 / 2, k * (x - A * sp.sin(W * t)) ** 2 / 2)
    assert sp.expand(s.gravity_vector[0] - k * (x - A * sp.sin(W * t))) == 0
    assert s.rheonomic_terms == sp.zeros(1, 1)  # V holds t, T does not
    p = {"m": 2.0, "k": 8.0, "A": 0.1, "W": 1.3}
    w = 2.0
    tr = rd.simulate(s, [0.0], [0.0], (0, 5), params=p)
    expected = w ** 2 * 0.1 / (w ** 2 - 1.3 ** 2) * (np.sin(1.3 * tr.t)
                                                    - 1.3 / w * np.sin(w * tr.t))
    assert_allclose(tr.q[:, 0], expected, atol=1e-9)
    # the energy is evaluated at each sample's own time
    E = 0.5 * 2.0 * tr.qd[:, 0] ** 2 + 0.5 * 8.0 * (tr.q[:, 0] - 0.1 * np.sin(1.3 * tr.t)) ** 2
    assert_allclose(tr.energy, E, rtol=1e-12, atol=1e-14)
    num = s.numeric(p)
    assert num.gravity_vector([0.1], t=0.4)[0] == pytest.approx(8 * (0.1 - 0.1 * np.sin(0.52)))


def test_kinetic_energy_with_terms_of_order_0_and_1_needs_time():
    x = rd.dynamicsymbols("x")
    V0 = sp.Symbol("V0")
    moving = m * (x.diff(t) + V0 * sp.cos(t)) ** 2 / 2  # measured from a cart moving as V0 sin t
    s = rd.LagrangianSystem([x], moving, 0)
    assert s.mass_matrix == sp.Matrix([[m]])
    # the cart's acceleration -V0 sin t appears as the inertial force: m ẍ - m V0 sin t = 0
    assert sp.expand(s.equations_of_motion[0] - (m * x.diff(t, 2) - m * V0 * sp.sin(t))) == 0
    assert sp.expand(s.rheonomic_terms[0] + m * V0 * sp.sin(t)) == 0
    with pytest.raises(ValueError, match=r"^kinetic must be a quadratic form .* accepted when "
                                         r"kinetic holds that motion"):
        _ = rd.LagrangianSystem([x], m * (x.diff(t) + V0) ** 2 / 2, 0).mass_matrix


# -- singular M, regular with the constraints -----------------------------------------------
K_S = {"m": 2.0, "k": 8.0, "g": 9.81}


@pytest.fixture(scope="module")
def redundant():
    """A point mass in (x, y) with a spring written in a third coordinate s, held to s = x:
    T does not see s, so M = diag(m, m, 0) is singular, but with the constraint the motion
    is determined: a harmonic x, ω = √(k/m), and free fall in y."""
    x, y, s = rd.dynamicsymbols("x y s")
    k = sp.Symbol("k", positive=True)
    T = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
    return rd.LagrangianSystem([x, y, s], T, k * s ** 2 / 2 + m * g * y, constraints=[s - x],
                               name="the point mass with a redundant coordinate")


def test_singular_mass_matrix_with_constraints_symbolically(redundant):
    x, y, s = redundant.coordinates
    k = redundant.parameters["k"]
    assert redundant.mass_matrix.det() == 0
    assert sp.simplify(redundant.multipliers[0] - k * s) == 0  # λ holds s to x
    assert sp.simplify(redundant.constraint_forces - sp.Matrix([-k * s, 0, k * s])) == \
        sp.zeros(3, 1)


def test_singular_mass_matrix_with_constraints_numerically(redundant):
    nc = redundant.numeric(K_S).constraints
    qdd, lam = nc.accelerations([0.3, 1.0, 0.3], [0.5, 0.0, 0.5])
    assert_allclose(qdd, [-8.0 * 0.3 / 2.0, -9.81, -8.0 * 0.3 / 2.0], rtol=1e-13)
    assert lam[0] == pytest.approx(8.0 * 0.3, rel=1e-13)
    tr = rd.simulate(redundant, [0.3, 1.0, 0.3], [0.0, 0.0, 0.0], (0, 3), params=K_S)
    assert_allclose(tr.q[:, 0], 0.3 * np.cos(2.0 * tr.t), atol=1e-9)
    assert_allclose(tr.q[:, 2], tr.q[:, 0], atol=1e-10)
    assert_allclose(tr.q[:, 1], 1.0 - 9.81 * tr.t ** 2 / 2, atol=1e-8)
    assert_allclose(tr.energy, tr.energy[0], atol=1e-9)


def test_singular_even_with_constraints_is_a_clear_error():
    # y has neither mass nor a constraint: [M Ψᵀ; Ψ 0] is singular
    x, y, s = rd.dynamicsymbols("x y s")
    k = sp.Symbol("k", positive=True)
    bad = rd.LagrangianSystem([x, y, s], m * x.diff(t) ** 2 / 2, k * s ** 2 / 2,
                              constraints=[s - x], name="the massless pair")
    with pytest.raises(ValueError, match=r"^the mass matrix of the massless pair is singular "
                                         r"and stays singular with its constraints"):
        _ = bad.multipliers
    nc = bad.numeric({"m": 1.0, "k": 1.0}).constraints
    with pytest.raises(ValueError, match=r"^the constrained accelerations of the massless pair "
                                         r"are not determined at q = \[0\.1, 0\.0, 0\.1\]: the "
                                         r"matrix \[M Ψᵀ; Ψ 0\] is singular"):
        nc.accelerations([0.1, 0.0, 0.1], [0.0, 0.0, 0.0])
    # singular at x = 0 only: T = ½ m (ẋ² + x² ẏ²) gives y no mass there
    polar = rd.LagrangianSystem([x, y, s], m * (x.diff(t) ** 2 + x ** 2 * y.diff(t) ** 2) / 2,
                                k * s ** 2 / 2, constraints=[s - x], name="the polar pair")
    nc = polar.numeric({"m": 1.0, "k": 1.0}).constraints
    qdd, _ = nc.accelerations([0.5, 0.0, 0.5], [0.0, 0.0, 0.0])
    assert_allclose(qdd, [-0.5, 0.0, -0.5], atol=1e-15)
    with pytest.raises(ValueError, match=r"of the polar pair are not determined at sample 1, "
                                         r"q = \[0\.0, 0\.3, 0\.0\]"):
        nc.accelerations([[0.1, 0.0, 0.1], [0.0, 0.3, 0.0]], np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"^M\(q0\) of the massless pair is singular or not "
                                         r"positive definite .* the constraints do not make up "
                                         r"for it"):
        rd.simulate(bad, [0.1, 0.0, 0.1], [0.0, 0.0, 0.0], (0, 1), params={"m": 1.0, "k": 1.0})


def quaternion_body():
    """A free rigid body described by a unit quaternion (e0, e1, e2, e3), no gravity:
    ω (body frame) = 2 G(e) ė, T = ½ ωᵀ diag(I1, I2, I3) ω. M = 4 Gᵀ I G has rank 3
    (G e = 0), the unit constraint |e|² = 1 makes up the fourth direction."""
    e = rd.dynamicsymbols("e0:4")
    inertia = sp.symbols("I1:4", positive=True)
    G = sp.Matrix([[-e[1], e[0], e[3], -e[2]],
                   [-e[2], -e[3], e[0], e[1]],
                   [-e[3], e[2], -e[1], e[0]]])
    w = 2 * G * sp.Matrix([c.diff(t) for c in e])
    T = sum(i * wi ** 2 for i, wi in zip(inertia, w)) / 2
    return rd.LagrangianSystem(list(e), T, 0, constraints=[sum(c ** 2 for c in e) - 1],
                               name="the quaternion body")


def test_quaternion_body_moves_as_eulers_equations_say():
    body = quaternion_body()
    p = {"I1": 1.0, "I2": 2.0, "I3": 3.0}
    inertia = np.array([1.0, 2.0, 3.0])
    e0 = np.array([1.0, 0.0, 0.0, 0.0])
    w0 = np.array([0.3, 1.5, -0.4])  # near the intermediate axis: a tumbling motion

    def G(e):
        return np.array([[-e[1], e[0], e[3], -e[2]], [-e[2], -e[3], e[0], e[1]],
                         [-e[3], e[2], -e[1], e[0]]])
    ed0 = G(e0).T @ w0 / 2  # ė = ½ Gᵀ ω for a unit quaternion
    num = body.numeric(p)
    assert np.linalg.matrix_rank(num.mass_matrix(e0)) == 3
    tr = rd.simulate(body, e0, ed0, (0, 4), params=p)
    omega = np.array([2 * G(e) @ ed for e, ed in zip(tr.q, tr.qd)])

    def euler(_, w):  # I ω̇ + ω × I ω = 0, independent of the quaternion
        return -np.cross(w, inertia * w) / inertia
    ref = solve_ivp(euler, (0, 4), w0, t_eval=tr.t, rtol=1e-11, atol=1e-12, method="DOP853")
    assert_allclose(omega, ref.y.T, atol=1e-7)
    assert_allclose(np.sum(tr.q ** 2, axis=1), 1.0, atol=1e-10)
    assert_allclose(tr.energy, tr.energy[0], rtol=1e-9)


def test_numeric_functions_of_energies_that_hold_time():
    # the bead's angle model: M = m l(t)², h_t = 2 m l l̇ θ̇, G = m g l(t) sin θ
    th = rd.dynamicsymbols("theta")
    L = l0 - v * t
    pend = rd.LagrangianSystem([th], m * (L.diff(t) ** 2 + L ** 2 * th.diff(t) ** 2) / 2,
                               -m * g * L * sp.cos(th))
    num = pend.numeric(P_ROD)
    times = np.array([0.0, 0.5, 1.5])
    q, qd = np.array([[0.3], [-0.2], [1.0]]), np.array([[0.5], [1.0], [-2.0]])
    Lt = length(times)
    assert_allclose(num.mass_matrix(q, t=times)[:, 0, 0], P_ROD["m"] * Lt ** 2, rtol=1e-14)
    assert_allclose(num.gravity_vector(q, t=times)[:, 0],
                    P_ROD["m"] * P_ROD["g"] * Lt * np.sin(q[:, 0]), rtol=1e-14)
    h = 2 * P_ROD["m"] * Lt * -P_ROD["v"] * qd[:, 0] + P_ROD["m"] * P_ROD["g"] * Lt \
        * np.sin(q[:, 0])
    assert_allclose(num.bias(q, qd, t=times)[:, 0], h, rtol=1e-13)
    tau = np.array([[0.1], [0.0], [-0.3]])
    qdd = num.forward_dynamics(q, qd, tau, t=times)
    assert_allclose(num.inverse_dynamics(q, qd, qdd, t=times), tau, atol=1e-13)
    E = P_ROD["m"] * (P_ROD["v"] ** 2 + Lt ** 2 * qd[:, 0] ** 2) / 2 \
        - P_ROD["m"] * P_ROD["g"] * Lt * np.cos(q[:, 0])
    assert_allclose(num.energy(q, qd, t=times), E, rtol=1e-13)
    assert num.mass_matrix([0.3], t=1.0)[0, 0] == pytest.approx(P_ROD["m"] * length(1.0) ** 2)
