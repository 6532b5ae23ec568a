"""Arms in space (spatial.py, models.serial_arm and the ready arms), checked independently.

* against sympy.physics.mechanics: KanesMethod on models built from scratch (frames turned
  by orientnew, points placed by the DH offsets, velocities by differentiating positions,
  rigid bodies with full inertia dyadics, gravity as a force), for the RP polar arm and for
  3-joint spatial arms in both DH conventions: M and the forcing terms equal at random
  points;
* against closed forms: the RP polar arm with a point-mass slider, M = diag(Iyy1 + m2 q2²,
  m2); a planar DH arm is models.planar_arm;
* the structure: M symmetric positive definite, Ṁ - 2C skew-symmetric, energy conserved in
  a free swing (rd.simulate), velocity propagation equal to the derivative of the frames,
  M by the Jacobian route equal to M by propagation;
* recursive Newton–Euler (symbolic and the numeric layer) equal to Lagrange–Euler;
* the ready arms against the Robotics Toolbox for Python (numbers stored below);
* every bad input of the contract is a ValueError that says what is wrong.
"""

import doctest
import math
import random

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

import robodyn as rd
from robodyn import spatial

t = rd.t
pi = sp.pi


# -- helpers ------------------------------------------------------------------------------------

def point_values(arm, seed, low=0.3, high=1.5):
    """Random numbers for the parameters, coordinates, rates and accelerations of an arm."""
    rng = random.Random(seed)
    values = {}
    for s in arm.parameters.values():
        values[s] = rng.uniform(low, high)
    for group in (arm.coordinates, arm.velocities, arm.accelerations):
        values.update({x: rng.uniform(-1.2, 1.2) for x in group})
    return values


def at(expr, values):
    """expr (or a Matrix) at the numbers of point_values: accelerations, then rates, then
    coordinates replaced (q̈ and q̇ are derivatives of q)."""
    if isinstance(expr, sp.MatrixBase):
        return np.array([[at(e, values) for e in row] for row in expr.tolist()], dtype=float)
    e = sp.sympify(expr)
    for level in (2, 1, 0):
        e = sp.sympify(e).xreplace({s: sp.Float(v) for s, v in values.items()
                                    if getattr(s, "derivative_count", 0) == level})
    return float(e)


def vanishes(expr):
    """Identically zero, by expanding the trigonometry and sin² = 1 - cos²."""
    if isinstance(expr, sp.MatrixBase):
        return all(vanishes(e) for e in expr)
    return spatial._reduce_squares(sp.expand(sp.expand_trig(expr))) == 0


# -- an independent model: sympy.physics.mechanics from the DH table ----------------------------

def kane_model(rows, joints, convention, gravity, masses, coms, inertias, g):
    """M and the forcing of Kane's equations (M u̇ = forcing, u = q̇) for a DH chain, built
    with sympy.physics.mechanics alone. rows: (a, alpha, d, theta) per link."""
    n = len(joints)
    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = me.dynamicsymbols(f"u1:{n + 1}")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frame, origin = N, O
    bodies, loads = [], []
    down = sum((gi * e for gi, e in zip(gravity, (N.x, N.y, N.z))), 0 * N.x)
    size = sp.sqrt(sum(gi ** 2 for gi in gravity))
    for i, ((a, alpha, d, theta), kind) in enumerate(zip(rows, joints)):
        theta = theta + q[i] if kind == "R" else theta
        d = d + q[i] if kind == "P" else d
        if convention == "standard":  # Rz(θ) Tz(d) Tx(a) Rx(α)
            A = frame.orientnew(f"A{i}", "Axis", (theta, frame.z))
            F = A.orientnew(f"F{i}", "Axis", (alpha, A.x))
            P = origin.locatenew(f"O{i + 1}", d * frame.z + a * A.x)
        else:  # Rx(α) Tx(a) Rz(θ) Tz(d)
            A = frame.orientnew(f"A{i}", "Axis", (alpha, frame.x))
            F = A.orientnew(f"F{i}", "Axis", (theta, A.z))
            P = origin.locatenew(f"O{i + 1}", a * frame.x + d * F.z)
        P.set_vel(N, P.pos_from(O).dt(N))
        cx, cy, cz = coms[i]
        C = P.locatenew(f"C{i + 1}", cx * F.x + cy * F.y + cz * F.z)
        C.set_vel(N, C.pos_from(O).dt(N))
        Ixx, Iyy, Izz, Ixy, Ixz, Iyz = inertias[i]
        dyadic = me.inertia(F, Ixx, Iyy, Izz, Ixy, Iyz, Ixz)
        bodies.append(me.RigidBody(f"B{i + 1}", C, F, masses[i], (dyadic, C)))
        loads.append((C, masses[i] * g * down / size))
        frame, origin = F, P
    kd = [qi.diff(t) - ui for qi, ui in zip(q, u)]
    km = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    km.kanes_equations(bodies, loads)
    rates = {ui: qi.diff(t) for qi, ui in zip(q, u)}
    return km.mass_matrix.xreplace(rates), km.forcing.xreplace(rates), q


def arm_symbols(arm):
    """The arm's m, c, I symbols per link, as kane_model takes them."""
    masses, coms, inertias = [], [], []
    for m, c, I in arm.inertial:
        masses.append(m)
        coms.append(tuple(c))
        inertias.append((I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]))
    return masses, coms, inertias


def compare_with_kane(arm, rows, gravity, seeds=(1, 2, 3)):
    masses, coms, inertias = arm_symbols(arm)
    g = arm.parameters["g"]
    M_k, forcing, q = kane_model(rows, arm.joints, arm.convention, gravity, masses, coms,
                                 inertias, g)
    assert q == arm.coordinates
    h = arm.coriolis_matrix * sp.Matrix(arm.velocities) + arm.gravity_vector
    for seed in seeds:
        values = point_values(arm, seed)
        np.testing.assert_allclose(at(arm.mass_matrix, values), at(M_k, values),
                                   rtol=1e-11, atol=1e-11)
        np.testing.assert_allclose(at(h, values), -at(forcing, values), rtol=1e-11,
                                   atol=1e-11)


# -- rotations and frames --------------------------------------------------------------------------

def test_rotations_are_orthonormal_and_dh_frames_follow_their_definitions():
    a, al, d, th = sp.symbols("a alpha d theta", real=True)
    for R in (spatial.rot_x(al), spatial.rot_y(al), spatial.rot_z(al)):
        assert vanishes(R * R.T - sp.eye(3)) and vanishes(R.det() - 1)
    def shift(x, y, z):
        T = sp.eye(4)
        T[:3, 3] = sp.Matrix([x, y, z])
        return T

    def turn(R):
        T = sp.eye(4)
        T[:3, :3] = R
        return T
    standard = turn(spatial.rot_z(th)) * shift(0, 0, d) * shift(a, 0, 0) * turn(spatial.rot_x(al))
    modified = turn(spatial.rot_x(al)) * shift(a, 0, 0) * turn(spatial.rot_z(th)) * shift(0, 0, d)
    assert vanishes(spatial.dh_transform(a, al, d, th) - standard)
    assert vanishes(spatial.dh_transform(a, al, d, th, convention="modified") - modified)


def test_floats_near_quarter_turns_are_exact():
    T = spatial.dh_transform(0.5, np.pi / 2, 0.0, -np.pi)
    assert all(x.is_Rational or isinstance(x, sp.Float) for x in T)
    assert T[:3, :3] == sp.Matrix([[-1, 0, 0], [0, 0, 1], [0, 1, 0]])
    arm = spatial.serial_arm([(0.0, np.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)], "RP")
    exact = spatial.serial_arm([(0, pi / 2, 0, 0), (0, 0, 0, 0)], "RP")
    assert arm.mass_matrix == exact.mass_matrix
    # a float that is not a quarter turn stays a float
    assert spatial.dh_transform(0, 0.3, 0, 0)[1, 1] == sp.Float(math.cos(0.3))


