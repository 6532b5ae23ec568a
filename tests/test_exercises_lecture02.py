"""The exercises of lecture 2 (one-degree-of-freedom systems).

Every expected answer is verified against a computation that does not use it: sympy's
LagrangesMethod on a particle built from scratch (springs from the lengths between their
anchors, gravity as an applied force), Newton's law with the spring forces from geometry, the
eigenvalues of a two-mass chain whose middle mass tends to zero, and numerical integration
with scipy's solve_ivp (the free response, and a long forced run whose steady state is fitted
by least squares). Then: right answers pass however they are written, every listed mistake
fails with its own hint, generic slips are named, and missing or malformed answers get "not
attempted" or "invalid" without raising.
"""

import importlib.util
import time
from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me
from scipy.integrate import solve_ivp

import robodyn as rd

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "lectures" / "02_one_dof_systems.ipynb"

ex = rd.checking.exercises("02")
t = rd.t
x = rd.dynamicsymbols("x")
xd, xdd = x.diff(t), x.diff(t, 2)
m, k, c, g = sp.symbols("m k c g", positive=True)
k1, k2, Y = sp.symbols("k1 k2 Y", positive=True)
w = sp.Symbol("omega", positive=True)      # the driving frequency ω
beta = sp.Symbol("beta", positive=True)
BY_NAME = {s.name: s for s in (m, k, c, g, k1, k2, w, Y, beta)}


