"""Constraints and Lagrange multipliers: the Cartesian pendulum, a four-bar linkage, a knife edge.

Independent references: the closed-form rod tension T = m l θ̇² + m g cos θ, the angle
pendulum of lecture 3, sympy.physics.mechanics.LagrangesMethod with hol_coneqs and
nonhol_coneqs (compared through Ψᵀλ, since sympy's multipliers have the opposite sign, sympy
issue 30215, and their size depends on how η is scaled), energy conservation, and the
circle a knife edge rolls on.
"""

import warnings

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from sympy.physics import mechanics as me

import robodyn as rd
from robodyn.constraints import ConstraintWarning

t = rd.t
P = {"m": 0.8, "l": 1.3, "g": 9.81}
FB = {"l0": 1.0, "l1": 0.35, "l2": 1.0, "l3": 0.8, "m1": 0.5, "m2": 1.0, "m3": 0.8, "g": 9.81}


def start(theta0, omega0=0.0, l=P["l"]):
    """The Cartesian state of the pendulum at angle theta0 (from the downward vertical)."""
    q0 = [l * np.sin(theta0), -l * np.cos(theta0)]
    qd0 = [l * np.cos(theta0) * omega0, l * np.sin(theta0) * omega0]
    return q0, qd0


def angle_and_rate(traj, l=P["l"]):
    x, y = traj.q.T
    xd, yd = traj.qd.T
    return np.unwrap(np.arctan2(x, -y)), (x * yd - y * xd) / l ** 2


def tension(theta, omega, p=P):
    return p["m"] * p["l"] * omega ** 2 + p["m"] * p["g"] * np.cos(theta)


@pytest.fixture(scope="module")
def cart():
    return rd.models.cartesian_pendulum()


@pytest.fixture(scope="module")
def swing(cart):
    """A large swing (θ0 = 2.5 rad, 143°), released from rest, 10 s, default settings."""
    q0, qd0 = start(2.5)
    return rd.simulate(cart, q0, qd0, (0, 10), params=P)


@pytest.fixture(scope="module")
def four_bar():
    return rd.models.four_bar_linkage()


# -- the symbolic layer -------------------------------------------------------------------
def test_cartesian_pendulum_jacobian_rate_term_and_multiplier(cart):
    x, y = cart.coordinates
    m, l, g = (cart.parameters[k] for k in "mlg")
    xd, yd = x.diff(t), y.diff(t)
    assert cart.constraint_jacobian == sp.Matrix([[2 * x, 2 * y]])
    assert sp.expand(cart.constraints.rate_term[0] - 2 * (xd ** 2 + yd ** 2)) == 0
    # the seed's result: (2 λ / m) l² = g y - (ẋ² + ẏ²), with x² + y² = l²
    lam = cart.multipliers[0]
    assert sp.simplify(lam - m * (g * y - xd ** 2 - yd ** 2) / (2 * (x ** 2 + y ** 2))) == 0
    # in the angle: 2 l λ = -(m l θ̇² + m g cos θ), minus the rod tension
    th = rd.dynamicsymbols("theta")
    on_circle = {x: l * sp.sin(th), y: -l * sp.cos(th)}
    rates = {xd: sp.diff(l * sp.sin(th), t), yd: sp.diff(-l * sp.cos(th), t)}
    lam_theta = lam.xreplace(rates).xreplace(on_circle)
    T_rod = m * l * th.diff(t) ** 2 + m * g * sp.cos(th)
    assert sp.simplify(2 * l * lam_theta + T_rod) == 0
    # and the force on the bob is the tension along the rod, towards the pivot
    F = cart.constraint_forces.xreplace(rates).xreplace(on_circle)
    assert sp.simplify(F - T_rod * sp.Matrix([-sp.sin(th), sp.cos(th)])) == sp.zeros(2, 1)


def test_constrained_equations_and_their_multiplier_symbols(cart):
    x, y = cart.coordinates
    m, g = cart.parameters["m"], cart.parameters["g"]
    lam1 = cart.constraints.multiplier_symbols[0]
    expected = sp.Matrix([m * x.diff(t, 2) - 2 * lam1 * x,
                          m * y.diff(t, 2) + m * g - 2 * lam1 * y])
    assert sp.expand(cart.constrained_equations - expected) == sp.zeros(2, 1)


