"""The exercises of lecture 2: right answers pass, known mistakes get their hint.

The expected answers are also checked against physics computed independently:
sympy's own LagrangesMethod, and simulations of the library's models.

The registry, missing answers, giveaways and wrong kinds of answer: test_exercise_registry.py.
"""

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import (
    LagrangesMethod,
    Lagrangian,
    Particle,
    Point,
    ReferenceFrame,
)

import robodyn as rd

t = rd.t
x = rd.dynamicsymbols("x")
xd, xdd = x.diff(t), x.diff(t, 2)
m, k, c, F0, w = sp.symbols("m k c F0 w", positive=True)


@pytest.fixture(scope="module")
def ex():
    return rd.checking.exercises("02")


def by_name(expr):
    """expr with its symbols replaced by this file's symbols of the same name."""
    ours = {s.name: s for s in (m, k, c, F0, w)}
    return expr.xreplace({s: ours[s.name] for s in expr.free_symbols if s.name in ours})


def assert_hint(feedback, words):
    assert not feedback.passed
    assert feedback.status == "incorrect"
    assert words in feedback.message, feedback.message


# -- Exercise 2.1: spring-mass EOM ----------------------------------------------------------------
def test_spring_mass_eom_right_answers(ex):
    a, b = sp.symbols("m k")  # a student's plain symbols are the exercise's m and k
    for answer in [m * xdd + k * x,
                   -k * x - m * xdd,                    # the sides swapped
                   sp.Eq(m * xdd, -k * x),              # Newton's form, as an equation
                   a * x.diff(t, 2) + b * x,
                   sp.Matrix([m * xdd + k * x])]:
        fb = ex.spring_mass_eom.check(answer)
        assert fb.passed, (answer, fb.message)


def test_spring_mass_eom_mistakes(ex):
    assert_hint(ex.spring_mass_eom.check(m * xdd - k * x), "sign of the k x term")
    assert_hint(ex.spring_mass_eom.check(m * xdd + k * x / 2), "½ k x² is k x")
    assert_hint(ex.spring_mass_eom.check(m * xd + k * x), "differentiated with respect to time")
    assert not ex.spring_mass_eom.check(m * xdd + c * xd + k * x).passed  # c is unknown here


def test_spring_mass_eom_is_the_models_and_newtons():
    expected = rd.checking.exercises("02").spring_mass_eom.expected()
    assert sp.expand(rd.models.spring_mass().equations_of_motion[0] - expected) == 0
    newton = m * xdd - (-k * x)  # free-body diagram: the spring force -k x is the only one
    assert sp.expand(newton - expected) == 0


# -- Exercise 2.2: damped EOM ---------------------------------------------------------------------
def test_damped_eom_right_answers(ex):
    for answer in [m * xdd + c * xd + k * x,
                   sp.Eq(m * xdd, -c * xd - k * x),
                   -(m * xdd + c * xd + k * x),
                   sp.Symbol("m") * xdd + sp.Symbol("c") * xd + sp.Symbol("k") * x]:
        fb = ex.damped_eom.check(answer)
        assert fb.passed, (answer, fb.message)


def test_damped_eom_sign_diagnosis(ex):
    # Q = -c x' moved to the wrong side: the classic sign error, in both ways of writing it
    assert_hint(ex.damped_eom.check(m * xdd - c * xd + k * x), "sign of the damping term")
    assert_hint(ex.damped_eom.check(sp.Eq(m * xdd + k * x, c * xd)), "sign of the damping term")


def test_damped_eom_other_mistakes(ex):
    assert_hint(ex.damped_eom.check(m * xdd + k * x), "the damper is missing")
    assert_hint(ex.damped_eom.check(m * xdd + c * x + k * x), "proportional to the velocity")
    assert_hint(ex.damped_eom.check((m - c) * xdd + k * x), "does not belong in the Lagrangian")