def _exercise_module():
    path = ROOT / "lectures" / "exercises" / "lecture02.py"
    spec = importlib.util.spec_from_file_location("lecture02_exercises_under_test", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MODULE = _exercise_module()


def ours(expr):
    """expr with its symbols (and x(t)) replaced by this file's, matched by name."""
    swap = {s: BY_NAME[s.name] for s in expr.free_symbols if s.name in BY_NAME}
    return expr.xreplace(swap)


def expected(name):
    return getattr(ex, name).expected_answer()


def mistakes(name):
    return getattr(ex, name).mistake_answers()


def assert_hint(feedback, hint):
    assert not feedback.passed, feedback.message
    assert feedback.status == "incorrect", feedback
    assert hint in feedback.message, feedback.message


def assert_malformed_answers_are_handled(check):
    for answer in (None, rd.checking.NOT_ATTEMPTED):
        assert check(answer).status == "not attempted"
    for answer in ("m*x'' + k*x", {"x": 1.0}, object()):
        fb = check(answer)
        assert not fb.passed and fb.status == "invalid", (answer, fb)


def same_equation(a, b):
    """a = 0 and b = 0 are the same equation: a is a nonzero constant multiple of b."""
    ratio = sp.simplify(a / b)
    return ratio != 0 and not ratio.has(x) and not ratio.has(t)


def spring_force(position, anchor, stiffness, rest):
    """The force of a spring from `anchor` to `position` (1-D), from its length."""
    length = sp.sqrt((position - anchor) ** 2)
    return -stiffness * (length - rest) * (position - anchor) / length


# -- Exercise 2.1: the cart between two springs ----------------------------------------------------

def test_two_springs_eom_agrees_with_lagranges_method_and_newton():
    L1, L2 = sp.symbols("L1 L2", positive=True)    # rest lengths; the walls at -L1 and +L2
    N = me.ReferenceFrame("N")
    P = me.Point("O").locatenew("P", x * N.x)
    P.set_vel(N, xd * N.x)
    cart = me.Particle("cart", P, m)
    left, right = x + L1, L2 - x                   # the spring lengths (both positive near 0)
    cart.potential_energy = k1 * (left - L1) ** 2 / 2 + k2 * (right - L2) ** 2 / 2
    lm = me.LagrangesMethod(me.Lagrangian(N, cart), [x], forcelist=[(P, -c * xd * N.x)],
                            frame=N)
    reference = lm.form_lagranges_equations()[0]
    assert same_equation(ours(expected("two_springs_eom")), reference)
    # Newton, with each spring's force from its own length, near x = 0 (lengths positive)
    forces = spring_force(x, -L1, k1, L1) + spring_force(x, L2, k2, L2) - c * xd
    newton = m * xdd - forces
    values = {L1: 0.7, L2: 0.9, x: 0.13, xd: -0.4, xdd: 0.25, m: 1.3, c: 0.2, k1: 3.0, k2: 5.0}
    gap = (newton - expected("two_springs_eom")).subs(values)
    assert abs(float(gap)) < 1e-12


def test_two_springs_eom_right_answers_pass():
    check = ex.two_springs_eom.check
    for answer in [m * xdd + c * xd + (k1 + k2) * x,
                   sp.Eq(m * xdd, -k1 * x - k2 * x - c * xd),
                   -(m * xdd + c * xd + k1 * x + k2 * x),
                   xdd + c / m * xd + (k1 + k2) / m * x,
                   sp.Matrix([m * xdd + c * xd + (k1 + k2) * x])]:
        fb = check(answer)
        assert fb.passed, (answer, fb.message)


@pytest.mark.parametrize("hint", list(MODULE._two_mistakes()))
def test_two_springs_eom_listed_mistakes_fail_with_their_hint(hint):
    assert_hint(ex.two_springs_eom.check(MODULE._two_mistakes()[hint]), hint)


def test_two_springs_eom_generic_slips():
    check = ex.two_springs_eom.check
    fb = check(m * xdd - c * xd + (k1 + k2) * x)
    assert fb.diagnosis == "damping sign" and "opposes the velocity" in fb.message
    fb = check(m * xdd + (k1 + k2) * x)
    assert fb.diagnosis == "damping missing"
    fb = check(m * xdd + c * xd + (k1 + k2) * x + sp.Symbol("q"))
    assert fb.status == "invalid" and "c, k1, k2, m and x(t)" in fb.message
    assert not check(m * xdd + c * xd + k * x).passed       # the page's single spring
    assert not check(m * xdd + c * xd + (k1 + 1.01 * k2) * x).passed


def test_two_springs_eom_malformed_answers():
    assert_malformed_answers_are_handled(ex.two_springs_eom.check)
    fb = ex.two_springs_eom.check(sp.Matrix([m * xdd, k1 * x]))
    assert not fb.passed and fb.diagnosis == "wrong shape"


# -- Exercise 2.2: the block on a slope ------------------------------------------------------------

def slope_reference():
    """The block on the slope from LagrangesMethod: gravity an applied force, x down the slope."""
    N = me.ReferenceFrame("N")
    down_slope = sp.cos(beta) * N.x - sp.sin(beta) * N.y
    P = me.Point("O").locatenew("P", x * down_slope)
    P.set_vel(N, xd * down_slope)
    block = me.Particle("block", P, m)
    block.potential_energy = k * x**2 / 2
    lm = me.LagrangesMethod(me.Lagrangian(N, block), [x], forcelist=[(P, -m * g * N.y)],
                            frame=N)
    return lm.form_lagranges_equations()[0]


def test_incline_eom_agrees_with_lagranges_method():
    assert same_equation(ours(expected("incline_eom")), slope_reference())


def test_incline_eom_limits_level_ground_and_hanging_spring():
    eom = expected("incline_eom")
    assert sp.simplify(eom.subs(beta, 0) - (m * xdd + k * x)) == 0
    assert sp.simplify(eom.subs(beta, sp.pi / 2) - (m * xdd + k * x - m * g)) == 0


def test_incline_eom_right_answers_pass():
    check = ex.incline_eom.check
    for answer in [m * xdd + k * x - m * g * sp.sin(beta),
                   sp.Eq(m * xdd, m * g * sp.sin(beta) - k * x),
                   xdd + k / m * x - g * sp.sin(beta),
                   m * xdd + k * x - m * g * sp.cos(sp.pi / 2 - beta),
                   k * (x - m * g * sp.sin(beta) / k) + m * xdd]:
        fb = check(answer)
        assert fb.passed, (answer, fb.message)


@pytest.mark.parametrize("hint", list(MODULE._incline_mistakes()))
def test_incline_eom_listed_mistakes_fail_with_their_hint(hint):
    assert_hint(ex.incline_eom.check(MODULE._incline_mistakes()[hint]), hint)


def test_incline_eom_generic_slips():
    check = ex.incline_eom.check
    fb = check(m * xdd + k * x - m * g * beta)
    assert "small-angle" in fb.message
    fb = check(m * xdd + k * x / 2 - m * g * sp.sin(beta))
    assert not fb.passed and "half" in fb.message
    assert not check(m * xdd + k * x - 1.01 * m * g * sp.sin(beta)).passed


def test_incline_eom_malformed_answers():
    assert_malformed_answers_are_handled(ex.incline_eom.check)


# -- Exercise 2.3: two springs, one below the other ----------------------------------------------

def test_series_stiffness_from_a_massless_junction():
    # the junction between the springs carries no mass: the same force F in both springs,
    # whose stretches add up to the displacement x of the hanging mass
    F, s1, s2, X = sp.symbols("F s1 s2 X", positive=True)
    sol = sp.solve([sp.Eq(F, k1 * s1), sp.Eq(F, k2 * s2), sp.Eq(s1 + s2, X)], [F, s1, s2],
                   dict=True)[0]
    k_eq = sp.simplify(sol[F] / X)
    data = MODULE.HANGING
    value = float(k_eq.subs({k1: data["k1"], k2: data["k2"]}))
    assert value == pytest.approx(8.0, rel=1e-12)
    assert np.sqrt(value / data["m"]) == pytest.approx(expected("series_frequency"), rel=1e-12)


def test_series_frequency_is_the_low_mode_of_a_chain_with_a_vanishing_middle_mass():
    # ceiling - k1 - junction (mass eps) - k2 - mass m; gravity only shifts the equilibrium
    data = MODULE.HANGING
    lows = []
    for eps in (1e-4, 1e-6, 1e-8):
        M = np.diag([eps, data["m"]])
        K = np.array([[data["k1"] + data["k2"], -data["k2"]], [-data["k2"], data["k2"]]])
        lows.append(np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(M, K)).real)))
    assert lows[-1] == pytest.approx(expected("series_frequency"), rel=1e-7)
    assert abs(lows[-1] - lows[0]) < abs(lows[0] - expected("series_frequency")) + 1e-9


