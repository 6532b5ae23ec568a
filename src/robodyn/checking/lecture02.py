"""Exercises of lecture 2: 1-DoF systems (spring-mass, damping)."""

from __future__ import annotations

import sympy as sp

from ..lagrange import dynamicsymbols, t
from .registry import Exercise, register


def _spring_mass():
    x = dynamicsymbols("x")
    m, k = sp.symbols("m k", positive=True)
    return x, m, k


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
    }


register(Exercise(
    lecture="02", name="spring_mass_eom", title="The spring-mass equation of motion",
    expected=_eom_expected, mistakes=_eom_mistakes, up_to_sign=True,
    hint_text="Compute d/dt(∂L/∂ẋ) - ∂L/∂x with L = ½ m ẋ² - ½ k x², and set it to 0.",
    solution_text="m ẍ + k x = 0, from ∂L/∂ẋ = m ẋ and ∂L/∂x = -k x.",
))