def test_scaling_the_constraint_scales_lambda_not_the_constraint_force(cart):
    x, y = cart.coordinates
    m, l, g = (cart.parameters[k] for k in "mlg")
    doubled = rd.LagrangianSystem([x, y], cart.kinetic, cart.potential,
                                  constraints=[2 * (x ** 2 + y ** 2 - l ** 2)])
    assert sp.simplify(doubled.multipliers[0] - cart.multipliers[0] / 2) == 0
    assert sp.simplify(doubled.constraint_forces - cart.constraint_forces) == sp.zeros(2, 1)
    # written with the rod length itself, sqrt(x² + y²) - l, λ is the force in newtons
    unit = rd.LagrangianSystem([x, y], cart.kinetic, cart.potential,
                               constraints=[sp.sqrt(x ** 2 + y ** 2) - l])
    # (the two agree on the circle, where the motion is; off it, η and its scalings differ)
    th = rd.dynamicsymbols("theta")
    rates = {x.diff(t): sp.diff(l * sp.sin(th), t), y.diff(t): sp.diff(-l * sp.cos(th), t)}
    circle = {x: l * sp.sin(th), y: -l * sp.cos(th)}
    diff = (unit.constraint_forces - cart.constraint_forces).xreplace(rates).xreplace(circle)
    assert diff.applyfunc(sp.simplify) == sp.zeros(2, 1)
    # hanging at rest the rod carries the weight: λ = -m g (minus the tension)
    at_rest = {x.diff(t): 0, y.diff(t): 0}
    assert sp.simplify(unit.multipliers[0].xreplace(at_rest).subs({x: 0, y: -l}) + m * g) == 0


def test_multipliers_with_an_actuator_force(cart):
    """A horizontal push F on the bob: the rod takes up its radial component."""
    x, y = cart.coordinates
    F = sp.Symbol("F", real=True)
    lam0 = cart.multipliers[0]
    lamF = rd.constraints.multipliers(cart, tau=[F, 0])[0]
    # λ_F - λ_0 = -F x / (2 (x² + y²)): the radial part of (F, 0), with the sign of Ψᵀλ
    assert sp.simplify(lamF - lam0 + F * x / (2 * (x ** 2 + y ** 2))) == 0
    with pytest.raises(ValueError, match=r"^tau must be a list or column Matrix of 2"):
        rd.constraints.multipliers(cart, tau=[F])


def test_unconstrained_systems_have_no_constraint_properties():
    pend = rd.models.pendulum()
    assert pend.constraints is None
    for prop in ["constraint_jacobian", "multipliers", "constraint_forces",
                 "constrained_equations"]:
        with pytest.raises(ValueError, match=r"the pendulum has no constraints"):
            getattr(pend, prop)
    assert pend.numeric({"m": 1, "l": 1, "g": 9.81}).constraints is None


# -- the constrained pendulum in motion ---------------------------------------------------
def test_multiplier_is_the_rod_tension_at_every_sample(swing):
    theta, omega = angle_and_rate(swing)
    T_rod = tension(theta, omega)
    assert T_rod.min() < 0 < T_rod.max()  # the rod is pushed as well as pulled
    # Ψ = (2x, 2y), so Ψᵀλ = -T (x, y)/l: λ = -T / (2 l)
    assert swing.multipliers.shape == (len(swing.t), 1)
    assert_allclose(swing.multipliers[:, 0], -T_rod / (2 * P["l"]), rtol=0,
                    atol=1e-7 * P["m"] * P["g"])
    towards_pivot = -swing.q / P["l"]
    assert_allclose(swing.constraint_forces, T_rod[:, None] * towards_pivot, rtol=0,
                    atol=1e-7 * P["m"] * P["g"])


def test_the_sampled_multipliers_are_the_closed_form(swing, cart):
    num = swing.model
    x, y = swing.q.T
    xd, yd = swing.qd.T
    closed = P["m"] * (P["g"] * y - xd ** 2 - yd ** 2) / (2 * (x ** 2 + y ** 2))
    # the samples carry the multipliers the integration used, stabilization included:
    # they differ from the closed form by β² η, at integration-error level
    assert_allclose(swing.multipliers[:, 0], closed, rtol=0, atol=1e-7)
    assert_allclose(num.constraints.multipliers(swing.q, swing.qd)[:, 0], closed, rtol=1e-12,
                    atol=1e-12)
    # the equations M q̈ + C q̇ + G = τ + Ψᵀλ hold at every sample
    residual = num.inverse_dynamics(swing.q, swing.qd, swing.qdd) - swing.constraint_forces
    assert_allclose(residual, 0, atol=1e-10)


