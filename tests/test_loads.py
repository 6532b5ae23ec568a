"""rd.point_force and rd.body_torque: generalized forces by virtual work.

Checked against sympy.physics.mechanics.KanesMethod with the same loads at points and on
bodies (in the plane and in space), against Jᵀ F of the 2R arm's tip, against Newton–Euler
with a tip force, and in use with the pendulum and the planar arm.
"""

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me
from numpy.testing import assert_allclose

import robodyn as rd
from robodyn import newton_euler

t = rd.t


def _numbers(rng, symbols):
    return {s: float(rng.uniform(0.4, 1.6)) for s in symbols}


def euler_lagrange(system):
    """d/dt ∂T/∂q̇ - ∂T/∂q - Q of a system with V = 0, untidied (the library's tidy-up
    runs trigsimp, which costs seconds here and is tested elsewhere)."""
    T = system.kinetic
    return [T.diff(v).diff(t) - T.diff(c) - f
            for c, v, f in zip(system.coordinates, system.velocities, system.forces,
                               strict=True)]


def assert_same_equations(system, kane, q, u, rng, symbols, samples=4):
    """Our equations of motion (= 0) against Kane's fr + frstar (= 0): ours = -(fr + frstar)
    with u = q̇, at random states and parameter values."""
    ours = euler_lagrange(system)
    qd = [c.diff(t) for c in q]
    qdd = [c.diff(t, 2) for c in q]
    to_rates = {**{ui.diff(t): a for ui, a in zip(u, qdd, strict=True)},
                **dict(zip(u, qd, strict=True))}
    kane = kane.xreplace(to_rates)
    for _ in range(samples):
        # the accelerations first, then the rates, then q: q(t) inside them stays whole
        point = [{a: float(rng.uniform(-2, 2)) for a in qdd},
                 {v: float(rng.uniform(-2, 2)) for v in qd},
                 {c: float(rng.uniform(-3, 3)) for c in q}, _numbers(rng, symbols)]

        def value(expr, point=point):
            for step in point:
                expr = expr.xreplace(step)
            return float(expr)
        for i in range(len(q)):
            a, b = value(ours[i]), value(kane[i])
            assert abs(a + b) <= 1e-10 * (1 + abs(a) + abs(b)), (i, a, -b)


