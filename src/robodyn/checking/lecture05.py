"""Exercises of lecture 5: the constrained pendulum (constraint Jacobian, rod tension, λ).

Example:
    >>> import robodyn as rd
    >>> ex = rd.checking.exercises("05")
    >>> sorted(vars(ex))
    ['constraint_jacobian', 'multiplier_value', 'tension_at_bottom']
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..lagrange import dynamicsymbols, t
from .compare import NOT_ATTEMPTED, _has_text, compare
from .registry import Exercise, register

# -- 5.1 the constraint Jacobian of the Cartesian pendulum ------------------------------------


def _xy():
    x, y = dynamicsymbols("x y")
    return x, y, sp.Symbol("l", positive=True)


def _jacobian_expected():
    x, y, _ = _xy()
    return sp.Matrix([[2 * x, 2 * y]])


def _jacobian_mistakes():
    x, y, l = _xy()
    return {
        "the factor 2 is missing: the derivative of x² with respect to x is 2x.":
            sp.Matrix([[x, y]]),
        "those are time derivatives of η (velocities appear); Ψ holds the partial derivatives "
        "∂η/∂x and ∂η/∂y, which depend on the position only.":
            sp.Matrix([[2 * x.diff(t), 2 * y.diff(t)]]),
        "the rod length l is a constant parameter: it drops out when differentiating with "
        "respect to x and y.":
            sp.Matrix([[2 * x - 2 * l, 2 * y - 2 * l]]),
        "the entries are swapped: the first column is ∂η/∂x, the derivative with respect to "
        "the first coordinate.":
            sp.Matrix([[2 * y, 2 * x]]),
    }


def _row(answer):
    """A plain list [a, b] (or a 1-D array) means the row (a, b): Ψ has one row per
    constraint. Text is left as it is, for compare to say that it is text."""
    if isinstance(answer, np.ndarray) and answer.ndim == 1:
        answer = answer.tolist()
    if _has_text(answer):
        return answer
    if isinstance(answer, (list, tuple)) and len(answer) == 2 and \
            not any(isinstance(a, (list, tuple, sp.MatrixBase)) for a in answer):
        return sp.Matrix([list(answer)])
    if isinstance(answer, sp.MatrixBase) and answer.shape == (2, 1):
        return answer.T
    return answer


def _check_jacobian(answer):
    if answer is None or answer is NOT_ATTEMPTED:
        return compare(answer, _jacobian_expected())
    return compare(_row(answer), _jacobian_expected(), mistakes=_jacobian_mistakes())


register(Exercise(
    lecture="05", name="constraint_jacobian",
    title="The constraint Jacobian of the Cartesian pendulum",
    expected=_jacobian_expected, mistakes=_jacobian_mistakes, check_fn=_check_jacobian,
    hint_text="Ψ has one row per constraint and one column per coordinate: the partial "
              "derivatives of η = x² + y² - l² with respect to x and to y, in that order.",
    solution_text="Ψ = [∂η/∂x, ∂η/∂y] = [2x, 2y].",
))


# -- 5.2 the rod tension at the bottom of a swing -----------------------------------------------


def _swing_symbols():
    m, l, g = sp.symbols("m l g", positive=True)
    return m, l, g, sp.Symbol("theta_0", positive=True)


def _tension_expected():
    m, _, g, th0 = _swing_symbols()
    return m * g * (3 - 2 * sp.cos(th0))


def _tension_mistakes():
    m, l, g, th0 = _swing_symbols()
    return {
        "that is the tension of a bob at rest. At the bottom the bob moves on a circle, and "
        "the rod must also supply the centripetal force m l θ̇².":
            m * g,
        "the speed at the bottom is too small: energy conservation gives "
        "½ m l² θ̇² = m g l (1 - cos θ0), so l θ̇² is twice g (1 - cos θ0).":
            m * g * (2 - sp.cos(th0)),
        "the height the bob falls is l (1 - cos θ0), measured from the bottom; l cos θ0 is the "
        "depth of the release point below the pivot.":
            m * g * (1 + 2 * sp.cos(th0)),
        "that is the multiplier λ of the constraint x² + y² - l² = 0, not the tension: the "
        "force on the bob is Ψᵀλ with Ψ = (2x, 2y), whose length is 2l.":
            -m * g * (3 - 2 * sp.cos(th0)) / (2 * l),
        "that is the tension at the release point, where θ̇ = 0 and only gravity's component "
        "along the rod is left.":
            m * g * sp.cos(th0),
    }


register(Exercise(
    lecture="05", name="tension_at_bottom", title="The rod tension at the bottom of a swing",
    expected=_tension_expected, mistakes=_tension_mistakes,
    hint_text="Use T = m l θ̇² + m g cos θ at θ = 0, and find θ̇² there from the energy: the "
              "bob starts at rest at θ0 and falls the height l (1 - cos θ0).",
    solution_text="Energy: ½ m l² θ̇² = m g l (1 - cos θ0), so m l θ̇² = 2 m g (1 - cos θ0); "
                  "with cos 0 = 1, T = m g + 2 m g (1 - cos θ0) = m g (3 - 2 cos θ0).",
))


# -- 5.3 the value of the multiplier ------------------------------------------------------

PASS_BOTTOM = {"m": 1.0, "l": 0.8, "g": 9.81, "omega": 3.0}
"""The numbers of exercise 5.3: the bob passes the bottom at θ̇ = omega (rad/s)."""


def _tension_number(m, l, g, omega):
    return m * l * omega ** 2 + m * g


def _lambda_expected():
    p = PASS_BOTTOM
    return -_tension_number(p["m"], p["l"], p["g"], p["omega"]) / (2 * p["l"])


def _lambda_mistakes():
    p = PASS_BOTTOM
    m, l, g, w = p["m"], p["l"], p["g"], p["omega"]
    T = _tension_number(m, l, g, w)
    return {
        "that is the tension itself. λ belongs to the constraint as written, "
        "x² + y² - l² = 0: the force on the bob is Ψᵀλ, with Ψ = (2x, 2y).":
            T,
        "the size is off: λ depends on how η is written. Here Ψ = (2x, 2y) has length 2l, so "
        "the force Ψᵀλ has size 2 l |λ|.":
            -T,
        "the sign is off: at the bottom Ψ = (0, -2l) points down, away from the pivot, and "
        "the force Ψᵀλ pulls up, towards the pivot.":
            T / (2 * l),
        "the centripetal part m l θ̇² is missing: the bob is moving, not hanging still.":
            -m * g / (2 * l),
        "the centripetal force is m l θ̇², with θ̇ squared.":
            -(m * l * w + m * g) / (2 * l),
    }


register(Exercise(
    lecture="05", name="multiplier_value", title="The value of the multiplier λ at the bottom",
    expected=_lambda_expected, mistakes=_lambda_mistakes, rtol=1e-6,
    hint_text="Find the tension at the bottom first, then ask which λ makes Ψᵀλ, with "
              "Ψ = (2x, 2y) at (x, y) = (0, -l), equal to that force pointing up.",
    solution_text="T = m l θ̇² + m g = 0.8·9 + 9.81 = 17.01 N; Ψᵀλ = (0, -2 l λ) = (0, T) "
                  "gives λ = -T/(2l) = -10.63125 N/m.",
))

__all__ = ["PASS_BOTTOM"]
