"""The checked exercises of lecture 5 (constraints and multipliers the page does not work out).

Each expected answer is confirmed independently of the exercise file: by
sympy.physics.mechanics (LagrangesMethod with holonomic constraints, whose multipliers have
the opposite sign of the page's, see `test_sympy_multipliers_have_the_opposite_sign`), by
Newton's second law written out here, and by scipy's solve_ivp. Right answers written in
different ways pass, the listed mistakes fail with their hints, generic slips get a sensible
diagnosis, and missing or malformed answers never raise.
"""

import math
from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me
from scipy.integrate import solve_ivp

import robodyn as rd
from robodyn.checking import NOT_ATTEMPTED

ex = rd.checking.exercises("05")
NOTEBOOK = Path(__file__).resolve().parents[1] / "lectures" / "05_constrained_pendulum.ipynb"

t = rd.t
x, y = rd.dynamicsymbols("x y")
m, g, a, F, alpha, l = sp.symbols("m g a F alpha l", positive=True)
xd, yd = x.diff(t), y.diff(t)
NAMES = ["parabola_jacobian", "parabola_multiplier", "incline_force", "slack_angle",
         "flipped_multiplier"]


def task(number):
    """The markdown text of the task 'Exercise 5.<number>' in the notebook."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    return next(c.source for c in nb.cells
                if c.cell_type == "markdown" and f"Exercise 5.{number} " in c.source)


# -- the independent reference: a particle in the plane by sympy's LagrangesMethod -------------

def particle(constraint, push=(0, 0)):
    """(λ in the page's convention, sympy's λ, the LagrangesMethod) for a point mass m at
    (x, y) with gravity g along -y, a constant applied force `push` and one holonomic
    constraint. sympy writes its equations as ... + Ψᵀλ_sympy = Q, the page as
    ... = τ + Q + Ψᵀλ, so λ = -λ_sympy."""
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", x * N.x + y * N.y)
    P.set_vel(N, xd * N.x + yd * N.y)
    loads = [(P, -m * g * N.y + push[0] * N.x + push[1] * N.y)]
    lm = me.LagrangesMethod(me.Lagrangian(N, me.Particle("p", P, m)), [x, y],
                            hol_coneqs=[constraint], forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    qdd = [x.diff(t, 2), y.diff(t, 2)]
    lam = lm.lam_vec[0]
    second = lm._m_cd * sp.Matrix(qdd) - lm._f_cd       # the constraint differentiated twice
    sol = sp.solve(list(lm.eom) + list(second), qdd + [lam], dict=True)[0]
    return -sol[lam], sol[lam], lm


def test_sympy_multipliers_have_the_opposite_sign():
    # the page: for x² + y² - l² = 0, 2 l λ = -(tension); at the bottom, moving at l θ̇,
    # the tension is m l θ̇² + m g (Newton: the centripetal force plus the weight)
    lam, lam_sympy, _ = particle(x**2 + y**2 - l**2)
    rate = sp.Symbol("w", positive=True)
    at_bottom = {xd: l * rate, yd: 0, x: 0, y: -l}
    assert sp.simplify(lam.subs(at_bottom) + (m * l * rate**2 + m * g) / (2 * l)) == 0
    assert sp.simplify(lam + lam_sympy) == 0
    # and the page's library agrees with that convention
    assert sp.simplify(rd.models.cartesian_pendulum().multipliers[0] - lam) == 0


# -- 5.1 the constraint matrix of the bead ---------------------------------------------------------

def test_parabola_jacobian_expected_is_d_eta_dq():
    eta = y - a * x**2
    psi = sp.Matrix([eta]).jacobian([x, y])
    assert psi == ex.parabola_jacobian.expected_answer()
    # sympy's lam_coeffs are -Ψ (the coefficients of q̇ in the differentiated constraint)
    _, _, lm = particle(eta)
    assert sp.simplify(-lm.lam_coeffs - psi) == sp.zeros(1, 2)
    # Ψ is normal to the wire: its tangent (1, 2 a x) is a velocity the wire allows
    assert sp.expand((psi * sp.Matrix([1, 2 * a * x]))[0]) == 0


@pytest.mark.parametrize("answer", [
    sp.Matrix([[-2 * a * x, 1]]),
    sp.Matrix([y - a * x**2]).jacobian([x, y]),
    [[-a * x - a * x, sp.Integer(1)]],
    np.array([[-2 * a * x, 1]], dtype=object),
])
def test_parabola_jacobian_accepts_right_answers(answer):
    fb = ex.parabola_jacobian.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (sp.Matrix([[-a * x, 1]]), "factor 2 is missing"),
    (sp.Matrix([[1, -2 * a * x]]), "columns are in the wrong order"),
    (sp.Matrix([[2 * a * x, -1]]), "opposite sign"),
    (sp.Matrix([[-2 * a * x, 0]]), "entry for y is missing"),
])
def test_parabola_jacobian_rejects_listed_mistakes_with_their_hint(answer, fragment):
    fb = ex.parabola_jacobian.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


def test_parabola_jacobian_generic_slips_and_shapes():
    fb = ex.parabola_jacobian.check(sp.Matrix([[-2 * a * xd, 1]]))      # a rate for x
    assert not fb.passed and "1 of 2 entries differ" in fb.message
    fb = ex.parabola_jacobian.check([-2 * a * x, 1])                   # a list is a column
    assert not fb.passed and "transpose it" in fb.message
    fb = ex.parabola_jacobian.check(sp.Matrix([[-2 * a * x, 1, 0]]))
    assert not fb.passed and fb.diagnosis == "wrong shape"


# -- 5.2 the multiplier of the bead ----------------------------------------------------------------

LAMBDA = m * (g + 2 * a * xd**2) / (1 + 4 * a**2 * x**2)


def test_parabola_multiplier_expected_agrees_with_lagranges_method():
    lam, _, _ = particle(y - a * x**2)
    on_wire = sp.simplify(lam.subs(yd, 2 * a * x * xd).subs(y, a * x**2))
    assert sp.simplify(on_wire - ex.parabola_multiplier.expected_answer()) == 0


def test_parabola_multiplier_at_the_vertex_is_weight_plus_centripetal_force():
    # Newton at the vertex: N - m g = m v²/ρ, with the radius of curvature ρ = 1/(2a) there
    v = sp.Symbol("v", positive=True)
    normal_force = m * g + m * v**2 * 2 * a
    lam = ex.parabola_multiplier.expected_answer().subs(xd, v).subs(x, 0)
    assert sp.simplify(lam - normal_force) == 0       # Ψ = (0, 1) there: Ψᵀλ = (0, λ)


def test_parabola_multiplier_holds_a_simulated_bead_on_its_wire():
    """The bead, integrated with scipy from Newton's law plus the force Ψᵀλ of the expected λ,
    stays on the wire (a wrong λ lets it leave: the check can fail)."""
    values = {m: 0.3, g: 9.81, a: 1.5}

    def drift(lam_expr):
        lam = sp.lambdify([x, xd], lam_expr.subs(values))

        def rhs(_, s):
            px, py, vx, vy = s
            force = lam(px, vx)
            return [vx, vy, force * (-2 * 1.5 * px) / 0.3, force / 0.3 - 9.81]

        sol = solve_ivp(rhs, (0, 2), [0.5, 1.5 * 0.25, -0.8, 2 * 1.5 * 0.5 * -0.8],
                        rtol=1e-11, atol=1e-12, method="DOP853")
        return np.max(np.abs(sol.y[1] - 1.5 * sol.y[0]**2))

    assert drift(ex.parabola_multiplier.expected_answer()) < 1e-6
    assert drift(m * g / (1 + 4 * a**2 * x**2)) > 1e-2


@pytest.mark.parametrize("answer", [
    LAMBDA,
    (m * g + 2 * m * a * xd**2) / (1 + (2 * a * x)**2),
    sp.apart(LAMBDA, g),
    sp.Eq(sp.Symbol("lambda"), LAMBDA),
])
def test_parabola_multiplier_accepts_right_answers(answer):
    fb = ex.parabola_multiplier.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (m * g / (1 + 4 * a**2 * x**2), "rate term"),
    (m * (g + 2 * a * xd**2), "is not 1/m here"),
    (m * (g - 2 * a * xd**2) / (1 + 4 * a**2 * x**2), "rate term has the wrong sign"),
    (LAMBDA * sp.sqrt(1 + 4 * a**2 * x**2), "size of the force"),
    (-LAMBDA, "wire must hold the bead up"),
])
def test_parabola_multiplier_rejects_listed_mistakes_with_their_hint(answer, fragment):
    fb = ex.parabola_multiplier.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


def test_parabola_multiplier_generic_slips_and_symbols():
    fb = ex.parabola_multiplier.check(m * (g + a * xd**2) / (1 + 4 * a**2 * x**2))
    assert not fb.passed and "half what they should be" in fb.message
    # y and ẏ are to be eliminated: an answer with them is told which symbols to use
    fb = ex.parabola_multiplier.check(m * (g + 2 * a * xd**2) / (1 + 4 * a * y))
    assert fb.status == "invalid" and "uses y(t)" in fb.message
    assert "a, g, m and x(t)" in fb.message


# -- 5.3 the block pushed on the incline -----------------------------------------------------------

NORMAL = sp.Matrix([-sp.sin(alpha), sp.cos(alpha)])
FORCE = (m * g * sp.cos(alpha) + F * sp.sin(alpha)) * NORMAL


def test_incline_force_expected_agrees_with_lagranges_method():
    eta = x * sp.sin(alpha) - y * sp.cos(alpha)
    lam, _, _ = particle(eta, push=(F, 0))
    psi = sp.Matrix([eta]).jacobian([x, y])
    force = sp.simplify(psi.T * lam)
    assert sp.simplify(force - ex.incline_force.expected_answer()) == sp.zeros(2, 1)


def test_incline_force_expected_agrees_with_newton():
    # m s̈ e_t = (F, 0) + (0, -m g) + N e_n, with e_t along the plane and e_n its normal
    s_dd, normal = sp.symbols("s_dd N")
    e_t = sp.Matrix([sp.cos(alpha), sp.sin(alpha)])
    e_n = sp.Matrix([-sp.sin(alpha), sp.cos(alpha)])
    balance = m * s_dd * e_t - sp.Matrix([F, -m * g]) - normal * e_n
    sol = sp.solve(list(balance), [s_dd, normal], dict=True)[0]
    assert sp.simplify(sol[normal] * e_n - ex.incline_force.expected_answer()) == sp.zeros(2, 1)
    assert sp.simplify(sol[normal] - (m * g * sp.cos(alpha) + F * sp.sin(alpha))) == 0


@pytest.mark.parametrize("answer", [
    FORCE,
    [-(m * g * sp.cos(alpha) + F * sp.sin(alpha)) * sp.sin(alpha),
     m * g * sp.cos(alpha)**2 + F * sp.sin(2 * alpha) / 2],
    sp.simplify(FORCE),
    sp.Matrix([-(m * g * sp.sin(2 * alpha) / 2 + F * sp.sin(alpha)**2),
               m * g * (1 + sp.cos(2 * alpha)) / 2 + F * sp.sin(alpha) * sp.cos(alpha)]),
])
def test_incline_force_accepts_right_answers(answer):
    fb = ex.incline_force.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (m * g * sp.cos(alpha) * NORMAL, "push is missing"),
    ((m * g * sp.cos(alpha) - F * sp.sin(alpha)) * NORMAL, "push's component has the wrong"),
    (sp.Matrix([0, m * g]), "does not carry the whole weight"),
    ((m * g * sp.sin(alpha) + F * sp.cos(alpha)) * NORMAL, "components of the forces along"),
    (-FORCE, "points into the plane"),
])
def test_incline_force_rejects_listed_mistakes_with_their_hint(answer, fragment):
    fb = ex.incline_force.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


def test_incline_force_generic_slips_and_shapes():
    fb = ex.incline_force.check(FORCE * 2)
    assert not fb.passed and "twice the right value" in fb.message
    fb = ex.incline_force.check(m * g * sp.cos(alpha) + F * sp.sin(alpha))   # λ's size only
    assert not fb.passed and fb.diagnosis == "wrong shape"
    fb = ex.incline_force.check(FORCE.T)
    assert not fb.passed and "transpose it" in fb.message


# -- 5.4 where the string goes slack ---------------------------------------------------------------

L_STRING, G = 0.8, 9.81


def slack_reference(v0):
    """The angle where the tension of the string, from LagrangesMethod's multiplier of the
    Cartesian pendulum, first reaches zero along a solve_ivp run of θ̈ = -(g/l) sin θ."""
    lam, _, _ = particle(x**2 + y**2 - l**2)
    tension = sp.lambdify([x, y, xd, yd], (-2 * l * lam).subs({m: 1.0, g: G, l: L_STRING}))

    def state(s):
        angle, rate = s
        return (L_STRING * np.sin(angle), -L_STRING * np.cos(angle),
                L_STRING * rate * np.cos(angle), L_STRING * rate * np.sin(angle))

    def slack(_, s):
        return tension(*state(s))

    slack.terminal, slack.direction = True, -1
    sol = solve_ivp(lambda _, s: [s[1], -G / L_STRING * np.sin(s[0])], (0, 5),
                    [0.0, v0 / L_STRING], events=slack, rtol=1e-12, atol=1e-12,
                    method="DOP853")
    return float(sol.y_events[0][0][0])


def test_slack_task_states_the_numbers_used_here():
    text = task(4)
    for fragment in ("l = 0.8$ m", "4.2 to 5.5 m/s", "9.81", "radians", "lambda v0"):
        assert fragment in text
    assert math.sqrt(2 * G * L_STRING) < 4.2 and 5.5 < math.sqrt(5 * G * L_STRING)


@pytest.mark.parametrize("v0", [4.2, 4.8, 5.0, 5.5])
def test_slack_expected_agrees_with_the_simulated_tension(v0):
    expected = ex.slack_angle.expected(v0)
    assert slack_reference(v0) == pytest.approx(expected, rel=1e-8)
    assert np.pi / 2 < expected < np.pi               # above the pivot's height


@pytest.mark.parametrize("answer", [
    lambda v0: np.arccos((2 * 9.81 - v0**2 / 0.8) / (3 * 9.81)),
    lambda v0: math.acos(2 / 3 - v0**2 / (3 * 9.81 * 0.8)),
    lambda v0: np.pi / 2 + np.arcsin((v0**2 / 0.8 - 2 * 9.81) / (3 * 9.81)),
])
def test_slack_accepts_right_answers(answer):
    fb = ex.slack_angle.check(answer)
    assert fb.passed, fb.message


def slack_wrong(kind):
    return {
        "stop": lambda v0: np.arccos(1 - v0**2 / (2 * G * L_STRING)),
        "up": lambda v0: np.arccos((v0**2 / L_STRING - 2 * G) / (3 * G)),
        "deg": lambda v0: np.degrees(np.arccos((2 * G - v0**2 / L_STRING) / (3 * G))),
        "rate": lambda v0: np.arccos((2 * G - v0**2 * L_STRING) / (3 * G)),
    }[kind]


@pytest.mark.parametrize("kind, fragment", [
    ("stop", "come to rest if a rigid rod held it"),
    ("up", "upward vertical"),
    ("deg", "returns degrees"),
    ("rate", "θ̇ = v0 / l"),
])
def test_slack_rejects_listed_mistakes_with_their_hint(kind, fragment):
    fb = ex.slack_angle.check(slack_wrong(kind))
    assert not fb.passed and fragment in fb.message, fb.message


@pytest.mark.parametrize("answer, status, fragment", [
    (lambda v0: np.arccos((2 * 9.8 - v0**2 / 0.8) / (3 * 9.8)) * 1.001, "incorrect", "differ"),
    (lambda v0: -np.arccos((2 * 9.81 - v0**2 / 0.8) / (3 * 9.81)), "incorrect", "sign"),
    (lambda v0, l: 1.0, "invalid", "arguments"),
    (lambda v0: 1 / 0, "invalid", "raised ZeroDivisionError"),
    (1.98, "invalid", "a Python function of (v0)"),
    ("np.arccos(v0)", "invalid", "a Python function"),
    ({"v0": 1.98}, "invalid", "a Python function"),
    (lambda v0: [1.0, 2.0], "invalid", "value(s)"),
])
def test_slack_rejects_slips_and_malformed_answers(answer, status, fragment):
    fb = ex.slack_angle.check(answer)
    assert not fb.passed and fb.status == status and fragment in fb.message, fb.message


# -- 5.5 the multiplier of l - √(x² + y²) = 0 ------------------------------------------------------

STATE = {"m": 0.5, "l": 1.2, "g": 9.81, "theta": math.radians(110), "rate": 2.5}


def flipped_reference():
    lam, _, _ = particle(l - sp.sqrt(x**2 + y**2))
    th, w, length = STATE["theta"], STATE["rate"], STATE["l"]
    values = {xd: length * w * math.cos(th), yd: length * w * math.sin(th)}
    where = {x: length * math.sin(th), y: -length * math.cos(th),
             m: STATE["m"], l: length, g: STATE["g"]}
    return float(lam.subs(values).subs(where))


def test_flipped_task_states_the_numbers_used_here():
    text = task(5)
    for fragment in ("0.5 kg", "1.2 m", "110°", "2.5", "9.81", "three significant", "in N"):
        assert fragment in text


def test_flipped_expected_agrees_with_lagranges_method_and_the_library():
    expected = ex.flipped_multiplier.expected_answer()
    assert flipped_reference() == pytest.approx(expected, rel=1e-12)
    # the library's constrained system with this η gives the same multiplier
    system = rd.LagrangianSystem([x, y], m * (xd**2 + yd**2) / 2, m * g * y,
                                 constraints=[l - sp.sqrt(x**2 + y**2)])
    num = system.numeric({"m": STATE["m"], "l": STATE["l"], "g": STATE["g"]})
    th, w, length = STATE["theta"], STATE["rate"], STATE["l"]
    lam = num.constraints.multipliers([length * math.sin(th), -length * math.cos(th)],
                                      [length * w * math.cos(th), length * w * math.sin(th)])
    assert lam[0] == pytest.approx(expected, rel=1e-9)
    assert expected > 0                       # the rod pulls; λ is the tension itself


@pytest.mark.parametrize("answer", [2.07, 2.072, 2.0723911969875948, np.float64(2.07),
                                    0.5 * 1.2 * 2.5**2 - 0.5 * 9.81 * math.sin(math.radians(20))])
def test_flipped_accepts_the_value_to_three_figures(answer):
    fb = ex.flipped_multiplier.check(answer)
    assert fb.passed, fb.message
    assert "3 significant figures, in N" in fb.message


@pytest.mark.parametrize("answer", [2.06, 2.08])
def test_flipped_rejects_one_unit_off_in_the_last_figure(answer):
    fb = ex.flipped_multiplier.check(answer)
    assert not fb.passed and fb.diagnosis == "close", fb.message


def test_flipped_too_coarse_says_so():
    fb = ex.flipped_multiplier.check(2.1)
    assert not fb.passed and "rounded too coarsely" in fb.message


@pytest.mark.parametrize("answer, fragment", [
    (-2.07, "the sign is flipped"),
    (5.43, "above the pivot's height"),
    (3.75, "weight's component along the rod is missing"),
    (0.863, "with its sign flipped"),
    (-0.863, "the exercise writes the constraint as l − √(x² + y²)"),
    (0.5 * 1.2 * 2.5**2 + 0.5 * 9.81 * math.cos(110), "take radians"),
    (0.00207, "in kN"),
    (2 * 2.0724, "twice the right value"),
])
def test_flipped_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.flipped_multiplier.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- every exercise: missing and malformed answers ------------------------------------------------

def test_every_exercise_is_set_up_and_named_as_in_the_notebook():
    assert sorted(dir(ex)) == sorted(NAMES)
    for name in NAMES:
        getattr(ex, name).key()          # raises if the key cannot be made
        assert getattr(ex, name).hint() and getattr(ex, name).solution()


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("answer", [None, NOT_ATTEMPTED])
def test_missing_answers_are_not_attempted(name, answer):
    assert getattr(ex, name).check(answer).status == "not attempted"


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("answer", ["[-2*a*x, 1]", {"answer": 1}])
def test_strings_and_dicts_are_invalid(name, answer):
    fb = getattr(ex, name).check(answer)
    assert fb.status == "invalid" and fb.diagnosis != "misconfigured", fb.message


@pytest.mark.parametrize("name, answer", [
    ("parabola_jacobian", sp.Matrix([[-2 * a * x, 1], [0, 0]])),
    ("parabola_multiplier", [LAMBDA, LAMBDA]),
    ("incline_force", [FORCE[0], FORCE[1], 0]),
    ("flipped_multiplier", [2.07, 2.07]),
])
def test_wrong_shapes_are_refused_with_a_message(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed
    assert fb.status in ("invalid", "incorrect") and "expected" in fb.message, fb.message
    assert fb.diagnosis != "misconfigured"


def test_numbers_are_refused_for_formulas_and_formulas_for_numbers():
    fb = ex.parabola_multiplier.check(9.81)
    assert not fb.passed and "is a number" in fb.message
    fb = ex.flipped_multiplier.check(m * l)
    assert fb.status == "invalid" and "wants a number" in fb.message


def test_hints_do_not_give_the_answers_away():
    assert "2.07" not in ex.flipped_multiplier.hint()
    assert "arccos" not in ex.slack_angle.hint()
    assert "1 + 4 a² x²" not in ex.parabola_multiplier.hint()


@pytest.mark.parametrize("name", NAMES)
def test_every_listed_mistake_fails_with_its_own_hint(name):
    exercise = getattr(ex, name)
    mistakes = exercise.mistakes() if callable(getattr(exercise, "mistakes", None)) else \
        getattr(exercise, "mistakes", None) or {}
    for hint, wrong in mistakes.items():
        fb = exercise.check(wrong)
        assert not fb.passed and fb.message == f"Not yet: {hint}", (hint, fb.message)