def test_constraint_forces_do_no_work(swing):
    power = np.sum(swing.constraint_forces * swing.qd, axis=1)
    size = np.abs(swing.constraint_forces).max() * np.abs(swing.qd).max()
    assert size > 1.0                                   # the forces and speeds are not small
    assert np.max(np.abs(power)) < 1e-8 * size
    E = swing.energy
    assert np.max(np.abs(E - E[0])) < 1e-8 * P["m"] * P["g"] * P["l"]


def test_cartesian_and_angle_pendulum_give_the_same_motion(swing):
    angle = rd.simulate(rd.models.pendulum(), [2.5], [0.0], (0, 10), params=P, t_eval=swing.t)
    theta, omega = angle_and_rate(swing)
    assert np.ptp(theta) > 4.9
    assert_allclose(theta, angle.q[:, 0], rtol=0, atol=1e-7)
    assert_allclose(omega, angle.qd[:, 0], rtol=0, atol=1e-6)
    assert_allclose(swing.energy, angle.energy, rtol=0, atol=1e-8)


def test_applied_and_damping_forces_match_the_angle_pendulum(cart):
    """A horizontal push F(t) on the bob (the actuator τ), a steady wind W and air drag -c v
    (generalized forces Q): the Cartesian model with the rod constraint against the angle
    model with the torques they make about the pivot."""
    x, y = cart.coordinates
    m, l, g = (cart.parameters[k] for k in "mlg")
    c, W = sp.symbols("c W", positive=True)
    drag = [-c * x.diff(t) + W, -c * y.diff(t)]
    damped_cart = rd.LagrangianSystem([x, y], cart.kinetic, cart.potential, forces=drag,
                                      constraints=cart.constraints.expressions)
    th = rd.dynamicsymbols("theta")
    damped_angle = rd.LagrangianSystem([th], m * l ** 2 * th.diff(t) ** 2 / 2,
                                       m * g * l * (1 - sp.cos(th)),
                                       forces=[-c * l ** 2 * th.diff(t) + W * l * sp.cos(th)])
    p = {**P, "c": 0.3, "W": 1.5}
    def horizontal(time, q, qd):
        return [2.0 * np.sin(3.0 * time), 0.0]

    def about_pivot(time, q, qd):          # torque of (F, 0) at (l sin θ, -l cos θ)
        return [2.0 * np.sin(3.0 * time) * p["l"] * np.cos(q[0])]

    q0, qd0 = start(0.8, 0.5)
    tr_c = rd.simulate(damped_cart, q0, qd0, (0, 8), params=p, tau=horizontal)
    tr_a = rd.simulate(damped_angle, [0.8], [0.5], (0, 8), params=p, tau=about_pivot,
                       t_eval=tr_c.t)
    theta, omega = angle_and_rate(tr_c)
    assert_allclose(theta, tr_a.q[:, 0], atol=1e-7)
    assert_allclose(omega, tr_a.qd[:, 0], atol=1e-6)
    # the constraint force is still the rod force: along the rod, no work
    F, q = tr_c.constraint_forces, tr_c.q
    assert np.max(np.abs(F[:, 0] * q[:, 1] - F[:, 1] * q[:, 0])) < 1e-7    # parallel to the rod
    assert np.max(np.abs(np.sum(F * tr_c.qd, axis=1))) < 1e-7
    # the symbolic closed form with the forces Q and τ gives the same constraint force
    Fx = sp.Symbol("F_x", real=True)
    symbolic = rd.constraints.constraint_forces(damped_cart, tau=[Fx, 0])
    for k in (100, 500):
        subs = {x.diff(t): tr_c.qd[k, 0], y.diff(t): tr_c.qd[k, 1], x: q[k, 0], y: q[k, 1],
                m: p["m"], l: p["l"], g: p["g"], c: p["c"], W: p["W"], Fx: tr_c.tau[k, 0]}
        assert_allclose(np.array(symbolic.xreplace(subs), dtype=float)[:, 0], F[k], atol=1e-6)
    # energy balance: the push and the drag change T + V, the rod does not
    power = (tr_c.tau[:, 0] + p["W"]) * tr_c.qd[:, 0] - p["c"] * np.sum(tr_c.qd ** 2, axis=1)
    work = np.sum((power[1:] + power[:-1]) / 2 * np.diff(tr_c.t))
    assert tr_c.energy[-1] - tr_c.energy[0] == pytest.approx(work, rel=1e-4, abs=1e-5)