def test_damped_eom_agrees_with_sympys_lagranges_method():
    expected = rd.checking.exercises("02").damped_eom.expected()
    N = ReferenceFrame("N")
    P = Point("O").locatenew("P", x * N.x)
    P.set_vel(N, xd * N.x)
    cart = Particle("cart", P, m)
    cart.potential_energy = k * x ** 2 / 2
    lm = LagrangesMethod(Lagrangian(N, cart), [x], forcelist=[(P, -c * xd * N.x)], frame=N)
    reference = lm.form_lagranges_equations()[0]
    model = rd.models.spring_mass(damping=True).equations_of_motion[0]
    assert sp.expand(reference - by_name(expected)) == 0
    assert sp.expand(reference - by_name(model)) == 0


# -- Exercise 2.3: natural frequency --------------------------------------------------------------
def test_natural_frequency_right_answers(ex):
    for answer in [sp.sqrt(k / m), sp.sqrt(k) / sp.sqrt(m), (k / m) ** sp.Rational(1, 2),
                   sp.sqrt(k * m) / m]:
        fb = ex.natural_frequency.check(answer)
        assert fb.passed, (answer, fb.message)


def test_natural_frequency_mistakes(ex):
    assert_hint(ex.natural_frequency.check(sp.sqrt(m / k)), "upside down")
    assert_hint(ex.natural_frequency.check(k / m), "square of the natural frequency")
    assert_hint(ex.natural_frequency.check(sp.sqrt(k / m) / (2 * sp.pi)), "hertz")
    assert_hint(ex.natural_frequency.check(2 * sp.pi * sp.sqrt(m / k)), "period")
    assert not ex.natural_frequency.check(1.01 * sp.sqrt(k / m)).passed  # a near miss


def test_natural_frequency_matches_the_simulated_period():
    values = {"m": 1.7, "k": 23.0}
    wn = float(rd.checking.exercises("02").natural_frequency.expected().subs(
        {m: values["m"], k: values["k"]}))
    tr = rd.simulate(rd.models.spring_mass(), [0.3], [0.0], (0, 10), params=values,
                     t_eval=np.linspace(0, 10, 20001))
    xs = tr.q[:, 0]
    up = np.nonzero((xs[:-1] < 0) & (xs[1:] >= 0))[0]  # upward zero crossings
    crossings = tr.t[up] - xs[up] * (tr.t[up + 1] - tr.t[up]) / (xs[up + 1] - xs[up])
    period = np.mean(np.diff(crossings))
    assert len(crossings) >= 5
    assert period == pytest.approx(2 * np.pi / wn, rel=1e-6)


# -- Exercise 2.4: steady-state amplitude ----------------------------------------------------------
def test_steady_state_amplitude_right_answers(ex):
    for answer in [F0 / sp.sqrt((k - m * w ** 2) ** 2 + (c * w) ** 2),
                   sp.Abs(F0) / sp.sqrt(k ** 2 - 2 * k * m * w ** 2 + m ** 2 * w ** 4
                                        + c ** 2 * w ** 2),
                   (F0 / k) / sp.sqrt((1 - m * w ** 2 / k) ** 2 + (c * w / k) ** 2)]:
        fb = ex.steady_state_amplitude.check(answer)
        assert fb.passed, (answer, fb.message)


def test_steady_state_amplitude_mistakes(ex):
    check = ex.steady_state_amplitude.check
    assert_hint(check(F0 / (k - m * w ** 2)), "the damper is missing")
    assert_hint(check(F0 / sp.sqrt((k + m * w ** 2) ** 2 + (c * w) ** 2)),
                "inertia term has the wrong sign")
    assert_hint(check(F0 / ((k - m * w ** 2) ** 2 + (c * w) ** 2)), "square root is missing")
    assert_hint(check(F0 / k), "static deflection")
    assert not check(F0 / sp.sqrt((k - m * w ** 2) ** 2 + c * w ** 2)).passed