def test_velocity_propagation_equals_the_derivative_of_the_frames():
    """ω_i and v_i from propagation (in frame i) against Ṙ_0i R_0iᵀ and d/dt o_i."""
    a2, d1 = sp.symbols("a2 d1", positive=True)
    for convention in spatial.CONVENTIONS:
        arm = spatial.serial_arm([(0.2, pi / 2, d1, 0), (a2, 0.7, 0, 0.3),
                                  (0.1, -pi / 2, 0.4, 0)], "RPR", convention)
        values = point_values(arm, 7)
        for (w, v), T in zip(arm.link_velocities, arm.frames[1:]):
            R, o = T[:3, :3], T[:3, 3]
            W = R.diff(t) * R.T
            omega = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
            np.testing.assert_allclose(at(R * w, values), at(omega, values), atol=1e-12)
            np.testing.assert_allclose(at(R * v, values), at(o.diff(t), values), atol=1e-12)
        # and the readable version in spatial.propagate_velocities gives the same
        readable = spatial.propagate_velocities(arm.geometry, arm.joints, arm.velocities,
                                                convention)
        for (w, v), (w2, v2) in zip(arm.link_velocities, readable):
            np.testing.assert_allclose(at(w - w2, values), 0, atol=1e-13)
            np.testing.assert_allclose(at(v - v2, values), 0, atol=1e-13)


def test_kinetic_energy_in_the_base_equals_that_in_the_link_frame():
    m, q = sp.symbols("m q")
    I = spatial.inertia_matrix(*sp.symbols("Ixx Iyy Izz Ixy Ixz Iyz"))
    R = spatial.rot_z(q) * spatial.rot_x(sp.Symbol("b"))
    w_link = sp.Matrix(sp.symbols("w1:4"))
    v = sp.Matrix(sp.symbols("v1:4"))
    base = spatial.kinetic_energy(m, v, R * w_link, I, R)
    link = spatial.kinetic_energy(m, v, w_link, I)
    assert vanishes(base - link)


def test_geometric_jacobian_gives_the_tool_velocity_and_the_last_links_rotation():
    a2, d1 = sp.symbols("a2 d1", positive=True)
    for convention in spatial.CONVENTIONS:
        arm = spatial.serial_arm([(0, pi / 2, d1, 0), (a2, 0, 0, 0), (0.3, -pi / 2, 0, 0.2)],
                                 "RRP", convention)
        values = point_values(arm, 3)
        qd = sp.Matrix(arm.velocities)
        J = arm.jacobian
        R = arm.frames[-1][:3, :3]
        W = R.diff(t) * R.T
        np.testing.assert_allclose(at(J[:3, :] * qd, values), at(arm.tool_point.diff(t), values),
                                   atol=1e-12)
        np.testing.assert_allclose(at(J[3:, :] * qd, values),
                                   at(sp.Matrix([W[2, 1], W[0, 2], W[1, 0]]), values),
                                   atol=1e-12)


# -- against sympy.physics.mechanics ---------------------------------------------------------

def test_rp_polar_arm_matches_kanes_method():
    rows = [(0, pi / 2, 0, 0), (0, 0, 0, 0)]
    arm = rd.models.serial_arm(rows, "RP")
    compare_with_kane(arm, rows, (0, 0, -1))
    # standing in a vertical plane, gravity along -y
    arm = rd.models.serial_arm(rows, "RP", gravity=(0, -1, 0))
    compare_with_kane(arm, rows, (0, -1, 0))


def test_spatial_three_joint_arm_with_full_inertia_matches_kanes_method():
    d1, a2, th0 = sp.symbols("d1 a2 theta0", real=True)
    rows = [(0.25, pi / 2, d1, 0), (a2, 0.7, 0.1, th0), (0.3, -pi / 2, 0.15, 0.4)]
    arm = rd.models.serial_arm(rows, "RPR", gravity=(0.3, -0.4, -1))
    compare_with_kane(arm, rows, (0.3, -0.4, -1))


def test_modified_dh_arm_matches_kanes_method():
    rows = [(0, 0, 0.3, 0), (0.1, -pi / 2, 0, 0), (0.4, pi / 2, 0.2, 0)]
    arm = rd.models.serial_arm(rows, "RRP", convention="modified")
    assert arm.convention == "modified"
    compare_with_kane(arm, rows, (0, 0, -1), seeds=(4, 5))


# -- closed forms --------------------------------------------------------------------------

def test_rp_polar_arm_with_a_point_mass_slider():
    """Frame 1's y axis is the vertical joint axis z0, so link 1 turns about its y axis."""
    arm = rd.models.polar_arm()
    assert arm.frames[1][:3, 1] == sp.Matrix([0, 0, 1])
    point = {s: 0 for s in arm.parameters.values()
             if s.name in ("cx1", "cz1", "cx2", "cy2", "cz2") or s.name.endswith("2")
             and s.name.startswith("I")}
    q2 = arm.coordinates[1]
    m2, Iyy1 = arm.parameters["m2"], arm.parameters["Iyy1"]
    assert sp.expand(arm.mass_matrix.xreplace(point) - sp.diag(Iyy1 + m2 * q2 ** 2, m2)) == \
        sp.zeros(2, 2)
    # the slider's Coriolis and centrifugal terms: 2 m2 q2 q̇1 q̇2 and -m2 q2 q̇1²
    w1, w2 = arm.velocities
    h = (arm.coriolis_matrix * sp.Matrix(arm.velocities)).xreplace(point)
    assert sp.expand(h - sp.Matrix([2 * m2 * q2 * w1 * w2, -m2 * q2 * w1 ** 2])) == sp.zeros(2, 1)
    assert arm.gravity_vector == sp.zeros(2, 1)  # it turns about the vertical


def test_a_planar_dh_arm_is_the_planar_arm():
    n = 3
    planar = rd.models.planar_arm(n)
    P = planar.parameters
    rows = [(P[f"l{i}"], 0, 0, 0) for i in range(1, n + 1)]
    arm = rd.models.serial_arm(rows, "R" * n, gravity=(0, -1, 0))
    A = arm.parameters
    same = {A["g"]: P["g"]}
    for i in range(1, n + 1):
        # frame i sits at the end of link i, x along it: the centre of mass at r_i - l_i
        same.update({A[f"m{i}"]: P[f"m{i}"], A[f"cx{i}"]: P[f"r{i}"] - P[f"l{i}"],
                     A[f"Izz{i}"]: P[f"I{i}"]})
        same.update({A[f"{k}{i}"]: 0 for k in ("cy", "cz", "Ixx", "Iyy", "Ixy", "Ixz", "Iyz")})
    same.update(dict(zip(arm.coordinates, planar.coordinates)))
    rates = dict(zip(arm.velocities, planar.velocities))
    for mine, theirs in ((arm.mass_matrix, planar.mass_matrix),
                         (arm.coriolis_matrix, planar.coriolis_matrix),
                         (arm.gravity_vector, planar.gravity_vector)):
        assert vanishes(mine.xreplace(rates).xreplace(same) - theirs)


def test_the_jacobian_route_gives_the_same_mass_matrix():
    d1, a2 = sp.symbols("d1 a2", real=True)
    for convention in spatial.CONVENTIONS:
        tenth = sp.Rational(1, 10)  # exact lengths: the two routes must agree symbol for symbol
        arm = rd.models.serial_arm([(tenth, pi / 2, d1, 0), (a2, 0, 0, 0),
                                    (0, -pi / 2, 2 * tenth, 0)], "RRP", convention=convention)
        assert vanishes(spatial.mass_matrix_from_jacobians(arm) - arm.mass_matrix)