def test_series_frequency_rounding():
    check = ex.series_frequency.check
    for answer in (3.16, 3.162, 3.1623, np.sqrt(10.0)):
        fb = check(answer)
        assert fb.passed, (answer, fb.message)
    assert "rad/s" in check(3.16).message
    for answer in (3.15, 3.17):                     # one unit off in the third figure
        assert not check(answer).passed, answer
    fb = check(3.2)
    assert not fb.passed and fb.diagnosis == "too coarse" and "too coarsely" in fb.message


@pytest.mark.parametrize("hint", list(MODULE._series_mistakes()))
def test_series_frequency_listed_mistakes_fail_with_their_hint(hint):
    value = MODULE._series_mistakes()[hint]
    assert f"{value:.3g}" != f"{expected('series_frequency'):.3g}"
    assert_hint(ex.series_frequency.check(round(value, 3)), hint)


def test_series_frequency_unit_slips_and_the_pages_numbers():
    check = ex.series_frequency.check
    wn = expected("series_frequency")
    assert "in Hz" in check(round(wn / (2 * np.pi), 3)).message
    assert "in rpm" in check(round(wn * 60 / (2 * np.pi), 2)).message
    for page_value in (4.0, 1.570796, 0.8348, 19.1652):   # printed by the lecture: all fail
        assert not check(page_value).passed


def test_series_frequency_malformed_answers():
    check = ex.series_frequency.check
    assert_malformed_answers_are_handled(check)
    assert check([3.16, 5.0]).status == "invalid"
    fb = check(sp.sqrt(k / m))
    assert fb.status == "invalid" and "number" in fb.message


# -- Exercise 2.4: the free response on the slope --------------------------------------------------

def simulated_slope(x0, v0, times):
    data = MODULE.SLOPE
    mass, stiff, damp = data["m"], data["k"], data["c"]
    pull = mass * data["g"] * np.sin(data["beta"])

    def newton(_, y):                        # m ẍ = -k x - c ẋ + m g sin β
        return [y[1], (-stiff * y[0] - damp * y[1] + pull) / mass]

    sol = solve_ivp(newton, (0.0, times[-1]), [x0, v0], t_eval=times, rtol=1e-12, atol=1e-13,
                    method="DOP853")
    return sol.y[0]


@pytest.mark.parametrize("x0, v0", [(0.0, 0.0), (0.3, -1.2), (-0.25, 0.8), (0.1962, 0.0)])
def test_incline_free_response_matches_a_simulation(x0, v0):
    times = np.linspace(0.0, 4.0, 401)
    fn = ex.incline_free_response.expected
    assert np.allclose(fn(times, x0, v0), simulated_slope(x0, v0, times), rtol=0, atol=1e-9)


def test_incline_free_response_is_dsolves():
    tt, x0, v0 = sp.symbols("tt x0 v0", real=True)
    y = sp.Function("y")
    data = {name: sp.nsimplify(v) for name, v in MODULE.SLOPE.items() if name != "beta"}
    ode = sp.Eq(data["m"] * y(tt).diff(tt, 2) + data["c"] * y(tt).diff(tt) + data["k"] * y(tt),
                data["m"] * data["g"] * sp.sin(sp.pi / 6))
    sol = sp.dsolve(ode, y(tt), ics={y(0): x0, y(tt).diff(tt).subs(tt, 0): v0}).rhs
    f = sp.lambdify((tt, x0, v0), sol, "numpy")
    rng = np.random.default_rng(3)
    for _ in range(5):
        args = rng.uniform([0, -0.3, -1.5], [4, 0.5, 1.5])
        assert ex.incline_free_response.expected(*args) == pytest.approx(f(*args), abs=1e-12)


