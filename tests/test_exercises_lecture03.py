"""The checked exercises of lecture 3 (variants of the pendulum the page does not work out).

Each expected answer is confirmed independently of the exercise file: by
sympy.physics.mechanics (LagrangesMethod built here from bodies and forces), by integrating
s² dm, by scipy's elliptic integral and by measuring periods of scipy.integrate.solve_ivp
runs. Right answers written in different ways pass, the listed mistakes fail with their
hints, generic slips get a sensible diagnosis, and missing or malformed answers never raise.
"""

import math
from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me
from scipy.integrate import solve_ivp
from scipy.special import ellipk

import robodyn as rd
from robodyn.checking import NOT_ATTEMPTED

ex = rd.checking.exercises("03")
NOTEBOOK = Path(__file__).resolve().parents[1] / "lectures" / "03_pendulum.ipynb"

t = rd.t
th = rd.dynamicsymbols("theta")
r = rd.dynamicsymbols("r")
m, g, R, l, d, k, l_0 = sp.symbols("m g R l d k l_0", positive=True)
thd, thdd = th.diff(t), th.diff(t, 2)
rdot, rddot = r.diff(t), r.diff(t, 2)
NAMES = ["hoop_eom", "offset_rod_frequency", "composite_period", "spring_pendulum_misprint",
         "period_changes"]


def task(number):
    """The markdown text of the task 'Exercise 3.<number>' in the notebook."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    return next(c.source for c in nb.cells
                if c.cell_type == "markdown" and f"Exercise 3.{number} " in c.source)


# -- independent references: sympy.physics.mechanics -------------------------------------------

def swinging_bodies(bodies, gravity):
    """The equation of motion (= τ) of rigid bodies fixed to one frame that turns by θ about a
    fixed pivot, by sympy's LagrangesMethod. Each body: (mass, d, Izz), its centre of mass at
    d below the pivot along the frame's -y axis when θ = 0 (d < 0: above), Izz about it."""
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (th, N.z))
    O = me.Point("O")
    O.set_vel(N, 0)
    parts, loads = [], []
    for i, (mass, dist, izz) in enumerate(bodies):
        C = O.locatenew(f"C{i}", -dist * B.y)
        C.v2pt_theory(O, N, B)
        parts.append(me.RigidBody(f"b{i}", C, B, mass, (me.inertia(B, 0, 0, izz), C)))
        loads.append((C, -mass * gravity * N.y))
    lm = me.LagrangesMethod(me.Lagrangian(N, *parts), [th], forcelist=loads, frame=N)
    return sp.expand(lm.form_lagranges_equations()[0])


def small_angle_omega(eom):
    """ω of a one-coordinate equation J θ̈ + G(θ) = 0, linearised at θ = 0."""
    inertia = eom.coeff(thdd)
    stiffness = sp.diff(eom.subs(thdd, 0), th).subs(th, 0)
    return sp.sqrt(stiffness / inertia)


def simulated_period(inertia, gravity_torque, theta0, damping=0.0):
    """The period of J θ̈ + c θ̇ + G(θ) = 0 from rest at theta0, measured by solve_ivp
    (the mean spacing of successive downward zero crossings)."""
    def rhs(_, s):
        return [s[1], -(damping * s[1] + gravity_torque(s[0])) / inertia]

    def crossing(_, s):
        return s[0]

    crossing.direction = -1
    guess = 2 * np.pi * np.sqrt(inertia / abs(
        (gravity_torque(1e-6) - gravity_torque(-1e-6)) / 2e-6))
    sol = solve_ivp(rhs, (0, 6.5 * guess), [theta0, 0.0], events=crossing, method="DOP853",
                    rtol=1e-12, atol=1e-12)
    times = sol.t_events[0]
    assert len(times) >= 4
    return float(np.mean(np.diff(times)))


# -- 3.1 the hoop on a nail -----------------------------------------------------------------------

HOOP = 2 * m * R**2 * thdd + m * g * R * sp.sin(th)