def test_drift_stays_below_1e6_l2_with_stabilization_and_grows_without(cart, swing):
    nc = swing.model.constraints
    l2 = P["l"] ** 2
    assert np.max(np.abs(nc.residual(swing.q))) < 1e-6 * l2
    assert np.max(np.abs(nc.velocity_residual(swing.q, swing.qd))) < 1e-6 * l2
    q0, qd0 = start(2.5)
    loose = dict(params=P, rtol=1e-6, atol=1e-9)
    bare = rd.simulate(cart, q0, qd0, (0, 10), baumgarte=(0, 0), **loose)
    held = rd.simulate(cart, q0, qd0, (0, 10), **loose)
    drift_bare = np.abs(nc.residual(bare.q))[:, 0]
    drift_held = np.abs(nc.residual(held.q))[:, 0]
    assert drift_bare.max() > 1e-6 * l2                      # without: it has drifted off
    assert drift_bare[-200:].mean() > 5 * drift_bare[:200].mean()   # and keeps growing
    assert drift_held.max() < drift_bare.max() / 5


# -- sympy's LagrangesMethod ----------------------------------------------------------------
def _sympy_constraint_force(method, qs, state, values):
    """q̈ and the constraint force from sympy's LagrangesMethod at one state.

    sympy's signs are not consistent (sympy issue 30215): ``eom`` reads
    (d/dt ∂L/∂q̇ - ∂L/∂q - Q) - lam_coeffs.T λ = 0, while ``mass_matrix_full``
    solves (d/dt ∂L/∂q̇ ...) + lam_coeffs.T λ = 0, with lam_coeffs = -Ψ. So the force
    is taken sign-free, as what the motion needs beyond the unconstrained equations:
    M q̈ - forcing (= Ψᵀλ in our convention).
    """
    n = len(qs)
    subs = {**values, **state}
    Mf = method.mass_matrix_full.xreplace(subs)
    ff = method.forcing_full.xreplace(subs)
    sol = np.linalg.solve(np.array(Mf, dtype=float), np.array(ff, dtype=float)[:, 0])
    qdd, lam = sol[n:2 * n], sol[2 * n:]
    M = np.array(method.mass_matrix[:, :n].xreplace(subs), dtype=float)
    forcing = np.array(method.forcing.xreplace(subs), dtype=float)[:, 0]
    force = M @ qdd - forcing
    coeffs = np.array(method.lam_coeffs.xreplace(subs), dtype=float)
    assert_allclose(-coeffs.T @ lam, force, rtol=1e-10, atol=1e-10)  # the full form's sign
    return qdd, force


