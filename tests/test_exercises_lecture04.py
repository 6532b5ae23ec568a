"""The checked exercises of lecture 4 (lectures/exercises/lecture04.py).

Every expected answer is confirmed independently: the loaded arm on the tilted table and the
RP arm are built from scratch with sympy.physics.mechanics (frames, points, rigid bodies, a
particle, gravity as a force along the world's vertical) and their equations come from its
LagrangesMethod; the Coriolis matrix is rebuilt from the Christoffel symbols of that mass
matrix, and the number of 4.5 is that model's torque at the stated state, and robodyn's
numeric Newton–Euler on the merged tip link as a second opinion. Then, per exercise: right
answers written in different ways pass, every listed mistake fails with its own hint, generic
slips are diagnosed, and answers that are no answer at all are told so without raising.
"""

import itertools

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

import robodyn as rd
from robodyn import newton_euler

ex = rd.checking.exercises("04")
t = rd.t
th1, th2 = rd.dynamicsymbols("theta1 theta2")
th, d = rd.dynamicsymbols("theta d")
m1, l1, r1, I1, m2, l2, r2, I2, g = sp.symbols("m1 l1 r1 I1 m2 l2 r2 I2 g", positive=True)
m_p, alpha = sp.symbols("m_p alpha", positive=True)
w1, w2, a1, a2 = th1.diff(t), th2.diff(t), th1.diff(t, 2), th2.diff(t, 2)
c1, c2, s2, c12 = sp.cos(th1), sp.cos(th2), sp.sin(th2), sp.cos(th1 + th2)
NAMES = ["payload_mass_matrix", "payload_coriolis_matrix", "tilted_gravity_vector",
         "rp_arm_misprints", "tilted_torque"]
FORMULAS = NAMES[:4]
P = {"m1": 3.0, "l1": 0.5, "r1": 0.3, "I1": 0.08,            # the arm of the page
     "m2": 1.2, "l2": 0.4, "r2": 0.25, "I2": 0.012, "g": 9.81}


def vanishes(expr):
    """Identically zero (entry by entry), by expanding the trigonometry."""
    if isinstance(expr, sp.MatrixBase):
        return all(vanishes(e) for e in expr)
    e = sp.expand(sp.expand_trig(expr))
    e = e.subs({sp.sin(q)**2: 1 - sp.cos(q)**2 for q in (th1, th2, th, alpha)})
    return sp.expand(e) == 0


def expected(name):
    return getattr(ex, name).expected_answer()


def mistakes(name):
    return getattr(ex, name).mistake_answers()


# -- independent references: sympy.physics.mechanics from scratch --------------------------------

