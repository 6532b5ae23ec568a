"""The checked exercises of lecture 3 (the pendulum).

For each exercise: right answers written in different ways pass, the known mistakes fail with
their specific hint, and the expected answer itself is confirmed by an independent computation
(sympy.physics.mechanics, integration, simulation).

The registry, missing answers, giveaways and wrong kinds of answer: test_exercise_registry.py.
"""

import math

import numpy as np
import pytest
import sympy as sp
from sympy.physics import mechanics as me

import robodyn as rd
from robodyn.checking.lecture03 import HOLD

ex = rd.checking.exercises("03")
th = rd.dynamicsymbols("theta")
t = rd.t
m, l, g, r, I = sp.symbols("m l g r I", positive=True)
thd, thdd = th.diff(t), th.diff(t, 2)


def measured_period(traj):
    """Twice the mean spacing of the zero crossings of theta (linear interpolation)."""
    q, time = traj.q[:, 0], traj.t
    k = np.nonzero(np.sign(q[:-1]) != np.sign(q[1:]))[0]
    crossings = time[k] - q[k] * (time[k + 1] - time[k]) / (q[k + 1] - q[k])
    return 2 * np.mean(np.diff(crossings))


# -- 3.1 the pendulum's equation of motion ---------------------------------------------------

@pytest.mark.parametrize("answer", [
    m * l**2 * thdd + m * g * l * sp.sin(th),
    l * m * (g * sp.sin(th) + l * thdd),
    -(m * l**2 * thdd + m * g * l * sp.sin(th)),              # both sides swapped
    sp.Eq(m * l**2 * thdd, -m * g * l * sp.sin(th)),          # as an equation with tau = 0
    rd.models.pendulum().equations_of_motion,                 # a 1x1 Matrix
    sp.Symbol("m") * sp.Symbol("l")**2 * thdd + sp.Symbol("m") * sp.Symbol("g")
    * sp.Symbol("l") * sp.sin(th),                            # symbols without assumptions
])
def test_pendulum_eom_accepts_right_answers(answer):
    fb = ex.pendulum_eom.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (m * l**2 * thdd - m * g * l * sp.sin(th), "gravity term has the wrong sign"),
    (m * l**2 * thdd + m * g * l * sp.cos(th), "sin and cos are swapped"),
    (m * l**2 * thdd / 2 + m * g * l * sp.sin(th), "the ½ of the kinetic energy"),
    (2 * m * l**2 * thdd + m * g * l * sp.sin(th), "twice too large"),
    (m * l * thdd + m * g * l * sp.sin(th), "one factor l too few"),
    (m * l**2 * thdd + m * g * sp.sin(th), "differs from the right answer"),
])
def test_pendulum_eom_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.pendulum_eom.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_the_sign_error_of_the_course_source_is_diagnosed():
    # seed 001 writes L = T + V; the Lagrangian machinery then gives m l² θ̈ - m g l sin θ
    pend = rd.models.pendulum()
    source = rd.LagrangianSystem([th], pend.kinetic, -pend.potential)
    fb = ex.pendulum_eom.check(source.equations_of_motion)
    assert not fb.passed
    assert "wrong sign" in fb.message and "unstable" in fb.message


def test_pendulum_eom_expected_agrees_with_sympy_mechanics():
    frame = me.ReferenceFrame("N")
    pivot = me.Point("O")
    pivot.set_vel(frame, 0)
    bob = pivot.locatenew("P", l * sp.sin(th) * frame.x - l * sp.cos(th) * frame.y)
    bob.set_vel(frame, bob.pos_from(pivot).dt(frame))
    particle = me.Particle("bob", bob, m)
    particle.potential_energy = m * g * bob.pos_from(pivot).dot(frame.y)
    method = me.LagrangesMethod(me.Lagrangian(frame, particle), [th])
    eom = method.form_lagranges_equations()[0]
    assert sp.simplify(eom - ex.pendulum_eom.expected()) == 0
    assert sp.simplify(rd.models.pendulum().equations_of_motion[0]
                       - ex.pendulum_eom.expected()) == 0


# -- 3.2 the inertia about the pivot -------------------------------------------------------------

def test_pivot_inertia_accepts_right_answers():
    T = m / 2 * (r * thd)**2 + I / 2 * thd**2       # kinetic energy, König's theorem
    for answer in [I + m * r**2, (2 * I + 2 * m * r**2) / 2, sp.diff(T, thd, 2),
                   m * r**2 + I]:
        fb = ex.pivot_inertia.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (I, "inertia about the wrong point"),
    (m * r**2, "point mass"),
    (I - m * r**2, "added, never subtracted"),
    (I + m * r, "units"),
    (I + m * r**2 / 2, "one term is half what it should be"),
    (I + m * r**3 / 2, "differs from the right answer"),
])
def test_pivot_inertia_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.pivot_inertia.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_pivot_inertia_expected_agrees_with_the_model_and_with_integration():
    body = rd.models.pendulum(rigid_body=True)
    assert sp.simplify(body.mass_matrix[0, 0] - ex.pivot_inertia.expected()) == 0
    # a uniform rod of length L: integrate s² dm about its centre and about its end
    L, s = sp.symbols("L s", positive=True)
    about_centre = sp.integrate(m / L * s**2, (s, -L / 2, L / 2))
    about_end = sp.integrate(m / L * s**2, (s, 0, L))
    assert sp.simplify(about_centre - m * L**2 / 12) == 0
    rod = ex.pivot_inertia.expected().subs({I: about_centre, r: L / 2})
    assert sp.simplify(rod - about_end) == 0
    assert sp.simplify(rod - m * L**2 / 3) == 0


