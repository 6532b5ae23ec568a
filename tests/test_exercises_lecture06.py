"""The checked exercises of lecture 6 (lectures/exercises/lecture06.py).

Every expected answer is confirmed independently: the friction in absolute angles by
sympy.physics.mechanics' KanesMethod (bearing torques on the link frames, generalized active
forces) and by transforming the relative-angle friction of `planar_arm` as a covector; the
pushing torques by the moments of the force about the joints (cross products, no Jacobian);
the rotors behind the belt by their kinetic energy, with the belt's kinematics written in
link 1's frame; the motor torque by KanesMethod's arm (tests/mechanics_reference.py) and by
numeric Newton–Euler. Then, per exercise: right answers written in different ways pass,
every listed mistake fails with its own hint, generic slips are diagnosed, and answers that
are no answer at all are told so without raising.
"""

import itertools

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

import robodyn as rd
from robodyn import newton_euler

from .mechanics_reference import sympy_arm

ex = rd.checking.exercises("06")
t = rd.t
th1, th2 = rd.dynamicsymbols("theta1 theta2")
phi1, phi2 = rd.dynamicsymbols("phi1 phi2")
c1, c2, tau_C1, tau_C2, eps = sp.symbols("c1 c2 tau_C1 tau_C2 eps", positive=True)
l1, l2, a, F_n = sp.symbols("l1 l2 a F_n", positive=True)
N1, N2, J_m1, J_m2 = sp.symbols("N1 N2 J_m1 J_m2", positive=True)
p1, p2 = phi1.diff(t), phi2.diff(t)
w1, w2 = th1.diff(t), th2.diff(t)
NAMES = ["absolute_angle_friction", "forearm_push_torques", "belt_reflected_inertia",
         "motor_torque", "belt_motor_speed"]
FORMULAS = NAMES[:3]
P = {"m1": 2.0, "l1": 0.5, "r1": 0.25, "I1": 2.0 * 0.5**2 / 12,      # the arm of the page
     "m2": 1.5, "l2": 0.4, "r2": 0.2, "I2": 1.5 * 0.4**2 / 12, "g": 9.81}
STATE = dict(q=np.array([-0.4, 1.1]), qd=np.array([1.3, -2.15]), qdd=np.array([6.0, 4.0]))


def vanishes(expr):
    """Identically zero (entry by entry), by expanding the trigonometry."""
    if isinstance(expr, sp.MatrixBase):
        return all(vanishes(e) for e in expr)
    e = sp.expand(sp.expand_trig(expr))
    e = e.subs({sp.sin(q)**2: 1 - sp.cos(q)**2 for q in (th1, th2)})
    return sp.expand(e) == 0


def expected(name):
    return getattr(ex, name).expected_answer()


def mistakes(name):
    return getattr(ex, name).mistake_answers()


# -- independent references ----------------------------------------------------------------------

def test_absolute_angle_friction_is_kanes_generalized_active_force():
    u1, u2 = me.dynamicsymbols("u1 u2")
    N = me.ReferenceFrame("N")
    A1 = N.orientnew("A1", "Axis", (phi1, N.z))
    A2 = N.orientnew("A2", "Axis", (phi2, N.z))
    A1.set_ang_vel(N, u1 * N.z)
    A2.set_ang_vel(N, u2 * N.z)
    O = me.Point("O")
    O.set_vel(N, 0)
    C1 = O.locatenew("C1", A1.x / 2)
    C1.v2pt_theory(O, N, A1)
    E = O.locatenew("E", A1.x)
    E.v2pt_theory(O, N, A1)
    C2 = E.locatenew("C2", A2.x / 2)
    C2.v2pt_theory(E, N, A2)
    bodies = [me.RigidBody("B1", C1, A1, 1, (me.inertia(A1, 0, 0, 1), C1)),
              me.RigidBody("B2", C2, A2, 1, (me.inertia(A2, 0, 0, 1), C2))]
    # each bearing's torque on its outer link, from the relative angular velocity of its sides
    rel1 = A1.ang_vel_in(N).dot(N.z)
    rel2 = A2.ang_vel_in(A1).dot(N.z)
    base = -(c1 * rel1 + tau_C1 * sp.tanh(rel1 / eps))
    elbow = -(c2 * rel2 + tau_C2 * sp.tanh(rel2 / eps))
    loads = [(A1, base * N.z - elbow * N.z), (A2, elbow * N.z)]   # the elbow reacts on link 1
    kane = me.KanesMethod(N, q_ind=[phi1, phi2], u_ind=[u1, u2],
                          kd_eqs=[p1 - u1, p2 - u2])
    fr, _ = kane.kanes_equations(bodies, loads)
    fr = fr.xreplace({u1: p1, u2: p2})
    assert sp.simplify(fr - expected("absolute_angle_friction")) == sp.zeros(2, 1)