@pytest.fixture(scope="module")
def loaded_arm():
    """The 2R arm with a particle m_p at the tip, in a plane tilted by α about its x axis
    (gravity -g along the world's vertical): M, the velocity terms and G from LagrangesMethod."""
    N = me.ReferenceFrame("N")
    plane = N.orientnew("plane", "Axis", (alpha, N.x))
    A1 = plane.orientnew("A1", "Axis", (th1, plane.z))
    A2 = A1.orientnew("A2", "Axis", (th2, A1.z))
    O = me.Point("O")
    O.set_vel(N, 0)
    C1 = O.locatenew("C1", r1 * A1.x)
    C1.v2pt_theory(O, N, A1)
    E = O.locatenew("E", l1 * A1.x)
    E.v2pt_theory(O, N, A1)
    C2 = E.locatenew("C2", r2 * A2.x)
    C2.v2pt_theory(E, N, A2)
    tip = E.locatenew("tip", l2 * A2.x)
    tip.v2pt_theory(E, N, A2)
    bodies = [me.RigidBody("B1", C1, A1, m1, (me.inertia(A1, 0, 0, I1), C1)),
              me.RigidBody("B2", C2, A2, m2, (me.inertia(A2, 0, 0, I2), C2)),
              me.Particle("payload", tip, m_p)]
    loads = [(C1, -m1 * g * N.z), (C2, -m2 * g * N.z), (tip, -m_p * g * N.z)]
    lm = me.LagrangesMethod(me.Lagrangian(N, *bodies), [th1, th2], forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    M = lm.mass_matrix
    forcing = lm.forcing        # M q̈ = forcing = -(C q̇ + G)
    G = -forcing.subs({w1: 0, w2: 0})
    h = -forcing.subs(g, 0)
    return M, h, G


@pytest.fixture(scope="module")
def rp_arm():
    """The RP arm: link 1 turns by θ, a slider (a rigid body turning with it) at d along it;
    τ and f as generalized forces; returns [τ, f] solved from LagrangesMethod, and T + V."""
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (th, N.z))
    O = me.Point("O")
    O.set_vel(N, 0)
    C1 = O.locatenew("C1", r1 * A.x)
    C1.v2pt_theory(O, N, A)
    C2 = O.locatenew("C2", d * A.x)
    C2.set_vel(N, C2.pos_from(O).dt(N))
    link = me.RigidBody("link", C1, A, m1, (me.inertia(A, 0, 0, I1), C1))
    slider = me.RigidBody("slider", C2, A, m2, (me.inertia(A, 0, 0, I2), C2))
    tau, f = sp.symbols("tau f")
    loads = [(C1, -m1 * g * N.y), (C2, -m2 * g * N.y), (A, tau * N.z),
             (C2, f * A.x), (O, -f * A.x)]   # the slide's actuator pushes slider and link apart
    lm = me.LagrangesMethod(me.Lagrangian(N, link, slider), [th, d], forcelist=loads, frame=N)
    eqs = lm.form_lagranges_equations()
    solved = sp.solve(list(eqs), [tau, f], dict=True)[0]
    energy = (link.kinetic_energy(N) + slider.kinetic_energy(N)
              + m1 * g * C1.pos_from(O).dot(N.y) + m2 * g * C2.pos_from(O).dot(N.y))
    return sp.Matrix([solved[tau], solved[f]]), energy


def christoffel_C(M, q, qd):
    n = len(q)
    gam = [[[(M[k, j].diff(q[i]) + M[k, i].diff(q[j]) - M[i, j].diff(q[k])) / 2
             for j in range(n)] for i in range(n)] for k in range(n)]
    return sp.Matrix(n, n, lambda k, j: sum(gam[k][i][j] * qd[i] for i in range(n)))


def test_payload_mass_matrix_is_what_the_particle_adds(loaded_arm):
    M, _, _ = loaded_arm
    assert vanishes(M - M.subs(m_p, 0) - expected("payload_mass_matrix"))
    # and the arm without payload is the page's arm
    assert vanishes(M.subs(m_p, 0) - rd.models.planar_arm(2).mass_matrix)


def test_payload_coriolis_matrix_is_christoffel_of_the_loaded_arm(loaded_arm):
    M, h, _ = loaded_arm
    C = expected("payload_coriolis_matrix")
    assert vanishes(C - christoffel_C(M, [th1, th2], [w1, w2]))
    assert vanishes(C * sp.Matrix([w1, w2]) - h)       # the velocity terms of the equations
    N = M.diff(t) - 2 * C
    assert vanishes(N + N.T)                            # Ṁ - 2C skew-symmetric


def test_tilted_gravity_vector_is_that_of_the_tilted_model(loaded_arm):
    _, _, G = loaded_arm
    assert vanishes(G - expected("tilted_gravity_vector"))
    # a vertical plane (α = 90°) without payload is the page's arm
    assert vanishes(G.subs({alpha: sp.pi / 2, m_p: 0}) - rd.models.planar_arm(2).gravity_vector)


def test_rp_equations_are_those_of_the_mechanics_model(rp_arm):
    tau_f, _ = rp_arm
    assert vanishes(tau_f - expected("rp_arm_misprints"))


def test_rp_corrected_equations_balance_power_and_the_printed_do_not(rp_arm):
    """dE/dt = τ θ̇ + f ḋ: the test the task suggests, true for the answer only."""
    _, energy = rp_arm
    rates = sp.Matrix([th.diff(t), d.diff(t)])
    power = lambda eqs: (eqs.T * rates)[0]                      # noqa: E731
    assert vanishes(energy.diff(t) - power(expected("rp_arm_misprints")))
    printed = next(w for h, w in mistakes("rp_arm_misprints").items() if "printed" in h)
    assert not vanishes(energy.diff(t) - power(printed))


