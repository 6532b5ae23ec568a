"""LagrangianSystem.linearize and rd.normal_modes: small motions about an equilibrium.

Checked against closed forms (the pendulum's √(g/l), the double pendulum's two modes, the
pushed pendulum's effective gravity), against sympy.physics.mechanics' Linearizer (the 2R
arm with a torque input and joint damping; the Cartesian pendulum with its constraint), and
against a one-degree-of-freedom reduction of the four-bar linkage by finite differences.
"""

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me
from numpy.testing import assert_allclose
from scipy.optimize import brentq

import robodyn as rd

t = rd.t
ARM = {"m1": 1.3, "l1": 0.9, "r1": 0.4, "I1": 0.05, "m2": 0.7, "l2": 0.6, "r2": 0.35,
       "I2": 0.02, "g": 9.81}
PEND = {"m": 0.8, "l": 1.3, "g": 9.81}


# -- closed forms ---------------------------------------------------------------------

def test_pendulum_frequency_is_sqrt_g_over_l():
    omega, shapes = rd.normal_modes(rd.models.pendulum(), [0.0], PEND)
    assert_allclose(omega, [np.sqrt(9.81 / 1.3)], rtol=1e-12)
    assert_allclose(shapes, [[1 / np.sqrt(0.8 * 1.3 ** 2)]], rtol=1e-12)  # m l² s² = 1


def test_rigid_body_pendulum_frequency():
    p = {"m": 2.0, "r": 0.3, "I": 0.05, "g": 9.81}
    omega, _ = rd.normal_modes(rd.models.pendulum(rigid_body=True), [0.0], p)
    assert_allclose(omega, [np.sqrt(2.0 * 9.81 * 0.3 / (0.05 + 2.0 * 0.3 ** 2))], rtol=1e-12)


def test_damped_pendulum_linearization_in_closed_form():
    p = {**PEND, "c": 0.4}
    A, B = rd.models.pendulum(damping=True).linearize([0.0], p)
    ml2 = 0.8 * 1.3 ** 2
    assert_allclose(A, [[0, 1], [-9.81 / 1.3, -0.4 / ml2]], rtol=1e-12)
    assert_allclose(B, [[0], [1 / ml2]], rtol=1e-12)
    assert isinstance(A, np.ndarray) and isinstance(B, np.ndarray)
    # the damping is left out of the normal modes: the same frequency as undamped
    omega, _ = rd.normal_modes(rd.models.pendulum(damping=True), [0.0], p)
    assert_allclose(omega, [np.sqrt(9.81 / 1.3)], rtol=1e-12)


def test_double_pendulum_modes_in_closed_form():
    m, l, g = 0.7, 0.5, 9.81
    p = {"m1": m, "l1": l, "r1": l, "I1": 0.0, "m2": m, "l2": l, "r2": l, "I2": 0.0, "g": g}
    arm = rd.models.planar_arm(2)
    omega, shapes = rd.normal_modes(arm, [-np.pi / 2, 0.0], p)
    assert_allclose(omega ** 2, [g / l * (2 - np.sqrt(2)), g / l * (2 + np.sqrt(2))], rtol=1e-12)
    # in absolute angles the modes are (1, √2) and (1, -√2); θ2 is relative: φ2 - φ1
    assert_allclose(shapes[1] / shapes[0], [np.sqrt(2) - 1, -np.sqrt(2) - 1], rtol=1e-12)
    M = arm.numeric(p).mass_matrix([-np.pi / 2, 0.0])
    assert_allclose(shapes.T @ M @ shapes, np.eye(2), atol=1e-12)
    # the undamped A has the eigenvalues ±iω
    A, _ = arm.linearize([-np.pi / 2, 0.0], p)
    assert_allclose(np.sort(np.linalg.eigvals(A).imag), [-omega[1], -omega[0], omega[0],
                                                        omega[1]], rtol=1e-10)
    assert_allclose(np.linalg.eigvals(A).real, 0, atol=1e-10)