def test_absolute_angle_friction_is_the_relative_one_transformed():
    """θ = A φ (θ1 = φ1, θ2 = φ2 - φ1), so the generalized force transforms as Q_φ = Aᵀ Q_θ."""
    rough = rd.models.planar_arm(2, friction="both", epsilon=0)       # exact sgn
    par = rough.parameters
    # the library's friction parameters as the course's symbols (whatever their assumptions)
    Q_theta = sp.Matrix(rough.forces).xreplace({par[k]: v for k, v in
                                                zip(("c1", "c2", "tau_C1", "tau_C2"),
                                                    (c1, c2, tau_C1, tau_C2))})
    Q_theta = Q_theta.replace(sp.sign, lambda x: sp.tanh(x / eps))     # the smoothed law
    A = sp.Matrix([[1, 0], [-1, 1]])
    to_phi = {w1: p1, w2: p2 - p1}
    Q_phi = A.T * Q_theta.xreplace(to_phi)
    assert sp.expand(Q_phi - expected("absolute_angle_friction")) == sp.zeros(2, 1)
    # and it only takes energy out: Q·φ̇ = -(heat of both bearings)
    power = (expected("absolute_angle_friction").T * sp.Matrix([p1, p2]))[0]
    w = p2 - p1
    heat = c1 * p1**2 + c2 * w**2 + tau_C1 * p1 * sp.tanh(p1 / eps) + tau_C2 * w * sp.tanh(w / eps)
    assert sp.expand(power + heat) == 0


def test_forearm_push_torques_are_the_moments_of_the_force():
    c1, s1 = sp.cos(th1), sp.sin(th1)
    c12, s12 = sp.cos(th1 + th2), sp.sin(th1 + th2)
    elbow = sp.Matrix([l1 * c1, l1 * s1, 0])
    contact = elbow + a * sp.Matrix([c12, s12, 0])
    on_post = F_n * sp.Matrix([-s12, c12, 0])
    # at rest, each motor balances the moment of the post's push (-on_post) about its joint
    # on everything beyond it: τ_i = ((contact - joint_i) × on_post)_z
    tau = sp.Matrix([contact.cross(on_post)[2], (contact - elbow).cross(on_post)[2]])
    assert vanishes(tau - expected("forearm_push_torques"))
    # at the tip (a = l2) it is the page's Jᵀ F_p
    J = rd.models.arm_jacobian(2)
    F_p = sp.Matrix(on_post[:2])
    assert vanishes((J.T * F_p).subs(sp.Symbol("l1", positive=True), l1)
                    - expected("forearm_push_torques").subs(a, sp.Symbol("l2", positive=True)))