def test_mass_matrix_is_compact_and_exact():
    """Issue 15's size goal, in sympy.count_ops with every inertial parameter a symbol: the
    3R elbow arm's M well below KanesMethod's (810; 421 collected by parameter alone), and
    the Puma 560's table within a quarter of KanesMethod's (44,646, benchmarks/spatial.py)."""
    elbow = rd.models.elbow_arm()
    assert sp.count_ops(elbow.mass_matrix) <= 350
    assert vanishes(spatial.mass_matrix_from_jacobians(elbow) - elbow.mass_matrix)
    assert elbow.mass_matrix[2, 2] == sp.sympify("Izz3 + a3**2*m3 + 2*a3*cx3*m3 + m3*(cx3**2 + "
                                                 "cy3**2)", locals=elbow.parameters)
    puma = rd.models.serial_arm(rd.models.PUMA560_DH, "RRRRRR")
    M = puma.mass_matrix
    assert sp.count_ops(M) <= 44646 // 4
    # the same numbers as recursive Newton–Euler's (the numeric model) at random points
    for seed in (1, 2):
        values = point_values(puma, seed)
        num = puma.numeric({k: values[s] for k, s in puma.parameters.items()})
        q = [values[x] for x in puma.coordinates]
        np.testing.assert_allclose(at(M, values), num.mass_matrix(q), rtol=1e-12, atol=1e-12)


# -- structure ---------------------------------------------------------------------------------

def _small_arms():
    d1, a2, a3 = sp.symbols("d1 a2 a3", positive=True)
    return [rd.models.polar_arm(gravity=(0, -1, 0)), rd.models.elbow_arm(), rd.models.scara(),
            rd.models.serial_arm([(0.1, pi / 2, d1, 0), (a2, 0.7, 0.1, 0.2), (a3, -pi / 2, 0, 0)],
                                 "RPR", convention="modified", gravity=(1, 0, -2))]


@pytest.mark.parametrize("k", range(4))
def test_mass_matrix_is_symmetric_positive_definite_and_mdot_minus_2c_skew(k):
    arm = _small_arms()[k]
    M, C = arm.mass_matrix, arm.coriolis_matrix
    assert M == M.T
    N = M.diff(t) - 2 * C
    for seed in range(3):
        values = point_values(arm, seed)
        assert np.all(np.linalg.eigvalsh(at(M, values)) > 0)
        Nv = at(N, values)
        np.testing.assert_allclose(Nv, -Nv.T, atol=1e-12)


def test_ready_arms_have_positive_definite_mass_matrices():
    rng = np.random.default_rng(3)
    for make in (rd.models.puma560, rd.models.stanford_arm, rd.models.panda):
        num = make().numeric()
        q = rng.uniform(-2, 2, (20, num.n))
        if make is rd.models.stanford_arm:
            q[:, 2] = rng.uniform(0.3, 1.2, 20)
        M = num.mass_matrix(q)
        np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > 0


def test_energy_is_conserved_in_a_free_swing():
    arm = rd.models.puma560()
    traj = rd.simulate(arm, [0.1, 0.4, -0.3, 0.5, 0.8, 0.2], [0.5, -0.3, 0.4, 1.0, -0.8, 2.0],
                       (0, 1.0), t_eval=np.linspace(0, 1.0, 21))
    drift = np.abs(traj.energy - traj.energy[0]).max()
    assert drift < 1e-8 * (1 + abs(traj.energy[0]))
    # a prismatic joint too: the polar arm in a vertical plane, the slider thrown out
    polar = rd.models.polar_arm(gravity=(0, -1, 0))
    p = dict.fromkeys(polar.parameters, 0.0) | {"m1": 2.0, "Iyy1": 0.3, "Ixx1": 0.3,
                                                 "Izz1": 0.3, "cx1": 0.1, "m2": 1.0,
                                                 "Ixx2": 0.02, "Iyy2": 0.02, "Izz2": 0.01,
                                                 "g": 9.81}
    traj = rd.simulate(polar, [0.3, 0.5], [2.0, 0.5], (0, 1.0), params=p)
    assert np.abs(traj.energy - traj.energy[0]).max() < 1e-8 * (1 + abs(traj.energy[0]))


# -- Newton–Euler against Lagrange–Euler -------------------------------------------------------

@pytest.mark.parametrize("k", range(4))
def test_newton_euler_equals_lagrange_euler_symbolically(k):
    arm = _small_arms()[k]
    tau = spatial.rnea_symbolic(arm)
    lagrange = arm.equations_of_motion
    for seed in (10, 11):
        values = point_values(arm, seed)
        np.testing.assert_allclose(at(tau, values), at(lagrange, values), rtol=1e-12, atol=1e-12)


def _lambdified(arm, params):
    """M, C, G of the closed forms as numpy functions of (q, q̇), the parameters bound."""
    n = arm.n
    q = sp.symbols(f"x0:{n}")
    v = sp.symbols(f"y0:{n}")
    plain = dict(zip(arm.velocities, v))
    coords = dict(zip(arm.coordinates, q))
    bound = {arm.parameters[k]: val for k, val in params.items()}

    def f(expr):
        return sp.lambdify([*q, *v], expr.xreplace(plain).xreplace(coords).xreplace(bound),
                           "numpy")
    return f(arm.mass_matrix), f(arm.coriolis_matrix), f(arm.gravity_vector), f(
        sp.Matrix([arm.energy]))


@pytest.mark.parametrize("k", range(4))
def test_numeric_layer_equals_the_closed_forms(k):
    arm = _small_arms()[k]
    rng = np.random.default_rng(k)
    params = {name: float(rng.uniform(0.3, 1.5)) for name in arm.parameters}
    num = arm.numeric(params)
    Mf, Cf, Gf, Ef = _lambdified(arm, params)
    q, qd, qdd = rng.uniform(-1.2, 1.2, (3, 6, arm.n))
    tau = num.inverse_dynamics(q, qd, qdd)
    for s in range(6):
        M = np.array(Mf(*q[s], *qd[s]), float)
        C = np.array(Cf(*q[s], *qd[s]), float)
        G = np.array(Gf(*q[s], *qd[s]), float).ravel()
        np.testing.assert_allclose(num.mass_matrix(q[s]), M, atol=1e-12)
        np.testing.assert_allclose(num.coriolis_matrix(q[s], qd[s]), C, atol=1e-12)
        np.testing.assert_allclose(num.gravity_vector(q[s]), G, atol=1e-12)
        np.testing.assert_allclose(tau[s], M @ qdd[s] + C @ qd[s] + G, atol=1e-12)
        np.testing.assert_allclose(num.inverse_dynamics(q[s], qd[s], qdd[s]), tau[s],
                                   atol=1e-13)
        assert abs(num.energy(q[s], qd[s]) - float(np.ravel(Ef(*q[s], *qd[s]))[0])) < 1e-12
    np.testing.assert_allclose(num.forward_dynamics(q, qd, tau), qdd, atol=1e-10)
    np.testing.assert_allclose(num.bias(q, qd), tau - np.einsum("sij,sj->si",
                                                                num.mass_matrix(q), qdd),
                               atol=1e-12)
    np.testing.assert_allclose(num.coriolis_matrix(q, qd)[2],
                               num.coriolis_matrix(q[2], qd[2]), atol=1e-13)