def test_planar_arm_loads_agree_with_kanes_method(rng):
    """A 2R arm with gravity at the centres of mass, a velocity-dependent force at the tip
    and a torque on each link: Kane's generalized active forces against ours."""
    q = me.dynamicsymbols("q1:3")
    u = me.dynamicsymbols("u1:3")
    m1, m2, l1, l2, r1, r2, I1, I2, g, Fx, Fy, c, T1, T2 = sp.symbols(
        "m1 m2 l1 l2 r1 r2 I1 I2 g Fx Fy c T1 T2")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (q[0], N.z))
    B = A.orientnew("B", "Axis", (q[1], A.z))
    A.set_ang_vel(N, u[0] * N.z)
    B.set_ang_vel(N, (u[0] + u[1]) * N.z)
    O = me.Point("O")
    O.set_vel(N, 0)
    C1 = O.locatenew("C1", r1 * A.x)
    C1.v2pt_theory(O, N, A)
    J = O.locatenew("J", l1 * A.x)
    J.v2pt_theory(O, N, A)
    C2 = J.locatenew("C2", r2 * B.x)
    C2.v2pt_theory(J, N, B)
    tip = J.locatenew("P", l2 * B.x)
    tip.v2pt_theory(J, N, B)
    link1 = me.RigidBody("L1", C1, A, m1, (me.inertia(A, 0, 0, I1), C1))
    link2 = me.RigidBody("L2", C2, B, m2, (me.inertia(B, 0, 0, I2), C2))
    drag = Fx * N.x + Fy * N.y - c * tip.vel(N)
    loads = [(C1, -m1 * g * N.y), (C2, -m2 * g * N.y), (tip, drag),
             (A, (T1 - T2) * N.z), (B, T2 * N.z)]
    kane = me.KanesMethod(N, q_ind=q, u_ind=u,
                          kd_eqs=[a.diff(t) - b for a, b in zip(q, u, strict=True)])
    fr, frstar = kane.kanes_equations([link1, link2], loads)

    # ours: the same arm from its kinetic energy alone, every load by virtual work
    qd = [a.diff(t) for a in q]
    by_rates = dict(zip(u, qd, strict=True))
    T = (link1.kinetic_energy(N) + link2.kinetic_energy(N)).xreplace(by_rates)

    def plane(point):
        return list(point.pos_from(O).to_matrix(N)[:2])
    tip_p = plane(tip)
    tip_v = [e.diff(t) for e in tip_p]
    Q = (rd.point_force(plane(C1), [0, -m1 * g], q) + rd.point_force(plane(C2), [0, -m2 * g], q)
         + rd.point_force(tip_p, [Fx - c * tip_v[0], Fy - c * tip_v[1]], q)
         + rd.body_torque(qd[0], T1 - T2, q) + rd.body_torque(qd[0] + qd[1], T2, q))
    system = rd.LagrangianSystem(list(q), T, 0, forces=list(Q))
    symbols = [m1, m2, l1, l2, r1, r2, I1, I2, g, Fx, Fy, c, T1, T2]
    assert_same_equations(system, fr + frstar, q, u, rng, symbols)
    # the check can fail: a force at the centre of mass instead of the tip is told apart
    wrong = rd.LagrangianSystem(list(q), T, 0, forces=list(
        Q - rd.point_force(tip_p, [Fx, Fy], q) + rd.point_force(plane(C2), [Fx, Fy], q)))
    with pytest.raises(AssertionError):
        assert_same_equations(wrong, fr + frstar, q, u, rng, symbols)


def test_spatial_loads_agree_with_kanes_method(rng):
    """A rigid body on a two-axis gimbal (yaw q1 about z, then tilt q2 about the new x):
    a 3-D force at a point of the body and a 3-D torque on it, in the fixed frame."""
    q = me.dynamicsymbols("q1:3")
    u = me.dynamicsymbols("u1:3")
    m, L, g, Ixx, Iyy, Izz, Fx, Fy, Fz, Tx, Ty, Tz = sp.symbols(
        "m L g Ixx Iyy Izz Fx Fy Fz Tx Ty Tz")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (q[0], N.z))
    B = A.orientnew("B", "Axis", (q[1], A.x))
    O = me.Point("O")
    O.set_vel(N, 0)
    C = O.locatenew("C", -L * B.z + L / 3 * B.y)
    C.v2pt_theory(O, N, B)
    body = me.RigidBody("B", C, B, m, (me.inertia(B, Ixx, Iyy, Izz), C))
    loads = [(C, (Fx * N.x + Fy * N.y + (Fz - m * g) * N.z)), (B, Tx * N.x + Ty * N.y + Tz * N.z)]
    kane = me.KanesMethod(N, q_ind=q, u_ind=u,
                          kd_eqs=[a.diff(t) - b for a, b in zip(q, u, strict=True)])
    fr, frstar = kane.kanes_equations([body], loads)

    T = body.kinetic_energy(N)  # in q̇ here: no angular velocity was set in u
    omega = list(B.ang_vel_in(N).to_matrix(N))
    position = list(C.pos_from(O).to_matrix(N))
    Q = rd.point_force(position, [Fx, Fy, Fz - m * g], q) + rd.body_torque(omega, [Tx, Ty, Tz], q)
    assert Q.shape == (2, 1)
    system = rd.LagrangianSystem(list(q), T, 0, forces=list(Q))
    symbols = [m, L, g, Ixx, Iyy, Izz, Fx, Fy, Fz, Tx, Ty, Tz]
    assert_same_equations(system, fr + frstar, q, u, rng, symbols)


