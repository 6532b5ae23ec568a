"""The checked exercises of lecture 4 (the 2R planar arm).

For each exercise: right answers written in different ways pass, the known mistakes fail with
their specific hint, and the expected answer itself is confirmed independently (symbolic
Newton–Euler, the Christoffel construction, the model).

The registry, missing answers, giveaways and wrong kinds of answer: test_exercise_registry.py.
"""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn import newton_euler
from robodyn.checking.lecture04 import MISPRINTS, _rod_tau

ex = rd.checking.exercises("04")
t = rd.t
th1, th2 = rd.dynamicsymbols("theta1 theta2")
m1, l1, r1, I1, m2, l2, r2, I2, g = sp.symbols("m1 l1 r1 I1 m2 l2 r2 I2 g", positive=True)
w1, w2, a1, a2 = th1.diff(t), th2.diff(t), th1.diff(t, 2), th2.diff(t, 2)
c1, c2, s2, c12 = sp.cos(th1), sp.cos(th2), sp.sin(th2), sp.cos(th1 + th2)
b = m2 * l1 * r2
NAMES = ["mass_matrix", "coriolis_matrix", "gravity_vector", "rod_arm_misprints"]
PARAMS = {"m1": m1, "l1": l1, "r1": r1, "I1": I1, "m2": m2, "l2": l2, "r2": r2, "I2": I2,
          "g": g}
ROD = {r1: l1 / 2, I1: m1 * l1**2 / 12, r2: l2 / 2, I2: m2 * l2**2 / 12}


def vanishes(expr):
    """Identically zero (entry by entry), by expanding the trigonometry."""
    if isinstance(expr, sp.MatrixBase):
        return all(vanishes(e) for e in expr)
    e = sp.expand(sp.expand_trig(expr))
    e = e.subs({sp.sin(q)**2: 1 - sp.cos(q)**2 for q in (th1, th2)})
    return sp.expand(e) == 0


def newton_euler_tau():
    """τ(q, q̇, q̈) of the 2R arm by symbolic Newton–Euler (no energies involved)."""
    return newton_euler.inverse_dynamics_symbolic([th1, th2], PARAMS)


def _values(expr, points):
    """The entries of expr at each random point (derivatives replaced before the angles)."""
    out = []
    for rates, angles, params in points:
        e = sp.Matrix([expr]) if not isinstance(expr, sp.MatrixBase) else expr
        e = e.xreplace(rates).xreplace(angles).xreplace(params)
        out.append([complex(v) for v in e])
    return np.array(out)


@pytest.mark.parametrize("name", NAMES)
def test_the_listed_mistakes_differ_from_the_answer_and_from_each_other(name):
    exercise = getattr(ex, name)
    rng = np.random.default_rng(7)
    g2 = sp.Symbol("g2", positive=True)
    points = [({a1: rng.normal(), a2: rng.normal(), w1: rng.normal(), w2: rng.normal()},
               {th1: rng.uniform(-3, 3), th2: rng.uniform(-3, 3)},
               {s: rng.uniform(0.5, 2) for s in (m1, l1, r1, I1, m2, l2, r2, I2, g, g2)})
              for _ in range(3)]
    values = [_values(w, points) for w in [exercise.expected(), *exercise.mistakes().values()]]
    for k, v in enumerate(values):
        for other in values[k + 1:]:
            assert not np.allclose(v, other, rtol=1e-6, atol=1e-9)


# -- 4.1 the mass matrix --------------------------------------------------------------------

def _M(I1_=I1, I2_=I2, r1_=r1, r2_=r2, l1_=l1):
    m11 = I1_ + m1 * r1_**2 + I2_ + m2 * (l1_**2 + r2_**2 + 2 * l1_ * r2_ * c2)
    m12 = I2_ + m2 * (r2_**2 + l1_ * r2_ * c2)
    return sp.Matrix([[m11, m12], [m12, I2_ + m2 * r2_**2]])


def _kinetic():
    """T of the arm from König's theorem with the raw centre-of-mass velocities."""
    p1 = sp.Matrix([r1 * c1, r1 * sp.sin(th1)])
    p2 = sp.Matrix([l1 * c1 + r2 * c12, l1 * sp.sin(th1) + r2 * sp.sin(th1 + th2)])
    v1, v2 = p1.diff(t), p2.diff(t)
    return (m1 * v1.dot(v1) + I1 * w1**2 + m2 * v2.dot(v2) + I2 * (w1 + w2)**2) / 2