def _rotor_kinetic_energy():
    """The rotors' T, with the belt written in link 1's frame (pulleys of equal size move the
    belt equally, so they turn at the same rate relative to link 1)."""
    N = me.ReferenceFrame("N")
    A1 = N.orientnew("A1", "Axis", (th1, N.z))
    A2 = A1.orientnew("A2", "Axis", (th2, A1.z))
    beta_rate = sp.Symbol("beta_rate")                       # base pulley's rate w.r.t. ground
    pulley = N.orientnew("pulley", "Axis", (0, N.z))
    pulley.set_ang_vel(N, beta_rate * N.z)
    belt = sp.Eq(pulley.ang_vel_in(A1).dot(N.z), A2.ang_vel_in(A1).dot(N.z))
    rate = sp.solve(belt, beta_rate)[0]
    rotor1 = N1 * A1.ang_vel_in(N).dot(N.z)        # housing fixed to the base
    rotor2 = N2 * rate
    return (J_m1 * rotor1**2 + J_m2 * rotor2**2) / 2, rotor2


def test_belt_reflected_inertia_is_the_hessian_of_the_rotors_energy():
    T, _ = _rotor_kinetic_energy()
    assert sp.expand(sp.hessian(T, [w1, w2]) - expected("belt_reflected_inertia")) \
        == sp.zeros(2, 2)


def test_belt_motor_speed_follows_the_belt():
    _, rotor2 = _rotor_kinetic_energy()
    value = float(rotor2.subs({N2: 72.0, w1: STATE["qd"][0], w2: STATE["qd"][1]}))
    assert expected("belt_motor_speed") == pytest.approx(value, rel=1e-12)
    assert value == pytest.approx(-61.2, rel=1e-12)


def test_motor_torque_is_kanes_arm_plus_the_rotor():
    q, u, bodies, loads, frame = sympy_arm(2)
    kane = me.KanesMethod(frame, q_ind=q, u_ind=u,
                          kd_eqs=[qi.diff() - ui for qi, ui in zip(q, u)])
    kane.kanes_equations(bodies, loads)
    udot = sp.symbols("udot1 udot2")
    tau = kane.mass_matrix * sp.Matrix(udot) - kane.forcing       # M u̇ - forcing = τ
    names = {s.name: s for s in tau.free_symbols if isinstance(s, sp.Symbol)}
    subs = {names[k]: v for k, v in P.items() if k in names}
    subs.update(dict(zip(udot, STATE["qdd"])))
    tau = tau.xreplace(dict(zip(u, STATE["qd"]))).xreplace(dict(zip(q, STATE["q"])))
    tau1 = float(tau.xreplace(subs)[0])
    ratio, rotor = 60.0, 1.5e-5
    # the motor shaft: τ_m = J_m (N q̈1) + τ1 / N (the rotor's own acceleration, then the gear)
    reference = rotor * ratio * STATE["qdd"][0] + tau1 / ratio
    assert expected("motor_torque") == pytest.approx(reference, rel=1e-12)
    tau_ne = newton_euler.inverse_dynamics(STATE["q"][None], STATE["qd"][None],
                                           STATE["qdd"][None], P)[0]
    assert tau_ne[0] == pytest.approx(tau1, rel=1e-12)
    # and the library's geared model says the same
    geared = rd.actuators.with_rotor_inertia(rd.models.planar_arm(2), [60, 60], [rotor, rotor])
    joint = geared.numeric(P).inverse_dynamics(STATE["q"], STATE["qd"], STATE["qdd"])
    assert rd.actuators.motor_torque(joint, [60, 60])[0] == pytest.approx(reference, rel=1e-12)


# -- every exercise: the key builds, the answer passes, the mistakes are told --------------------

@pytest.mark.parametrize("name", NAMES)
def test_key_builds_and_expected_answer_passes(name):
    exercise = getattr(ex, name)
    exercise.key()                      # raises if the exercise is set up wrongly
    fb = exercise.check(exercise.expected_answer())
    assert fb.passed and fb.status == "correct", fb.message
    assert fb.diagnosis != "misconfigured"
    assert exercise.hint() and exercise.solution()