def _mechanics_tau1(loaded_arm, params, mp, tilt, q, qd):
    M, h, G = loaded_arm
    values = {sp.Symbol(k, positive=True): v for k, v in params.items()}
    values.update({m_p: mp, alpha: tilt})
    tau = (h + G).subs({w1: qd[0], w2: qd[1]}).subs({th1: q[0], th2: q[1]}).subs(values)
    return float(tau[0])


def test_tilted_torque_is_the_mechanics_models_torque(loaded_arm):
    q, qd, tilt = np.radians([50.0, -80.0]), [1.5, -2.0], np.radians(25.0)
    ref = _mechanics_tau1(loaded_arm, P, 0.5, tilt, q, qd)
    assert expected("tilted_torque") == pytest.approx(ref, rel=1e-12)
    # second opinion: numeric Newton–Euler of the arm with the payload merged into link 2,
    # in the plane's gravity g sin α
    merged = rd.models.tip_payload(P, 0.5) | {"g": P["g"] * np.sin(tilt)}
    tau_ne = newton_euler.inverse_dynamics(q[None], np.array(qd)[None], np.zeros((1, 2)),
                                           merged)
    assert tau_ne[0, 0] == pytest.approx(ref, rel=1e-10)
    assert ref == pytest.approx(5.966433, abs=1e-6)


def test_tilted_torque_mistakes_are_physics_slips(loaded_arm):
    """The listed wrong numbers are what the named slips give in the mechanics model."""
    q, qd, tilt = np.radians([50.0, -80.0]), [1.5, -2.0], np.radians(25.0)
    wrong = mistakes("tilted_torque")
    by_fragment = {
        "only g sin α": _mechanics_tau1(loaded_arm, P, 0.5, np.pi / 2, q, qd),
        "the payload is missing": _mechanics_tau1(loaded_arm, P, 0.0, tilt, q, qd),
        "velocity torques": _mechanics_tau1(loaded_arm, P, 0.5, tilt, q, [0.0, 0.0]),
    }
    for fragment, value in by_fragment.items():
        hint = next(h for h in wrong if fragment in h)
        assert wrong[hint] == pytest.approx(value, rel=1e-12)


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
    symbols = [m1, l1, r1, I1, m2, l2, r2, I2, g, m_p, alpha]
    funcs = [th1, th2, th, d]
    rates = [f.diff(t, k) for f in funcs for k in (2, 1)]
    values = []
    for candidate in [expected(name), *mistakes(name).values()]:
        rows = []
        for k in range(3):
            point = np.random.default_rng(k)
            subs = {s: point.uniform(0.5, 1.5) for s in rates}
            angles = {f: point.uniform(-2, 2) for f in funcs}
            params = {s: point.uniform(0.5, 2.0) for s in symbols}
            e = sp.Matrix(candidate).xreplace(subs).xreplace(angles).xreplace(params)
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
@pytest.mark.parametrize("answer", ["m_p*l2**2", {"M": 1}])
def test_strings_and_dicts_are_invalid(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed and fb.status == "invalid"


@pytest.mark.parametrize("name, answer", [
    ("payload_mass_matrix", sp.Matrix([m_p * l2**2, m_p * l1 * l2])),
    ("payload_coriolis_matrix", m2 * l1 * r2 * s2 * w1),
    ("tilted_gravity_vector", sp.Matrix([[g * m2 * r2 * c12, g * m2 * r2 * c12]])),
    ("rp_arm_misprints", sp.zeros(2, 2) + sp.eye(2) * m2 * d.diff(t, 2)),
])
def test_a_wrong_shape_is_told_and_never_raises(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed
    assert fb.diagnosis in ("wrong shape", "transposed shape"), fb.message


# -- 4.1 what a tip payload adds to M ------------------------------------------------------------

def _dM():
    k12 = l2**2 + l1 * l2 * c2
    return m_p * sp.Matrix([[l1**2 + l2**2 + 2 * l1 * l2 * c2, k12], [k12, l2**2]])


def _tip_kinetic():
    tip = sp.Matrix([l1 * c1 + l2 * c12, l1 * sp.sin(th1) + l2 * sp.sin(th1 + th2)])
    v = tip.diff(t)
    return m_p * v.dot(v) / 2


def test_payload_mass_matrix_accepts_right_answers():
    for answer in [_dM(),
                   sp.hessian(_tip_kinetic(), [w1, w2]),            # raw: holds θ1, sin², cos²
                   _dM().applyfunc(sp.expand),
                   [[_dM()[0, 0], _dM()[0, 1]], [_dM()[1, 0], _dM()[1, 1]]]]:
        fb = ex.payload_mass_matrix.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (-_dM(), "sign"),
    (_dM().subs(l2, r2), "not at link 2's centre of mass"),
    (_dM() + rd.models.planar_arm(2).mass_matrix, "the whole mass matrix"),
    (_dM() + m_p * sp.Matrix([[2 * l1 * l2 * (1 - c2), 0], [0, 0]]), "law of cosines"),
    (_dM() + m_p * sp.Matrix([[0, _dM()[0, 1] / m_p], [_dM()[1, 0] / m_p, 0]]), "twice"),
])
def test_payload_mass_matrix_diagnoses_slips(answer, fragment):
    fb = ex.payload_mass_matrix.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 4.2 the Coriolis matrix of the loaded arm ---------------------------------------------------