# -- 3.3 the small-angle natural frequency ---------------------------------------------------------

def test_natural_frequency_accepts_right_answers():
    for answer in [sp.sqrt(m * g * r / (I + m * r**2)),
                   sp.sqrt(g * r * m) / sp.sqrt(I + m * r**2),
                   (m * g * r / (I + m * r**2))**sp.Rational(1, 2),
                   1 / sp.sqrt((I + m * r**2) / (m * g * r))]:
        fb = ex.natural_frequency.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (sp.sqrt(m * g * r / I), "inertia about the wrong point"),
    (sp.sqrt(g / r), "point-mass pendulum of length r"),
    (m * g * r / (I + m * r**2), "that is ω², not ω"),
    (sp.sqrt((I + m * r**2) / (m * g * r)), "upside down"),
    (sp.sqrt(m * g * r / (I + m * r**2)) / (2 * sp.pi), "frequency f in hertz"),
    (2 * sp.pi * sp.sqrt((I + m * r**2) / (m * g * r)), "the period"),
    (sp.sqrt(g * r / (I + m * r**2)), "differs from the right answer"),
])
def test_natural_frequency_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.natural_frequency.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def test_natural_frequency_point_mass_limit_is_sqrt_g_over_l():
    limit = ex.natural_frequency.expected().subs({I: 0, r: l})
    assert sp.simplify(limit - sp.sqrt(g / l)) == 0


@pytest.mark.parametrize("params", [
    {"m": 1.0, "r": 0.5, "I": 1.0 / 12, "g": 9.81},     # a uniform 1 m rod
    {"m": 2.5, "r": 0.3, "I": 0.4, "g": 9.81},          # a bulky body close to the pivot
])
def test_natural_frequency_expected_matches_the_simulated_period(params):
    body = rd.models.pendulum(rigid_body=True)
    omega = float(ex.natural_frequency.expected().subs(
        {body.parameters[k]: v for k, v in params.items()}))
    tr = rd.simulate(body, [1e-3], [0.0], (0, 4 * 2 * np.pi / omega), params=params,
                     t_eval=np.arange(0, 4 * 2 * np.pi / omega, 1e-3))
    # amplitude 1e-3 rad: the finite-amplitude correction θ0²/16 is below 1e-7
    assert measured_period(tr) == pytest.approx(2 * np.pi / omega, rel=1e-6)


def test_the_exact_period_formula_matches_simulation_at_large_amplitude():
    # the lecture's T = 4 sqrt(l/g) K(sin²(θ0/2)), scipy's ellipk taking the parameter m
    from scipy.special import ellipk
    num = rd.models.pendulum().numeric({"m": 1.0, "l": 0.7, "g": 9.81})
    for th0 in (0.5, 2.0, 3.0):
        exact = 4 * np.sqrt(0.7 / 9.81) * ellipk(np.sin(th0 / 2)**2)
        tr = rd.simulate(num, [th0], [0.0], (0, 2.2 * exact),
                         t_eval=np.arange(0, 2.2 * exact, 1e-3))
        assert measured_period(tr) == pytest.approx(exact, rel=1e-6)
        assert exact > 2 * np.pi * np.sqrt(0.7 / 9.81) * (1 + th0**2 / 16) * (1 - 1e-9)


# -- 3.4 the holding torque ------------------------------------------------------------------

def _numbers():
    return HOLD["m"], HOLD["L"], HOLD["m_p"], HOLD["g"], math.radians(HOLD["theta_deg"])


def test_holding_torque_accepts_right_answers():
    assert (HOLD["m"], HOLD["L"], HOLD["m_p"], HOLD["g"], HOLD["theta_deg"]) == \
        (2.0, 0.5, 1.5, 9.81, 60.0)                 # the numbers the notebook's task states
    for answer in [(2.0 * 0.5 / 2 + 1.5 * 0.5) * 9.81 * np.sin(np.radians(60)),
                   1.25 * 9.81 * math.sqrt(3) / 2,
                   np.float64(9.81) * (0.5 + 0.75) * np.cos(np.pi / 6),
                   sp.Rational(5, 4) * sp.Rational(981, 100) * sp.sqrt(3) / 2]:
        fb = ex.holding_torque.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (1.25 * 9.81 * math.cos(math.radians(60)), "sin and cos are swapped"),
    (0.5 * 9.81 * math.sin(math.radians(60)), "payload at the tip is missing"),
    (0.75 * 9.81 * math.sin(math.radians(60)), "link's own weight is missing"),
    ((2.0 * 0.5 + 1.5 * 0.5) * 9.81 * math.sin(math.radians(60)), "centre of mass, halfway"),
    (1.25 * 9.81 * np.sin(60), "take radians"),
    (1.25 * 9.81, "arm horizontal"),
    (1.25 * 9.80665 * math.sin(math.radians(60)), "g = 9.81"),
    (-1.25 * 9.81 * math.sin(math.radians(60)), "sign"),
    (10.62, "close (0.0034 % off) but not exact"),            # rounded: a near miss
])
def test_holding_torque_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.holding_torque.check(answer)
    assert not fb.passed
    assert fragment in fb.message