def test_numeric_right_hand_side_and_single_state_paths_agree():
    num = rd.models.panda().numeric()
    rng = np.random.default_rng(8)
    q, qd, tau = rng.uniform(-1, 1, (3, num.n))
    f = num.ode_rhs()
    y = np.concatenate([q, qd])
    np.testing.assert_allclose(f(0.0, y, tau)[num.n:], num.forward_dynamics(q, qd, tau),
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(num._eval_scalar("G", *q, 0.0), num.gravity_vector(q), atol=1e-13)
    M = np.array(num._eval_scalar("M", *q)).reshape(num.n, num.n)
    np.testing.assert_allclose(M, num.mass_matrix(q), atol=1e-13)


# -- the numeric layer's one-state and batch paths ---------------------------------------------
#
# One state given plainly (lists, tuples or 1-D arrays of floats) runs generated plain-Python
# code that checks the state as it reads it; a batch runs generated numpy code in blocks. Both
# must give the numbers of the general path and of Newton–Euler, and bad input the general
# path's errors.

def _numeric_arms():
    """Ready arms (numbers in them) and arms with symbols, both conventions, prismatic joints."""
    d1, a2 = sp.symbols("d1 a2", positive=True)
    rows = [(0.1, pi / 2, d1, 0.3), (a2, -pi / 3, 0.2, 0), (0.05, 0.4, 0.1, -0.2), (0.2, 0, 0.1, 0)]
    arms = [rd.models.puma560(), rd.models.panda(), rd.models.stanford_arm()]
    for convention in ("standard", "modified"):
        arm = rd.models.serial_arm(rows, "RPRP", convention=convention, gravity=(0.3, -0.5, -0.8))
        rng = np.random.default_rng(5)
        params = {k: float(rng.uniform(0.2, 1.0)) for k in arm.parameters}
        for i in range(1, 5):  # full inertia matrices, positive definite
            params |= {f"Ixy{i}": 0.02, f"Ixz{i}": -0.01, f"Iyz{i}": 0.015}
        arms.append((arm, params))
    return [(a, None) if not isinstance(a, tuple) else a for a in arms]


def _no_general_path(num, monkeypatch):
    """Make the general path fail loudly: what still answers took the one-state code."""
    def refuse(**arrays):
        raise AssertionError("the general path was taken")
    monkeypatch.setattr(num, "_states", refuse)


@pytest.mark.parametrize("k", range(5))
def test_one_state_code_equals_the_general_path_and_newton_euler(k, monkeypatch):
    arm, params = _numeric_arms()[k]
    num, n = arm.numeric(params), arm.n
    rng = np.random.default_rng(k)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (3, 4, n))
    # the general path: a batch
    tau, M, h = num.inverse_dynamics(q, qd, qdd), num.mass_matrix(q), num.bias(q, qd)
    G, E = num.gravity_vector(q), num.energy(q, qd)
    qdd_of = num.forward_dynamics(q, qd, tau)
    # M by composite bodies, column j also the torque of q̈ = e_j at rest, less G
    for j in range(n):
        unit = np.zeros((4, n))
        unit[:, j] = 1.0
        np.testing.assert_allclose(M[:, :, j], num.inverse_dynamics(q, 0 * q, unit) - G,
                                   atol=1e-12)
    np.testing.assert_allclose(tau, np.einsum("sij,sj->si", M, qdd) + h, atol=1e-11)
    np.testing.assert_allclose(qdd_of, qdd, atol=1e-9)
    # Newton–Euler on floats, the recursion itself (not the generated code)
    chain = spatial._NumericChain(arm, num.params)
    np.testing.assert_allclose(
        chain.torques(q[0].tolist(), qd[0].tolist(), qdd[0].tolist(), math.cos, math.sin),
        tau[0], atol=1e-12)
    _no_general_path(num, monkeypatch)
    for s in range(4):
        for kind in (list, tuple, np.array):
            x, v, a = kind(q[s].tolist()), kind(qd[s].tolist()), kind(qdd[s].tolist())
            np.testing.assert_allclose(num.inverse_dynamics(x, v, a), tau[s], atol=1e-12)
            np.testing.assert_allclose(num.mass_matrix(x), M[s], atol=1e-13)
            np.testing.assert_allclose(num.bias(x, v), h[s], atol=1e-12)
            np.testing.assert_allclose(num.gravity_vector(x), G[s], atol=1e-12)
            assert abs(num.energy(x, v) - E[s]) < 1e-11
            np.testing.assert_allclose(num.forward_dynamics(x, v, tau[s].tolist()), qdd[s],
                                       atol=1e-9)
            np.testing.assert_allclose(num.forward_dynamics(x, v),
                                       np.linalg.solve(M[s], -h[s]), atol=1e-9)
        assert num.mass_matrix(q[s].tolist()).shape == (n, n)
        assert isinstance(num.energy(q[s].tolist(), qd[s].tolist()), float)
    # ints are one state given plainly too; t may be an int
    zeros = [0] * n
    np.testing.assert_allclose(num.inverse_dynamics(zeros, zeros, zeros, t=1),
                               num.gravity_vector([0.0] * n), atol=1e-13)


@pytest.mark.parametrize("method, count", [("forward_dynamics", 3), ("inverse_dynamics", 3),
                                           ("mass_matrix", 1), ("bias", 2),
                                           ("gravity_vector", 1), ("energy", 2)])
def test_one_state_bad_input_gets_the_general_paths_error(method, count):
    num = rd.models.puma560().numeric()
    call = getattr(num, method)
    good = [0.1] * 6
    bad = [([0.1] * 5, ValueError, "q has 5 entries but the Puma 560 has 6 coordinates"),
           ([0.1] * 7, ValueError, "q has 7 entries"),
           ([0.1] * 5 + [math.nan], ValueError, r"q contains a NaN or infinite value: q\[5\]"),
           ([math.inf] + [0.1] * 5, ValueError, r"q contains a NaN or infinite value: q\[0\]"),
           ([True] * 6, TypeError, "q must be a list of 6 real numbers"),
           (["0.1"] * 6, TypeError, "q must be a list of 6 real numbers"),
           ([0.1] * 5 + [1j], TypeError, "q must be a list of 6 real numbers"),
           (None, TypeError, "q must be a list of 6 real numbers"),
           ("abcdef", TypeError, "q must be a list of 6 real numbers")]
    for value, error, message in bad:
        with pytest.raises(error, match=message):
            call(value, *[good] * (count - 1))
    if count > 1:  # the last argument read, checked as well
        name = {"forward_dynamics": "tau", "inverse_dynamics": "qdd"}.get(method, "qd")
        with pytest.raises(ValueError, match=rf"{name} contains a NaN"):
            call(*[good] * (count - 1), [0.1] * 5 + [math.nan])
        with pytest.raises(TypeError, match=f"{name} must be a list of 6 real numbers"):
            call(*[good] * (count - 1), [False] * 6)
    if method != "energy":  # energy takes t as it comes (a serial arm does not depend on it)
        with pytest.raises(TypeError, match="t must be a number"):
            call(*[good] * count, t="now")
    # numbers given another way answer the same: ints, numpy floats, a float32 array
    floats = call(*[[0.0, 1.0, 0.0, 1.0, 0.0, 1.0]] * count)
    for other in ([0, 1, 0, 1, 0, 1], [np.float64(x) for x in (0, 1, 0, 1, 0, 1)],
                  np.array([0, 1, 0, 1, 0, 1], dtype=np.float32)):
        np.testing.assert_allclose(call(*[other] * count), floats, rtol=1e-12, atol=1e-12)


def test_a_singular_mass_matrix_is_refused_on_every_path():
    arm = rd.models.polar_arm()
    num = arm.numeric(dict.fromkeys(arm.parameters, 0.0) | {"g": 9.81})
    for q in ([0.1, 0.2], np.array([0.1, 0.2]), np.array([[0.1, 0.2], [0.3, 0.4]])):
        with pytest.raises(ValueError, match="mass matrix M.q. of the RP polar arm is singular"):
            num.forward_dynamics(q, np.zeros_like(np.asarray(q)))
    with pytest.raises(np.linalg.LinAlgError):  # the integrator's right-hand side: numpy's
        num.ode_rhs()(0.0, np.array([0.1, 0.2, 0.0, 0.0]))