B = l1 * (m2 * r2 + m_p * l2)


def _C(b=B):
    return b * s2 * sp.Matrix([[-w2, -(w1 + w2)], [w1, 0]])


def test_payload_coriolis_matrix_accepts_right_answers():
    M = rd.models.planar_arm(2).mass_matrix + _dM()
    for answer in [_C(), _C().applyfunc(sp.expand), christoffel_C(M, [th1, th2], [w1, w2]),
                   sp.Matrix([[-(m2 * r2 * l1 + m_p * l1 * l2) * s2 * w2,
                               -(m2 * r2 * l1 + m_p * l1 * l2) * s2 * w1
                               - (m2 * r2 * l1 + m_p * l1 * l2) * s2 * w2],
                              [(m2 * r2 * l1 + m_p * l1 * l2) * s2 * w1, 0]])]:
        fb = ex.payload_coriolis_matrix.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (_C().T, "transpose"),
    (2 * _C(), "twice"),
    (-_C(), "sign"),
    (rd.models.planar_arm(2).coriolis_matrix, "the payload is missing"),
    (B * s2 * sp.Matrix([[-2 * w2, -w2], [w1, 0]]), "not the one built from the Christoffel"),
])
def test_payload_coriolis_matrix_diagnoses_slips(answer, fragment):
    fb = ex.payload_coriolis_matrix.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 4.3 gravity on the tilted table -------------------------------------------------------------

SIN_ALPHA, SIN_TH = sp.sin(alpha), sp.sin(th)


def _G(tilt=SIN_ALPHA):
    outer = m2 * r2 + m_p * l2
    return g * tilt * sp.Matrix([(m1 * r1 + (m2 + m_p) * l1) * c1 + outer * c12, outer * c12])


def test_tilted_gravity_vector_accepts_right_answers():
    s1, s12 = sp.sin(th1), sp.sin(th1 + th2)
    V = g * sp.sin(alpha) * (m1 * r1 * s1 + m2 * (l1 * s1 + r2 * s12) + m_p * (l1 * s1 + l2 * s12))
    for answer in [_G(), sp.Matrix([V.diff(th1), V.diff(th2)]),
                   _G(sp.cos(sp.pi / 2 - alpha)),                               # trig rewritten
                   _G().applyfunc(lambda e: sp.expand(sp.expand_trig(e))),
                   [_G()[0], _G()[1]]]:
        fb = ex.tilted_gravity_vector.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (-_G(), "sign"),
    (_G(sp.cos(alpha)), "g sin α"),
    (_G(1), "only the part of gravity that lies in the plane"),
    (rd.models.planar_arm(2).gravity_vector * sp.sin(alpha), "payload's weight is missing"),
])
def test_tilted_gravity_vector_diagnoses_slips(answer, fragment):
    fb = ex.tilted_gravity_vector.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 4.4 the RP arm's misprints ------------------------------------------------------------------