def test_hoop_expected_agrees_with_lagranges_method_and_integration():
    phi = sp.Symbol("phi")
    # the ring's inertia about the nail at (0, 0), its centre at (0, -R): ∫ |p|² dm
    px, py = R * sp.sin(phi), -R + R * sp.cos(phi)
    about_nail = sp.integrate(m / (2 * sp.pi) * (px**2 + py**2), (phi, 0, 2 * sp.pi))
    about_centre = sp.integrate(m / (2 * sp.pi) * R**2, (phi, 0, 2 * sp.pi))
    assert sp.simplify(about_nail - 2 * m * R**2) == 0
    eom = swinging_bodies([(m, R, about_centre)], g)
    assert sp.simplify(eom - ex.hoop_eom.expected_answer()) == 0
    assert sp.simplify(eom - HOOP) == 0


@pytest.mark.parametrize("answer", [
    HOOP,
    m * R * (2 * R * thdd + g * sp.sin(th)),
    sp.Eq(sp.Symbol("tau"), 2 * m * R**2 * thdd + m * g * R * sp.sin(th)),
    sp.Eq(2 * m * R**2 * thdd, -m * g * R * 2 * sp.sin(th / 2) * sp.cos(th / 2)),
    -HOOP,                                     # the same equation, sides swapped
])
def test_hoop_accepts_right_answers(answer):
    fb = ex.hoop_eom.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (m * R**2 * thdd + m * g * R * sp.sin(th), "hoop's inertia about its own centre"),
    (m * R**2 * thdd / 2 + m * g * R * sp.sin(th), "inertia of a uniform disk"),
    (3 * m * R**2 * thdd / 2 + m * g * R * sp.sin(th), "disk hung by its rim"),
    (2 * m * R**2 * thdd + 2 * m * g * R * sp.sin(th), "centre of mass, which is the centre"),
    (4 * m * R**2 * thdd + 2 * m * g * R * sp.sin(th), "point mass at the far end"),
])
def test_hoop_rejects_listed_mistakes_with_their_hint(answer, fragment):
    fb = ex.hoop_eom.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message
    assert fb.message == "Not yet: " + fb.diagnosis


@pytest.mark.parametrize("answer, fragment", [
    (2 * m * R**2 * thdd - m * g * R * sp.sin(th), "gravity terms have the wrong sign"),
    (2 * m * R**2 * thdd + m * g * R * th, "small-angle approximation"),
    (2 * m * R**2 * thdd + m * g * R * sp.cos(th), "sin and cos are swapped"),
    (2 * R * thdd + g * sp.sin(th), "you divided by R*m"),
])
def test_hoop_generic_slips_are_diagnosed(answer, fragment):
    fb = ex.hoop_eom.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


# -- 3.2 the rod pivoted off its end --------------------------------------------------------------

OMEGA_ROD = sp.sqrt(12 * g * d / (l**2 + 12 * d**2))


def test_offset_rod_expected_agrees_with_lagranges_method_and_simulation():
    s = sp.Symbol("s")
    about_centre = sp.integrate(m / l * s**2, (s, -l / 2, l / 2))
    about_pivot = sp.integrate(m / l * s**2, (s, d - l / 2, d + l / 2))
    assert sp.simplify(about_pivot - about_centre - m * d**2) == 0     # parallel axes
    eom = swinging_bodies([(m, d, about_centre)], g)
    omega = small_angle_omega(eom)
    assert sp.simplify(omega - ex.offset_rod_frequency.expected_answer()) == 0
    # d = ℓ/2 is the page's rod, √(3g/(2ℓ))
    assert sp.simplify(omega.subs(d, l / 2) - sp.sqrt(3 * g / (2 * l))) == 0
    for values in ({m: 0.7, l: 1.3, d: 0.2, g: 9.81}, {m: 2.0, l: 0.9, d: 0.45, g: 9.81}):
        w = float(ex.offset_rod_frequency.expected_answer().subs(values))
        inertia = float(about_pivot.subs(values))
        weight = float((m * g * d).subs(values))
        period = simulated_period(inertia, lambda q, w_=weight: w_ * np.sin(q), 1e-4)
        assert period == pytest.approx(2 * np.pi / w, rel=1e-6)