def test_cartesian_pendulum_agrees_with_sympy_lagranges_method(cart):
    x, y = cart.coordinates
    m, l, g = (cart.parameters[k] for k in "mlg")
    frame = me.ReferenceFrame("N")
    pivot = me.Point("O")
    pivot.set_vel(frame, 0)
    bob = pivot.locatenew("P", x * frame.x + y * frame.y)
    bob.set_vel(frame, bob.pos_from(pivot).dt(frame))
    particle = me.Particle("bob", bob, m)
    particle.potential_energy = m * g * y
    method = me.LagrangesMethod(me.Lagrangian(frame, particle), [x, y],
                                hol_coneqs=[x ** 2 + y ** 2 - l ** 2])
    method.form_lagranges_equations()
    # symbolically: sympy's lam_coeffs.T λ_sympy equals our Ψᵀλ
    lam = method.solve_multipliers()
    theirs = (method.lam_coeffs.T * sp.Matrix([lam[s] for s in method.lam_vec])).applyfunc(
        sp.simplify)
    assert (theirs - cart.constraint_forces).applyfunc(sp.simplify) == sp.zeros(2, 1)
    # and sympy's multiplier is minus ours (the sign convention of sympy issue 30215)
    assert sp.simplify(lam[method.lam_vec[0]] + cart.multipliers[0]) == 0
    # numerically along the motion, with our accelerations too
    num = cart.numeric(P)
    values = {m: P["m"], l: P["l"], g: P["g"]}
    for theta, omega in [(0.3, 1.1), (2.0, -0.7), (-2.9, 2.5)]:
        q0, qd0 = start(theta, omega)
        state = {x.diff(t): qd0[0], y.diff(t): qd0[1], x: q0[0], y: q0[1]}
        qdd, force = _sympy_constraint_force(method, [x, y], state, values)
        ours_qdd, ours_lam = num.constraints.accelerations(q0, qd0)
        assert_allclose(ours_qdd, qdd, rtol=1e-12, atol=1e-12)
        assert_allclose(num.constraints.constraint_forces(q0, qd0), force, rtol=1e-12,
                        atol=1e-12)


def _four_bar_by_sympy(fb):
    """The four-bar from its link positions, assembled by sympy.physics.mechanics."""
    th = fb.coordinates
    l0, l1, l2, l3, m1, m2, m3, g = (fb.parameters[k] for k in
                                    ["l0", "l1", "l2", "l3", "m1", "m2", "m3", "g"])
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frames = [N.orientnew(f"F{i}", "Axis", [a, N.z]) for i, a in enumerate(th)]
    for F, a in zip(frames, th, strict=True):
        F.set_ang_vel(N, a.diff(t) * N.z)
    A = O.locatenew("A", l1 * frames[0].x)
    B = O.locatenew("B", l0 * N.x)
    centres = [O.locatenew("C1", l1 / 2 * frames[0].x),
               A.locatenew("C2", l2 / 2 * frames[1].x),
               B.locatenew("C3", l3 / 2 * frames[2].x)]
    bodies = []
    for i, (C, F, mi, li) in enumerate(zip(centres, frames, [m1, m2, m3], [l1, l2, l3],
                                           strict=True)):
        C.set_vel(N, C.pos_from(O).dt(N))
        inertia = me.inertia(F, 0, 0, mi * li ** 2 / 12)
        body = me.RigidBody(f"link{i + 1}", C, F, mi, (inertia, C))
        body.potential_energy = mi * g * C.pos_from(O).dot(N.y)
        bodies.append(body)
    tip = A.locatenew("D", l2 * frames[1].x)
    rocker_end = B.locatenew("E", l3 * frames[2].x)
    gap = tip.pos_from(rocker_end)
    method = me.LagrangesMethod(me.Lagrangian(N, *bodies), list(th),
                                hol_coneqs=[gap.dot(N.x), gap.dot(N.y)])
    method.form_lagranges_equations()
    return method


def test_four_bar_agrees_with_sympy_lagranges_method(four_bar):
    method = _four_bar_by_sympy(four_bar)
    th = four_bar.coordinates
    values = {four_bar.parameters[k]: v for k, v in FB.items()}
    num = four_bar.numeric(FB)
    # the closed-form M of the model is the Hessian of sympy's kinetic energy
    M_sympy = method._m_d.xreplace(values)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q, qd = num.constraints.project(rng.uniform(-np.pi, np.pi, 3), rng.normal(size=3),
                                        keep=[0])
        state = {**{a.diff(t): v for a, v in zip(th, qd, strict=True)},
                 **{a: v for a, v in zip(th, q, strict=True)}}
        assert_allclose(num.mass_matrix(q), np.array(M_sympy.xreplace(state), dtype=float),
                        rtol=1e-12, atol=1e-12)
        qdd, force = _sympy_constraint_force(method, th, state, values)
        ours_qdd, _ = num.constraints.accelerations(q, qd)
        assert_allclose(ours_qdd, qdd, rtol=1e-10, atol=1e-10)
        assert_allclose(num.constraints.constraint_forces(q, qd), force, rtol=1e-10,
                        atol=1e-10)
        assert np.abs(force).max() > 0.1


