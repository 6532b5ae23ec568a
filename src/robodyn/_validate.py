"""Input checks shared by the public functions: clear errors that name the argument."""

from __future__ import annotations

import numbers

import numpy as np
import sympy as sp


def check_expression(value, name):
    """Return `value` as a sympy expression, or raise a TypeError that names `name`."""
    if isinstance(value, (sp.Equality, sp.Rel)):
        raise TypeError(f"{name} must be an expression, not an equation ({value})")
    if isinstance(value, sp.MatrixBase) or isinstance(value, (list, tuple, dict, set)):
        raise TypeError(f"{name} must be a scalar expression, got {type(value).__name__}")
    if isinstance(value, str):
        raise TypeError(f"{name} must be a sympy expression, got the string {value!r}")
    try:
        expr = sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError):
        raise TypeError(f"{name} must be a sympy expression, got {type(value).__name__}") \
            from None
    if not isinstance(expr, sp.Expr):
        raise TypeError(f"{name} must be a sympy expression, got {expr!r}")
    if expr.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        raise ValueError(f"{name} is not finite: {expr}")
    return expr


def check_real(value, name):
    """Return `value` as a finite float, or raise naming `name`."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating,
                                                         np.integer)):
        if isinstance(value, sp.Basic) and value.is_number and value.is_real:
            value = float(value)
        else:
            raise TypeError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def check_state(value, name, n, what):
    """Return `value` as a float array whose last axis has length n (a leading sample axis
    is allowed), or raise naming `name`. `what` describes the system in the message."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of {n} real numbers, got {value!r}") from None
    if arr.ndim == 0 and n == 1:
        arr = arr.reshape(1)
    if arr.ndim not in (1, 2) or arr.shape[-1] != n:
        got = arr.shape[-1] if arr.ndim in (1, 2) else f"shape {arr.shape}"
        raise ValueError(f"{name} has {got} entries but {what} has {n} coordinates"
                         if arr.ndim in (1, 2) else
                         f"{name} must have shape ({n},) or (samples, {n}), got {got}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains a NaN or infinite value: {value!r}")
    return arr
