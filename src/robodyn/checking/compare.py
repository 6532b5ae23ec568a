"""Decide whether a student's answer equals the expected one, and say so plainly.

`compare` evaluates both at random admissible points: parameters (plain
symbols, or symbols declared positive) get positive values, coordinates,
their rates and symbols declared only real get values of either sign. It never
raises: whatever it is given, it returns a `Feedback`.

Example:
    >>> import sympy as sp
    >>> from robodyn.checking import compare
    >>> m, g, l = sp.symbols('m g l', positive=True)
    >>> compare(m*g*l, l*g*m).passed
    True
    >>> print(compare(-m*g*l, m*g*l).message)
    Not yet: the sign of your whole answer is flipped.
"""

from __future__ import annotations

import html
import random
import warnings
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

__all__ = ["Feedback", "compare", "NOT_ATTEMPTED"]


class _NotAttempted:
    """The placeholder a student replaces with an answer (``answer = ...`` works too)."""

    def __repr__(self):
        return "NOT_ATTEMPTED"


NOT_ATTEMPTED = _NotAttempted()


@dataclass
class Feedback:
    """The outcome of a check: `passed`, a plain `message`, and the `status`.

    `status` is one of "correct", "incorrect", "not attempted", "invalid"; `score`
    is the fraction of parts right (1.0 or 0.0 for a one-part exercise).

    Example:
        >>> fb = Feedback(True, "Correct.")
        >>> bool(fb), fb.status
        (True, 'correct')
    """

    passed: bool
    message: str
    status: str = ""
    score: float | None = None
    diagnosis: str | None = None

    def __post_init__(self):
        if not self.status:
            self.status = "correct" if self.passed else "incorrect"
        if self.score is None:
            self.score = 1.0 if self.passed else 0.0

    def __bool__(self):
        return bool(self.passed)

    def __str__(self):
        mark = {"correct": "PASS", "not attempted": "NOT ATTEMPTED"}.get(self.status, "FAIL")
        return f"[{mark}] {self.message}"

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))

    def _repr_html_(self):
        colour = {"correct": "#1b7a33", "not attempted": "#6b6b6b"}.get(self.status, "#b3261e")
        mark = {"correct": "&#10004; Correct", "not attempted": "&#8230; Not attempted"}.get(
            self.status, "&#10008; Not yet")
        return (f'<div style="border-left:4px solid {colour};padding:4px 10px;">'
                f'<b style="color:{colour}">{mark}</b> {html.escape(self.message)}</div>')


def _fail(message, status="incorrect", diagnosis=None):
    return Feedback(False, message, status=status, diagnosis=diagnosis)


def _has_text(value):
    """Whether a (nested) list or tuple holds a string anywhere."""
    if isinstance(value, (str, bytes)):
        return True
    return isinstance(value, (list, tuple)) and any(_has_text(v) for v in value)