def test_knife_edge_agrees_with_sympy_nonholonomic_constraints():
    knife = rd.models.knife_edge()
    x, y, phi = knife.coordinates
    m, inertia = knife.parameters["m"], knife.parameters["I"]
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", [phi, N.z])
    B.set_ang_vel(N, phi.diff(t) * N.z)
    O = me.Point("O")
    O.set_vel(N, 0)
    C = O.locatenew("C", x * N.x + y * N.y)
    C.set_vel(N, C.pos_from(O).dt(N))
    body = me.RigidBody("skate", C, B, m, (me.inertia(B, 0, 0, inertia), C))
    method = me.LagrangesMethod(me.Lagrangian(N, body), [x, y, phi],
                                nonhol_coneqs=[C.vel(N).dot(B.y)])
    method.form_lagranges_equations()
    params = {"m": 2.0, "I": 0.3}
    num = knife.numeric(params)
    values = {m: 2.0, inertia: 0.3}
    for q, qd in [([0.1, 0.2, 0.4], [1.5, 0.0, 0.8]), ([-1.0, 2.0, -2.2], [0.3, 0.0, -1.9])]:
        q, qd = num.constraints.project(q, qd, keep=[2])
        state = {**{a.diff(t): v for a, v in zip(knife.coordinates, qd, strict=True)},
                 **{a: v for a, v in zip(knife.coordinates, q, strict=True)}}
        qdd, force = _sympy_constraint_force(method, knife.coordinates, state, values)
        assert_allclose(num.constraints.accelerations(q, qd)[0], qdd, rtol=1e-12, atol=1e-12)
        assert_allclose(num.constraints.constraint_forces(q, qd), force, rtol=1e-12,
                        atol=1e-12)


def test_symbolic_multipliers_of_the_closed_chain_match_the_numeric_ones(four_bar):
    """The symbolic closed form with n = 3, m = 2 (LU solves, no simplification) evaluated
    at a state equals the numeric λ."""
    num = four_bar.numeric(FB)
    q, qd = num.constraints.project([2.0, 0.4, 1.9], [1.5, 0.0, 0.0], keep=[0])
    th = four_bar.coordinates
    subs = {**{a.diff(t): v for a, v in zip(th, qd, strict=True)},
            **{a: v for a, v in zip(th, q, strict=True)},
            **{four_bar.parameters[k]: v for k, v in FB.items()}}
    lam = np.array(four_bar.multipliers.xreplace(subs), dtype=float)[:, 0]
    assert_allclose(lam, num.constraints.multipliers(q, qd), rtol=1e-10)
    force = np.array(four_bar.constraint_forces.xreplace(subs), dtype=float)[:, 0]
    assert_allclose(force, num.constraints.constraint_forces(q, qd), rtol=1e-10, atol=1e-12)


def test_knife_edge_multiplier_is_m_v_omega():
    knife = rd.models.knife_edge()
    x, y, phi = knife.coordinates
    m = knife.parameters["m"]
    v = sp.cos(phi) * x.diff(t) + sp.sin(phi) * y.diff(t)     # the speed along the blade
    assert sp.simplify(knife.multipliers[0] - m * v * phi.diff(t)) == 0
    assert knife.constraints.kinds == ["pfaffian"]


# -- the four-bar linkage and the knife edge in motion -----------------------------------------
def test_four_bar_keeps_its_loop_closed(four_bar):
    num = four_bar.numeric(FB)
    q0, qd0 = num.constraints.project([0.5, 0.5, 1.5], [8.0, 0.0, 0.0], keep=[0])
    tr = rd.simulate(num, q0, qd0, (0, 10))
    th1, th2, th3 = tr.q.T
    gap_x = FB["l1"] * np.cos(th1) + FB["l2"] * np.cos(th2) - FB["l0"] - FB["l3"] * np.cos(th3)
    gap_y = FB["l1"] * np.sin(th1) + FB["l2"] * np.sin(th2) - FB["l3"] * np.sin(th3)
    assert np.max(np.hypot(gap_x, gap_y)) < 1e-6 * FB["l0"]
    assert np.ptp(th1) > 4 * np.pi                    # the crank goes round and round
    E = tr.energy
    assert np.max(np.abs(E - E[0])) < 1e-7 * abs(E).max()
    power = np.sum(tr.constraint_forces * tr.qd, axis=1)
    assert np.max(np.abs(power)) < 1e-7 * np.abs(tr.constraint_forces).max() * 8.0
    assert tr.multipliers.shape == (len(tr.t), 2) and tr.constraint_forces.shape == (len(tr.t), 3)