@pytest.mark.parametrize("answer", [
    OMEGA_ROD,
    sp.sqrt(g * d / (l**2 / 12 + d**2)),
    sp.sqrt(m * g * d / (m * l**2 / 12 + m * d**2)),      # m cancels
    2 * sp.sqrt(3 * g * d) / sp.sqrt(l**2 + 12 * d**2),
])
def test_offset_rod_accepts_right_answers(answer):
    fb = ex.offset_rod_frequency.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (sp.sqrt(g / d), "point mass at the distance d"),
    (sp.sqrt(12 * g * d / l**2), "inertia about the centre of mass alone"),
    (sp.sqrt(g * d / (l**2 / 3 + d**2)), "inertia about the END"),
    (OMEGA_ROD / (2 * sp.pi), "frequency f = ω_n/(2π) in hertz"),
    (12 * g * d / (l**2 + 12 * d**2), "that is ω_n², not ω_n"),
])
def test_offset_rod_rejects_listed_mistakes_with_their_hint(answer, fragment):
    fb = ex.offset_rod_frequency.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


def test_offset_rod_generic_slips():
    fb = ex.offset_rod_frequency.check(sp.sqrt(12 * g * d / (l**2 + 12 * d**2)) * 2)
    assert not fb.passed and "twice the right value" in fb.message
    fb = ex.offset_rod_frequency.check(2 * sp.pi / OMEGA_ROD)           # the period
    assert not fb.passed and "differs from the right answer" in fb.message


# -- 3.3 the period of the rod with a disk -------------------------------------------------------

def composite_reference():
    """The period from 60°, measured in a solve_ivp run of LagrangesMethod's equation."""
    eom = swinging_bodies([(0.4, 0.3, 0.4 * 0.6**2 / 12), (1.2, 0.6, 0.5 * 1.2 * 0.2**2)],
                          9.81)
    inertia = float(eom.coeff(thdd))
    torque = sp.lambdify(th, eom.subs(thdd, 0))
    return inertia, torque, simulated_period(inertia, torque, math.radians(60))


def test_composite_task_states_the_numbers_used_here():
    text = task(3)
    for fragment in ("0.4 kg", "0.6 m", "1.2 kg", "0.2 m", "60°", "9.81", "three significant",
                     "seconds"):
        assert fragment in text


def test_composite_expected_agrees_with_simulation_and_elliptic_closed_form():
    inertia, torque, measured = composite_reference()
    assert inertia == pytest.approx(0.504, rel=1e-12)
    expected = ex.composite_period.expected_answer()
    assert measured == pytest.approx(expected, rel=1e-8)
    closed = 4 * math.sqrt(inertia / float(torque(math.pi / 2))) * ellipk(math.sin(
        math.radians(30))**2)
    assert closed == pytest.approx(expected, rel=1e-12)
    assert round(expected, 2) == 1.67


@pytest.mark.parametrize("answer", [1.67, 1.6676, 1.668, np.float64(1.6676095462600156),
                                    sp.Float(1.67)])
def test_composite_accepts_the_value_to_three_figures(answer):
    fb = ex.composite_period.check(answer)
    assert fb.passed, fb.message
    assert "3 significant figures, in s" in fb.message


@pytest.mark.parametrize("answer", [1.66, 1.68])
def test_composite_rejects_one_unit_off_in_the_last_figure(answer):
    fb = ex.composite_period.check(answer)
    assert not fb.passed and fb.diagnosis == "close", fb.message


def test_composite_too_coarse_says_so():
    fb = ex.composite_period.check(1.7)
    assert not fb.passed and "rounded too coarsely" in fb.message


def composite_variant(rod=0.048, disk_own=0.024, disk_shift=0.432, small=False, mod=False):
    inertia, weight = rod + disk_own + disk_shift, (0.4 * 0.3 + 1.2 * 0.6) * 9.81
    if small:
        return 2 * math.pi * math.sqrt(inertia / weight)
    arg = math.sin(math.radians(30)) if mod else math.sin(math.radians(30))**2
    return 4 * math.sqrt(inertia / weight) * ellipk(arg)