def test_batches_in_blocks_equal_one_state_at_a_time(monkeypatch):
    """Blocks of a batch (a shorter last one), the tangent of the half angle for the sines
    and cosines (at and near multiples of π/2 too), and the complex steps of C."""
    num = rd.models.panda().numeric()
    n = num.n
    rng = np.random.default_rng(4)
    q, qd, qdd = rng.uniform(-3, 3, (3, 23, n))
    q[:8, 0] = [math.pi, -math.pi, math.pi / 2, -math.pi / 2, 0.0, 1e-9, 3 * math.pi, 1e5]
    C_stacked = num.coriolis_matrix(q, qd)  # the n complex steps as one batch
    monkeypatch.setattr(spatial, "_BLOCK", 5)
    tau, M, E = num.inverse_dynamics(q, qd, qdd), num.mass_matrix(q), num.energy(q, qd)
    qdd_of = num.forward_dynamics(q, qd, tau)
    C = num.coriolis_matrix(q, qd)  # a step at a time, each batch in blocks
    np.testing.assert_allclose(C, C_stacked, atol=1e-13)
    for s in range(23):
        x, v, a = q[s].tolist(), qd[s].tolist(), qdd[s].tolist()
        np.testing.assert_allclose(tau[s], num.inverse_dynamics(x, v, a), atol=1e-12)
        np.testing.assert_allclose(M[s], num.mass_matrix(x), atol=1e-13)
        assert abs(E[s] - num.energy(x, v)) < 1e-11
        np.testing.assert_allclose(qdd_of[s], qdd[s], atol=1e-8)
        np.testing.assert_allclose(C[s], num.coriolis_matrix(x, v), atol=1e-13)
    # C q̇ + G is h; Ṁ = C + Cᵀ (Ṁ by a finite difference along q̇)
    np.testing.assert_allclose(np.einsum("sij,sj->si", C, qd) + num.gravity_vector(q),
                               num.bias(q, qd), atol=1e-11)
    step = 1e-6
    Mdot = (num.mass_matrix(q + step * qd) - num.mass_matrix(q - step * qd)) / (2 * step)
    np.testing.assert_allclose(Mdot, C + np.swapaxes(C, 1, 2), atol=1e-7)


def test_the_right_hand_side_falls_back_where_its_code_cannot_answer():
    num = rd.models.puma560().numeric()
    y = np.full(12, 0.3)
    ones = num.ode_rhs(lambda time, q, qd: np.ones(6))(0.0, y)
    # a number broadcasts to every joint, as numpy does; a list is read as it is
    np.testing.assert_allclose(num.ode_rhs(lambda time, q, qd: 1.0)(0.0, y), ones, atol=1e-14)
    np.testing.assert_allclose(num.ode_rhs(lambda time, q, qd: [1.0] * 6)(0.0, y), ones,
                               atol=1e-14)
    np.testing.assert_allclose(ones[6:], num.forward_dynamics(y[:6], y[6:], np.ones(6)),
                               atol=1e-12)
    with pytest.raises(ValueError, match="could not be broadcast"):
        num.ode_rhs(lambda time, q, qd: np.ones(5))(0.0, y)


# -- parameters and bad input ------------------------------------------------------------------

def test_every_parameter_name_is_accepted_even_where_it_drops_out():
    arm = rd.models.polar_arm()  # gravity along the joint axis: G is zero, g drops out
    names = list(arm.parameters)
    assert names == spatial.link_parameter_names(2)
    num = arm.numeric(dict.fromkeys(names, 1.0))
    assert num.gravity_vector([0.3, 0.5]).tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="unknown name 'mass1'"):
        arm.numeric(dict.fromkeys(names, 1.0) | {"mass1": 2.0})
    d1 = sp.Symbol("d1", positive=True)
    arm = rd.models.serial_arm([(0, 0, d1, 0)], "R")
    assert list(arm.parameters)[0] == "d1" and len(arm.parameters) == 12
    # a ready arm takes its published values, and g
    puma = rd.models.puma560()
    assert list(puma.parameters) == ["g"]
    with pytest.raises(ValueError, match="unknown name 'm6'"):
        puma.numeric({"m6": 1.0})
    np.testing.assert_allclose(puma.numeric({"g": 0.0}).gravity_vector(np.zeros(6)), 0.0)


BAD = [
    (dict(dh=[(0, 0, 0, 0)], joints="X"), "letter 'X' at position 1"),
    (dict(dh=[(0, 0, 0, 0), (0, 0, 0, 0)], joints="Rr"), "letter 'r' at position 2"),
    (dict(dh=[(0, 0, 0, 0)], joints=""), "joints is empty"),
    (dict(dh=[(0, 0, 0, 0)], joints=["R"]), "joints must be a string"),
    (dict(dh=[(0, 0, 0, 0)], joints="RP"), "dh has 1 row but joints 'RP' has 2 letters"),
    (dict(dh=[(0, 0, 0, 0), (1, 0, 0, 0)], joints="R"), "dh has 2 rows but joints 'R' has 1"),
    (dict(dh=[(0, 0, 0)], joints="R"), "dh row 1 must have four entries"),
    (dict(dh=[(0, 0, 0, 0), (1, 0, 0, 0, 5)], joints="RR"), "dh row 2 must have four entries"),
    (dict(dh=[(0, 0, "a", 0)], joints="R"), "dh row 1 d must be a number"),
    (dict(dh=[(0, 0, float("nan"), 0)], joints="R"), "dh row 1 d must be finite"),
    (dict(dh=[(0, 0, rd.dynamicsymbols("x"), 0)], joints="R"), "depends on time"),
    (dict(dh=[(0, 0, 0, 0)], joints="R", convention="craig"), "convention must be 'standard'"),
    (dict(dh=[(0, 0, 0, 0)], joints="R", gravity=(0, 0, 0)), "gravity must not be zero"),
    (dict(dh=[(0, 0, 0, 0)], joints="R", gravity=(0, -1)), "gravity must be a 3-vector"),
    (dict(dh=[(0, 0, 0, 0)], joints="R", gravity="down"), "gravity must be a 3-vector"),
    (dict(dh=[(0, 0, 0, 0)], joints="R", gravity=(0, sp.Symbol("y"), 1)),
     "gravity must be a 3-vector of real numbers"),
    (dict(dh=[(sp.Symbol("m1"), 0, 0, 0)], joints="R"), "the dh table uses the symbol 'm1'"),
    (dict(dh=[(sp.Symbol("a"), 0, 0, 0), (sp.Symbol("a", positive=True), 0, 0, 0)],
          joints="RR"), "two different symbols named 'a'"),
    (dict(dh=5, joints="R"), "dh must be a list of rows"),
]