def test_mode_shapes_are_mass_normalized_and_ascending(rng):
    arm = rd.models.planar_arm(3)
    p = {f"{k}{i}": float(rng.uniform(0.2, 1.5)) for i in (1, 2, 3) for k in "mlrI"}
    q_eq = [-np.pi / 2, 0.0, 0.0]
    omega, shapes = rd.normal_modes(arm, q_eq, {**p, "g": 9.81})
    M = arm.numeric({**p, "g": 9.81}).mass_matrix(q_eq)
    assert shapes.shape == (3, 3) and np.all(np.diff(omega) > 0)
    assert_allclose(shapes.T @ M @ shapes, np.eye(3), atol=1e-12)
    # the stiffness at the hanging equilibrium is the Hessian of V: ∂G/∂q
    K = np.array(sp.Matrix(arm.gravity_vector).jacobian(arm.coordinates)
                 .subs({arm.parameters[k]: v for k, v in {**p, "g": 9.81}.items()})
                 .subs(dict(zip(arm.coordinates, q_eq))), dtype=float)
    assert_allclose(K @ shapes, M @ shapes * omega ** 2, rtol=1e-9, atol=1e-9)


def test_free_arm_without_gravity_has_neutral_modes():
    omega, shapes = rd.normal_modes(rd.models.planar_arm(2), [0.4, 0.3], {**ARM, "g": 0.0})
    assert_allclose(omega, [0.0, 0.0], atol=1e-12)
    assert shapes.shape == (2, 2)


def test_pushed_cartesian_pendulum_oscillates_in_its_effective_gravity():
    """A constant horizontal force F on the bob tilts the equilibrium to tan θ = F/(m g);
    the bob then swings as under the effective gravity √(g² + (F/m)²)."""
    p = {"m": 0.5, "l": 0.8, "g": 9.81}
    F = 3.0
    tilt = np.arctan2(F, p["m"] * p["g"])
    q_eq = [p["l"] * np.sin(tilt), -p["l"] * np.cos(tilt)]
    omega, _ = rd.normal_modes(rd.models.cartesian_pendulum(), q_eq, p, tau=[F, 0.0])
    assert_allclose(omega, [np.sqrt(np.hypot(p["g"], F / p["m"]) / p["l"])], rtol=1e-10)


# -- against sympy's Linearizer -------------------------------------------------------