@pytest.mark.parametrize("answer, fragment", [
    (composite_variant(small=True), "small-angle period"),
    (composite_variant(disk_own=0.0), "treated as a point mass"),
    (composite_variant(rod=0.012), "⅓ m L² (about its end)"),
    (composite_variant(disk_shift=0.0), "parallel-axis theorem"),
    (composite_variant(mod=True), "PARAMETER"),
    (1667.6, "in ms"),
    (2 * 1.6676, "twice the right value"),
    (-1.67, "sign of your number"),
])
def test_composite_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.composite_period.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


def test_composite_small_angle_value_is_measured_too():
    inertia, torque, _ = composite_reference()
    assert simulated_period(inertia, torque, 1e-4) == pytest.approx(
        composite_variant(small=True), rel=1e-6)


# -- 3.4 the pendulum on a spring, find the misprints ---------------------------------------------

SPRING = [m * rddot - m * r * thd**2 - m * g * sp.cos(th) + k * (r - l_0),
          m * r**2 * thdd + 2 * m * r * rdot * thd + m * g * r * sp.sin(th)]
HALF = sp.Rational(1, 2)
PRINTED = [SPRING[0] + HALF * m * r * thd**2, SPRING[1] - 2 * m * g * r * sp.sin(th)]


def spring_pendulum_reference():
    """LagrangesMethod of a particle on a spring: gravity and the spring force as loads."""
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", r * sp.sin(th) * N.x - r * sp.cos(th) * N.y)
    P.set_vel(N, P.pos_from(O).dt(N))
    bob = me.Particle("bob", P, m)
    outward = sp.sin(th) * N.x - sp.cos(th) * N.y      # the unit vector from O to P
    loads = [(P, -m * g * N.y - k * (r - l_0) * outward)]
    lm = me.LagrangesMethod(me.Lagrangian(N, bob), [r, th], forcelist=loads, frame=N)
    return [sp.simplify(e) for e in lm.form_lagranges_equations()]


def test_spring_expected_agrees_with_lagranges_method():
    reference = spring_pendulum_reference()
    expected = ex.spring_pendulum_misprint.expected_answer()
    for mine, theirs, written in zip(expected, reference, SPRING):
        assert sp.simplify(mine - theirs) == 0
        assert sp.simplify(mine - written) == 0


def energy_drift(rows):
    """The relative change of T + V over 5 s of motion under the equations `rows`."""
    values = {m: 0.5, g: 9.81, k: 40.0, l_0: 0.6}
    qdd = sp.solve([e.subs(values) for e in rows], [rddot, thdd], dict=True)[0]
    f = sp.lambdify([r, th, rdot, thd], [qdd[rddot], qdd[thdd]])
    energy = sp.lambdify([r, th, rdot, thd], (m * (rdot**2 + r**2 * thd**2) / 2
                                              - m * g * r * sp.cos(th)
                                              + k * (r - l_0)**2 / 2).subs(values))

    def rhs(_, s):
        return [s[2], s[3], *f(*s)]

    sol = solve_ivp(rhs, (0, 5), [0.8, 0.9, 0.0, 1.0], rtol=1e-11, atol=1e-12,
                    method="DOP853")
    e = [energy(*s) for s in sol.y.T]
    return abs(e[-1] - e[0]) / abs(e[0]), max(abs(v - e[0]) for v in e) / abs(e[0])


def test_spring_corrected_equations_conserve_energy_and_the_printed_ones_do_not():
    assert energy_drift(SPRING)[1] < 1e-8
    assert energy_drift(PRINTED)[1] > 1e-2


def test_spring_task_shows_the_two_errors():
    text = task(4)
    assert r"\tfrac12 m r\dot\theta^2 + m g\cos\theta" in text        # line 4: the ½
    assert r"\partial L/\partial\theta = m g r\sin\theta" in text     # line 6: the sign