@pytest.mark.parametrize("kwargs, message", BAD, ids=[m for _, m in BAD])
def test_bad_input_is_a_value_error_that_says_what_is_wrong(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        rd.models.serial_arm(**kwargs)


def test_bad_parameters_and_states_are_refused_by_the_numeric_model():
    arm = rd.models.polar_arm()
    params = dict.fromkeys(arm.parameters, 1.0)
    with pytest.raises(ValueError, match="params is missing 'g'"):
        arm.numeric({k: v for k, v in params.items() if k != "g"})
    with pytest.raises(ValueError, match="must not be negative"):
        arm.numeric(params | {"m2": -1.0})
    num = arm.numeric(params)
    with pytest.raises(ValueError, match="has 3 entries but the RP polar arm has 2"):
        num.mass_matrix([0.0, 0.1, 0.2])
    with pytest.raises(TypeError, match="SerialArm"):
        spatial.rnea_symbolic(rd.models.pendulum())


# -- the ready arms against the Robotics Toolbox for Python ------------------------------------
#
# The numbers below were computed with roboticstoolbox-python 1.5.0 in a separate virtual
# environment (never a course dependency), by this script:
#
#     import numpy as np, roboticstoolbox as rtb
#     rng = np.random.default_rng(2024)
#     for name, robot in [("puma560", rtb.models.DH.Puma560()),
#                         ("stanford_arm", rtb.models.DH.Stanford()),
#                         ("panda", rtb.models.DH.Panda())]:
#         robot = robot.nofriction(coulomb=True, viscous=True)   # rigid body only:
#         for link in robot.links:                               # no friction and
#             link.Jm = 0.0                                      # no motor inertia
#         robot.gravity = [0, 0, -9.81]
#         for _ in range(3):
#             q = rng.uniform(-1.5, 1.5, robot.n)
#             if name == "stanford_arm":
#                 q[2] = rng.uniform(0.3, 1.2)                   # the prismatic joint
#             qd, qdd = rng.uniform(-1, 1, robot.n), rng.uniform(-1, 1, robot.n)
#             print(q, qd, qdd, robot.inertia(q), robot.gravload(q), robot.rne(q, qd, qdd))

RTB = {
    'puma560': [
        {
            'q': [0.5274940139438455, -0.857030396285227, -0.5716439073549249,
                0.8983982903244994, 1.4874062965964003, -1.0733045541598445],
            'qd': [-0.842548932476002, -0.6383523726062907, -0.28070621662129813,
                -0.6607615005859033, 0.1775186310794603, 0.23361502764755615],
            'qdd': [-0.7892286405032487, 0.1314621020516611, -0.9907407133432284,
                -0.06976160118235541, 0.9512443952570753, 0.5988568769029938],
            'M': [[3.0691406959063388, 0.49069570763489356, -0.01635574357330826,
                -0.000976488984306087, -0.0010606031142983156, 2.5049573308029475e-05],
                [0.4906957076348936, 2.541048256129359, 0.5760884982096077, -0.001507161438120415,
                -0.0006010954786962656, 3.1184468814896184e-05], [-0.016355743573308264,
                0.5760884982096077, 0.35924274228985653, -0.0009826402292553047,
                0.00040623510287348205, 3.1184468814896184e-05], [-0.0009764889843060868,
                -0.001507161438120414, -0.000982640229255305, 0.0018407574557308976,
                5.129197524853472e-20, 3.331736647257738e-06], [-0.0010606031142983156,
                -0.0006010954786962656, 0.0004062351028734821, 5.128530066891665e-20, 0.00064216,
                2.4492935982947065e-21], [2.5049573308029482e-05, 3.1184468814896184e-05,
                3.1184468814896184e-05, 3.331736647257738e-06, 2.4492935982947065e-21, 4e-05]],
            'G': [2.0722302002910444e-15, 33.842087395873044, 8.690892675361734,
                -0.021804138086127144, -0.0025369453909488762, 0.0],
            'tau': [-1.582585297097319, 32.35615047554193, 8.598473514769383,
                -0.02043044031660076, 0.0004951170644761903, -2.033444935157564e-05],
        },
        {
            'q': [0.29046710011235577, -0.5239510347518325, -0.880968265843409,
                -0.17182329872149404, -0.6658758007739543, 1.1248735203786717],
            'qd': [-0.5736853085320646, -0.45150999148943893, 0.6143639729357167,
                -0.46326934805004316, -0.4638742608647415, -0.8582364315396864],
            'qdd': [-0.06558237234931807, -0.47158912011906295, 0.7778840760629846,
                -0.4273633749147705, 0.547533863397075, -0.025510277895429256],
            'M': [[3.7438203131648478, 0.30601108692548734, -0.01889610804257215,
                0.0017942637018522796, 0.0006272770969861548, -1.8818110878989745e-05],
                [0.3060110869254873, 2.7195990552195717, 0.6663995614105288,
                -0.00024945836376287576, 0.0028644639712690906, 4.224879980952107e-06],
                [-0.018896108042572166, 0.6663995614105288, 0.3613140696014864,
                -0.0001481409576785409, 0.0016323444132997774, 4.224879980952107e-06],
                [0.0017942637018522503, -0.00024945836376287457, -0.00014814095767854053,
                0.001717146821060006, 2.1603837199206155e-20, 3.1455042501532265e-05],
                [0.0006272770969861543, 0.0028644639712690906, 0.0016323444132997776,
                2.477145795210399e-20, 0.00064216, 2.4492935982947065e-21],
                [-1.881811087898974e-05, 4.224879980952107e-06, 4.224879980952107e-06,
                3.1455042501532265e-05, 2.4492935982947065e-21, 4e-05]],
            'G': [-4.56784624055008e-15, 41.44184460070746, 8.689781410007226,
                -0.0029431570035142107, 0.024471514096349716, 0.0],
            'tau': [-0.06043497523074891, 40.43936575423453, 8.735383021866609,
                -0.003567753108413037, 0.024198197205706755, 4.568942157653425e-07],
        },
        {
            'q': [-0.09594285919617374, 1.3947906248414341, 1.1946820029346337,
                -1.2628970487073445, -0.7643871880252027, -0.9456387639701129],
            'qd': [0.8109498080818738, 0.10766408444034936, -0.2566820383469497,
                0.6677940618579081, -0.30245484314477356, 0.36330810396863034],
            'qdd': [-0.5432988604885252, -0.9522554217439287, 0.39223796696481217,
                -0.32629446846347654, -0.31601480455760167, -0.4483182639859076],
            'M': [[1.6264605024631866, -0.5678351888341333, 0.11685655025135265,
                -0.001839062482540484, -0.0007304693287686178, -2.0181881625579028e-05],
                [-0.5678351888341335, 1.3996722306568548, 0.006245741374862434,
                -0.00015357445085010404, 0.0005702242724448436, 2.6381887129884137e-05],
                [0.11685655025135265, 0.0062457413748623816, 0.36093325409287047,
                -0.0009164437231171367, 0.0005071064877098554, 2.6381887129884137e-05],
                [-0.001839062482540483, -0.0001535744508501049, -0.0009164437231171388,
                0.0017368336712022057, 8.288534337826333e-21, 2.8872264676893098e-05],
                [-0.0007304693287686179, 0.0005702242724448436, 0.0005071064877098557,
                2.596611950015771e-20, 0.00064216, 2.4492935982947065e-21],
                [-2.0181881625579028e-05, 2.6381887129884144e-05, 2.6381887129884144e-05,
                2.8872264676893098e-05, 2.4492935982947065e-21, 4e-05]],
            'G': [-1.7336426755768469e-15, 0.6975752331716057, -4.813825825301956,
                0.009773439112075101, -0.019889741256912966, 0.0],
            'tau': [-0.2833261160826615, -0.22378632080891747, -4.6774297341151705,
                0.009822060220726308, -0.020295557515794267, -2.0066255298438925e-05],
        },
    ],
    'stanford_arm': [
        {
            'q': [-0.7459687916474895, 0.21031658647429619, 0.8268485043070604,
                -0.22320662384787449, -0.8942105821747406, 0.015479012855587726],
            'qd': [-0.15939967820424106, -0.1931062678098121, 0.8878856333875023,
                -0.9035752427081445, -0.3478524189708998, 0.037862661138285514],
            'qdd': [0.19690831616806914, -0.9154097875520535, -0.5174864120709559,
                -0.8914873129989516, -0.9845384812906448, -0.35580442703805404],
            'M': [[12.025244078019059, 1.8534354649394642, -0.29292022300149306,
                1.1169278898637582, -0.34071700717286213, 0.0001728914357765427],
                [1.8534354649394642, 139.6776875215107, -0.4279764257258067, -1.037381895093544,
                -0.36744923193100465, 0.00022811171421922928], [-0.29292022300149306,
                -0.4279764257258067, 6.47, -1.7582062829127757e-17, 0.6194290211436927, 0.0],
                [1.1169278898637585, -1.037381895093544, 1.7582062829127757e-17,
                0.9645843142970266, -0.0006698011546656607, 0.0001878403597133026],
                [-0.34071700717286213, -0.3674492319310046, 0.6194290211436927,
                -0.0006698011546656582, 1.24501283, 1.8369701987210296e-20],
                [0.0001728914357765427, 0.00022811171421922928, 0.0, 0.0001878403597133026,
                1.8369701987210296e-20, 0.0003]],
            'G': [6.875068589025858e-16, 40.23794779063276, 62.07211488243176,
                1.10192243073331, 6.1682040749369325, 0.0],
            'tau': [1.7810499300878608, -78.85472376671727, 59.405239724431546,
                1.0621644514243502, 5.798622951489492, -0.0003614598816974622],
        },
        {
            'q': [-0.27900386846376213, 1.077523058549617, 0.43175497725861156,
                0.6487068152059177, -0.12913949715708872, 0.26722503826750854],
            'qd': [0.6039180051371291, -0.24139417961551835, -0.18036864265241714,
                0.13164222137007364, -0.47856789492562757, -0.12728309762156043],
            'qdd': [-0.7303622824651372, 0.4057823166464707, -0.7988779380281315,
                -0.44096450255947617, -0.5629587772389999, -0.73674671862618],
            'M': [[127.8137823433903, 1.4991666111775144, -0.9924362344643394,
                0.11066085844710262, -1.1553285289051904, 0.000161429156316671],
                [1.4991666111775137, 158.68913588081355, -0.175863522915662, -0.24381649254054644,
                0.9575722756477969, 3.0786315300523855e-05], [-0.9924362344643394,
                -0.17586352291566204, 6.47, -6.743740620177858e-19, 0.1023073729707381, 0.0],
                [0.1106608584471027, -0.2438164925405464, -6.264519841889444e-18,
                0.22695962970006658, -0.0010608323575405842, 0.0002975019231422391],
                [-1.1553285289051904, 0.9575722756477971, 0.10230737297073812,
                -0.0010608323575405836, 1.2450128299999998, 1.8369701987210296e-20],
                [0.000161429156316671, 3.0786315300523855e-05, 0.0, 0.0002975019231422391,
                1.8369701987210296e-20, 0.0003]],
            'G': [7.275351353636099e-15, 205.8458304976184, 30.054104708621217,
                2.2614067589618463, -3.6373416238018628, 0.0],
            'tau': [-107.03104279856352, 242.20285059847905, 32.96430895347567,
                2.037288034187098, -2.9538201570296962, -0.00040748843581481296],
        },
        {
            'q': [0.14727342420844236, -0.9091285307368762, 0.3791784616407189,
                -0.6603818689937389, 1.4040242910932497, 0.19533815786104913],
            'qd': [0.24046319283539708, -0.5819614775409714, -0.24450482542600782,
                -0.5849194785029745, -0.4317493357520199, 0.2264992294513637],
            'qdd': [0.010929671344543923, -0.960761976770959, 0.8334675015276773,
                -0.5063496340979781, -0.028429915456444466, -0.7434807124442804],
            'M': [[104.90460490743642, 1.9767779623108255, 0.050003354978971126,
                0.9748159263016662, 0.7313268386669199, -0.00011257716604920567],
                [1.976777962310825, 159.9779786280943, 0.24500363519460264, 0.46862651682236695,
                -0.7935543359991748, -0.0002336402219140289], [0.050003354978971,
                0.24500363519460244, 6.47, 1.448014773351524e-17, -0.7834078762145678, 0.0],
                [0.974815926301666, 0.4686265168223669, -4.223572334914416e-17,
                1.4192154207886858, -0.0001775768835734897, 4.9800012219882865e-05],
                [0.7313268386669202, -0.7935543359991745, -0.7834078762145676,
                -0.0001775768835735927, 1.2450128300000003, 1.8369701987210296e-20],
                [-0.00011257716604920564, -0.00023364022191402887, 0.0, 4.9800012219882865e-05,
                1.8369701987210296e-20, 0.0003]],
            'G': [-1.058774567334542e-15, -191.35175320580296, 38.99852717840109,
                6.2046801649636665, -5.3481721022758135, 0.0],
            'tau': [23.29993996923974, -347.9868596614135, 53.04791857043122,
                5.039472293635195, -4.68366894217001, -0.00019703928358514637],
        },
    ],
    'panda': [
        {
            'q': [-0.34942168659674455, 0.8469845855211617, -0.7825563205293237,
                1.0336510544035638, 0.34223790423304257, 0.4012593672172078, 1.2152237339489274],
            'qd': [0.01936032378828978, -0.7224877508264547, 0.2809582158784758,
                0.26885247984297367, 0.6001363149037109, -0.7469155512043659,
                -0.5639543198555741],
            'qdd': [0.8651410190634308, 0.12561411873658956, -0.5920882963557532,
                -0.15237146767349552, -0.2171923628472503, -0.7393218906878714,
                0.1844949616945124],
            'M': [[0.8188484186206745, -0.35809568946334397, 0.022009270974158508,
                0.39846817335743184, 0.0630073490159787, 0.04451602936863364,
                -0.004554343260136425], [-0.35809568946334397, 1.6083495577805123,
                -0.3740627275068979, -0.462538739807131, 0.02689688753343817,
                -0.05659807879796253, -0.004862939750646782], [0.022009270974158477,
                -0.37406272750689806, 0.3447686086161787, 0.021491912627138732,
                -0.024198862213760417, 0.010610061846403073, 0.0006772325118145041],
                [0.3984681733574319, -0.462538739807131, 0.02149191262713876, 0.6432302644532076,
                0.04486121647680048, 0.017433543775014406, -0.0008181710140841626],
                [0.06300734901597871, 0.026896887533438177, -0.024198862213760435,
                0.04486121647680049, 0.03609406013410111, 0.0018783547639178158,
                -0.005001967940459017], [0.04451602936863366, -0.056598078797962546,
                0.010610061846403082, 0.017433543775014416, 0.0018783547639178156,
                0.03324911714585427, -0.0017587630870577035], [-0.004554343260136426,
                -0.004862939750646781, 0.0006772325118145032, -0.000818171014084163,
                -0.005001967940459017, -0.0017587630870577035, 0.004909651967360946]],
            'G': [-9.781171806660719e-16, -23.226392973163037, 5.808689123346117,
                -7.76599002530609, -1.054098389227492, 1.4318089004773484, 0.008472752286712636],
            'tau': [0.5515118936888057, -22.70967666008027, 5.377830225835943,
                -7.196797002190731, -0.9507506259865384, 1.3671960162191084,
                0.004706472769742285],
        },
        {
            'q': [-1.3441991261007036, -1.3206842381188357, -0.7235140115355491,
                -0.3900763744597264, 0.1897091679770555, 1.2195698429729016, -0.8078710379384559],
            'qd': [-0.7014317275817539, -0.731761400443482, -0.8531099149067858,
                -0.6900792668885611, -0.5597591274760836, 0.8963051654700627, 0.7472298315387793],
            'qdd': [-0.7183230794197346, 0.5603759683002227, -0.9869314167387246,
                0.3278947057791268, -0.3747258608834694, -0.2843733894273994,
                -0.5488642845456191],
            'M': [[2.4966465989649453, 0.1696336318274561, -0.4574443989640067,
                -0.8617292979206874, -0.0764893864668631, -0.05497579576642723,
                0.004147969479549677], [0.1696336318274571, 2.9782114017323824,
                0.3667233744471477, -1.0348046762953207, -0.00770814754159058,
                -0.09778113443910179, -0.0006711307524882878], [-0.4574443989640066,
                0.36672337444714775, 0.21934208929873752, 0.03161743300785929,
                0.04837391297889933, -0.007132739707097479, -0.005057940989878844],
                [-0.8617292979206876, -1.0348046762953207, 0.03161743300785928,
                0.7519710458032324, 0.03560839123640381, 0.07238943956892697,
                -0.0018313813153609665], [-0.07648938646686311, -0.007708147541590569,
                0.04837391297889933, 0.03560839123640381, 0.032233808995107235,
                -0.0008289646084909801, -0.003239925116864363], [-0.054975795766427214,
                -0.09778113443910177, -0.007132739707097477, 0.07238943956892696,
                -0.0008289646084909802, 0.03259202763254862, 0.0008299624880424236],
                [0.004147969479549678, -0.0006711307524882889, -0.005057940989878843,
                -0.001831381315360966, -0.0032399251168643635, 0.0008299624880424237,
                0.004909651967360946]],
            'G': [2.5457121296738578e-15, 45.20089770415289, 5.5490327793995355,
                -12.482118589425399, 0.04049047762879482, -0.29859466784705124,
                0.03830200575529171],
            'tau': [-1.8506367205203162, 44.58861029902454, 5.756126094512218,
                -11.553977299761145, 0.06409029370685981, -0.29537475975913313,
                0.02945725217454597],
        },
        {
            'q': [0.1863091936415815, 1.291176628808171, 0.9876440957581605,
                0.9458579863261662, 0.033653725172003046, 1.4218850606637585, 1.0179619724723237],
            'qd': [0.25355629616473996, 0.77828777732811, -0.8249536614048443,
                -0.5646231328014124, 0.81497381603333, -0.6396184089739554, -0.8333871524654233],
            'qdd': [-0.2200376409822027, 0.43483052984032855, 0.1905907192702443,
                0.0646548325383447, 0.4853767897034724, 0.6669135108151292, -0.9579631217350264],
            'M': [[1.5855666428452753, 0.26279104711269613, -0.22255701742144637,
                -0.6855246406779727, 0.0057899993573394615, -0.10768860070669699,
                -0.00017017381220631558], [0.26279104711269613, 1.7855756958075337,
                0.44110684686844215, -0.4959205502482407, -0.07319615646657832,
                -0.07251725835774568, 0.007591522803031614], [-0.22255701742144637,
                0.44110684686844226, 0.3992340207949108, 0.012064065105460929,
                -0.013279061415090838, 0.0016015796435359638, 0.005467353847441535],
                [-0.6855246406779724, -0.49592055024824055, 0.012064065105460918,
                0.7753995271287275, 0.024362249217651916, 0.08653716654839412,
                -0.0012937454823564315], [0.005789999357339455, -0.0731961564665783,
                -0.013279061415090833, 0.024362249217651923, 0.029138726940566795,
                0.0009803303308568057, -0.0012231774207588082], [-0.107688600706697,
                -0.0725172583577457, 0.0016015796435359649, 0.08653716654839413,
                0.0009803303308568063, 0.032973120445692755, -0.001711293186838948],
                [-0.00017017381220631544, 0.007591522803031615, 0.0054673538474415365,
                -0.0012937454823564315, -0.001223177420758808, -0.001711293186838948,
                0.004909651967360946]],
            'G': [3.207322556403268e-15, -34.650773811269126, -8.033604842276732,
                -0.8123124521505259, 0.6590814890014651, 0.6340789760977721,
                -0.08097138503751108],
            'tau': [0.337168509512248, -32.61001348549051, -7.2882308289630355,
                -0.7728930967613036, 0.5928473497405894, 0.538407005508653, -0.07319030877453232],
        },
    ],
}


@pytest.mark.parametrize("name", sorted(RTB))
def test_ready_arms_match_the_robotics_toolbox(name):
    num = getattr(rd.models, name)().numeric()
    for state in RTB[name]:
        q, qd, qdd = state["q"], state["qd"], state["qdd"]
        for mine, theirs in ((num.mass_matrix(q), state["M"]),
                             (num.gravity_vector(q), state["G"]),
                             (num.inverse_dynamics(q, qd, qdd), state["tau"])):
            theirs = np.array(theirs)
            scale = np.abs(theirs).max()
            np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-9 * scale)