@pytest.mark.parametrize("n", [2, 3])
def test_tip_force_is_the_transposed_jacobian_times_the_force(n):
    th = rd.dynamicsymbols(f"theta1:{n + 1}")
    F = sp.symbols("Fx Fy", real=True)
    Q = rd.point_force(rd.models.arm_tip(n), F, th)
    assert (Q - rd.models.arm_jacobian(n).T * sp.Matrix(F)).expand() == sp.zeros(n, 1)
    assert (Q - rd.models.planar_arm(n, tip_force=True).forces).expand() == sp.zeros(n, 1)


def test_planar_arm_with_a_tip_force_agrees_with_newton_euler(rng):
    arm = rd.models.planar_arm(2)
    F = sp.symbols("Fx Fy", real=True)
    loaded = rd.LagrangianSystem(arm.coordinates, arm.kinetic, arm.potential,
                                 forces=list(rd.point_force(rd.models.arm_tip(2), F, arm)),
                                 name="the pushed arm")
    p = {"m1": 1.3, "l1": 0.9, "r1": 0.4, "I1": 0.05, "m2": 0.7, "l2": 0.6, "r2": 0.35,
         "I2": 0.02, "g": 9.81}
    num = loaded.numeric({**p, "Fx": 3.0, "Fy": -2.0})
    q, qd, qdd = rng.uniform(-3, 3, (6, 2)), rng.uniform(-2, 2, (6, 2)), rng.uniform(-2, 2, (6, 2))
    # Newton–Euler's tip_force is what the tip exerts: the environment's push is minus it
    expected = newton_euler.inverse_dynamics(q, qd, qdd, p, tip_force=[-3.0, 2.0])
    assert_allclose(num.inverse_dynamics(q, qd, qdd), expected, rtol=1e-12, atol=1e-12)


def test_a_motor_between_two_links_gives_its_torque_to_its_own_joint():
    th1, th2 = rd.dynamicsymbols("theta1 theta2")
    T = sp.Symbol("T", real=True)
    on_link2 = rd.body_torque(th1.diff(t) + th2.diff(t), T, [th1, th2])
    assert on_link2.T == sp.Matrix([[T, T]])  # a torque on link 2 alone turns both joints
    reaction = rd.body_torque(th1.diff(t), -T, [th1, th2])
    assert (on_link2 + reaction).T == sp.Matrix([[0, T]])


def test_pendulum_with_a_horizontal_push_and_its_equilibrium():
    pend = rd.models.pendulum()
    th = pend.coordinates[0]
    m, l, g = (pend.parameters[k] for k in "mlg")
    F = sp.Symbol("F", real=True)
    bob = [l * sp.sin(th), -l * sp.cos(th)]
    Q = rd.point_force(bob, [F, 0], pend)
    assert Q == sp.Matrix([F * l * sp.cos(th)])
    # gravity as a force at the bob is minus the gradient of the model's potential
    assert sp.simplify(rd.point_force(bob, [0, -m * g], [th])[0] + pend.gravity_vector[0]) == 0
    pushed = rd.LagrangianSystem(pend.coordinates, pend.kinetic, pend.potential, forces=list(Q),
                                 name="the pushed pendulum")
    P = {"m": 0.5, "l": 0.8, "g": 9.81, "F": 2.0}
    tilt = np.arctan2(P["F"], P["m"] * P["g"])  # tan θ = F / (m g)
    tr = rd.simulate(pushed, [tilt], [0.0], (0, 2), params=P)
    assert np.max(np.abs(tr.q[:, 0] - tilt)) < 1e-9
    off = rd.simulate(pushed, [tilt + 0.1], [0.0], (0, 2), params=P)
    assert np.max(np.abs(off.q[:, 0] - tilt)) > 0.09  # elsewhere it swings


def test_a_fixed_point_has_no_generalized_force():
    q1, q2 = rd.dynamicsymbols("q1 q2")
    a = sp.Symbol("a")
    assert rd.point_force([a, 2, 0], [1, 2, 3], [q1, q2]) == sp.zeros(2, 1)


