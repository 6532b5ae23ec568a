"""The checked exercises of lecture 5 (the constrained pendulum).

Right answers written in different ways pass, the known mistakes fail with their specific
hint, and each expected answer is confirmed independently (the model's Jacobian, a
simulation, the numeric multipliers).

The registry, missing answers, giveaways and wrong kinds of answer: test_exercise_registry.py.
"""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn.checking.lecture05 import PASS_BOTTOM

ex = rd.checking.exercises("05")
t = rd.t
x, y = rd.dynamicsymbols("x y")
m, l, g = sp.symbols("m l g", positive=True)
th0 = sp.Symbol("theta_0", positive=True)


# -- 5.1 -------------------------------------------------------------------------------------
@pytest.mark.parametrize("answer", [
    [2 * x, 2 * y],
    sp.Matrix([[2 * x, 2 * y]]),
    sp.Matrix([2 * x, 2 * y]),                                   # written as a column
    sp.Matrix([x ** 2 + y ** 2 - l ** 2]).jacobian([x, y]),
    (2 * x, y + y),
])
def test_constraint_jacobian_accepts_right_answers(answer):
    fb = ex.constraint_jacobian.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    ([x, y], "factor 2 is missing"),
    ([2 * x.diff(t), 2 * y.diff(t)], "time derivatives"),
    ([2 * x - 2 * l, 2 * y - 2 * l], "constant parameter"),
    ([2 * y, 2 * x], "swapped"),
    ([2 * x, 2 * y, 0], "a row of 2 is expected"),
    ([2 * x, -2 * y], "entries differ from the right answer"),
])
def test_constraint_jacobian_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.constraint_jacobian.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_constraint_jacobian_expected_is_the_models():
    model = rd.models.cartesian_pendulum()
    assert model.constraint_jacobian == ex.constraint_jacobian.expected()


# -- 5.2 -------------------------------------------------------------------------------------
@pytest.mark.parametrize("answer", [
    m * g * (3 - 2 * sp.cos(th0)),
    m * g + 2 * m * g * (1 - sp.cos(th0)),
    3 * m * g - 2 * m * g * sp.cos(th0),
    sp.Symbol("m") * sp.Symbol("g") * (3 - 2 * sp.cos(sp.Symbol("theta_0"))),
])
def test_tension_accepts_right_answers(answer):
    fb = ex.tension_at_bottom.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (m * g, "tension of a bob at rest"),
    (m * g * (2 - sp.cos(th0)), "speed at the bottom is too small"),
    (m * g * (1 + 2 * sp.cos(th0)), "the height the bob falls"),
    (-m * g * (3 - 2 * sp.cos(th0)) / (2 * l), "multiplier λ"),
    (m * g * sp.cos(th0), "tension at the release point"),
    (m * g * (3 - sp.cos(th0)), "differs from the right answer"),
])
def test_tension_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.tension_at_bottom.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_tension_expected_matches_the_simulated_multiplier_at_the_bottom():
    p = {"m": 0.7, "l": 1.1, "g": 9.81}
    angle = 1.9
    tr = rd.simulate(rd.models.cartesian_pendulum(),
                     [p["l"] * np.sin(angle), -p["l"] * np.cos(angle)], [0.0, 0.0], (0, 3),
                     params=p, t_eval=np.linspace(0, 3, 30001))
    bottom = np.argmin(tr.q[:, 1])                    # the lowest sample, θ ≈ 0
    assert abs(tr.q[bottom, 0]) < 1e-3
    T_sim = np.linalg.norm(tr.constraint_forces[bottom])
    values = {m: p["m"], l: p["l"], g: p["g"], th0: angle}
    assert T_sim == pytest.approx(float(ex.tension_at_bottom.expected().subs(values)), rel=1e-6)


# -- 5.3 -------------------------------------------------------------------------------------
def test_multiplier_value_numbers_are_the_notebooks():
    assert PASS_BOTTOM == {"m": 1.0, "l": 0.8, "g": 9.81, "omega": 3.0}


@pytest.mark.parametrize("answer", [
    -(1.0 * 0.8 * 3.0 ** 2 + 1.0 * 9.81) / (2 * 0.8),
    -10.63125,
    sp.Rational(-1701, 160),
    np.float64(-17.01) / 1.6,
])
def test_multiplier_value_accepts_right_answers(answer):
    fb = ex.multiplier_value.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (17.01, "that is the tension itself"),
    (-17.01, "the size is off"),
    (10.63125, "the sign is off"),
    (-9.81 / 1.6, "centripetal part"),
    (-(0.8 * 3.0 + 9.81) / 1.6, "θ̇ squared"),
    (-10.63, "close (0.012 % off) but not exact"),           # rounded
])
def test_multiplier_value_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.multiplier_value.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_multiplier_value_expected_is_the_numeric_closed_form():
    p = PASS_BOTTOM
    num = rd.models.cartesian_pendulum().numeric({k: p[k] for k in "mlg"})
    lam = num.constraints.multipliers([0.0, -p["l"]], [p["l"] * p["omega"], 0.0])
    assert lam[0] == pytest.approx(ex.multiplier_value.expected(), rel=1e-12)


def test_review_jacobian_strings_and_arrays():
    ex = rd.checking.exercises("05")
    x, y = rd.dynamicsymbols("x y")
    fb = ex.constraint_jacobian.check(["2*x", "2*y"])
    assert fb.status == "invalid" and "string" in fb.message
    assert ex.constraint_jacobian.check(np.array([2 * x, 2 * y], dtype=object)).passed
    fb = ex.multiplier_value.check(sp.Symbol("m"))
    assert "wants a number" in fb.message