@pytest.mark.parametrize("answer", [
    SPRING,
    sp.Matrix(SPRING),
    [sp.Eq(m * rddot, m * r * thd**2 + m * g * sp.cos(th) - k * (r - l_0)),
     sp.Eq(m * r**2 * thdd, -2 * m * r * rdot * thd - m * g * r * sp.sin(th))],
    [-SPRING[0], sp.expand(SPRING[1])],           # a row with its sides swapped
])
def test_spring_accepts_right_answers(answer):
    fb = ex.spring_pendulum_misprint.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (PRINTED, "the printed result"),
    ([SPRING[0], PRINTED[1]], "the θ equation still makes gravity push"),
    ([PRINTED[0], SPRING[1]], "the r equation still has one term too small"),
    ([SPRING[0], SPRING[1] - m * r * rdot * thd], "product rule"),
    ([SPRING[0] + 2 * m * r * thd**2, SPRING[1]], "centrifugal term has the wrong sign"),
])
def test_spring_rejects_listed_mistakes_with_their_hint(answer, fragment):
    fb = ex.spring_pendulum_misprint.check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


def test_spring_generic_slips_and_shapes():
    fb = ex.spring_pendulum_misprint.check([SPRING[0] + 2 * m * g * sp.cos(th), SPRING[1]])
    assert not fb.passed and "one term of row 1 has the wrong sign" in fb.message
    assert "Score: 1/2" in fb.message
    fb = ex.spring_pendulum_misprint.check([SPRING[0] + k * l_0, SPRING[1]])
    assert not fb.passed and "one term of row 1 is missing" in fb.message
    fb = ex.spring_pendulum_misprint.check(sp.Matrix([SPRING]))             # a row
    assert not fb.passed and "transpose it" in fb.message


# -- 3.5 longer, shorter or unchanged -------------------------------------------------------------

def verdict(before, after, tol=1e-9):
    if abs(after - before) <= tol * before:
        return "unchanged"
    return "longer" if after > before else "shorter"


def period_of(eom, values):
    return float(2 * sp.pi / small_angle_omega(eom).subs(values))


def physical_verdicts():
    """Each item of 3.5, decided by periods computed here."""
    out = []
    vals = {m: 1.3, R: 0.4, g: 9.81}
    hoop = swinging_bodies([(m, R, m * R**2)], g)
    disk = swinging_bodies([(m, R, m * R**2 / 2)], g)
    out.append(verdict(period_of(hoop, vals), period_of(disk, vals)))
    light = swinging_bodies([(m, 0.9, 0)], g)
    out.append(verdict(period_of(light, {m: 0.5, g: 9.81}), period_of(light, {m: 1.0, g: 9.81})))
    out.append(verdict(period_of(light, {m: 0.5, g: 9.81}), period_of(light, {m: 0.5, g: 1.62})))
    rod = {m: 0.8, l: 1.1, g: 9.81}
    at_end = swinging_bodies([(m, l / 2, m * l**2 / 12)], g)
    at_quarter = swinging_bodies([(m, l / 4, m * l**2 / 12)], g)
    out.append(verdict(period_of(at_end, rod), period_of(at_quarter, rod)))
    putty = swinging_bodies([(m, l / 2, m * l**2 / 12), (0.3, l / 2, 0)], g)
    out.append(verdict(period_of(at_end, rod), period_of(putty, rod)))
    small = simulated_period(1.0, lambda q: 9.81 * np.sin(q), math.radians(5))
    large = simulated_period(1.0, lambda q: 9.81 * np.sin(q), math.radians(40))
    out.append(verdict(small, large, tol=1e-6))
    free = simulated_period(1.0, lambda q: 9.81 * q, 0.01)
    damped = simulated_period(1.0, lambda q: 9.81 * q, 0.01, damping=0.5)
    out.append(verdict(free, damped, tol=1e-6))
    return out


def test_period_changes_expected_agrees_with_computed_periods():
    assert physical_verdicts() == list(ex.period_changes.expected)