def test_the_result_is_a_sympy_column_that_forces_accepts():
    x = rd.dynamicsymbols("x")
    k = sp.Symbol("k", positive=True)
    Q = rd.point_force(sp.Matrix([x, 0]), np.array([-k * x.diff(t), 0], dtype=object), x)
    assert isinstance(Q, sp.MatrixBase) and Q.shape == (1, 1)
    system = rd.LagrangianSystem([x], x.diff(t) ** 2 / 2, x ** 2 / 2, forces=Q)
    assert system.equations_of_motion[0] == \
        x.diff(t, 2) + k * x.diff(t) + x


TH = rd.dynamicsymbols("theta1:3")
W = TH[0].diff(t)


@pytest.mark.parametrize("call, error, message", [
    (lambda: rd.point_force([1, 2], [1, 2, 3], TH), ValueError,
     r"^force has 3 components but position has 2"),
    (lambda: rd.point_force([1, 2, 3, 4], [1, 2], TH), ValueError,
     r"^position must have 2 or 3 components, got 4"),
    (lambda: rd.point_force([TH[0]], [1], TH), ValueError,
     r"^position must have 2 or 3 components, got 1"),
    (lambda: rd.point_force("x, y", [1, 2], TH), TypeError, r"^position must be a 2- or 3-vector"),
    (lambda: rd.point_force([TH[0], "y"], [1, 2], TH), TypeError,
     r"^position\[1\] must be a sympy expression, got the string 'y'"),
    (lambda: rd.point_force([TH[0], 0], [object(), 0], TH), TypeError,
     r"^force\[0\] must be a sympy expression"),
    (lambda: rd.point_force([TH[0], 0], 5, TH), TypeError, r"^force must be a 2- or 3-vector"),
    (lambda: rd.point_force([W, 0], [1, 0], TH), ValueError,
     r"^position\[0\] = Derivative\(theta1\(t\), t\) contains the rate"),
    (lambda: rd.point_force([TH[0], 0], [TH[0].diff(t, 2), 0], TH), ValueError,
     r"^force\[0\] = .* contains the acceleration"),
    (lambda: rd.point_force([rd.dynamicsymbols("u"), 0], [1, 0], TH), ValueError,
     r"^position\[0\] = u\(t\) uses u\(t\), which is not among the coordinates"),
    (lambda: rd.point_force([TH[0], 0], [1, 0], [sp.Symbol("q")]), TypeError,
     r"^coordinates\[0\] must be a function of time t"),
    (lambda: rd.point_force([TH[0], 0], [1, 0], []), TypeError,
     r"^coordinates must be a non-empty list"),
    (lambda: rd.point_force([TH[0], 0], [1, 0], [TH[0], TH[0]]), ValueError,
     r"^coordinates has a repeated entry"),
    (lambda: rd.point_force(sp.eye(2), [1, 0], TH), ValueError,
     r"^position must be a vector \(a column or a row\)"),
    (lambda: rd.body_torque(W, [1, 2, 3], TH), ValueError,
     r"^torque must be a single expression when angular_velocity is one"),
    (lambda: rd.body_torque([W, 0, 0], [1, 2], TH), ValueError,
     r"^torque must have 1 or 3 components, got 2"),
    (lambda: rd.body_torque([W, 0], [1, 2], TH), ValueError,
     r"^angular_velocity must have 1 or 3 components, got 2"),
    (lambda: rd.body_torque(W ** 2, 1, TH), ValueError,
     r"^angular_velocity = Derivative\(theta1\(t\), t\)\*\*2 is not linear"),
    (lambda: rd.body_torque(W + 1, 1, TH), ValueError,
     r"^angular_velocity = .* is not linear and homogeneous in the rates"),
    (lambda: rd.body_torque(W, sp.Eq(W, 1), TH), TypeError,
     r"^torque must be an expression, not an equation"),
    (lambda: rd.body_torque(W, TH[1].diff(t, 2), TH), ValueError,
     r"^torque = .* contains the acceleration"),
])
def test_bad_input_is_a_clear_error(call, error, message):
    with pytest.raises(error, match=message):
        call()