def test_ready_arms_closed_forms_agree_with_their_numeric_models():
    """The Puma's symbolic M and G (published numbers in them) against the recursions."""
    arm = rd.models.puma560()
    num = arm.numeric()
    Mf, Cf, Gf, _ = _lambdified(arm, {"g": 9.81})
    state = RTB["puma560"][0]
    q, qd = state["q"], state["qd"]
    np.testing.assert_allclose(np.array(Mf(*q, *qd), float), state["M"], atol=1e-12)
    np.testing.assert_allclose(np.array(Gf(*q, *qd), float).ravel(), state["G"], atol=1e-12)
    np.testing.assert_allclose(np.array(Cf(*q, *qd), float), num.coriolis_matrix(q, qd),
                               atol=1e-12)


def test_ready_arms_are_fresh_objects_with_their_sources_named():
    a, b = rd.models.puma560(), rd.models.puma560()
    assert a is not b and a.mass_matrix == b.mass_matrix
    for name in ("puma560", "stanford_arm", "panda", "scara", "polar_arm", "elbow_arm"):
        doc = getattr(rd.models, name).__doc__
        assert "Source" in doc or "Spong" in doc, name
    assert rd.models.stanford_arm().joints == "RRPRRR"
    assert rd.models.scara().joints == "RRPR"
    assert rd.models.panda().convention == "modified"