def test_period_changes_task_lists_the_seven_items_in_order():
    text = task(5)
    items = [line.split(". ", 1)[1] for line in text.splitlines() if line[:2] in
             {f"{i}." for i in range(1, 8)}]
    assert len(items) == 7
    assert "3.1" in items[0] and "disk" in items[0]
    assert "twice as heavy" in items[1] and "Moon" in items[2]
    assert "quarter of its length" in items[3] and "putty" in items[4]
    assert "5° to 40°" in items[5] and "damping" in items[6]


RIGHT = ["shorter", "unchanged", "longer", "shorter", "shorter", "longer", "longer"]


@pytest.mark.parametrize("answer", [RIGHT, tuple(RIGHT), [w.upper() for w in RIGHT],
                                    np.array(RIGHT)])
def test_period_changes_accepts_right_answers(answer):
    fb = ex.period_changes.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, status, fragment", [
    (["longer"] * 7, "incorrect", "for every item"),
    (["longer"] + RIGHT[1:], "incorrect", "1 of the 7 items"),
    (RIGHT[:6], "invalid", "there are 7 items"),
    (RIGHT[:6] + ["faster"], "invalid", "Entry 7"),
    ("shorter", "invalid", "single string"),
    ({"1": "shorter"}, "invalid", "dict"),
])
def test_period_changes_rejects_wrong_or_malformed_lists(answer, status, fragment):
    fb = ex.period_changes.check(answer)
    assert not fb.passed and fb.status == status and fragment in fb.message, fb.message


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


@pytest.mark.parametrize("name", ["hoop_eom", "offset_rod_frequency", "composite_period",
                                  "spring_pendulum_misprint"])
@pytest.mark.parametrize("answer", ["2*m*R**2", {"answer": 1}])
def test_strings_and_dicts_are_invalid(name, answer):
    fb = getattr(ex, name).check(answer)
    assert fb.status == "invalid" and fb.diagnosis != "misconfigured", fb.message


@pytest.mark.parametrize("name, answer", [
    ("hoop_eom", [HOOP, HOOP]),
    ("offset_rod_frequency", sp.Matrix([OMEGA_ROD, OMEGA_ROD])),
    ("spring_pendulum_misprint", SPRING[0]),
    ("spring_pendulum_misprint", SPRING + [0]),
    ("composite_period", [1.67, 1.67]),
])
def test_wrong_shapes_are_refused_with_a_message(name, answer):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed
    assert fb.status in ("invalid", "incorrect") and "expected" in fb.message, fb.message
    assert fb.diagnosis != "misconfigured"


def test_unknown_symbols_are_named_with_the_exercise_symbols():
    fb = ex.hoop_eom.check(HOOP + sp.Symbol("L"))            # no symbol of any exercise
    assert fb.status == "invalid" and "uses L" in fb.message
    assert "R, g, m and theta(t)" in fb.message
    # the symbols of the other exercises are known, but they do not cancel here
    fb = ex.hoop_eom.check(HOOP.subs(R, l))
    assert not fb.passed


def test_numbers_are_refused_for_formulas_and_formulas_for_numbers():
    fb = ex.hoop_eom.check(3.0)
    assert not fb.passed and "is a number" in fb.message
    fb = ex.composite_period.check(m * g)
    assert fb.status == "invalid" and "wants a number" in fb.message


def test_hints_do_not_give_the_numbers_away():
    assert "1.67" not in ex.composite_period.hint()
    assert "2 m R²" not in ex.hoop_eom.hint()


@pytest.mark.parametrize("name", NAMES)
def test_every_listed_mistake_fails_with_its_own_hint(name):
    exercise = getattr(ex, name)
    mistakes = exercise.mistakes() if callable(getattr(exercise, "mistakes", None)) else \
        getattr(exercise, "mistakes", None) or {}
    for hint, wrong in mistakes.items():
        fb = exercise.check(wrong)
        assert not fb.passed and fb.message == f"Not yet: {hint}", (hint, fb.message)