@pytest.fixture(scope="module")
def sympy_linearizer():
    """The damped 2R arm in sympy.physics.mechanics, joint torques τ1, τ2 as the inputs."""
    q = me.dynamicsymbols("q1:3")
    qd = [a.diff(t) for a in q]
    tau = me.dynamicsymbols("tau1:3")
    m1, m2, l1, l2, r1, r2, I1, I2, g, c1, c2 = sp.symbols("m1 m2 l1 l2 r1 r2 I1 I2 g c1 c2")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (q[0], N.z))
    B = A.orientnew("B", "Axis", (q[1], A.z))
    O = me.Point("O")
    O.set_vel(N, 0)
    C1 = O.locatenew("C1", r1 * A.x)
    C1.v2pt_theory(O, N, A)
    J = O.locatenew("J", l1 * A.x)
    J.v2pt_theory(O, N, A)
    C2 = J.locatenew("C2", r2 * B.x)
    C2.v2pt_theory(J, N, B)
    link1 = me.RigidBody("L1", C1, A, m1, (me.inertia(A, 0, 0, I1), C1))
    link2 = me.RigidBody("L2", C2, B, m2, (me.inertia(B, 0, 0, I2), C2))
    # each joint's motor torque and viscous friction act on the link it drives and, reversed,
    # on the link before it
    joint1, joint2 = tau[0] - c1 * qd[0], tau[1] - c2 * qd[1]
    loads = [(C1, -m1 * g * N.y), (C2, -m2 * g * N.y), (A, (joint1 - joint2) * N.z),
             (B, joint2 * N.z)]
    lm = me.LagrangesMethod(me.Lagrangian(N, link1, link2), q, forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    return lm.to_linearizer(q_ind=q, qd_ind=qd), q, qd, tau


@pytest.mark.parametrize("q_eq", [[-np.pi / 2, 0.0], [0.3, 0.5]])
def test_2r_arm_agrees_with_sympys_linearizer(sympy_linearizer, q_eq):
    """About the hanging equilibrium (τ = 0) and a posture held by τ = G(q)."""
    lin, q, qd, tau = sympy_linearizer
    p = {**ARM, "c1": 0.3, "c2": 0.15}
    arm = rd.models.planar_arm(2, friction="viscous")
    hold = arm.numeric(p).gravity_vector(q_eq)
    op = {**dict(zip(q, q_eq)), **dict.fromkeys(qd, 0), **{v.diff(t): 0 for v in qd},
          **dict(zip(tau, hold))}
    A_ref, B_ref = lin.linearize(op_point=[op, {sp.Symbol(k): v for k, v in p.items()}],
                                 A_and_B=True)
    A, B = arm.linearize(q_eq, p, tau=hold)
    assert A.shape == (4, 4) and B.shape == (4, 2)
    assert_allclose(A, np.array(A_ref.evalf(), dtype=float), rtol=1e-12, atol=1e-12)
    assert_allclose(B, np.array(B_ref.evalf(), dtype=float), rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(A[2:, 2:])) > 0.1  # the damping is in there, and was compared


def test_cartesian_pendulum_agrees_with_sympys_constrained_linearizer():
    x, y = me.dynamicsymbols("x y")
    xd, yd = x.diff(t), y.diff(t)
    F = me.dynamicsymbols("F")
    m, l, g = sp.symbols("m l g", positive=True)
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", x * N.x + y * N.y)
    P.set_vel(N, xd * N.x + yd * N.y)
    lm = me.LagrangesMethod(me.Lagrangian(N, me.Particle("bob", P, m)), [x, y],
                            hol_coneqs=[x ** 2 + y ** 2 - l ** 2],
                            forcelist=[(P, -m * g * N.y + F * N.x)], frame=N)
    lm.form_lagranges_equations()
    lin = lm.to_linearizer(q_ind=[x], qd_ind=[xd], q_dep=[y], qd_dep=[yd])
    values = {m: 1.3, l: 0.7, g: 9.81}
    op = {x: 0, y: -0.7, xd: 0, yd: 0, xd.diff(t): 0, yd.diff(t): 0, F: 0}
    lam = sp.solve([e.subs(op).subs(values) for e in lm.eom], list(lm.lam_vec), dict=True)[0]
    A_ref, B_ref = lin.linearize(op_point=[op, values, lam], A_and_B=True)
    A_ref, B_ref = np.array(A_ref, dtype=float), np.array(B_ref, dtype=float)  # in (x, ẋ)

    A, B = rd.models.cartesian_pendulum().linearize([0.0, -0.7], {"m": 1.3, "l": 0.7,
                                                                   "g": 9.81})
    assert A.shape == (4, 4) and B.shape == (4, 2)
    # at the bottom the tangent direction is x: the restriction to (x, ẋ) is sympy's
    rows = cols = [0, 2]
    assert_allclose(A[np.ix_(rows, cols)], A_ref, rtol=1e-12)
    assert_allclose(B[rows, 0], B_ref[:, 0], rtol=1e-12)
    # and nothing leaves the circle: ÿ stays 0 to first order, whatever the input
    assert_allclose(A[3], 0, atol=1e-12)
    assert_allclose(B[3], 0, atol=1e-12)


# -- with constraints ----------------------------------------------------------------

def test_cartesian_pendulum_has_the_frequency_of_the_angle_pendulum():
    p = {"m": 0.8, "l": 1.3, "g": 9.81}
    omega, shapes = rd.normal_modes(rd.models.cartesian_pendulum(), [0.0, -1.3], p)
    angle, _ = rd.normal_modes(rd.models.pendulum(), [0.0], p)
    assert_allclose(omega, angle, rtol=1e-12)
    assert_allclose(omega, [np.sqrt(9.81 / 1.3)], rtol=1e-12)
    assert shapes.shape == (2, 1)
    assert_allclose(shapes[:, 0], [1 / np.sqrt(0.8), 0.0], atol=1e-12)  # along x, m s² = 1


def test_constrained_linearization_is_the_angle_pendulums_on_the_manifold():
    """x = l sin θ, y = -l cos θ: a tangent motion (δq, δq̇) = (T δθ, T δθ̇) with T = ∂q/∂θ
    evolves as the angle pendulum's (δθ, δθ̇), off the bottom too (a tilted equilibrium
    held by a constant horizontal force F at the bob)."""
    p = {"m": 0.8, "l": 1.3, "g": 9.81}
    F = 2.5
    tilt = np.arctan2(F, p["m"] * p["g"])
    q_eq = [1.3 * np.sin(tilt), -1.3 * np.cos(tilt)]
    A, B = rd.models.cartesian_pendulum().linearize(q_eq, p, tau=[F, 0.0])
    # the angle pendulum pushed by F at the bob: stiffness m g l cos θ + F l sin θ
    ml2 = p["m"] * p["l"] ** 2
    k = p["m"] * p["g"] * p["l"] * np.cos(tilt) + F * p["l"] * np.sin(tilt)
    T = np.array([1.3 * np.cos(tilt), 1.3 * np.sin(tilt)])
    for dth, dthd in [(1.0, 0.0), (0.0, 1.0), (0.3, -0.7)]:
        dx = np.concatenate([T * dth, T * dthd])
        assert_allclose(A @ dx, np.concatenate([T * dthd, T * (-k / ml2 * dth)]), atol=1e-12)
    # a small force δF on the bob: the angle pendulum sees the torque Tᵀ δF
    dF = np.array([0.4, -1.1])
    assert_allclose(B @ dF, np.concatenate([[0, 0], T * (T @ dF) / ml2]), atol=1e-12)


def four_bar_reduced(p):
    """The four-bar's equilibrium and its frequency, from the crank angle θ alone: q(θ) by
    projection onto the loop, then ω² = V''(θ) / (q'(θ)ᵀ M q'(θ)) by finite differences."""
    num = rd.models.four_bar_linkage().numeric(p)
    nc = num.constraints

    def q_of(theta):
        return nc.project([theta, 1.2, 2.3], keep=[0])

    def tangent_force(theta):  # the generalized force along the loop's one free direction
        q = q_of(theta)
        tangent = np.linalg.svd(nc.jacobian(q))[2][-1]
        tangent = tangent / tangent[0]
        return tangent @ num.gravity_vector(q)

    theta = brentq(tangent_force, -2.6, -1.2, xtol=1e-14)
    h = 1e-3
    V = [num.energy(q_of(theta + k * h), np.zeros(3)) for k in (-1, 0, 1)]
    stiffness = (V[0] - 2 * V[1] + V[2]) / h ** 2
    dq = (q_of(theta + h) - q_of(theta - h)) / (2 * h)
    inertia = dq @ num.mass_matrix(q_of(theta)) @ dq
    return q_of(theta), np.sqrt(stiffness / inertia)


def test_four_bar_linkage_frequency_agrees_with_its_one_dof_reduction():
    p = {"l0": 1.0, "l1": 0.35, "l2": 1.0, "l3": 0.8, "m1": 1.0, "m2": 1.0, "m3": 1.0,
         "g": 9.81}
    q_eq, expected = four_bar_reduced(p)
    fb = rd.models.four_bar_linkage()
    omega, shapes = rd.normal_modes(fb, q_eq, p)
    assert omega.shape == (1,) and shapes.shape == (3, 1)
    assert_allclose(omega, [expected], rtol=1e-5)
    num = fb.numeric(p)
    assert_allclose(num.constraints.jacobian(q_eq) @ shapes, 0, atol=1e-12)  # tangent
    assert_allclose(shapes.T @ num.mass_matrix(q_eq) @ shapes, [[1.0]], rtol=1e-12)
    # the linearized constrained motion oscillates at the same frequency
    A, _ = fb.linearize(q_eq, p)
    assert_allclose(np.max(np.linalg.eigvals(A).imag), omega[0], rtol=1e-9)


def test_knife_edge_linearization_keeps_the_rates_admissible():
    knife = rd.models.knife_edge()
    A, B = knife.linearize([0.2, -0.1, 0.6], {"m": 2.0, "I": 0.3})
    assert_allclose(A[3:, :], 0, atol=1e-14)  # no forces: no acceleration from δq or δq̇
    Psi = knife.numeric({"m": 2.0, "I": 0.3}).constraints.jacobian([0.2, -0.1, 0.6])
    assert_allclose(Psi @ B[3:], 0, atol=1e-14)  # no input pushes it sideways
    assert_allclose(B[3:] @ [np.cos(0.6), np.sin(0.6), 0], [np.cos(0.6) / 2, np.sin(0.6) / 2,
                                                            0], atol=1e-14)  # F = m a
    with pytest.raises(ValueError, match=r"^normal_modes needs holonomic constraints, but the "
                                         r"knife edge has a Pfaffian"):
        rd.normal_modes(knife, [0.0, 0.0, 0.0], {"m": 2.0, "I": 0.3})


# -- errors -----------------------------------------------------------------------------

def test_a_point_that_is_not_an_equilibrium_is_refused_with_its_residual():
    residual = -0.8 * 9.81 * 1.3 * np.sin(0.3)
    with pytest.raises(ValueError, match=rf"^q_eq = \[0.3\] is not an equilibrium of the "
                                         rf"pendulum: at rest the net generalized force "
                                         rf"τ \+ Q - G is \[{residual:.6g}\], not 0"):
        rd.models.pendulum().linearize([0.3], PEND)
    with pytest.raises(ValueError, match=r"^q_eq = \[0.3, 0.5\] is not an equilibrium of the "
                                         r"planar 2-link arm with tau = \[1, 2\]"):
        rd.models.planar_arm(2).linearize([0.3, 0.5], ARM, tau=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"^q_eq = .* is not an equilibrium of the Cartesian "
                                         r"pendulum: .*, the constraint forces taken out"):
        rd.models.cartesian_pendulum().linearize([1.3 * np.sin(0.3), -1.3 * np.cos(0.3)], PEND)


def test_a_point_off_the_constraints_is_refused():
    with pytest.raises(ValueError, match=r"^q_eq = \[0, -1.5\] is not on the constraints of "
                                         r"the Cartesian pendulum: η\(q_eq\) = \[0.56\]"):
        rd.normal_modes(rd.models.cartesian_pendulum(), [0.0, -1.5], PEND)


def test_the_upright_pendulum_is_unstable_and_says_in_which_direction():
    with pytest.raises(ValueError, match=r"^q_eq = \[3.14159\] is not a minimum of the potential "
                                         r"of the pendulum: it is unstable in the direction "
                                         r"δq = \(theta: 1\), where the stiffness is "
                                         r"negative \(ω² = -7.54615"):
        rd.normal_modes(rd.models.pendulum(), [np.pi], PEND)
    # the double pendulum upright: both links want to fall, the first mode names them
    p = {"m1": 1, "l1": 1, "r1": 1, "I1": 0, "m2": 1, "l2": 1, "r2": 1, "I2": 0, "g": 9.81}
    with pytest.raises(ValueError, match=r"unstable in the direction δq = \(theta1: .*, theta2: "
                                         r".*\), mostly theta"):
        rd.normal_modes(rd.models.planar_arm(2), [np.pi / 2, 0.0], p)
    # linearize still answers there: it is an equilibrium, and A has a positive eigenvalue
    A, _ = rd.models.pendulum().linearize([np.pi], PEND)
    assert_allclose(np.max(np.linalg.eigvals(A).real), np.sqrt(9.81 / 1.3), rtol=1e-12)


def test_a_singular_mass_matrix_is_refused():
    p = {**ARM, "m1": 0.0, "I1": 0.0, "m2": 0.0, "I2": 0.0}
    with pytest.raises(ValueError, match=r"^M\(q_eq\) of the planar 2-link arm is not positive "
                                         r"definite"):
        rd.models.planar_arm(2).linearize([-np.pi / 2, 0.0], p)


def test_non_smooth_or_time_varying_forces_are_refused():
    arm = rd.models.planar_arm(2, friction="coulomb", epsilon=0)
    p = {**ARM, "tau_C1": 0.1, "tau_C2": 0.1}
    with pytest.raises(ValueError, match=r"^forces\[0\] of the planar 2-link arm with Coulomb "
                                         r"friction has no derivative in the velocities"):
        arm.linearize([-np.pi / 2, 0.0], p)
    omega, _ = rd.normal_modes(arm, [-np.pi / 2, 0.0], p)  # undamped: friction left out
    assert omega.shape == (2,)
    smooth = rd.models.planar_arm(2, friction="coulomb", epsilon=0.5)
    A, _ = smooth.linearize([-np.pi / 2, 0.0], p)
    assert np.all(np.isfinite(A))
    forced = rd.models.spring_mass(forcing=True)
    with pytest.raises(ValueError, match=r"depend on time t explicitly"):
        forced.linearize([0.0], {"m": 1, "k": 1, "F0": 1, "omega": 2})
    A, _ = forced.linearize([0.0], {"m": 1, "k": 4, "F0": 0, "omega": 2})  # no force: fine
    assert_allclose(A, [[0, 1], [-4, 0]])


def test_energies_that_change_with_time_are_refused():
    x = rd.dynamicsymbols("x")
    a = sp.Symbol("a", positive=True)
    with pytest.raises(ValueError, match=r"potential.* depends on time t explicitly"):
        shaken = rd.LagrangianSystem([x], x.diff(t) ** 2 / 2, (x - a * sp.sin(t)) ** 2 / 2)
        shaken.linearize([0.0], {"a": 0.1})
    y = rd.dynamicsymbols("y")
    with pytest.raises(ValueError, match=r"depends? on time t explicitly"):
        pulled = rd.LagrangianSystem([x, y], (x.diff(t) ** 2 + y.diff(t) ** 2) / 2, y,
                                     constraints=[x ** 2 + y ** 2 - (1 + a * sp.sin(t)) ** 2])
        rd.normal_modes(pulled, [0.0, -1.0], {"a": 0.1})


@pytest.mark.parametrize("call, error, message", [
    (lambda: rd.models.pendulum().linearize([0.0, 0.0], PEND), ValueError,
     r"^q_eq has 2 entries but the pendulum has 1 coordinate"),
    (lambda: rd.models.pendulum().linearize([[0.0]], PEND), ValueError,
     r"^q_eq must be a single configuration"),
    (lambda: rd.models.pendulum().linearize(["up"], PEND), TypeError, r"^q_eq must be"),
    (lambda: rd.models.pendulum().linearize([0.0], PEND, tau=lambda t, q, qd: [0]), TypeError,
     r"^tau must be 1 constant number \(the input that holds"),
    (lambda: rd.models.pendulum().linearize([0.0], PEND, tau=[0.0, 1.0]), ValueError,
     r"^tau has 2 entries but the pendulum has 1 coordinate"),
    (lambda: rd.models.pendulum().linearize([0.0], {"m": 1}), ValueError,
     r"^params is missing 'l', 'g'"),
    (lambda: rd.normal_modes("pendulum", [0.0], PEND), TypeError,
     r"^system must be a LagrangianSystem or a NumericModel, got str"),
    (lambda: rd.normal_modes(rd.models.pendulum().numeric(PEND), [0.0], PEND), ValueError,
     r"^params must be None when system is a NumericModel"),
    (lambda: rd.normal_modes(rd.models.pendulum(), [0.0], PEND, tol=-1), ValueError,
     r"^tol must be positive"),
])
def test_bad_input_is_a_clear_error(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_a_numeric_model_is_accepted():
    omega, _ = rd.normal_modes(rd.models.pendulum().numeric(PEND), [0.0])
    assert_allclose(omega, [np.sqrt(9.81 / 1.3)], rtol=1e-12)