def test_docstring_examples_of_the_spatial_module():
    result = doctest.testmod(spatial, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 10 and result.failed == 0


# -- pictures ----------------------------------------------------------------------------------

def test_the_3d_drawing_shows_links_joints_and_frames():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arm = rd.models.puma560()
    q = [0.1, 0.5, -0.9, 0.2, 0.6, 0.0]
    ax = rd.plotting.plot_arm_3d(arm, q)
    assert ax.name == "3d"
    artists = ax._robodyn_arm
    assert len(artists["joints"]) == 6 and len(artists["frames"]) == 3 * 7
    frames = arm.numeric().frames(q)
    x, y, z = artists["links"].get_data_3d()
    np.testing.assert_allclose(np.c_[x, y, z], frames[:, :3, 3])
    with pytest.raises(TypeError, match="3-D Axes"):
        spatial.draw_arm(arm, q, ax=plt.figure().add_subplot())
    with pytest.raises(TypeError, match="SerialArm"):
        spatial.draw_arm(rd.models.pendulum(), [0.0])
    plt.close("all")


def test_the_animation_follows_a_simulated_motion():
    import matplotlib

    matplotlib.use("Agg")
    polar = rd.models.polar_arm(gravity=(0, -1, 0))
    p = dict.fromkeys(polar.parameters, 0.1) | {"m2": 1.0, "g": 9.81}
    traj = rd.simulate(polar, [0.3, 0.5], [1.0, 0.2], (0, 1.0), params=p)
    anim = spatial.animate_arm(traj, fps=5)
    assert anim.frames == 6 and "<img" in anim.to_html()
    with pytest.raises(TypeError, match="serial arm"):
        spatial.animate_arm(rd.simulate(rd.models.pendulum(), [0.1], [0.0], (0, 0.2),
                                        params={"m": 1, "l": 1, "g": 9.81}))


def test_the_explorer_follows_its_sliders(monkeypatch):
    monkeypatch.setenv("ROBODYN_STATIC_EXPLORERS", "1")
    arm = rd.models.stanford_arm()
    ex = spatial.explore_arm(arm, q=[0, 0.3, 0.5, 0, 0, 0])
    assert ex.widget is None and list(ex.sliders) == [f"q{k}" for k in range(1, 7)]
    ex.sliders["q2"].value = 0.8
    num = arm.numeric()
    q = [0, 0.8, 0.5, 0, 0, 0]
    np.testing.assert_allclose(ex.G, num.gravity_vector(q), atol=1e-12)
    np.testing.assert_allclose(ex.M, num.mass_matrix(q), atol=1e-12)
    assert ex.png.startswith(b"\x89PNG") and "<table>" in ex.table()
    with pytest.raises(ValueError, match="outside ranges"):
        spatial.explore_arm(arm, q=[0, 0, 5.0, 0, 0, 0])
    with pytest.raises(ValueError, match="has 2 entries"):
        spatial.explore_arm(arm, q=[0, 0])