def test_knife_edge_rolls_on_a_circle_held_by_the_sideways_force():
    knife = rd.models.knife_edge()
    p = {"m": 2.0, "I": 0.3}
    v, w = 1.5, 0.8                                         # forward speed, turning rate
    tr = rd.simulate(knife, [0.0, 0.0, 0.0], [v, 0.0, w], (0, 10), params=p)
    x, y, phi = tr.q.T
    R = v / w
    assert_allclose(x, R * np.sin(w * tr.t), atol=1e-7)
    assert_allclose(y, R * (1 - np.cos(w * tr.t)), atol=1e-7)
    assert_allclose(phi, w * tr.t, atol=1e-7)
    assert np.max(np.abs(tr.model.constraints.velocity_residual(tr.q, tr.qd))) < 1e-9
    # the blade pushes sideways with the centripetal force m v² / R = m v ω, doing no work
    assert_allclose(np.linalg.norm(tr.constraint_forces[:, :2], axis=1), p["m"] * v * w,
                    rtol=1e-7)
    assert_allclose(tr.multipliers[:, 0], p["m"] * v * w, rtol=1e-7)
    assert np.max(np.abs(np.sum(tr.constraint_forces * tr.qd, axis=1))) < 1e-8


# -- the numeric layer -----------------------------------------------------------------------
def test_numeric_constraints_batch_and_single_agree(four_bar, rng):
    nc = four_bar.numeric(FB).constraints
    q, qd = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    for fn, args in [(nc.residual, (q,)), (nc.jacobian, (q,)), (nc.rate_term, (q, qd)),
                     (nc.velocity_residual, (q, qd)), (nc.multipliers, (q, qd))]:
        batch = fn(*args)
        for k in range(5):
            assert_allclose(batch[k], fn(*(a[k] for a in args)), rtol=1e-12, atol=1e-12)
    qdd, lam = nc.accelerations(q, qd)
    assert qdd.shape == (5, 3) and lam.shape == (5, 2)


def test_project_keeps_the_listed_coordinates(four_bar):
    nc = four_bar.numeric(FB).constraints
    q, qd = nc.project([1.0, 0.5, 1.5], [2.0, 0.0, 0.0], keep=[0])
    assert q[0] == 1.0 and qd[0] == 2.0
    assert np.max(np.abs(nc.residual(q))) < 1e-12
    assert np.max(np.abs(nc.velocity_residual(q, qd))) < 1e-12
    with pytest.raises(ValueError, match=r"^keep holds the index 5, but there are 3"):
        nc.project([1.0, 0.5, 1.5], keep=[5])
    with pytest.raises(ValueError, match=r"^qd could not be made admissible"):
        nc.project(q, [1.0, 1.0, 1.0], keep=[0, 1])


# -- bad input ------------------------------------------------------------------------------
X, Y, Z = rd.dynamicsymbols("x y z")
M_, L_ = sp.symbols("m l", positive=True)
T_XYZ = M_ * (X.diff(t) ** 2 + Y.diff(t) ** 2 + Z.diff(t) ** 2) / 2