def _arm():
    """The one-link arm with a payload, from its energies (link plus point payload)."""
    m_, L, m_p, g_ = sp.symbols("m L m_p g", positive=True)
    T = sp.Rational(1, 2) * (m_ * L**2 / 3 + m_p * L**2) * thd**2
    V = (m_ * L / 2 + m_p * L) * g_ * (1 - sp.cos(th))
    m_val, L_val, mp_val, g_val, _ = _numbers()
    system = rd.LagrangianSystem([th], T, V, name="the arm of exercise 3.4")
    return system.numeric({"m": m_val, "L": L_val, "m_p": mp_val, "g": g_val})


def test_holding_torque_expected_equals_inverse_dynamics_at_rest():
    angle = _numbers()[4]
    tau = _arm().inverse_dynamics([angle], [0.0], [0.0])[0]
    assert tau == pytest.approx(ex.holding_torque.expected(), rel=1e-12)


def test_holding_torque_expected_holds_the_arm_still_and_less_does_not():
    arm, angle, tau = _arm(), _numbers()[4], ex.holding_torque.expected()
    held = rd.simulate(arm, [angle], [0.0], (0, 2), tau=[tau])
    assert np.max(np.abs(held.q[:, 0] - angle)) < 1e-9
    weak = rd.simulate(arm, [angle], [0.0], (0, 2), tau=[0.99 * tau])
    assert np.max(np.abs(weak.q[:, 0] - angle)) > 1e-3


# -- the generic diagnoses and the symbols of the notebook ---------------------------------------

@pytest.mark.parametrize("name, answer, fragment", [
    ("pivot_inertia", I + m * l**2, "link length l appears where the centre-of-mass distance r"),
    ("natural_frequency", sp.sqrt(m * g * l / (I + m * l**2)), "link length l appears"),
    ("pendulum_eom", m * l**2 * thdd + m * g * l * th, "small-angle approximation"),
    ("pendulum_eom", m * l**2 * thdd + I * thdd + m * g * l * sp.sin(th), "differs"),
])
def test_generic_diagnoses(name, answer, fragment):
    fb = getattr(ex, name).check(answer)
    assert not fb.passed and fragment in fb.message, fb.message


def test_unknown_symbols_are_named_with_the_notebook_symbols():
    fb = ex.pivot_inertia.check(I + m * r**2 + sp.Symbol("tau"))
    assert fb.status == "invalid" and fb.diagnosis == "unknown symbol"
    # only the exercise's own symbols are listed, not l and g of the other exercises
    assert "uses tau" in fb.message and "are I, m and r." in fb.message
    # t cancels here: no unknown symbol
    assert ex.pivot_inertia.check(I + m * r**2 * (sp.sin(t)**2 + sp.cos(t)**2)).passed


# -- the student review ------------------------------------------------------------------------

def test_review_pendulum_torque_forms():
    fb = ex.pendulum_eom.check(thdd + g / l * sp.sin(th))
    assert not fb.passed and "you divided by l**2*m" in fb.message
    assert ex.pendulum_eom.check(sp.Eq(m * l**2 * thdd + m * g * l * sp.sin(th),
                                       sp.Symbol("tau"))).passed
    fb = ex.pendulum_eom.check(9.81)
    assert "your answer is a number; the exercise asks for a formula in g, l, m and theta(t)" \
        in fb.message
    fb = ex.pendulum_eom.check(m * l**2 * thdd + m * g * l * sp.sin(th) + sp.Symbol("zeta"))
    assert "are g, l, m and theta(t)." in fb.message        # not I and r of 3.2


def test_review_holding_torque_numbers():
    fb = ex.holding_torque.check(8.495709211125343)          # the 1 kg payload of section 7
    assert not fb.passed and "payload of 1 kg" in fb.message
    fb = ex.holding_torque.check(m * g)
    assert fb.status == "invalid" and "wants a number: put in the given values" in fb.message
    fb = ex.holding_torque.check(5.0)
    assert "symbols" not in fb.message
    # the number the solution shows passes when copied
    shown = float(ex.holding_torque.solution_text.split("= ")[-1].split(" ")[0])
    assert ex.holding_torque.check(shown).passed