def test_incline_free_response_right_answers_pass():
    check = ex.incline_free_response.check
    d, wd = 0.4 * 9.81 * 0.5 / 10, np.sqrt(24)

    def as_def(t, x0, v0):
        s1, s2 = -1 + 1j * wd, -1 - 1j * wd          # the roots of m s² + c s + k
        a = ((v0 - s2 * (x0 - d)) * np.exp(s1 * t) - (v0 - s1 * (x0 - d)) * np.exp(s2 * t))
        return d + (a / (s1 - s2)).real

    for answer in [
        lambda t, x0, v0: d + np.exp(-t) * ((x0 - d) * np.cos(wd * t)
                                            + (v0 + x0 - d) / wd * np.sin(wd * t)),
        as_def,
        lambda t, x0, v0: float(sp.N(d + sp.exp(-t) * ((x0 - d) * sp.cos(wd * t)
                                                       + (v0 + x0 - d) / wd * sp.sin(wd * t)))),
    ]:
        fb = check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("hint", list(MODULE._slope_mistakes()))
def test_incline_free_response_listed_mistakes_fail_with_their_hint(hint):
    assert_hint(ex.incline_free_response.check(MODULE._slope_mistakes()[hint]), hint)


def test_incline_free_response_generic_slips():
    check = ex.incline_free_response.check
    right = ex.incline_free_response.expected
    fb = check(lambda t, x0, v0: -right(t, x0, v0))
    assert fb.diagnosis == "sign"
    fb = check(lambda t, x0, v0: right(t, x0, v0) * (1.0 if t < 2.0 else 1.1))
    assert fb.diagnosis == "partly"
    fb = check(lambda t, x0, v0: right(t, x0, v0) * (1 + 1e-4))    # rounded constants
    assert not fb.passed
    fb = check(lambda t, x0: x0)
    assert fb.status == "invalid" and "(t, x0, v0)" in fb.message


def test_incline_free_response_malformed_answers():
    check = ex.incline_free_response.check
    assert_malformed_answers_are_handled(check)
    fb = check(lambda t, x0, v0: np.array([t, x0]))
    assert fb.status == "invalid" and fb.diagnosis == "wrong shape"
    fb = check(lambda t, x0, v0: 1 / 0)
    assert fb.status == "invalid" and "ZeroDivisionError" in fb.message


# -- Exercise 2.5: the cart on a shaken wall -------------------------------------------------------

def test_shaken_wall_amplitude_by_matching_cos_and_sin():
    A, B = sp.symbols("A B", real=True)
    # Lagrange with the wall's motion in V: V = ½ k (x - Y cos wt)², Q = -c ẋ
    T, V = m * xd**2 / 2, k * (x - Y * sp.cos(w * t)) ** 2 / 2
    L = T - V
    eom = L.diff(xd).diff(t) - L.diff(x) + c * xd
    trial = A * sp.cos(w * t) + B * sp.sin(w * t)
    residual = sp.expand(eom.subs(x, trial).doit())
    sol = sp.solve([residual.coeff(sp.cos(w * t)), residual.coeff(sp.sin(w * t))], [A, B])
    amplitude_sq = sp.simplify(sol[A] ** 2 + sol[B] ** 2)
    assert sp.simplify(amplitude_sq - expected("shaken_wall_amplitude") ** 2) == 0


def test_shaken_wall_amplitude_matches_a_long_simulation():
    values = {"m": 0.8, "k": 5.0, "c": 0.6, "omega": 2.1, "Y": 0.05}

    def newton(time, y):                      # m ẍ = -c ẋ - k (x - Y cos wt)
        wall = values["Y"] * np.cos(values["omega"] * time)
        return [y[1], (-values["c"] * y[1] - values["k"] * (y[0] - wall)) / values["m"]]

    tail = np.linspace(80.0, 100.0, 4001)     # the transient decays like exp(-0.375 t)
    sol = solve_ivp(newton, (0.0, 100.0), [0.02, 0.0], t_eval=tail, rtol=1e-11, atol=1e-13,
                    method="DOP853")
    basis = np.column_stack([np.cos(values["omega"] * tail), np.sin(values["omega"] * tail)])
    (a, b), *_ = np.linalg.lstsq(basis, sol.y[0], rcond=None)
    assert np.max(np.abs(basis @ [a, b] - sol.y[0])) < 1e-9
    X = expected("shaken_wall_amplitude").subs({BY_NAME[n]: v for n, v in values.items()})
    assert np.hypot(a, b) == pytest.approx(float(X), rel=1e-7)