def test_mass_matrix_accepts_right_answers():
    plain = {s: sp.Symbol(s.name) for s in (m1, l1, r1, I1, m2, r2, I2)}
    for answer in [_M(), rd.models.planar_arm(2).mass_matrix,
                   sp.hessian(_kinetic(), [w1, w2]),             # raw, unsimplified
                   _M().applyfunc(sp.expand),
                   _M().xreplace(plain),                        # symbols without assumptions
                   [[_M()[0, 0], _M()[0, 1]], [_M()[1, 0], _M()[1, 1]]]]:   # nested lists
        fb = ex.mass_matrix.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (_M(I1_=I1 + m1 * r1**2, I2_=I2 + m2 * r2**2), "counts that part twice"),
    (_M(I2_=I2 + m2 * r2**2), "link 2"),
    (_M(r1_=0), "not about joint 1"),
    (_M(r2_=l2), "l2 where the centre-of-mass distance r2 belongs"),
    (_M(r1_=l1), "l1 where the centre-of-mass distance r1 belongs"),
    (_M(l1_=r1), "r1 where the link length l1 belongs"),
    (_M() - I2 * sp.Matrix([[1, 1], [1, 0]]), "θ̇1 + θ̇2"),
    (_M() + sp.Matrix([[0, _M()[0, 1]], [_M()[1, 0], 0]]), "twice too large"),
    (_M().T.subs(c2, sp.sin(th2)), "differ"),
    (_M()[:, 0], "column of 2"),
])
def test_mass_matrix_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.mass_matrix.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_mass_matrix_expected_agrees_with_newton_euler():
    tau = newton_euler_tau()
    M_ne = sp.Matrix(2, 2, lambda i, j: tau[i].diff([a1, a2][j]))
    assert vanishes(M_ne - ex.mass_matrix.expected())


# -- 4.2 the Coriolis matrix ---------------------------------------------------------------

def _C():
    return sp.Matrix([[-b * s2 * w2, -b * s2 * (w1 + w2)], [b * s2 * w1, 0]])


def _christoffel_C(M):
    q, qd = [th1, th2], [w1, w2]
    gam = [[[(M[k, j].diff(q[i]) + M[k, i].diff(q[j]) - M[i, j].diff(q[k])) / 2
             for j in range(2)] for i in range(2)] for k in range(2)]
    return sp.Matrix(2, 2, lambda k, j: sum(gam[k][i][j] * qd[i] for i in range(2)))


def test_coriolis_matrix_accepts_right_answers():
    for answer in [_C(), rd.models.planar_arm(2).coriolis_matrix, _christoffel_C(_M()),
                   _C().applyfunc(sp.expand),
                   sp.Matrix([[-l1 * m2 * r2 * s2 * w2, -l1 * m2 * r2 * s2 * w1
                               - l1 * m2 * r2 * s2 * w2], [l1 * m2 * r2 * s2 * w1, 0]])]:
        fb = ex.coriolis_matrix.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (_C().T, "C transposed"),
    (2 * _C(), "the ½ of the Christoffel symbols is missing"),
    (_C().subs(r2, l2), "l2 where the centre-of-mass distance r2 belongs"),
    (sp.Matrix([[0, -b * s2 * w2], [b * s2 * w1, 0]]), "Coriolis term is dropped"),
    (sp.Matrix([[0, -b * s2 * (w1 + w2)], [b * s2 * w1, 0]]), "Coriolis term is halved"),
    (sp.Matrix([[-b * s2 * w2, -b * s2 * w2], [b * s2 * w1, 0]]), "Coriolis term is halved"),
    (sp.Matrix([[-b * s2 * w2, -b * s2 * w1], [0, 0]]), "centrifugal terms"),
    (sp.Matrix([[-2 * b * s2 * w2, -b * s2 * w2], [b * s2 * w1, 0]]),
     "not the one built from the Christoffel symbols"),
    (sp.Matrix([[0, -b * s2 * (2 * w1 + w2)], [b * s2 * w1, 0]]),
     "not the one built from the Christoffel symbols"),
    (-_C(), "sign"),
    (sp.Matrix([[-b * s2 * w2], [b * s2 * w1]]), "column of 2"),
    ("C", "string"),
])
def test_coriolis_matrix_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.coriolis_matrix.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_coriolis_matrix_expected_is_christoffel_skew_and_agrees_with_newton_euler():
    C, M = ex.coriolis_matrix.expected(), ex.mass_matrix.expected()
    assert vanishes(C - _christoffel_C(M))
    N = M.diff(t) - 2 * C
    assert vanishes(N + N.T)
    qd = sp.Matrix([w1, w2])
    at_zero_acc = newton_euler_tau().subs({a1: 0, a2: 0})
    G_ne = at_zero_acc.subs({w1: 0, w2: 0})
    assert vanishes(at_zero_acc - G_ne - C * qd)


