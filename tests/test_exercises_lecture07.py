"""The checked exercises of lecture 7 (lectures/exercises/lecture07.py).

Every expected answer is confirmed independently: the PR arm is built from scratch with
sympy.physics.mechanics (frames, points, a particle-like slider and a rigid link, gravity as
a force) and its M comes from LagrangesMethod; C is rebuilt from the Christoffel symbols of
that M and checked against the velocity terms of the mechanics model; the tip Jacobian is
the derivative of the mechanics model's tip position; and the Puma's loaded shoulder torque
is the bare arm's (checked against the Robotics Toolbox in test_spatial) plus the payload's
weight times its lever arm about the shoulder axis, from the DH frames alone. Then, per
exercise: right answers written in different ways pass, every listed mistake fails with its
own hint, and answers that are no answer at all are told so without raising.
"""

import itertools

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me

import robodyn as rd
from robodyn import spatial

ex = rd.checking.exercises("07")
t = rd.t
q1, q2 = rd.dynamicsymbols("q1 q2")
m1, m2, r2, l2, I2, g = sp.symbols("m1 m2 r2 l2 I2 g", positive=True)
w1, w2 = q1.diff(t), q2.diff(t)
NAMES = ["pr_mass_matrix", "pr_coriolis_matrix", "pr_tip_jacobian", "puma_payload_torque"]
FORMULAS = NAMES[:3]


def vanishes(expr):
    if isinstance(expr, sp.MatrixBase):
        return all(vanishes(e) for e in expr)
    e = sp.expand(sp.expand_trig(expr)).subs(sp.sin(q2) ** 2, 1 - sp.cos(q2) ** 2)
    return sp.expand(e) == 0


def expected(name):
    return getattr(ex, name).expected_answer()


def mistakes(name):
    return getattr(ex, name).mistake_answers()


# -- an independent model of the PR arm -----------------------------------------------------------

