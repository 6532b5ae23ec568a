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


def plural(n, word, words=None):
    """'1 number', '2 numbers': a count with its noun in the right number."""
    return f"{n} {word}" if n == 1 else f"{n} {words or word + 's'}"


def check_array(value, name, expected):
    """Return `value` as a float array, or raise naming `name`: a TypeError unless it is
    real numbers (None, bool, strings and complex numbers are not), a ValueError if one
    is NaN or infinite. `expected` says what was wanted, for the message."""
    def wrong():  # made only on failure: the repr of a large batch costs milliseconds
        return TypeError(f"{name} must be {expected}, got {value!r}")

    try:
        arr = np.asarray(value)
    except ValueError:  # a ragged nesting such as [[1], [2, 3]]
        raise wrong() from None
    if arr.dtype.kind not in "iuf":
        # bool would pass as 0/1 and None as NaN: neither is what the student meant
        if arr.dtype.kind != "O" or any(e is None or isinstance(e, (bool, np.bool_))
                                        for e in arr.flat):
            raise wrong()
        try:
            arr = arr.astype(float)  # e.g. sympy numbers
        except (TypeError, ValueError):
            raise wrong() from None
    arr = np.asarray(arr, dtype=float)
    if not np.all(np.isfinite(arr)):
        if arr.ndim == 0:
            raise ValueError(f"{name} must be finite, got {value!r}")
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ValueError(f"{name} contains a NaN or infinite value: "
                         f"{name}[{', '.join(map(str, where))}] = {arr[where]}")
    return arr


def check_state(value, name, n, what):
    """Return `value` as a float array whose last axis has length n (a leading sample axis
    is allowed), or raise naming `name`. `what` describes the system in the message."""
    arr = check_array(value, name, f"a list of {plural(n, 'real number')}")
    if arr.ndim == 0 and n == 1:
        arr = arr.reshape(1)
    if arr.ndim not in (1, 2):
        raise ValueError(f"{name} must have shape ({n},) or (samples, {n}), "
                         f"got shape {arr.shape}")
    if arr.shape[-1] != n:
        raise ValueError(f"{name} has {plural(arr.shape[-1], 'entry', 'entries')} "
                         f"but {what} has {plural(n, 'coordinate')}")
    return arr