def test_coriolis_check_is_fast():
    import time
    start = time.perf_counter()
    ex.coriolis_matrix.check(sp.Matrix([[-2 * b * s2 * w2, -b * s2 * w2], [b * s2 * w1, 0]]))
    assert time.perf_counter() - start < 2.0


# -- 4.3 the gravity vector -------------------------------------------------------------------

def _G(r1_=r1, l1_=l1, r2_=r2):
    return sp.Matrix([g * (m1 * r1_ + m2 * l1_) * c1 + g * m2 * r2_ * c12, g * m2 * r2_ * c12])


def test_gravity_vector_accepts_right_answers():
    V = m1 * g * r1 * sp.sin(th1) + m2 * g * (l1 * sp.sin(th1) + r2 * sp.sin(th1 + th2))
    for answer in [_G(), rd.models.planar_arm(2).gravity_vector,
                   sp.Matrix([V.diff(th1), V.diff(th2)]),
                   [g * m1 * r1 * c1 + g * m2 * (l1 * c1 + r2 * c12), g * m2 * r2 * c12],
                   _G().applyfunc(lambda e: sp.expand(sp.expand_trig(e)))]:
        fb = ex.gravity_vector.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (-_G(), "sign of the gravity term"),
    (_G().subs({c1: sp.sin(th1), c12: sp.sin(th1 + th2)}), "sin and cos are swapped"),
    (_G(r2_=l2), "l2 where the centre-of-mass distance r2 belongs"),
    (_G(l1_=r1), "r1 where the link length l1 belongs"),
    (_G(r1_=l1), "l1 where the centre-of-mass distance r1 belongs"),
    (sp.Matrix([g * m1 * r1 * c1, g * m2 * r2 * c12]), "holds up link 2"),
    (_G().subs(th1 + th2, th2), "relative"),
    (_G().T, "transpose"),
])
def test_gravity_vector_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.gravity_vector.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_gravity_vector_expected_agrees_with_newton_euler_and_statics():
    G_ne = newton_euler_tau().subs({a1: 0, a2: 0}).subs({w1: 0, w2: 0})
    assert vanishes(G_ne - ex.gravity_vector.expected())
    # the stretched arm held horizontal: each weight times its distance from the joint
    level = ex.gravity_vector.expected().subs({th1: 0, th2: 0})
    assert sp.expand(level[0] - g * (m1 * r1 + m2 * (l1 + r2))) == 0


# -- 4.4 the misprints of the uniform-rod equations ------------------------------------------------

ALL = tuple(MISPRINTS)


def _tau_rod():
    tau1 = ((m1 * l1**2 / 3 + m2 * l1**2 + m2 * l2**2 / 3 + m2 * l1 * l2 * c2) * a1
            + (m2 * l2**2 / 3 + m2 * l1 * l2 * c2 / 2) * a2 - m2 * l1 * l2 * s2 * w1 * w2
            - m2 * l1 * l2 * s2 * w2**2 / 2 + (m1 / 2 + m2) * g * l1 * c1
            + m2 * g * l2 * c12 / 2)
    tau2 = ((m2 * l2**2 / 3 + m2 * l1 * l2 * c2 / 2) * a1 + m2 * l2**2 / 3 * a2
            + m2 * l1 * l2 * s2 * w1**2 / 2 + m2 * g * l2 * c12 / 2)
    return sp.Matrix([tau1, tau2])


def test_rod_arm_accepts_right_answers():
    arm = rd.models.planar_arm(2)
    model = arm.equations_of_motion.subs(ROD)
    for answer in [_tau_rod(), model, -_tau_rod(), _tau_rod().applyfunc(sp.expand),
                   [_tau_rod()[0], _tau_rod()[1]]]:
        fb = ex.rod_arm_misprints.check(answer)
        assert fb.passed, fb.message


def _printed(*keys):
    return _rod_tau(keys)


@pytest.mark.parametrize("answer, fragments", [
    (_printed(*ALL), ["exactly as the source prints them"]),
    (_printed("tau1_g2", "tau2_g2"), ["3 of the 5", "g2", "only one gravitational"]),
    (_printed("tau1_acc2", "tau2_acc2", "coriolis"), ["m1 where m2 belongs", "symmetric",
                                                      "cannot appear", "massless link 2"]),
    (_printed("coriolis"), ["4 of the 5", "Coriolis", "m1 where m2 belongs"]),
    (_printed("tau2_acc2"), ["τ2's θ̈2 term has m1"]),
    (_rod_tau(link1_mass=m2), ["were right", "link 1 itself"]),
    (_rod_tau(coriolis_factor=sp.S.Half), ["Coriolis term of τ1 is halved"]),
    (_rod_tau(coriolis_factor=0), ["Coriolis term of τ1 is missing"]),
    (_tau_rod().subs(g, sp.Symbol("g3")), ["g3"]),
    (_tau_rod()[0], ["single formula"]),
])
def test_rod_arm_rejects_mistakes_with_their_hint(answer, fragments):
    fb = ex.rod_arm_misprints.check(answer)
    assert not fb.passed
    for fragment in fragments:
        assert fragment in fb.message