@pytest.fixture(scope="module")
def pr_arm():
    """The slider rises along N.z; link 2 turns about -N.y (q2 > 0 lifts it)."""
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (q2, -N.y))
    O = me.Point("O")
    O.set_vel(N, 0)
    S = O.locatenew("S", q1 * N.z)
    S.set_vel(N, S.pos_from(O).dt(N))
    C = S.locatenew("C", r2 * B.x)
    C.set_vel(N, C.pos_from(O).dt(N))
    tip = S.locatenew("E", l2 * B.x)
    tip.set_vel(N, tip.pos_from(O).dt(N))
    slider = me.Particle("slider", S, m1)
    # I2 is about the joint axis: about the centre of mass the link has I2 - m2 r2²
    link = me.RigidBody("link", C, B, m2, (me.inertia(B, 0, I2 - m2 * r2**2, 0), C))
    loads = [(S, -m1 * g * N.z), (C, -m2 * g * N.z)]
    lm = me.LagrangesMethod(me.Lagrangian(N, slider, link), [q1, q2], forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    M = lm.mass_matrix
    h = -lm.forcing.subs(g, 0)           # the velocity terms C q̇
    p_tip = tip.pos_from(O).to_matrix(N)
    return M, h, p_tip


def christoffel_C(M, q, qd):
    n = len(q)
    gam = [[[(M[k, j].diff(q[i]) + M[k, i].diff(q[j]) - M[i, j].diff(q[k])) / 2
             for j in range(n)] for i in range(n)] for k in range(n)]
    return sp.Matrix(n, n, lambda k, j: sum(gam[k][i][j] * qd[i] for i in range(n)))


def test_pr_mass_matrix_is_that_of_the_mechanics_model(pr_arm):
    M, _, _ = pr_arm
    assert vanishes(M - expected("pr_mass_matrix"))
    # and the library's serial arm from the DH table of the task, its parameters matched
    arm = rd.models.serial_arm([(0, sp.pi / 2, 0, 0), (l2, 0, 0, 0)], "PR")
    P = arm.parameters
    same = {P[k]: 0 for k in P if k not in ("m1", "m2", "cx2", "Izz2", "g", "l2")}
    same.update({P["m1"]: m1, P["m2"]: m2, P["cx2"]: r2 - l2, P["Izz2"]: I2 - m2 * r2**2,
                 P["l2"]: l2})
    assert vanishes(arm.mass_matrix.xreplace(same) - expected("pr_mass_matrix"))


def test_pr_coriolis_matrix_is_christoffel_of_the_mechanics_model(pr_arm):
    M, h, _ = pr_arm
    C = expected("pr_coriolis_matrix")
    assert vanishes(C - christoffel_C(M, [q1, q2], [w1, w2]))
    assert vanishes(C * sp.Matrix([w1, w2]) - h)
    N = M.diff(t) - 2 * C
    assert vanishes(N + N.T)


def test_pr_tip_jacobian_is_the_derivative_of_the_tip_position(pr_arm):
    _, _, p_tip = pr_arm
    assert vanishes(p_tip.jacobian([q1, q2]) - expected("pr_tip_jacobian"))
    arm = rd.models.serial_arm([(0, sp.pi / 2, 0, 0), (l2, 0, 0, 0)], "PR")
    ours = arm.jacobian[:3, :].xreplace({arm.parameters["l2"]: l2})
    assert vanishes(ours - expected("pr_tip_jacobian"))


def test_puma_payload_torque_is_the_bare_arm_plus_the_payloads_weight():
    m_p, offset = 1.5, 0.1
    q = np.radians([0.0, 30.0, -45.0, 0.0, 60.0, 0.0])
    bare = rd.models.puma560().numeric().gravity_vector(q)[1]
    # the DH frames alone (numbers): the payload at o6 + 0.1 z6, the shoulder axis z1 at o1
    T = np.eye(4)
    frames = [T]
    for (a, alpha, d, theta), qi in zip(rd.models.PUMA560_DH, q):
        A = np.array(spatial.dh_transform(a, alpha, d, theta + qi).evalf(), dtype=float)
        T = T @ A
        frames.append(T)
    p = frames[6][:3, 3] + offset * frames[6][:3, 2]
    z1, o1 = frames[1][:3, 2], frames[1][:3, 3]
    weight = np.array([0.0, 0.0, -m_p * 9.81])
    # the torque that holds the weight: minus the weight's moment about the axis
    extra = -np.dot(z1, np.cross(p - o1, weight))
    assert expected("puma_payload_torque") == pytest.approx(bare + extra, rel=1e-12)
    assert expected("puma_payload_torque") == pytest.approx(40.6129, abs=1e-4)


def test_puma_payload_mistakes_are_the_slips_they_name():
    wrong = mistakes("puma_payload_torque")
    q = np.radians([0.0, 30.0, -45.0, 0.0, 60.0, 0.0])
    bare = rd.models.puma560().numeric().gravity_vector(q)[1]
    hint = next(h for h in wrong if "payload is missing" in h)
    assert wrong[hint] == pytest.approx(bare, rel=1e-12)
    # the slips of merging, each computed here from the published parameters as a student
    # would type them, and each apart from the answer at four figures
    P = rd.models.PUMA560_PARAMETERS
    slips = {"mass-weighted mean of link 6's and the payload's, not": {"m6": 1.59, "cz6": 0.1},
             "did not move": {"m6": 1.59},
             "rather than replacing it": {"m6": 1.5, "cx6": 0.0, "cy6": 0.0, "cz6": 0.1}}
    arm = rd.models.serial_arm(rd.models.PUMA560_DH, "RRRRRR")   # masses as parameters
    for words, change in slips.items():
        hint = next(h for h in wrong if words in h)
        value = arm.numeric(P | change).gravity_vector(q)[1]
        assert wrong[hint] == pytest.approx(value, rel=1e-12)
        assert f"{value:.4g}" != f"{expected('puma_payload_torque'):.4g}"
        assert not ex.puma_payload_torque.check(float(f"{value:.4g}")).passed


# -- the answers written other ways --------------------------------------------------------------

REWRITES = {
    "pr_mass_matrix": [
        sp.Matrix([[m2 + m1, r2 * m2 * sp.sin(q2 + sp.pi / 2)],
                   [m2 * r2 * sp.cos(-q2), I2]]),
        sp.hessian(m1 * w1**2 / 2 + m2 * ((r2 * sp.sin(q2) * w2)**2
                                          + (w1 + r2 * sp.cos(q2) * w2)**2) / 2
                   + (I2 - m2 * r2**2) * w2**2 / 2, [w1, w2]),
    ],
    "pr_coriolis_matrix": [
        sp.Matrix([[0, m2 * r2 * sp.cos(q2 + sp.pi / 2) * w2], [0, 0]]),
        -m2 * r2 * sp.sin(q2) * sp.Matrix([[0, w2], [0, 0]]),
    ],
    "pr_tip_jacobian": [
        sp.Matrix([l2 * sp.cos(q2), 0, q1 + l2 * sp.sin(q2)]).jacobian([q1, q2]),
        sp.Matrix([[0, l2 * sp.cos(q2 + sp.pi / 2)], [0, 0], [1, l2 * sp.cos(q2)]]),
    ],
}


@pytest.mark.parametrize("name", FORMULAS)
def test_right_answers_written_differently_pass(name):
    for answer in REWRITES[name]:
        fb = getattr(ex, name).check(answer)
        assert fb.passed, (answer, fb.message)


def test_the_number_passes_at_its_precision_and_not_coarser():
    exercise = ex.puma_payload_torque
    value = expected("puma_payload_torque")
    assert exercise.check(value).passed
    assert exercise.check(round(value, 2)).passed          # 40.61: four figures
    assert not exercise.check(round(value, 1)).passed      # 40.6: too coarse
    assert not exercise.check(41.0).passed
    assert not exercise.check(-value).passed


# -- every exercise: the key builds, the answer passes, the mistakes are told -------------------

@pytest.mark.parametrize("name", NAMES)
def test_key_builds_and_expected_answer_passes(name):
    exercise = getattr(ex, name)
    exercise.key()
    fb = exercise.check(exercise.expected_answer())
    assert fb.passed and fb.status == "correct", fb.message
    assert exercise.hint() and exercise.solution()


@pytest.mark.parametrize("name", NAMES)
def test_every_listed_mistake_fails_with_its_hint(name):
    exercise = getattr(ex, name)
    listed = exercise.mistake_answers()
    assert len(listed) >= 2
    for hint, wrong in listed.items():
        fb = exercise.check(wrong)
        assert not fb.passed and fb.status == "incorrect", hint
        assert hint in fb.message, (hint, fb.message)


@pytest.mark.parametrize("name", FORMULAS)
def test_listed_mistakes_differ_from_the_answer_and_from_each_other(name):
    values = []
    for candidate in [expected(name), *mistakes(name).values()]:
        rows = []
        for k in range(3):
            rng = np.random.default_rng(k)
            rates = {w1: rng.uniform(0.5, 1.5), w2: rng.uniform(0.5, 1.5)}
            angles = {q1: rng.uniform(-2, 2), q2: rng.uniform(-2, 2)}
            params = {s: rng.uniform(0.5, 2.0) for s in (m1, m2, r2, l2, I2)}
            e = sp.Matrix(candidate).xreplace(rates).xreplace(angles).xreplace(params)
            rows.append([complex(v) for v in e])
        values.append(np.array(rows))
    for i, j in itertools.combinations(range(len(values)), 2):
        assert not np.allclose(values[i], values[j], rtol=1e-9, atol=1e-12), (i, j)


def test_a_prismatic_joint_and_a_number_with_precision_are_among_them():
    # 7.1 to 7.3 are about the PR arm, whose first joint slides
    arm = rd.models.serial_arm([(0, sp.pi / 2, 0, 0), (l2, 0, 0, 0)], "PR")
    assert arm.joints[0] == "P" and expected("pr_mass_matrix")[0, 0] == m1 + m2
    assert ex.puma_payload_torque.precision == 4


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("answer", [None, rd.checking.NOT_ATTEMPTED])
def test_missing_answers_are_not_attempted(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed and fb.status == "not attempted"


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("answer", ["m2*r2", {"M": 1}])
def test_strings_and_dicts_are_invalid_and_never_raise(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed and fb.status == "invalid"


@pytest.mark.parametrize("name, answer", [
    ("pr_mass_matrix", sp.Matrix([m1 + m2, I2])),
    ("pr_coriolis_matrix", sp.Matrix([-m2 * r2 * sp.sin(q2) * w2**2, 0])),
    ("pr_tip_jacobian", sp.Matrix([[0, -l2 * sp.sin(q2)], [1, l2 * sp.cos(q2)]])),
])
def test_a_wrong_shape_is_told(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed
    assert fb.diagnosis in ("wrong shape", "transposed shape"), fb.message