def _matrix(value):
    """sp.Matrix(value), without sympy's deprecation warning for non-Expr entries (which
    are reported to the student instead)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sp.Matrix(value)


def _as_sympy(value, what):
    """Turn an answer into a sympy Matrix or scalar; return (object, None) or (None, message)."""
    if isinstance(value, sp.Equality):
        return _as_sympy(value.lhs - value.rhs, what)
    if isinstance(value, bool):
        return None, f"{what} is True/False, but a formula or a number is expected."
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        if _has_text(value):  # sympy would parse the strings: text is not a formula
            return None, (f"{what} holds a string (text in quotes). Write each entry as a "
                          "sympy formula built from the exercise's symbols, without quotes.")
        try:
            value = _matrix(value)
        except Exception:
            return None, f"{what} is a list that is not a vector or a matrix of formulas."
    if isinstance(value, sp.MatrixBase):
        value = _matrix(value)
        for entry in value:
            if not isinstance(entry, sp.Expr):
                return None, f"{what} has an entry that is not a formula: {entry!r}."
        return value, None
    try:
        value = sp.sympify(value, strict=True)
    except Exception:
        return None, (f"{what} is a {type(value).__name__}, but a sympy formula or a number "
                      "is expected.")
    if not isinstance(value, sp.Expr):
        return None, f"{what} is not a formula or a number ({type(value).__name__})."
    return value, None


def _shape(obj):
    return obj.shape if isinstance(obj, sp.MatrixBase) else ()


def _describe_shape(shape):
    if shape == ():
        return "a single formula"
    rows, cols = shape
    if cols == 1:
        return f"a column of {rows}"
    if rows == 1:
        return f"a row of {cols}"
    return f"a {rows}x{cols} matrix"


def _unknowns(obj):
    """The free symbols and the functions of time (coordinates and their derivatives)."""
    symbols = set(obj.free_symbols)
    funcs = set(obj.atoms(AppliedUndef)) | set(obj.atoms(sp.Derivative))
    return symbols, funcs


def _random_point(symbols, funcs, rng):
    """Admissible random values: positive for parameters, any sign for coordinates."""
    point = {}
    for s in symbols:
        if s.is_positive or s.is_nonnegative or s.is_real is None:
            point[s] = sp.Float(rng.uniform(0.6, 2.2))
        else:
            point[s] = sp.Float(rng.choice([-1, 1]) * rng.uniform(0.3, 2.0))
    return point, {f: sp.Float(rng.choice([-1, 1]) * rng.uniform(0.2, 1.6)) for f in funcs}


def _evaluate(obj, point, fpoint):
    """A numpy array of the values of obj at the point (complex if it goes complex)."""
    # derivatives first (highest order first), so q(t) inside them is not replaced early
    derivs = sorted((f for f in fpoint if isinstance(f, sp.Derivative)),
                    key=lambda d: -d.derivative_count)
    expr = obj
    for d in derivs:
        expr = expr.xreplace({d: fpoint[d]})
    expr = expr.xreplace({f: v for f, v in fpoint.items() if not isinstance(f, sp.Derivative)})
    expr = expr.xreplace(point)
    entries = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    return np.array([complex(sp.N(e, 17)) for e in entries])


def _close(a, b, scale, rtol):
    return np.all(np.abs(a - b) <= rtol * scale + 1e-12)


def compare(answer, expected, mistakes=None, up_to_sign=False, rtol=1e-8, samples=6, seed=0,
            what="your answer"):
    """Check `answer` against `expected` by evaluation at random admissible points.

    Args:
        answer: what the student wrote: a sympy expression, Matrix, list, number
            or equation (an equation a = b is read as a - b).
        expected: the right answer, same kinds.
        mistakes: optional dict hint -> wrong expression: if the answer equals
            one of these wrong expressions, the hint is the message.
        up_to_sign: accept -expected too (an equation of motion written with
            its sides swapped).
        rtol: relative tolerance of the numeric comparison.
        samples: number of random points.
        seed: the random points are fixed by it, so feedback is reproducible.
        what: how the answer is called in messages.

    Returns:
        a Feedback; never raises.

    Example:
        >>> import sympy as sp
        >>> from robodyn.checking import compare
        >>> x = sp.Symbol('x')
        >>> compare(sp.sin(x)**2 + sp.cos(x)**2, 1).passed
        True
    """
    try:
        return _compare(answer, expected, mistakes, up_to_sign, rtol, samples, seed, what)
    except Exception as exc:  # the checker answers; it does not raise at a student
        cap = str(what)[:1].upper() + str(what)[1:]
        return _fail(f"{cap} could not be checked ({type(exc).__name__}: {exc}). "
                     "Write it as a sympy formula in the exercise's symbols.", status="invalid")


def _compare(answer, expected, mistakes, up_to_sign, rtol, samples, seed, what):
    Cap = what[:1].upper() + what[1:]
    if answer is None or answer is Ellipsis or answer is NOT_ATTEMPTED:
        return _fail("Not attempted yet: replace the placeholder with your answer.",
                     status="not attempted")
    if isinstance(answer, str):
        return _fail(f"{Cap} is a string (text in quotes). Write it as a sympy formula "
                     "built from the exercise's symbols, without quotes.", status="invalid")
    if isinstance(answer, dict):
        return _fail(f"{Cap} is a dict, but a formula, a vector or a matrix is expected.",
                     status="invalid")
    if callable(answer) and not isinstance(answer, sp.Basic):
        return _fail(f"{Cap} is a function. Return (or write) the formula itself, not a "
                     "function that makes it.", status="invalid")
    ans, problem = _as_sympy(answer, Cap)
    if problem:
        return _fail(problem, status="invalid")
    exp, problem = _as_sympy(expected, "the expected answer")
    if problem:
        raise ValueError(problem)
    # a 1x1 matrix and a scalar are the same answer
    if _shape(ans) == (1, 1) and _shape(exp) == ():
        ans = ans[0]
    if _shape(exp) == (1, 1) and _shape(ans) == ():
        ans = sp.Matrix([[ans]])
    if _shape(ans) != _shape(exp):
        if _shape(ans) != () and _shape(exp) != () and _shape(ans) == _shape(exp)[::-1]:
            return _fail(f"{Cap} is {_describe_shape(_shape(ans))}, but "
                         f"{_describe_shape(_shape(exp))} is expected: transpose it.",
                         diagnosis="transposed shape")
        return _fail(f"{Cap} is {_describe_shape(_shape(ans))}, but "
                     f"{_describe_shape(_shape(exp))} is expected.", diagnosis="wrong shape")

    exp_symbols, exp_funcs = _unknowns(exp)
    wrong = {}  # the listed mistakes, whose symbols an answer may use too
    for hint, expr in (mistakes or {}).items():
        w, problem = _as_sympy(expr, "a listed mistake")
        if problem is None and _shape(w) == _shape(exp):
            wrong[hint] = w
    mistake_symbols = set().union(*(w.free_symbols for w in wrong.values())) - exp_symbols
    # a student's Symbol('m') is the exercise's m, whatever assumptions either was made with
    by_name = {s.name: s for s in exp_symbols | mistake_symbols}
    ans = ans.xreplace({s: by_name[s.name] for s in ans.free_symbols
                        if s.name in by_name and s != by_name[s.name]})
    ans_symbols, ans_funcs = _unknowns(ans)
    known_names = {s.name for s in exp_symbols}
    strangers = sorted(s.name for s in ans_symbols - exp_symbols - mistake_symbols)
    if strangers:
        known = ", ".join(sorted(known_names | {str(f) for f in exp_funcs
                                                if isinstance(f, AppliedUndef)}))
        return _fail(f"{Cap} uses {', '.join(strangers)}, which this exercise does not know "
                     f"(it is written in {known or 'numbers only'}).",
                     status="invalid", diagnosis="unknown symbol")
    strange_funcs = sorted(str(f) for f in ans_funcs - exp_funcs if isinstance(f, AppliedUndef))
    if strange_funcs:
        return _fail(f"{Cap} uses {', '.join(strange_funcs)}, which this exercise does not know.",
                     status="invalid", diagnosis="unknown symbol")

    rng = random.Random(seed)
    symbols = exp_symbols | ans_symbols
    funcs = exp_funcs | ans_funcs
    for w in wrong.values():
        symbols |= w.free_symbols
        funcs |= set(w.atoms(AppliedUndef)) | set(w.atoms(sp.Derivative))
    points = [_random_point(symbols, funcs, rng) for _ in range(samples)]
    a_vals, e_vals = [], []
    for point, fpoint in points:
        a_vals.append(_evaluate(ans, point, fpoint))
        e_vals.append(_evaluate(exp, point, fpoint))
    a_vals, e_vals = np.array(a_vals), np.array(e_vals)
    if not np.all(np.isfinite(a_vals)):
        return _fail(f"{Cap} gives NaN or infinity at ordinary values of its symbols "
                     "(a division by zero?).", diagnosis="not finite")
    scale = max(np.max(np.abs(e_vals)), 1e-300)
    if _close(a_vals, e_vals, scale, rtol):
        return Feedback(True, "Correct.")
    if up_to_sign and _close(a_vals, -e_vals, scale, rtol):
        return Feedback(True, "Correct (written with the opposite overall sign, which is the "
                              "same equation).")
    for hint, w in wrong.items():
        w_vals = np.array([_evaluate(w, point, fpoint) for point, fpoint in points])
        if _close(a_vals, w_vals, scale, rtol) or (up_to_sign and
                                                   _close(a_vals, -w_vals, scale, rtol)):
            return _fail(f"Not yet: {hint}", diagnosis=hint)
    if np.max(np.abs(e_vals)) > 0 and _close(a_vals, -e_vals, scale, rtol):
        return _fail("Not yet: the sign of your whole answer is flipped.", diagnosis="sign")
    for factor, words in [(2, "twice"), (0.5, "half")]:
        if np.max(np.abs(e_vals)) > 0 and _close(a_vals, factor * e_vals, scale, rtol):
            return _fail(f"Not yet: {what} is {words} the right value everywhere (a missing or "
                         "extra factor ½?).", diagnosis="factor 2")
    if _shape(exp) not in ((), (1, 1)):
        rows, cols = _shape(exp)
        bad = [k for k in range(rows * cols)
               if not _close(a_vals[:, k], e_vals[:, k], scale, rtol)]
        where = ", ".join(f"row {k // cols + 1}" if cols == 1 else
                          f"({k // cols + 1}, {k % cols + 1})" for k in bad[:4])
        return _fail(f"Not yet: {len(bad)} of {rows * cols} entries differ from the right "
                     f"answer: {where}.", diagnosis="entries")
    return _fail(f"Not yet: {what} differs from the right answer at ordinary values of the "
                 "symbols.")