def test_rod_arm_expected_is_the_general_model_for_uniform_rods():
    arm = rd.models.planar_arm(2)
    assert vanishes(arm.equations_of_motion.subs(ROD) - ex.rod_arm_misprints.expected())
    assert vanishes(newton_euler_tau().subs(ROD) - ex.rod_arm_misprints.expected())


def test_the_printed_equations_fail_the_physical_tests_the_exercise_names():
    printed = _printed(*ALL)
    acc = [a1, a2]
    M_printed = sp.Matrix(2, 2, lambda i, j: printed[i].diff(acc[j]))
    assert sp.expand(M_printed[0, 1] - M_printed[1, 0]) != 0          # not symmetric
    assert printed[1].has(m1)                                          # τ2 depends on m1
    velocity = printed.subs({a1: 0, a2: 0, g: 0, sp.Symbol("g2", positive=True): 0})
    assert sp.expand(velocity.subs(m2, 0)) != sp.zeros(2, 1)           # survives m2 = 0
    assert sp.Symbol("g2", positive=True) in printed.free_symbols
    right = ex.rod_arm_misprints.expected()
    assert not right[1].has(m1)
    assert sp.expand(right.subs({a1: 0, a2: 0, g: 0}).subs(m2, 0)) == sp.zeros(2, 1)


def test_the_uniform_rod_arm_conserves_energy_and_matches_newton_euler_numerically():
    P = {"m1": 2.0, "l1": 0.8, "r1": 0.4, "I1": 2.0 * 0.8**2 / 12,
         "m2": 1.0, "l2": 0.6, "r2": 0.3, "I2": 1.0 * 0.6**2 / 12, "g": 9.81}
    num = rd.models.planar_arm(2).numeric(P)
    tr = rd.simulate(num, [0.4, 0.3], [0.0, 0.0], (0, 2))
    assert np.max(np.abs(tr.energy - tr.energy[0])) < 1e-8
    tau = ex.rod_arm_misprints.expected().xreplace(
        {sp.Symbol(k, positive=True): v for k, v in P.items()})
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, (3, 2))
        rates = {a1: qdd[0], a2: qdd[1], w1: qd[0], w2: qd[1]}   # derivatives before angles
        value = tau.xreplace(rates).xreplace({th1: q[0], th2: q[1]})
        expected = np.array([float(v) for v in value])
        assert np.allclose(expected, newton_euler.inverse_dynamics(q, qd, qdd, P), rtol=1e-10)


# -- the student review: the arm's symbols, θ1 in M, rows of 4.4 ----------------------------------

def test_review_the_arm_symbols_give_ordinary_wrong_answers():
    M = ex.mass_matrix.expected()
    fb = ex.mass_matrix.check(M.subs(m2, m1))
    assert fb.status == "incorrect" and "m1 appears where the mass m2 belongs" in fb.message
    assert ex.mass_matrix.check(M + g * sp.ones(2, 2)).status == "incorrect"
    fb = ex.mass_matrix.check(M + sp.cos(th1) * sp.ones(2, 2))
    assert fb.diagnosis == "depends on θ1" and "M cannot depend on θ1" in fb.message
    C = ex.coriolis_matrix.expected().copy()
    C[1, 1] = I2 * w1
    assert ex.coriolis_matrix.check(C).status == "incorrect"
    G = ex.gravity_vector.expected()
    assert "r1 appears where" in ex.gravity_vector.check(G.subs(r2, r1)).message


def test_review_rod_arm_rows_and_equations():
    R = ex.rod_arm_misprints.expected()
    one = sp.Matrix([R[0], -R[1]])
    assert ex.rod_arm_misprints.check(one).passed            # each row is its own equation
    tau1, tau2 = sp.symbols("tau1 tau2")
    assert ex.rod_arm_misprints.check([sp.Eq(tau1, R[0]), sp.Eq(tau2, R[1])]).passed
    fb = ex.rod_arm_misprints.check([sp.Eq(tau1, R[0]), sp.Eq(tau2, 2 * R[1])])
    assert not fb.passed and "row 2: twice" in fb.message
