"""Evaluate a sympy expression at a point by walking its tree: shared by lagrange.py
(checking given closed forms against the energies) and numeric.py (checking a given
rigid_body_torques), so that neither reaches into the other's private names.

Complex arguments work (the complex-step derivatives of lagrange.py need them), and
each shared subexpression is evaluated once (`memo`).

Example:
    >>> import sympy as sp
    >>> x, y = sp.symbols('x y')
    >>> evaluate(x**2 + sp.cos(y), {x: 3.0, y: 0.0}, {})
    (10+0j)
"""

from __future__ import annotations

import cmath
import math

import sympy as sp

__all__ = ["Unsupported", "evaluate"]

# analytic functions only: the complex-step derivatives need them
_CMATH = {sp.sin: cmath.sin, sp.cos: cmath.cos, sp.tan: cmath.tan, sp.exp: cmath.exp,
          sp.log: cmath.log, sp.sinh: cmath.sinh, sp.cosh: cmath.cosh, sp.tanh: cmath.tanh,
          sp.asin: cmath.asin, sp.acos: cmath.acos, sp.atan: cmath.atan}


class Unsupported(Exception):
    """An expression `evaluate` cannot evaluate (a non-analytic or unknown function)."""


def evaluate(expr, point, memo):
    """expr at point ({expression: number}) as a complex number, by walking its tree once;
    a hundred times faster than xreplace or lambdify on planar_arm(6)'s energies.

    `memo` ({} to start) keeps the value of every subexpression met, for the next call at
    the same point. A function it does not know raises Unsupported.

    Example:
        >>> import sympy as sp
        >>> x = sp.Symbol('x')
        >>> evaluate(sp.sin(x) * 2, {x: 0.5j}, {}).imag.__round__(6)   # 2 sinh(0.5)
        1.042191
    """
    if expr in point:
        return point[expr]
    if expr in memo:
        return memo[expr]
    if expr.is_Number or expr.is_NumberSymbol:
        value = complex(expr)
    elif expr.is_Pow and expr.exp.is_Integer:  # exact repeated products for the complex step
        value = evaluate(expr.base, point, memo) ** int(expr.exp)
    else:
        args = [evaluate(a, point, memo) for a in expr.args]
        if expr.is_Add:
            value = sum(args)
        elif expr.is_Mul:
            value = math.prod(args)
        elif expr.is_Pow:
            value = args[0] ** args[1]
        elif type(expr) in _CMATH:
            value = _CMATH[type(expr)](*args)
        else:
            raise Unsupported(expr)
    memo[expr] = value
    return value