@pytest.mark.parametrize("name", NAMES)
def test_every_listed_mistake_fails_with_its_hint(name):
    exercise = getattr(ex, name)
    listed = exercise.mistake_answers()
    assert 2 <= len(listed)
    for hint, wrong in listed.items():
        fb = exercise.check(wrong)
        assert not fb.passed and fb.status == "incorrect", hint
        assert hint in fb.message, (hint, fb.message)


@pytest.mark.parametrize("name", FORMULAS)
def test_listed_mistakes_differ_from_the_answer_and_from_each_other(name):
    symbols = [c1, c2, tau_C1, tau_C2, eps, l1, l2, a, F_n, N1, N2, J_m1, J_m2]
    funcs = [th1, th2, phi1, phi2]
    values = []
    for candidate in [expected(name), *mistakes(name).values()]:
        rows = []
        for k in range(3):
            point = np.random.default_rng(k)
            rates = {f.diff(t): point.uniform(-1.5, 1.5) for f in funcs}
            angles = {f: point.uniform(-2, 2) for f in funcs}
            params = {s: point.uniform(0.5, 2.0) for s in symbols}
            e = sp.Matrix(candidate).xreplace(rates).xreplace(angles).xreplace(params)
            rows.append([complex(v) for v in e])
        values.append(np.array(rows))
    for i, j in itertools.combinations(range(len(values)), 2):
        assert not np.allclose(values[i], values[j], rtol=1e-9, atol=1e-12), (i, j)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("answer", [None, rd.checking.NOT_ATTEMPTED])
def test_missing_answers_are_not_attempted(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed and fb.status == "not attempted"


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("answer", ["N1**2*J_m1", {"Q1": 1}])
def test_strings_and_dicts_are_invalid(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed and fb.status == "invalid"


@pytest.mark.parametrize("name, answer", [
    ("absolute_angle_friction", -c1 * p1),
    ("forearm_push_torques", F_n * sp.Matrix([a, a, a])),
    ("belt_reflected_inertia", N1**2 * J_m1 + N2**2 * J_m2),
])
def test_a_wrong_shape_is_told_and_never_raises(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed
    assert fb.diagnosis in ("wrong shape", "transposed shape"), fb.message


@pytest.mark.parametrize("name", ["motor_torque", "belt_motor_speed"])
def test_numbers_refuse_vectors_and_formulas(name):
    for answer in ([0.3, 0.2], N1 * 0.3):
        fb = getattr(ex, name).check(answer)
        assert not fb.passed and fb.status == "invalid"


# -- 6.1 friction in absolute angles -------------------------------------------------------------

W = p2 - p1


def s_(x):
    return sp.tanh(x / eps)


def _Q(elbow=None, coulomb=s_):
    e = -c2 * W - tau_C2 * coulomb(W) if elbow is None else elbow
    return sp.Matrix([-c1 * p1 - tau_C1 * coulomb(p1) - e, e])


def test_absolute_angle_friction_accepts_right_answers():
    for answer in [_Q(), _Q().applyfunc(sp.expand),
                   _Q(-c2 * W + tau_C2 * sp.tanh((p1 - p2) / eps)),          # tanh is odd
                   _Q(coulomb=lambda x: (sp.exp(2 * x / eps) - 1) / (sp.exp(2 * x / eps) + 1)),
                   [_Q()[0], _Q()[1]]]:
        fb = ex.absolute_angle_friction.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (-_Q(), "sign"),
    (sp.Matrix([-c1 * p1 - tau_C1 * s_(p1), -c2 * p2 - tau_C2 * s_(p2)]), "relative-angle model"),
    (sp.Matrix([-c1 * p1 - tau_C1 * s_(p1), -c2 * W - tau_C2 * s_(W)]), "third law"),
    (_Q(-c2 * W - tau_C2 * s_(p2)), "not φ̇2"),
    (_Q(coulomb=sp.sign), "smoothed law"),
    (sp.Matrix([-c1 * th1.diff(t), -c2 * th2.diff(t)]), "does not know"),
])
def test_absolute_angle_friction_diagnoses_slips(answer, fragment):
    fb = ex.absolute_angle_friction.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 6.2 pushing with the forearm ----------------------------------------------------------------

def _push():
    return F_n * sp.Matrix([a + l1 * sp.cos(th2), a])


def test_forearm_push_torques_accept_right_answers():
    c1, s1 = sp.cos(th1), sp.sin(th1)
    c12, s12 = sp.cos(th1 + th2), sp.sin(th1 + th2)
    J_a = sp.Matrix([[-l1 * s1 - a * s12, -a * s12], [l1 * c1 + a * c12, a * c12]])
    for answer in [_push(), J_a.T * F_n * sp.Matrix([-s12, c12]),          # unsimplified Jᵀ F
                   _push().applyfunc(sp.expand),
                   F_n * sp.Matrix([a + l1 * (c1 * c12 + s1 * s12), a])]:
        fb = ex.forearm_push_torques.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (-_push(), "the sign is flipped"),
    (_push().subs(a, l2), "not at the tip"),
    (F_n * sp.Matrix([a + l1, a]), "perpendicular distance"),
    (F_n * sp.Matrix([a + l1 * sp.sin(th2), a]), "sin and cos"),
    (_push().T, "transpose"),
])
def test_forearm_push_torques_diagnose_slips(answer, fragment):
    fb = ex.forearm_push_torques.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 6.3 both motors at the base -----------------------------------------------------------------