TD, DD = th.diff(t), d.diff(t)


def _rp(coriolis=2, centrifugal=-1, slider=I2, gravity=SIN_TH):
    return sp.Matrix([(I1 + m1 * r1**2 + slider + m2 * d**2) * th.diff(t, 2)
                      + coriolis * m2 * d * DD * TD + (m1 * r1 + m2 * d) * g * sp.cos(th),
                      m2 * d.diff(t, 2) + centrifugal * m2 * d * TD**2 + m2 * g * gravity])


PRINTED = _rp(coriolis=1, centrifugal=1, slider=0, gravity=sp.cos(th))   # as the task prints it


def test_rp_arm_accepts_right_answers():
    tau_, f_ = sp.symbols("tau f")
    right = _rp()
    for answer in [right, right.applyfunc(sp.expand),
                   -right,                                              # sides swapped
                   sp.Matrix([-right[0], right[1]]),                    # one row swapped
                   [sp.Eq(tau_, right[0]), sp.Eq(f_, right[1])],        # τ = ..., f = ...
                   right.subs(sp.sin(th), sp.cos(th - sp.pi / 2))]:
        fb = ex.rp_arm_misprints.check(answer)
        assert fb.passed, fb.message


def test_rp_arm_the_printed_equations_are_recognized():
    fb = ex.rp_arm_misprints.check(PRINTED)
    assert not fb.passed and "printed equations" in fb.message


FRAGMENTS = {"slider": "turns with link 1", "coriolis": "product term of τ is half",
             "centrifugal": "sign of the θ̇² term", "gravity": "gravity term of f"}


@pytest.mark.parametrize("answer, left", [
    (_rp(coriolis=1, centrifugal=1, slider=0), ["slider", "coriolis", "centrifugal"]),
    (_rp(centrifugal=1), ["centrifugal"]),
    (_rp(slider=0, gravity=sp.cos(th)), ["slider", "gravity"]),
    (_rp(coriolis=1), ["coriolis"]),
])
def test_rp_arm_partial_corrections_say_what_is_left(answer, left):
    fb = ex.rp_arm_misprints.check(answer)
    assert not fb.passed
    assert f"you found {4 - len(left)} of the 4 errors" in fb.message
    for key, fragment in FRAGMENTS.items():
        assert (fragment in fb.message) == (key in left), (key, fb.message)


@pytest.mark.parametrize("answer, fragment", [
    (_rp(centrifugal=0), "belongs there"),
    (_rp(coriolis=0), "belongs there"),
    (_rp(gravity=-sp.sin(th)), "sign"),
    (_rp().subs(th, th1), "does not know"),
])
def test_rp_arm_diagnoses_other_slips(answer, fragment):
    fb = ex.rp_arm_misprints.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 4.5 the torque on the tilted table ----------------------------------------------------------

def test_tilted_torque_precision_and_rounding():
    check = ex.tilted_torque.check
    value = expected("tilted_torque")
    assert check(5.97).passed and check(float(f"{value:.3g}")).passed and check(value).passed
    assert check(5.966).passed
    for off in (5.96, 5.98):                              # one unit off in the third figure
        fb = check(off)
        assert not fb.passed and fb.status == "incorrect"
    fb = check(6.0)
    assert not fb.passed and "rounded too coarsely" in fb.message
    fb = check(-5.97)
    assert not fb.passed and "sign" in fb.message
    fb = check(sp.Float(5.97) * g)
    assert not fb.passed and fb.status == "invalid" and "g" in fb.message


def test_tilted_torque_degree_slip_is_named():
    deg = [h for h in mistakes("tilted_torque") if "degrees" in h]
    assert len(deg) == 2
    for hint in deg:
        fb = ex.tilted_torque.check(round(mistakes("tilted_torque")[hint], 3))
        assert "radians" in fb.message