def test_steady_state_amplitude_matches_a_long_simulation():
    values = {"m": 0.8, "k": 5.0, "c": 0.6, "F0": 1.3, "w": 2.1}
    expected = rd.checking.exercises("02").steady_state_amplitude.expected()
    X = float(expected.subs({s: values[s.name] for s in expected.free_symbols}))
    # the transient decays like exp(-c t / (2 m)) = exp(-0.375 t): gone by t = 80
    tail = np.linspace(80, 100, 4001)
    tr = rd.simulate(rd.models.spring_mass(damping=True, forcing=True), [0.5], [0.0],
                     (0, 100), params=values, t_eval=tail)
    basis = np.column_stack([np.cos(values["w"] * tail), np.sin(values["w"] * tail)])
    (A, B), *_ = np.linalg.lstsq(basis, tr.q[:, 0], rcond=None)
    assert np.max(np.abs(basis @ [A, B] - tr.q[:, 0])) < 1e-8  # a pure sinusoid at w
    assert np.hypot(A, B) == pytest.approx(X, rel=1e-8)


def test_generic_diagnoses_and_notebook_symbols():
    x = rd.dynamicsymbols("x")
    m, k, c, F0, w = sp.symbols("m k c F0 w", positive=True)
    ex = rd.checking.exercises("02")
    fb = ex.steady_state_amplitude.check(F0 / sp.sqrt((k - m * w**2) ** 2))
    assert not fb.passed and "damp" in fb.message
    fb = ex.damped_eom.check(m * x.diff(rd.t, 2) + c * x.diff(rd.t) + k * x + sp.Symbol("b"))
    # only the exercise's own symbols are listed (the damped cart has no F0, w)
    assert fb.diagnosis == "unknown symbol" and "are c, k, m and x(t)." in fb.message
    fb = ex.spring_mass_eom.check(m * x.diff(rd.t, 2) + k * sp.Function("y")(rd.t))
    assert fb.diagnosis == "unknown symbol" and "uses y(t)" in fb.message


# -- the student review: an equation divided by a constant ---------------------------------------
def test_review_the_damped_equation_may_be_divided_by_a_constant(ex):
    for answer in [xdd + c / m * xd + k / m * x, sp.Eq(xdd, -(c * xd + k * x) / m),
                   -(xdd + c / m * xd + k / m * x), 3 * (m * xdd + c * xd + k * x)]:
        fb = ex.damped_eom.check(answer)
        assert fb.passed, (answer, fb.message)
    assert "divided by m" in ex.damped_eom.check(xdd + c / m * xd + k / m * x).message
    # a factor on one term only is still wrong, and the known slips keep their hints
    assert not ex.damped_eom.check(xdd + c / m * xd + 2 * k / m * x).passed
    assert_hint(ex.damped_eom.check(xdd - c / m * xd + k / m * x), "sign of the damping term")
    zeta, wn = sp.symbols("zeta omega_n", positive=True)
    fb = ex.damped_eom.check(xdd + 2 * zeta * wn * xd + wn**2 * x)
    assert fb.status == "invalid" and "zeta" in fb.message and "are c, k, m and x(t)." in fb.message


def test_review_the_spring_mass_expression_divided_by_m_is_named(ex):
    for answer in [xdd + k / m * x, sp.Eq(xdd, -k * x / m)]:
        fb = ex.spring_mass_eom.check(answer)
        assert not fb.passed and "you divided by m" in fb.message, fb.message
    assert ex.spring_mass_eom.check(sp.Eq(m * xdd + k * x, sp.Symbol("F"))).passed
    fb = ex.natural_frequency.check(4.0)
    assert "your answer is a number; the exercise asks for a formula in k and m" in fb.message
    fb = ex.spring_mass_eom.check(m * xdd + k * x + sp.Symbol("b"))
    assert "are k, m and x(t)." in fb.message               # not c, F0, w of 2.2 and 2.4