@pytest.mark.parametrize("constraints, error, pattern", [
    ([X ** 2 + Y ** 2 + Z ** 2 - L_ ** 2, 2 * X ** 2 + 2 * Y ** 2 + 2 * Z ** 2 - 2 * L_ ** 2],
     ValueError, r"^the constraints of the system are redundant or inconsistent: "
                 r"constraints\[1\] adds no independent condition"),
    ([X ** 2 + Y ** 2 + Z ** 2 - L_ ** 2, X ** 2 + Y ** 2 + Z ** 2 - 4 * L_ ** 2], ValueError,
     r"redundant or inconsistent: constraints\[1\]"),
    ([Z - L_, Z.diff(t)], ValueError, r"redundant or inconsistent: constraints\[1\]"),
    ([L_ - 1], ValueError, r"^constraints\[0\] = l - 1 does not involve the coordinates "
                           r"\(x, y, z\)"),
    ([sp.S.Zero], ValueError, r"^constraints\[0\] = 0 does not involve the coordinates"),
    ([X - rd.dynamicsymbols("w")], ValueError, r"^constraints\[0\] = .* involves w, which "
                                                r"is not one of the coordinates"),
    ([X.diff(t, 2)], ValueError, r"^constraints\[0\] contains .*not accelerations"),
    ([X.diff(t) ** 2 - Y.diff(t)], ValueError, r"not linear in the velocities"),
    # X.diff(t) - 1 and X - t, once refused, are constraints that move (test_rheonomic.py)
    ([X, Y, Z], ValueError, r"^constraints has 3 entries but the system has 3 coordinates"),
    ([], ValueError, r"^constraints is an empty list"),
    ("x**2", TypeError, r"^constraints must be a list of expressions"),
    ([X - sp.Symbol("m")], ValueError, r"two different symbols named 'm'"),
    (["x - 1"], TypeError, r"^constraints\[0\] must be a sympy expression, got the string"),
])
def test_bad_constraints_are_rejected_clearly(constraints, error, pattern):
    with pytest.raises(error, match=pattern):
        rd.LagrangianSystem([X, Y, Z], T_XYZ, M_ * Z, constraints=constraints)


def test_an_equation_is_read_as_its_difference():
    sys = rd.LagrangianSystem([X, Y, Z], T_XYZ, 0,
                              constraints=[sp.Eq(X ** 2 + Y ** 2, L_ ** 2)])
    assert sys.constraints.expressions == [X ** 2 + Y ** 2 - L_ ** 2]
    assert sys.parameters == {"l": L_, "m": M_}
    assert repr(sys.constraints).endswith("-l**2 + x(t)**2 + y(t)**2 = 0>")


def test_initial_conditions_off_the_constraint(cart):
    with pytest.raises(ValueError, match=r"^q0 = \[1.0, 0.0\] violates the constraints of the "
                                         r"Cartesian pendulum .*nearest admissible q0 is "
                                         r"\[1.3, 0.0\]"):
        rd.simulate(cart, [1.0, 0.0], [0.0, 0.0], (0, 1), params=P)
    with pytest.raises(ValueError, match=r"^qd0 = \[0.0, 1.0\] violates .*Ψ\(q0\) qd0"):
        rd.simulate(cart, [0.0, -1.3], [0.0, 1.0], (0, 1), params=P)
    # a rounded start is a little off: a warning, and the motion starts on the circle
    with pytest.warns(ConstraintWarning, match=r"^q0 = \[0.919, -0.919\] is slightly off"):
        tr = rd.simulate(cart, [0.919, -0.919], [0.0, 0.0], (0, 1), params=P)
    assert np.hypot(*tr.q[0]) == pytest.approx(P["l"], abs=1e-12)
    assert tr.q[0, 0] == pytest.approx(-tr.q[0, 1], abs=1e-12)     # moved along the radius
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # an exact start gives no warning
        rd.simulate(cart, *start(0.4, 0.2), (0, 0.1), params=P)


def test_singular_configuration_is_rejected():
    parallelogram = {**FB, "l0": 1.0, "l1": 0.5, "l2": 1.0, "l3": 0.5}
    with pytest.raises(ValueError, match=r"constraints of the four-bar linkage are not "
                                         r"independent .*rank 1 < 2.*singular configuration"):
        rd.simulate(rd.models.four_bar_linkage(), [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], (0, 1),
                    params=parallelogram)


def test_bad_baumgarte_rates(cart):
    q0, qd0 = start(0.3)
    with pytest.raises(ValueError, match=r"^baumgarte must be a pair \(alpha, beta\)"):
        rd.simulate(cart, q0, qd0, (0, 1), params=P, baumgarte=5.0)
    with pytest.raises(ValueError, match=r"^baumgarte rates must not be negative"):
        rd.simulate(cart, q0, qd0, (0, 1), params=P, baumgarte=(-1, 2))
    with pytest.raises(ValueError, match=r"^baumgarte applies to constrained systems only"):
        rd.simulate(rd.models.pendulum(), [0.3], [0.0], (0, 1), params=P, baumgarte=(1, 1))
