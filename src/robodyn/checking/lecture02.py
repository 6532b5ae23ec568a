"""Exercises of lecture 2: 1-DoF systems (spring-mass, damping, forced response).

Example:
    >>> import robodyn as rd
    >>> ex = rd.checking.exercises("02")
    >>> sorted(vars(ex))
    ['damped_eom', 'natural_frequency', 'spring_mass_eom', 'steady_state_amplitude']
"""

from __future__ import annotations

import sympy as sp

from ..lagrange import dynamicsymbols, t
from .registry import Exercise, own_symbols, register


def _spring_mass():
    x = dynamicsymbols("x")
    m, k = sp.symbols("m k", positive=True)
    return x, m, k


def _damper():
    return sp.Symbol("c", nonnegative=True)


def _forcing():
    # the amplitude of the force is taken positive here, so that "the amplitude"
    # F0/... and |F0|/... are the same answer
    return sp.symbols("F0 w", positive=True)


def _notebook_symbols():
    """The symbols the notebook's exercise section defines: m, k, c, F0, w (and x(t))."""
    return list(sp.symbols("m k c F0 w", positive=True))


# -- Exercise 2.1: the spring-mass equation of motion ---------------------------------
def _eom_expected():
    x, m, k = _spring_mass()
    return m * x.diff(t, 2) + k * x


def _eom_mistakes():
    x, m, k = _spring_mass()
    return {
        "the spring force pulls back towards x = 0: check the sign of the k x term.":
            m * x.diff(t, 2) - k * x,
        "the derivative of ½ k x² is k x, not ½ k x (the ½ goes with the 2 of the power).":
            m * x.diff(t, 2) + k * x / 2,
        "∂L/∂ẋ still has to be differentiated with respect to time (the d/dt of the "
        "Euler-Lagrange equation).":
            m * x.diff(t) + k * x,
    }


register(Exercise(
    lecture="02", name="spring_mass_eom", title="The spring-mass equation of motion",
    # the exercise asks for d/dt ∂L/∂ẋ - ∂L/∂x itself: a multiple of it is named, not passed
    **own_symbols(_notebook_symbols, "m k"),
    expected=_eom_expected, mistakes=_eom_mistakes, up_to_sign=True,
    hint_text="Compute d/dt(∂L/∂ẋ) - ∂L/∂x with L = ½ m ẋ² - ½ k x², and set it to 0.",
    solution_text="m ẍ + k x = 0, from ∂L/∂ẋ = m ẋ and ∂L/∂x = -k x.",
))


# -- Exercise 2.2: the damped equation of motion ----------------------------------------
def _damped_expected():
    x, m, k = _spring_mass()
    c = _damper()
    return m * x.diff(t, 2) + c * x.diff(t) + k * x


def _damped_mistakes():
    x, m, k = _spring_mass()
    c = _damper()
    xd, xdd = x.diff(t), x.diff(t, 2)
    return {
        "the sign of the damping term is wrong. Q = -c ẋ stands on the right-hand side, "
        "d/dt ∂L/∂ẋ - ∂L/∂x = Q: bringing it to the left changes its sign, and the damper "
        "must oppose the velocity.":
            m * xdd - c * xd + k * x,
        "the damper is missing: it enters as the generalized force Q on the right-hand side "
        "of the Euler-Lagrange equation.":
            m * xdd + k * x,
        "a viscous damper's force is proportional to the velocity ẋ, not to the "
        "displacement x.":
            m * xdd + c * x + k * x,
        "damping does not store energy, so it does not belong in the Lagrangian (as a "
        "term ½ c ẋ²): it enters as the generalized force Q.":
            (m - c) * xdd + k * x,
    }


register(Exercise(
    lecture="02", name="damped_eom", title="The damped spring-mass equation of motion",
    **own_symbols(_notebook_symbols, "m k c"),
    # the exercise asks for an equation (all terms on one side, = 0): any constant
    # multiple of it is the same equation
    expected=_damped_expected, mistakes=_damped_mistakes, up_to_sign=True, up_to_factor=True,
    hint_text="L is the same as without the damper; the damper only adds Q = -c ẋ on the "
              "right of d/dt(∂L/∂ẋ) - ∂L/∂x = Q. Bring everything to the left.",
    solution_text="m ẍ + c ẋ + k x = 0: d/dt ∂L/∂ẋ - ∂L/∂x = m ẍ + k x = Q = -c ẋ.",
))


# -- Exercise 2.3: the natural frequency ---------------------------------------------------
def _wn_expected():
    _, m, k = _spring_mass()
    return sp.sqrt(k / m)


def _wn_mistakes():
    _, m, k = _spring_mass()
    return {
        "your answer is upside down: a stiffer spring (larger k) must oscillate faster.":
            sp.sqrt(m / k),
        "that is the square of the natural frequency: the equation reads ẍ + ω_n² x = 0.":
            k / m,
        "that is the frequency in hertz (cycles per second); ω_n is an angular frequency "
        "in rad/s, without the factor 1/(2π).":
            sp.sqrt(k / m) / (2 * sp.pi),
        "that is the period of the oscillation (in seconds), not its angular frequency.":
            2 * sp.pi * sp.sqrt(m / k),
    }


register(Exercise(
    lecture="02", name="natural_frequency", title="The natural frequency of the spring-mass",
    **own_symbols(_notebook_symbols, "m k"),
    expected=_wn_expected, mistakes=_wn_mistakes,
    hint_text="Divide the equation of motion by m and compare it with ẍ + ω_n² x = 0.",
    solution_text="ω_n = √(k/m) (in rad/s); the period is 2π/ω_n = 2π √(m/k).",
))


# -- Exercise 2.4: the steady-state amplitude of the forced response ----------------------------
def _amplitude_expected():
    _, m, k = _spring_mass()
    c = _damper()
    F0, w = _forcing()
    return F0 / sp.sqrt((k - m * w ** 2) ** 2 + (c * w) ** 2)


def _amplitude_mistakes():
    _, m, k = _spring_mass()
    c = _damper()
    F0, w = _forcing()
    return {
        "the damper is missing: without it the amplitude would be infinite at w = ω_n.":
            F0 / (k - m * w ** 2),
        "the inertia term has the wrong sign: m ẍ of X cos(w t) is -m w² X cos(w t).":
            F0 / sp.sqrt((k + m * w ** 2) ** 2 + (c * w) ** 2),
        "the square root is missing: the amplitude of A cos(w t) + B sin(w t) is "
        "√(A² + B²).":
            F0 / ((k - m * w ** 2) ** 2 + (c * w) ** 2),
        "that is the static deflection under F0 (the limit w → 0), not the amplitude at "
        "the frequency w.":
            F0 / k,
    }


register(Exercise(
    lecture="02", name="steady_state_amplitude", symbols=_notebook_symbols,
    title="The steady-state amplitude of the forced, damped spring-mass",
    expected=_amplitude_expected, mistakes=_amplitude_mistakes,
    hint_text="Put x = A cos(w t) + B sin(w t) into m ẍ + c ẋ + k x = F0 cos(w t), match the "
              "cos and sin terms, solve for A and B, and take √(A² + B²).",
    solution_text="X = F0 / √((k - m w²)² + (c w)²), with the phase tan φ = c w/(k - m w²).",
))