def _dM():
    r2 = N2**2 * J_m2
    return sp.Matrix([[N1**2 * J_m1 + r2, r2], [r2, r2]])


def test_belt_reflected_inertia_accepts_right_answers():
    T = (J_m1 * (N1 * w1)**2 + J_m2 * (N2 * (w1 + w2))**2) / 2
    for answer in [_dM(), sp.hessian(T, [w1, w2]),
                   sp.diag(N1**2 * J_m1, 0) + N2**2 * J_m2 * sp.ones(2, 2),
                   [[_dM()[0, 0], _dM()[0, 1]], [_dM()[1, 0], _dM()[1, 1]]]]:
        fb = ex.belt_reflected_inertia.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (sp.diag(N1**2 * J_m1, N2**2 * J_m2), "page's diagonal formula"),
    (_dM() / 2, "half"),
    (-_dM(), "sign"),
    (sp.Matrix([[N1**2 * J_m1, N2**2 * J_m2], [N2**2 * J_m2, N2**2 * J_m2]]), "M11 as well"),
])
def test_belt_reflected_inertia_diagnoses_slips(answer, fragment):
    fb = ex.belt_reflected_inertia.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 6.4 and 6.5: the numbers --------------------------------------------------------------------

def test_motor_torque_precision_and_rounding():
    check = ex.motor_torque.check
    value = expected("motor_torque")
    assert check(0.319).passed and check(value).passed and check(0.3190).passed
    for off in (0.318, 0.320):                       # one unit off in the third figure
        fb = check(off)
        assert not fb.passed and fb.status == "incorrect"
    fb = check(0.32)
    assert not fb.passed and "rounded too coarsely" in fb.message
    fb = check(319.0)
    assert not fb.passed and "N·mm" in fb.message


def test_belt_motor_speed_precision_and_units():
    check = ex.belt_motor_speed.check
    assert check(-61.2).passed and check(72 * (1.3 - 2.15)).passed
    for off in (-61.1, -61.3):
        fb = check(off)
        assert not fb.passed and fb.status == "incorrect"
    fb = check(-61.0)
    assert not fb.passed and "rounded too coarsely" in fb.message
    fb = check(-61.2 * 60 / (2 * np.pi))                          # rpm for rad/s
    assert not fb.passed and "rpm" in fb.message
    fb = check(-61.2 / (2 * np.pi))                               # Hz for rad/s
    assert not fb.passed and "Hz" in fb.message
    fb = check(72 * -2.15)
    assert not fb.passed and "absolute angle" in fb.message