def test_shaken_wall_amplitude_right_answers_pass():
    check = ex.shaken_wall_amplitude.check
    for answer in [k * Y / sp.sqrt((k - m * w**2) ** 2 + (c * w) ** 2),
                   Y / sp.sqrt((1 - m * w**2 / k) ** 2 + (c * w / k) ** 2),
                   k * Y / sp.sqrt(k**2 - 2 * k * m * w**2 + m**2 * w**4 + c**2 * w**2),
                   sp.Eq(sp.Symbol("X"), k * Y * ((k - m * w**2) ** 2 + (c * w) ** 2)
                         ** sp.Rational(-1, 2))]:
        fb = check(answer)
        assert fb.passed, (answer, fb.message)


@pytest.mark.parametrize("hint", list(MODULE._shaken_mistakes()))
def test_shaken_wall_amplitude_listed_mistakes_fail_with_their_hint(hint):
    assert_hint(ex.shaken_wall_amplitude.check(MODULE._shaken_mistakes()[hint]), hint)


def test_shaken_wall_amplitude_generic_slips():
    check = ex.shaken_wall_amplitude.check
    root = sp.sqrt((k - m * w**2) ** 2 + (c * w) ** 2)
    assert check(-k * Y / root).diagnosis is not None
    assert "sign of your whole answer" in check(-k * Y / root).message
    fb = check(k * Y / sp.sqrt((k - m * w**2) ** 2))
    assert fb.diagnosis == "damping missing"
    F0 = sp.Symbol("F0", positive=True)                      # the page's amplitude, in F0
    fb = check(F0 / root)
    assert fb.status == "invalid" and "F0" in fb.message


def test_shaken_wall_amplitude_malformed_answers():
    assert_malformed_answers_are_handled(ex.shaken_wall_amplitude.check)


# -- the notebook's solution cells, speed ---------------------------------------------------------

def test_solution_cells_are_the_answers_and_pass():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    solutions = [c.source for c in nb.cells if "solution" in c.metadata.get("tags", [])]
    assert len(solutions) == 5
    scope = {"sp": sp, "np": np, "t": t, "x": x, **BY_NAME, "w": w}   # w: the symbol ω
    for source in solutions:
        exec(source, scope)
    assert ex.two_springs_eom.check(scope["answer_two"]).passed
    assert ex.incline_eom.check(scope["answer_slope"]).passed
    assert ex.series_frequency.check(scope["answer_wn"]).passed
    assert ex.incline_free_response.check(scope["answer_response"]).passed
    assert ex.shaken_wall_amplitude.check(scope["answer_X"]).passed


def test_the_task_texts_state_the_data_of_the_exercise_file():
    nb = nbformat.read(NOTEBOOK, as_version=4)

    def task(n):
        return next(c.source for c in nb.cells if f"Exercise 2.{n}" in c.source)

    assert MODULE.HANGING == {"m": 0.8, "k1": 12.0, "k2": 24.0, "g": 9.81}
    for text in ("0.8 kg", "12 N/m", "24 N/m", "rad/s", "three significant figures"):
        assert text in task(3), text
    assert MODULE.SLOPE == {"m": 0.4, "k": 10.0, "c": 0.8, "g": 9.81, "beta": np.pi / 6}
    for text in ("$m = 0.4$ kg", "$k = 10$ N/m", r"$\beta = 30°$", "$g = 9.81$",
                 "$c = 0.8$ N·s/m", "lambda t, x0, v0"):
        assert text in task(4), text


def test_every_exercise_compiles_and_checks_fast():
    answers = {"two_springs_eom": m * xdd + k1 * x,
               "incline_eom": m * xdd + k * x,
               "series_frequency": 4.0,
               "incline_free_response": lambda t, x0, v0: x0 * np.cos(5 * t),
               "shaken_wall_amplitude": Y}
    assert sorted(answers) == sorted(e.name for e in ex)
    for name, answer in answers.items():
        getattr(ex, name).key()                          # a set-up error raises here
        start = time.perf_counter()
        fb = getattr(ex, name).check(answer)
        assert time.perf_counter() - start < 1.0, name
        assert fb.diagnosis != "misconfigured" and not fb.passed, (name, fb)
