"""Decide whether a student's answer equals the expected one, and say so plainly.

`compare` evaluates both at random admissible points: parameters (plain
symbols, or symbols declared positive) get positive values, coordinates,
their rates and symbols declared only real get values of either sign. The
evaluation is vectorized over the points by a small numpy tree walker (no code
generation, so it costs microseconds per operation), answers larger than
`MAX_NODES` operations are refused before any symbolic work, and a fallback
through sympy's evalf runs under a time budget: every check returns in well
under a second, whatever it is given. It never raises: it returns a `Feedback`.

When the answer is wrong, the feedback names the mistake where it can tell,
first from the exercise's own list of known mistakes, then from generic ones
built from the expected answer: the overall sign, a factor 2 or ½, a transposed
matrix, the sign of the gravity terms (symbol ``g``), a missing damping term or
its sign (``c``, ``c1``, ``b``...), sin for cos, the small-angle form, one
symbol where another belongs (``l1`` where ``r1`` belongs), the inertia about the
wrong point (``I`` vs ``I + m r²``), the velocity-product (Coriolis and
centripetal) terms dropped, halved or doubled, a number put in for g, one term
(of one entry) dropped, halved, doubled or with its sign flipped, and, entry by
entry for a matrix, which entries are off and how (with a score: the fraction of
entries right), a constant multiple of an equation ("you divided by m"), a
number where a formula is asked for, and, for an exercise whose answer is a number,
a rounded value (how far off) or a formula where the number is asked for. A
message never shows the expected answer.

How an answer may be written: ``sp.Eq(a, b)`` is read as a - b, but ``τ = expr``
(one side a lone symbol the exercise does not know) as expr; ``up_to_sign``
accepts the opposite sign of an equation (row by row for a column of equations)
and ``up_to_factor`` any constant multiple of it (constant: free of the
coordinates, their rates and time). The random points come in twins that share
the parameters and differ in the coordinates, which is how a factor is told to be
constant.

An exercise module (``lectureNN.py``) lists only the mistakes these do not cover,
with its own words; ``symbols=`` names the exercise's own symbols (listed when an
answer uses an unknown one) and ``others=`` those the notebook defines for other
exercises, so that an answer using them is compared (and, when wrong, diagnosed)
instead of being told that it uses a symbol the exercise does not know.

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
import numbers
import random
import re
import time
import warnings
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

__all__ = ["Feedback", "compare", "NOT_ATTEMPTED", "MAX_NODES", "MAX_ENTRIES", "FormulaKey"]

MAX_NODES = 20000
"""Answers with more operations than this (all entries together) are refused as too large."""
MAX_ENTRIES = 400
"""Vectors and matrices with more entries than this are refused as too large."""
TIME_BUDGET = 0.4
"""Seconds the slow (evalf) evaluation path may take before the check gives up."""


class _NotAttempted:
    """The placeholder a student replaces with an answer (``answer = ...`` works too)."""

    def __repr__(self):
        return "NOT_ATTEMPTED"


NOT_ATTEMPTED = _NotAttempted()


@dataclass
class Feedback:
    """The outcome of a check: `passed`, a plain `message`, and the `status`.

    `status` is one of "correct", "incorrect", "not attempted", "invalid"; `score`
    is the fraction of parts right (1.0 or 0.0 for a one-part exercise, the
    fraction of entries right for a vector or a matrix); `diagnosis` names the
    mistake found (None when there is none to name).

    Example:
        >>> fb = Feedback(True, "Correct.")
        >>> bool(fb), fb.status, fb.score
        (True, 'correct', 1.0)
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
        # the verdict once: "✔ Correct.", "✘ Not yet: ...", "… Not attempted yet: ..."
        mark = {"correct": "✔", "not attempted": "…"}.get(self.status, "✘")
        text = self.message
        if not self.passed and not text.startswith(("Not yet", "Not attempted")):
            text = f"Not yet: {text[:1].lower()}{text[1:]}"
        return f"{mark} {text}"

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))

    def _repr_html_(self):
        colour = {"correct": "#1b7a33", "not attempted": "#6b6b6b"}.get(self.status, "#b3261e")
        mark = {"correct": "&#10004;", "not attempted": "&#8230;"}.get(self.status, "&#10008;")
        text = html.escape(self.message)
        # the verdict is said once: "✔ Correct.", "✘ Not yet: ...", "✘ Not yet: your answer
        # is a string ..." (a message that does not start with its verdict gets one)
        if not self.message.startswith(("Correct", "Not yet", "Not attempted")):
            text = f"Not yet: {text[:1].lower()}{text[1:]}" if not self.passed else text
        head, _, rest = text.partition(":") if text.startswith("Not yet:") else (text, "", "")
        body = f"<b>{head}:</b>{rest}" if rest else f"<b>{text}</b>" if self.passed or \
            self.status == "not attempted" else text
        return (f'<div style="border-left:4px solid {colour};padding:4px 10px;">'
                f'<b style="color:{colour}">{mark}</b> {body}</div>')


class _Unsupported(Exception):
    pass


class _TooSlow(Exception):
    pass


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


def _read_eq(value, known):
    """An equation a = b as a - b; but τ = expr (or expr = F), with τ a lone symbol the
    exercise does not know (`known`: the names it does), is the answer expr itself."""
    if not isinstance(value, sp.Equality):
        return value
    lone = [isinstance(side, sp.Symbol) and known is not None and side.name not in known
            for side in value.args]
    if lone[0] != lone[1]:
        return value.rhs if lone[0] else value.lhs
    return value.lhs - value.rhs


def _read_eqs(value, known):
    """`_read_eq` on a single answer and on each entry of a list, array or Matrix."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_read_eqs(v, known) for v in value]
    if isinstance(value, sp.MatrixBase):
        return [[_read_eq(value[i, j], known) for j in range(value.cols)]
                for i in range(value.rows)]
    return _read_eq(value, known)


def _as_sympy(value, what, known=None):
    """Turn an answer into a sympy Matrix or scalar; return (object, None) or (None, message).

    `known`: the names of the exercise's symbols, for reading τ = expr (see `_read_eq`)."""
    if isinstance(value, (np.ndarray, list, tuple, sp.MatrixBase, sp.Equality)):
        value = _read_eqs(value, known)
    if isinstance(value, bool):
        return None, f"{what} is True/False, but a formula or a number is expected."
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
                return None, (f"{what} has an entry that is not a formula (a "
                              f"{type(entry).__name__}).")
        return value, None
    try:
        value = sp.sympify(value, strict=True)
    except Exception:
        return None, (f"{what} is a {type(value).__name__}, but a sympy formula or a number "
                      "is expected.")
    if not isinstance(value, sp.Expr):
        return None, f"{what} is not a formula or a number ({type(value).__name__})."
    return value, None


def _count_entries(value, limit):
    """How many leaves a nested list/tuple holds, counting no further than `limit` + 1."""
    count, stack = 0, [value]
    while stack:
        item = stack.pop()
        if isinstance(item, (list, tuple)):
            stack.extend(item)
            count += not item  # an empty list still counts, so [[]] * 10**6 is bounded
        else:
            count += 1
        if count > limit:
            break
    return count


def _count_nodes(obj, limit):
    """The number of nodes of a sympy expression or Matrix, counting no further than `limit`+1."""
    count = 0
    for root in (obj if isinstance(obj, sp.MatrixBase) else [obj]):
        for _ in sp.preorder_traversal(root):
            count += 1
            if count > limit:
                return count
    return count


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


def _entries(obj):
    return list(obj) if isinstance(obj, sp.MatrixBase) else [obj]


def _unknowns(obj):
    """The free symbols and the functions of time (coordinates and their derivatives)."""
    symbols, funcs = set(), set()
    for e in _entries(obj):
        symbols |= e.free_symbols
        funcs |= set(e.atoms(AppliedUndef)) | set(e.atoms(sp.Derivative))
    return symbols, funcs


# -- vectorized numeric evaluation ------------------------------------------------------------

_UNARY = {sp.sin: np.sin, sp.cos: np.cos, sp.tan: np.tan, sp.exp: np.exp, sp.log: np.log,
          sp.sinh: np.sinh, sp.cosh: np.cosh, sp.tanh: np.tanh, sp.asin: np.arcsin,
          sp.acos: np.arccos, sp.atan: np.arctan, sp.asinh: np.arcsinh, sp.acosh: np.arccosh,
          sp.atanh: np.arctanh, sp.conjugate: np.conj,
          sp.sec: lambda x: 1 / np.cos(x), sp.csc: lambda x: 1 / np.sin(x),
          sp.cot: lambda x: 1 / np.tan(x),
          sp.Abs: lambda x: np.abs(x).astype(complex), sp.re: lambda x: x.real + 0j,
          sp.im: lambda x: x.imag + 0j, sp.sign: lambda x: np.sign(x.real) + 0j,
          sp.floor: lambda x: np.floor(x.real) + 0j,
          sp.ceiling: lambda x: np.ceil(x.real) + 0j}


def _constant(node):
    try:
        return complex(node)
    except OverflowError:  # an integer too large for a float
        return complex(float("inf") if node > 0 else -float("inf"))


def _apply(node, args):
    func = node.func
    if func is sp.Add:
        return sum(args[1:], args[0])
    if func is sp.Mul:
        out = args[0]
        for a in args[1:]:
            out = out * a
        return out
    if func is sp.Pow:
        return np.power(args[0], args[1])
    if func in _UNARY and len(args) == 1:
        return _UNARY[func](args[0])
    if func is sp.atan2:
        return np.arctan2(args[0].real, args[1].real) + 0j
    if func in (sp.Max, sp.Min):
        pick = np.maximum if func is sp.Max else np.minimum
        return pick.reduce([a.real for a in args]) + 0j
    raise _Unsupported(type(node).__name__)


def _numeric(roots, env, n):
    """Values of the sympy expressions `roots` at n points, as an (n, len(roots)) complex array.

    `env` maps the leaves (symbols, q(t), its derivatives) to arrays of n values; shared
    subexpressions are evaluated once; no recursion, so deep trees are fine.
    """
    memo = {}
    with np.errstate(all="ignore"):
        for root in roots:
            stack = [(root, False)]
            while stack:
                node, ready = stack.pop()
                if node in memo:
                    continue
                if node in env:
                    memo[node] = env[node]
                elif isinstance(node, (sp.Number, sp.NumberSymbol)) or node is sp.I:
                    memo[node] = np.full(n, _constant(node))
                elif isinstance(node, (sp.Symbol, sp.Derivative, AppliedUndef)) or not node.args:
                    raise _Unsupported(type(node).__name__)
                elif not ready:
                    stack.append((node, True))
                    stack.extend((a, False) for a in node.args if a not in memo)
                else:
                    memo[node] = np.asarray(_apply(node, [memo[a] for a in node.args]),
                                            dtype=complex) * np.ones(n)
        return np.stack([memo[r] for r in roots], axis=1)


def _numeric_slow(roots, env, n, deadline):
    """The same values through sympy's evalf, one point at a time, within the time budget."""
    out = np.empty((n, len(roots)), dtype=complex)
    for k in range(n):
        subs = {leaf: sp.Float(values[k].real, 17) for leaf, values in env.items()}
        for j, root in enumerate(roots):
            if deadline is not None and time.perf_counter() > deadline:
                raise _TooSlow
            value = sp.N(root.xreplace(subs), 17)
            try:
                out[k, j] = complex(value)
            except (TypeError, ValueError):
                out[k, j] = complex("nan")
    return out


class _Points:
    """Random admissible points and the evaluation of expressions there.

    The points come in twins: point k + half has the parameters of point k, and other
    values of the coordinates (functions of time, their rates, time, and the symbols that
    take either sign, as θ written as a plain symbol). So a factor that is the same at the
    twins is free of the coordinates: a constant, in the sense of an equation of motion.
    """

    def __init__(self, symbols, funcs, n, seed, deadline, times=(), ranges=None):
        rng = random.Random(seed)
        self.half, self.n, self.deadline = n, 2 * n, deadline
        self.ranges = dict(ranges or {})
        self.env = {}
        self.coordinates = set(funcs) | set(times)
        for s in sorted(symbols, key=str):
            values = self.draw(s, rng)
            if self._signed(s) or s in times:
                self.coordinates.add(s)
            else:
                values[n:] = values[:n]
            self.env[s] = values
        for f in sorted(funcs, key=str):
            span = self.ranges.get(str(f.func)) if isinstance(f, AppliedUndef) else None
            self.env[f] = np.array([rng.uniform(*span) if span else
                                    rng.choice([-1, 1]) * rng.uniform(0.2, 1.6)
                                    for _ in range(self.n)], dtype=complex)
        self.rng = rng

    @staticmethod
    def _signed(s):
        return not (s.is_positive or s.is_nonnegative or s.is_real is None)

    def draw(self, s, rng=None):
        rng = rng or self.rng
        span = self.ranges.get(s.name)
        if span:
            values = [rng.uniform(*span) for _ in range(self.n)]
        elif not self._signed(s):
            values = [rng.uniform(0.6, 2.2) for _ in range(self.n)]
        else:
            values = [rng.choice([-1, 1]) * rng.uniform(0.3, 2.0) for _ in range(self.n)]
        return np.array(values, dtype=complex)

    def fast_values(self, obj, env=None):
        return _numeric(_entries(obj), self.env if env is None else env, self.n)

    def values(self, obj, env=None):
        env = self.env if env is None else env
        roots = _entries(obj)
        try:
            return _numeric(roots, env, self.n)
        except _Unsupported:
            return _numeric_slow(roots, env, self.n, self.deadline)


def _close(a, b, rtol):
    """Whether a and b (arrays of shape (points, entries)) agree, entry by entry."""
    scale = np.max(np.abs(b), axis=0) if b.size else np.zeros(0)
    floor = 1e-9 * (np.max(scale) if scale.size else 0.0) + 1e-12
    return bool(np.all(np.abs(a - b) <= rtol * np.maximum(scale, floor) + 1e-12))


def _entry_close(a, b, rtol):
    """Per entry: whether the entry of a agrees with that of b at every point."""
    scale = np.max(np.abs(b), axis=0)
    floor = 1e-9 * (np.max(scale) if scale.size else 0.0) + 1e-12
    return np.all(np.abs(a - b) <= rtol * np.maximum(scale, floor) + 1e-12, axis=0)


# -- the generic mistakes, built from the expected answer -----------------------------------

_DAMPING = re.compile(r"^(c|b|d)(_?\w*\d+)?$")
_FAMILY = re.compile(r"^([A-Za-z]+?)_?(\d+)$")
_ROLES = {"r": "the centre-of-mass distance", "l": "the link length", "L": "the link length",
          "m": "the mass", "I": "the inertia"}


def _swap_message(wrong, right):
    """'l1 appears where r1 belongs', with the roles of the symbols when they are known."""
    def role(name):
        match = _FAMILY.match(name)
        key = match.group(1) if match else name
        return f"{_ROLES[key]} {name}" if key in _ROLES else name
    return f"{role(wrong)} appears where {role(right)} belongs."


def _trig_swap(expr):
    return expr.replace(lambda e: isinstance(e, (sp.sin, sp.cos)),
                        lambda e: (sp.cos if isinstance(e, sp.sin) else sp.sin)(e.args[0]))


def _small_angle(expr, second_order):
    def cos_form(u):
        return 1 - u ** 2 / 2 if second_order else sp.S.One
    return expr.replace(lambda e: isinstance(e, (sp.sin, sp.cos, sp.tan)),
                        lambda e: cos_form(e.args[0]) if isinstance(e, sp.cos) else e.args[0])


def _generic_mistakes(exp, points, known):
    """Yield (diagnosis, message, values) for the usual wrong versions of `exp`, cheapest
    and likeliest first.

    `values` is the wrong expression (evaluated by the caller, on the fast path only), its
    values already, or a function returning them. Most variants only change the values
    given to symbols (g -> -g, r2 -> l1), so they cost one evaluation and no sympy work.
    """
    fast = points.fast_values
    entries = _entries(exp)
    times = {a for e in entries for f in e.atoms(AppliedUndef) for a in f.args}
    symbols = {s.name: s for e in entries for s in e.free_symbols if s not in times}
    every = {s.name: s for s in known if s not in times and s in points.env}
    every.update(symbols)

    def sub(change):
        """The values of exp with some symbols given other values: {symbol: values}."""
        def evaluate():
            env = dict(points.env)
            env.update(change)
            return fast(exp, env)
        return evaluate

    env = points.env
    if "g" in symbols:
        g = symbols["g"]
        yield ("gravity sign", "the gravity terms have the wrong sign: check the sign of V in "
               "L = T − V, and which way gravity pulls.", sub({g: -env[g]}))
        yield ("gravity missing", "the gravity terms are missing.", sub({g: 0 * env[g]}))
        for value in (9.81, 9.8, 9.80665, 10):
            yield ("number for g", "a number was put in for g: keep g as the symbol g, the "
                   "exercise asks for a formula.", sub({g: 0 * env[g] + value}))
    damping = [s for name, s in symbols.items() if _DAMPING.match(name)]
    if damping:
        names = " and ".join(sorted(c.name for c in damping))
        yield ("damping sign", f"the damping terms (those with {names}) have the wrong sign: a "
               "damper's force opposes the velocity (Q = −c q̇ on the right-hand side of the "
               "Euler–Lagrange equation).", sub({c: -env[c] for c in damping}))
        yield ("damping missing", f"the damping terms (those with {names}) are missing.",
               sub({c: 0 * env[c] for c in damping}))
    # the velocity-product terms (Coriolis, centripetal): rates scaled by s, f(s) quadratic
    rates = [f for f in env if isinstance(f, sp.Derivative) and f.derivative_count == 1
             and any(e.has(f) for e in entries)]
    if rates:
        plus, zero, minus = (sub({f: factor * env[f] for f in rates})() for factor in (1, 0, -1))
        quadratic = (plus - 2 * zero + minus) / 2
        if np.max(np.abs(quadratic)) > 1e-9 * max(np.max(np.abs(plus)), 1e-300):
            for factor, words in [(0, "are missing"), (0.5, "are half what they should be"),
                                  (2, "are twice what they should be")]:
                yield ("coriolis", "the Coriolis and centripetal terms (the products of the "
                       f"rates, q̇_i q̇_j) {words}.", plus - (1 - factor) * quadratic)
    # the inertia about the wrong point: I_i without (or with an extra) m_i r_i²
    for name, inertia in symbols.items():
        match = _FAMILY.match(name) if name != "I" else None
        if name != "I" and not (match and match.group(1) == "I"):
            continue
        index = match.group(2) if match else ""
        mass, dist = every.get(f"m{index}"), every.get(f"r{index}")
        if mass is None or dist is None:
            continue
        parallel = env[mass] * env[dist] ** 2
        yield ("inertia point", "the inertia is taken about the wrong point: "
               f"{name} is the inertia about the centre of mass, and the inertia about the "
               "joint adds the mass times the squared distance (parallel-axis theorem).",
               sub({inertia: env[inertia] - parallel}))
        yield ("inertia point", "the inertia is taken about the wrong point: the "
               f"parallel-axis term is counted twice ({name} is already the inertia about the "
               "centre of mass, and the mass times the squared distance is added once).",
               sub({inertia: env[inertia] + parallel}))
    # one family of symbols where another belongs (l1, l2 for r1, r2)
    families = {}
    for name, s in every.items():
        match = _FAMILY.match(name)
        if match:
            families.setdefault(match.group(1), {})[match.group(2)] = s
    for right_key, right in families.items():
        for wrong_key, wrong in families.items():
            common = [k for k in right if k in wrong and right[k].name in symbols]
            if wrong_key == right_key or len(common) < 2:
                continue
            k = common[0]
            yield ("swapped symbols", _swap_message(wrong[k].name, right[k].name)[:-1]
                   + f", and likewise for the other links ({wrong_key} for {right_key}).",
                   sub({right[k]: env[wrong[k]] for k in common}))
    if any(e.has(sp.sin, sp.cos) for e in entries):
        yield ("sin for cos", "sin and cos are swapped: check from which line the angle is "
               "measured.", _map(exp, _trig_swap))
        for order in (False, True):
            yield ("small angle", "the small-angle approximation was used (sin θ ≈ θ, "
                   "cos θ ≈ 1), but the exercise asks for the exact form.",
                   _map(exp, lambda e, o=order: _small_angle(e, o)))
    # one symbol where another belongs
    count = 0
    for right in sorted(symbols):
        for wrong in sorted(every):
            if wrong == right or count >= 120:
                continue
            count += 1
            yield ("swapped symbols", _swap_message(wrong, right),
                   sub({symbols[right]: env[every[wrong]]}))
    # one term of one entry dropped, halved, doubled or with its sign flipped
    yield from _term_mistakes(exp, points)


def _terms(expr):
    """The terms of an entry: its own, and those of its expansion when that is small."""
    found = list(sp.Add.make_args(expr))
    found = found if len(found) > 1 else []
    if _count_nodes(expr, 200) <= 200:
        found += [a for a in sp.Add.make_args(sp.expand(expr)) if a not in found]
    return found if len(found) > 1 else []


def _term_mistakes(exp, points):
    """(diagnosis, message, values) for one term of one entry changed; the values come
    from a function that evaluates the changed entry only."""
    matrix = isinstance(exp, sp.MatrixBase)
    entries = _entries(exp)
    cols = exp.cols if matrix else 1
    base = points.fast_values(exp)
    count = 0

    def values(k, new):
        out = base.copy()
        out[:, k] = points.fast_values(new)[:, 0]
        return out

    for k, entry in enumerate(entries):
        where = ""
        if matrix:
            i, j = divmod(k, cols)
            where = f" of row {i + 1}" if cols == 1 else f" of entry ({i + 1}, {j + 1})"
        for term in _terms(entry):
            for change, words in [(-term, "is missing"),
                                  (term, "is twice what it should be (a missing ½?)"),
                                  (-term / 2, "is half what it should be (an extra ½?)"),
                                  (-2 * term, "has the wrong sign")]:
                count += 1
                if count > 160:
                    return
                yield ("term", f"one term{where} {words}.",
                       lambda k=k, new=entry + change: values(k, new))


def _map(obj, fn):
    return obj.applyfunc(fn) if isinstance(obj, sp.MatrixBase) else fn(obj)


def _entry_details(a_vals, e_vals, shape, rtol):
    """Which entries of a matrix are off, and how ('(1, 2): the wrong sign')."""
    rows, cols = shape
    ok = _entry_close(a_vals, e_vals, rtol)
    details = []
    for k in np.nonzero(~ok)[0]:
        i, j = divmod(int(k), cols)
        where = f"row {i + 1}" if cols == 1 else f"({i + 1}, {j + 1})"
        a, e = a_vals[:, k:k + 1], e_vals[:, k:k + 1]
        how = None
        if np.max(np.abs(e)) > 0:
            for factor, words in [(-1, "the wrong sign"), (0.5, "half the right value"),
                                  (2, "twice the right value"), (0, "zero, but it should not be")]:
                if _close(a, factor * e, rtol):
                    how = words
                    break
        if how is None and rows == cols and i != j:
            partner = j * cols + i
            if _close(a, e_vals[:, partner:partner + 1], rtol) and not _close(a, e, rtol):
                how = "it belongs at the transposed place"
        details.append(f"{where}: {how}" if how else where)
    return int(np.sum(ok)), details


# -- compare -------------------------------------------------------------------------------------

def compare(answer, expected, mistakes=None, up_to_sign=False, rtol=1e-8, samples=8, seed=0,
            what="your answer", symbols=None, up_to_factor=False, others=None):
    """Check `answer` against `expected` by evaluation at random admissible points.

    Args:
        answer: what the student wrote: a sympy expression, Matrix, list, number
            or equation (an equation a = b is read as a - b).
        expected: the right answer, same kinds.
        mistakes: optional dict hint -> wrong expression: if the answer equals
            one of these wrong expressions, the hint is the message.
        up_to_sign: accept -expected too (an equation of motion written with
            its sides swapped); for a column, each row is an equation of its own.
        up_to_factor: the answer is an equation (= 0): accept any nonzero constant
            multiple of it (constant: free of the coordinates, their rates and time;
            it may hold parameters), per row for a column. Without it, such a multiple
            is rejected with a message that names the factor ("you divided by m").
        rtol: relative tolerance of the numeric comparison.
        samples: number of random points.
        seed: the random points are fixed by it, so feedback is reproducible.
        what: how the answer is called in messages.
        symbols: the exercise's own symbols (Symbols, names or functions of time)
            besides those of `expected`; an answer may use them, and they are the
            ones listed when an answer uses a symbol that is unknown.
        others: symbols an answer may use too without their being listed (those the
            notebook defines for other exercises); the symbols of `mistakes` count
            among them. Any other symbol that changes the value is reported as unknown.

    Returns:
        a Feedback; never raises. A check that is set up wrongly (its expected
        answer, mistakes, rtol, samples, seed or symbols) fails every answer with a
        message that says so: the exercise author's error is not the student's.

    Example:
        >>> import sympy as sp
        >>> from robodyn.checking import compare
        >>> x = sp.Symbol('x')
        >>> compare(sp.sin(x)**2 + sp.cos(x)**2, 1).passed
        True
    """
    try:
        _check_settings(mistakes, rtol, samples, seed, symbols, others)
        return _compare(answer, expected, mistakes, up_to_sign, rtol, samples, seed, str(what),
                        symbols, up_to_factor, others)
    except _Misconfigured as exc:
        return _fail(f"This check is set up wrongly ({exc}): it cannot judge any answer. "
                     "Please tell the instructor.", status="invalid", diagnosis="misconfigured")
    except _TooSlow:
        cap = str(what)[:1].upper() + str(what)[1:]
        return _fail(f"{cap} takes too long to evaluate (it uses functions that only sympy's "
                     "slow numerics know). Write it with elementary functions.",
                     status="invalid", diagnosis="too slow")
    except RecursionError:
        cap = str(what)[:1].upper() + str(what)[1:]
        return _fail(f"{cap} is nested too deeply to check (a function of a function of ... "
                     "hundreds of levels). Simplify it before checking.", status="invalid",
                     diagnosis="too large")
    except Exception as exc:  # the checker answers; it does not raise at a student
        cap = str(what)[:1].upper() + str(what)[1:]
        return _fail(f"{cap} could not be checked ({type(exc).__name__}). Write it as a sympy "
                     "formula in the exercise's symbols.", status="invalid")


def _not_an_answer(answer, Cap):
    """The message for answers that are not formulas at all, or None."""
    if answer is None or answer is Ellipsis or answer is NOT_ATTEMPTED:
        return _fail("Not attempted yet: replace the placeholder with your answer.",
                     status="not attempted")
    if isinstance(answer, str):
        return _fail(f"{Cap} is a string (text in quotes). Write it as a sympy formula "
                     "built from the exercise's symbols, without quotes.", status="invalid")
    if isinstance(answer, dict):
        return _fail(f"{Cap} is a dict, but a formula, a vector or a matrix is expected.",
                     status="invalid")
    if callable(answer) and not isinstance(answer, (sp.Basic, sp.MatrixBase)):
        return _fail(f"{Cap} is a function. Return (or write) the formula itself, not a "
                     "function that makes it.", status="invalid")
    too_large = _fail(f"{Cap} is very large (more than {MAX_NODES} operations). Simplify it "
                      "(or write it out by hand) before checking.", status="invalid",
                      diagnosis="too large")
    if isinstance(answer, (list, tuple)) and _count_entries(answer, MAX_ENTRIES) > MAX_ENTRIES:
        return too_large
    if isinstance(answer, np.ndarray) and answer.size > MAX_ENTRIES:
        return too_large
    if isinstance(answer, sp.MatrixBase) and answer.rows * answer.cols > MAX_ENTRIES:
        return too_large
    return None


def _normalize(ans, by_name, funcs_by_name):
    """A student's Symbol('m') is the exercise's m, whatever assumptions either was made with;
    likewise theta(t) made with sp.Function."""
    rule = {}
    for e in _entries(ans):
        for s in e.free_symbols:
            if s.name in by_name and s != by_name[s.name]:
                rule[s] = by_name[s.name]
    if rule:
        ans = _map(ans, lambda e: e.xreplace(rule))
    rule = {}
    for e in _entries(ans):
        for f in e.atoms(AppliedUndef):
            target = funcs_by_name.get((str(f.func), f.args))
            if target is not None and target != f:
                rule[f] = target
    if rule:
        ans = _map(ans, lambda e: e.xreplace(rule))
    return ans


def _names(symbols, funcs):
    """How the exercise's symbols are listed to a student: 'I, g, m and theta(t)'."""
    shown = sorted({str(f) for f in funcs if isinstance(f, AppliedUndef)})
    t_in_funcs = any(isinstance(f, AppliedUndef) and sp.Symbol("t") in f.args for f in funcs)
    shown = sorted({s.name for s in symbols if not (t_in_funcs and s.name == "t")}) + shown
    if not shown:
        return "numbers only"
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]


def _split_known(items):
    """Symbols and functions of time out of a list of Symbols, names and q(t)."""
    symbols, funcs = set(), set()
    for s in items or ():
        if isinstance(s, AppliedUndef):
            funcs.add(s)
        elif isinstance(s, sp.Symbol):
            symbols.add(s)
        elif isinstance(s, str):
            symbols.add(sp.Symbol(s))
    return symbols, funcs


def _factors(a_vals, values, groups, half):
    """Per group of entries (one equation each): the factor f with a = f values at each
    point, as an array (points, groups); None unless every group has one, nonzero,
    finite and the same at the twin points (so free of the coordinates)."""
    out = np.empty((a_vals.shape[0], len(groups)), dtype=complex)
    rows = np.arange(a_vals.shape[0])
    for g, idx in enumerate(groups):
        v, a = values[:, idx], a_vals[:, idx]
        pick = np.argmax(np.abs(v), axis=1)
        denominator = v[rows, pick]
        if not np.all(np.abs(denominator) > 0):
            return None
        f = a[rows, pick] / denominator
        if not (np.all(np.isfinite(f)) and np.all(np.abs(f) > 1e-9)):
            return None
        if not _close(a, f[:, None] * v, 1e-9) or not np.allclose(
                f[:half], f[half:], rtol=1e-9, atol=0):
            return None
        out[:, g] = f
    return out


def _factor_text(f, points, parameters):
    """The factor f (values at the points) as a formula in the parameters: a number times
    a product of at most two of their powers (±1, ±2); None when it is no such thing."""
    half = points.half
    if not np.all(np.abs(f[:half].imag) < 1e-9 * np.abs(f[:half])):
        return None
    f = f[:half].real
    sign = 1 if f[0] > 0 else -1
    if not np.all(np.sign(f) == sign):
        return None
    logs = np.log(np.abs(f))
    params = sorted(parameters, key=str)
    plogs = [np.log(np.abs(points.env[p][:half].real)) for p in params]
    powers = (-2, -1, 1, 2)
    combos = [()] + [((i, n),) for i in range(len(params)) for n in powers] + [
        ((i, n), (j, q)) for i in range(len(params)) for j in range(i + 1, len(params))
        for n in powers for q in powers]
    for combo in combos:
        rest = logs - sum((n * plogs[i] for i, n in combo), np.zeros(half))
        if np.ptp(rest) > 1e-7:
            continue
        number = sp.Rational(float(np.exp(np.mean(rest)))).limit_denominator(12)
        if abs(float(number) - float(np.exp(np.mean(rest)))) > 1e-7 * float(number):
            continue
        return sign * number * sp.Mul(*[params[i] ** n for i, n in combo])
    return None


def _factor_words(factor):
    """'you divided by m', 'you multiplied by m', 'it is the right one times k/m'."""
    if factor is None:
        return "your answer is the right one times a constant factor"
    sign = ", and flipped its sign" if factor.could_extract_minus_sign() else ""
    size = -factor if sign else factor
    num, den = sp.fraction(size)
    if num == 1 and den != 1:
        return f"you divided by {den}{sign}"
    if den == 1 and not size.is_Number:
        return f"you multiplied by {num}{sign}"
    return f"your answer is the right one times {factor}"


class _Misconfigured(ValueError):
    """A check set up wrongly by its author: its every answer fails, saying so."""


def _check_settings(mistakes, rtol, samples, seed, symbols, others):
    """Raise _Misconfigured where a setting of the check (the author's) is wrong."""
    if isinstance(rtol, bool) or not isinstance(rtol, numbers.Real) or not 0 < rtol < 0.01:
        # a looser tolerance would pass near misses; NaN or a negative one fails everything
        raise _Misconfigured(f"rtol must be a number between 0 and 0.01, got {rtol!r}")
    for name, value, low in (("samples", samples, 1), ("seed", seed, 0)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
            raise _Misconfigured(f"{name} must be an integer of at least {low}, got {value!r}")
    if mistakes is not None and not isinstance(mistakes, dict):
        raise _Misconfigured(f"mistakes must be a dict hint -> wrong answer, got "
                             f"{type(mistakes).__name__}")
    for name, value in (("symbols", symbols), ("others", others)):
        if value is not None and not isinstance(value, (list, tuple, set, frozenset)):
            raise _Misconfigured(f"{name} must be a list of symbols or names, got {value!r}")


def _compare(answer, expected, mistakes, up_to_sign, rtol, samples, seed, what, symbols,
             up_to_factor=False, others=None):
    deadline = time.perf_counter() + TIME_BUDGET
    Cap = what[:1].upper() + what[1:]
    early = _not_an_answer(answer, Cap)
    if early is not None:
        return early
    exp, problem = _as_sympy(expected, "the expected answer")
    ans, unread = _as_sympy(answer, Cap)
    if problem is None and unread is None and _shape(ans) == _shape(exp) and \
            _count_nodes(ans, MAX_NODES) <= MAX_NODES and ans == exp:
        return Feedback(True, "Correct.")  # exact and free: nothing to evaluate
    key = FormulaKey.build(expected, mistakes, up_to_sign, rtol, samples, seed, symbols,
                           up_to_factor, others, deadline=deadline)
    return key.judge(answer, what, deadline=deadline, prechecked=True)


def _leaf_id(leaf):
    """A leaf of the points as plain data: ('s', name, assumptions) for a symbol,
    ('f', name, order) for q(t) and its derivatives (of the time symbol `t`)."""
    if isinstance(leaf, sp.Symbol):
        return ["s", leaf.name, {k: v for k, v in leaf.assumptions0.items() if v is not None}]
    if isinstance(leaf, sp.Derivative):
        return ["f", str(leaf.expr.func), int(leaf.derivative_count)]
    return ["f", str(leaf.func), 0]


def _leaf_from_id(data, time):
    kind, name, extra = data
    if kind == "s":
        return sp.Symbol(name, **extra)
    f = sp.Function(name)(time)
    return f.diff(time, extra) if extra else f


class _Lazy:
    """The generic mistakes of an expected answer, evaluated one by one when first asked
    for, and kept: (diagnosis, message, values) in the order they are tried."""

    def __init__(self, generator):
        self._gen, self._done = generator, []

    def __iter__(self):
        yield from self._done
        for item in self._gen:
            self._done.append(item)
            yield item

    def materialize(self):
        for _ in self:
            pass
        return self._done


class FormulaKey:
    """The expected side of a formula check, as values at random admissible points.

    Built from the expected answer (`build`), it holds everything `judge` needs: the
    points, the expected values there, the values of the listed and of the usual
    (generic) mistakes, the shape and the symbols' names. `judge` never looks at a
    formula of the key, so a key written out as data (`to_data`, the student edition's
    fingerprint) judges an answer exactly as the key it came from.

    Example:
        >>> import sympy as sp
        >>> x = sp.Symbol('x')
        >>> key = FormulaKey.build(2*x, {}, False, 1e-8, 8, 0, None, False, None)
        >>> key.judge(x + x).passed, FormulaKey.from_data(key.to_data()).judge(x).passed
        (True, False)
    """

    @classmethod
    def build(cls, expected, mistakes, up_to_sign, rtol, samples, seed, symbols,
              up_to_factor, others, deadline=None, ranges=None):
        self = cls()
        self.deadline = deadline
        exp, problem = _as_sympy(expected, "the expected answer")
        if problem:
            raise _Misconfigured(problem)
        exp_symbols, exp_funcs = _unknowns(exp)
        wrong = {}
        self.dropped = []  # listed mistakes that could never be recognised (another shape)
        for hint, expr in (mistakes or {}).items():
            w, problem = _as_sympy(expr, "a listed mistake")
            if problem is None and _shape(w) == () and _shape(exp) == (1, 1):
                w = sp.Matrix([[w]])
            if problem is None and _shape(w) == _shape(exp):
                wrong[hint] = w
            else:
                self.dropped.append(hint)
        own_symbols, own_funcs = _split_known(symbols)
        other_symbols, other_funcs = _split_known(others)
        known = own_symbols | other_symbols
        other = set().union(*(_unknowns(w)[0] for w in wrong.values())) | known
        mistake_funcs = set().union(*(_unknowns(w)[1] for w in wrong.values()))
        mistake_funcs |= own_funcs | other_funcs
        by_name = {s.name: s for s in other}
        by_name.update({s.name: s for s in exp_symbols})
        funcs = {f for f in exp_funcs | mistake_funcs if isinstance(f, AppliedUndef)}
        times = {a for f in funcs for a in f.args if isinstance(a, sp.Symbol)}
        for s in times:  # the time symbol is a coordinate, not a parameter
            by_name.setdefault(s.name, s)
        self.shape = _shape(exp)
        self.numeric = not (exp_symbols or exp_funcs)
        self.symbols = {name: by_name[name] for name in sorted(by_name)}
        self.functions = sorted(funcs, key=str)
        self.time = next(iter(times)) if len(times) == 1 else sp.Symbol("t")
        self.up_to_sign, self.up_to_factor, self.rtol, self.seed = (
            bool(up_to_sign), bool(up_to_factor), float(rtol), int(seed))
        leaves_funcs = set(exp_funcs) | {f for w in wrong.values() for f in _unknowns(w)[1]}
        # building a key may take the slow (evalf) path for an unusual function, but not
        # for ever
        budget = deadline if deadline is not None else time.perf_counter() + 10.0
        points = _Points(set(self.symbols.values()), leaves_funcs, samples, seed, budget,
                         times, ranges=ranges)
        self.points = points
        self.listed = _names(exp_symbols | own_symbols, {f for f in exp_funcs | own_funcs
                                                         if isinstance(f, AppliedUndef)})
        self.parameters = sorted((s for s in exp_symbols | known if s not in points.coordinates
                                  and s in points.env), key=str)
        self.moving = any(c in points.coordinates for c in exp_symbols | exp_funcs)
        self.e_vals = points.values(exp)
        if not np.all(np.isfinite(self.e_vals)):
            raise _Misconfigured("the expected answer is not finite at its own random points")
        self.wrong = [(hint, points.values(w)) for hint, w in wrong.items()]
        square = self.shape not in ((), (1, 1)) and exp.rows == exp.cols
        self.transposed = points.values(exp.T) if square else None
        self.generic = _Lazy(_generic_mistakes(exp, points, known)) if not self.numeric \
            else _Lazy(iter(()))
        points.deadline = deadline
        return self

    # -- as data (the student edition's fingerprint) ---------------------------------------

    def to_data(self, encode=None):
        """The key as JSON-able data; `encode` turns a complex array into data."""
        encode = encode or _encode_values
        points = self.points
        generic, seen = [], set()
        for diagnosis, message, values in self.generic:
            try:
                if callable(values):
                    values = values()
                elif not isinstance(values, np.ndarray):
                    values = points.fast_values(values)
            except Exception:  # a candidate that cannot be evaluated is never tried
                continue
            if np.all(np.isfinite(values)) and not _close(values, self.e_vals, self.rtol):
                digest = values.tobytes()
                if digest in seen:  # the first of equal candidates is the one that answers
                    continue
                seen.add(digest)
                generic.append([diagnosis, message, self._sparse(values, encode)])
        leaves = [[_leaf_id(leaf), encode(values), leaf in points.coordinates]
                  for leaf, values in points.env.items()]
        return {"shape": [int(x) for x in self.shape], "numeric": self.numeric,
                "symbols": [_leaf_id(s) for s in self.symbols.values()],
                "functions": [str(f.func) for f in self.functions], "time": self.time.name,
                "up_to_sign": self.up_to_sign, "up_to_factor": self.up_to_factor,
                "rtol": self.rtol, "seed": self.seed, "half": points.half,
                "leaves": leaves, "listed": self.listed,
                "parameters": [s.name for s in self.parameters], "moving": self.moving,
                "expected": encode(self.e_vals),
                "wrong": [[hint, self._sparse(v, encode)] for hint, v in self.wrong],
                "transposed": None if self.transposed is None else encode(self.transposed),
                "generic": generic}

    def _sparse(self, values, encode):
        """A candidate's values as the entries where it differs from the expected ones."""
        cols = [k for k in range(values.shape[1])
                if not np.array_equal(values[:, k], self.e_vals[:, k])]
        return {"cols": cols, "values": encode(values[:, cols])}

    def _dense(self, data, decode):
        values = self.e_vals.copy()
        cols = [int(k) for k in data["cols"]]
        if cols:
            values[:, cols] = decode(data["values"], values.shape[0])
        return values

    @classmethod
    def from_data(cls, data, decode=None):
        """The key back from `to_data` (KeyError/ValueError/TypeError if it is corrupt)."""
        decode = decode or _decode_values
        self = cls()
        self.deadline = None
        time_symbol = sp.Symbol(data["time"])
        self.time = time_symbol
        self.shape = tuple(int(x) for x in data["shape"])
        self.numeric = bool(data["numeric"])
        syms = [_leaf_from_id(d, time_symbol) for d in data["symbols"]]
        self.symbols = {s.name: s for s in syms}
        self.functions = [sp.Function(name)(time_symbol) for name in data["functions"]]
        self.up_to_sign, self.up_to_factor = bool(data["up_to_sign"]), bool(data["up_to_factor"])
        self.rtol, self.seed = float(data["rtol"]), int(data["seed"])
        points = _Points.__new__(_Points)
        points.half = int(data["half"])
        points.n = 2 * points.half
        points.deadline = None
        points.env, points.coordinates = {}, set()
        for leaf_id, values, moving in data["leaves"]:
            leaf = _leaf_from_id(leaf_id, time_symbol)
            points.env[leaf] = decode(values, points.n)
            if moving:
                points.coordinates.add(leaf)
        points.rng = random.Random(self.seed + 3)
        points.ranges = {}  # the points are given: no draw of a leaf of the key is made
        self.points = points
        self.listed = str(data["listed"])
        self.parameters = [self.symbols[name] for name in data["parameters"]]
        self.moving = bool(data["moving"])
        self.e_vals = decode(data["expected"], points.n)
        self.wrong = [(str(h), self._dense(v, decode)) for h, v in data["wrong"]]
        self.transposed = None if data["transposed"] is None else \
            decode(data["transposed"], points.n)
        self.generic = [(str(d), str(m), self._dense(v, decode)) for d, m, v in data["generic"]]
        return self

    # -- judging an answer -----------------------------------------------------------------

    def judge(self, answer, what="your answer", deadline=None, prechecked=False):
        """The feedback on `answer`; never raises (see `compare`)."""
        what = str(what)
        Cap = what[:1].upper() + what[1:]
        try:
            if not prechecked:
                early = _not_an_answer(answer, Cap)
                if early is not None:
                    return early
            return self._judge(answer, what, Cap, deadline)
        except _TooSlow:
            return _fail(f"{Cap} takes too long to evaluate (it uses functions that only "
                         "sympy's slow numerics know). Write it with elementary functions.",
                         status="invalid", diagnosis="too slow")
        except RecursionError:
            return _fail(f"{Cap} is nested too deeply to check (a function of a function of "
                         "... hundreds of levels). Simplify it before checking.",
                         status="invalid", diagnosis="too large")
        except Exception as exc:  # the checker answers; it does not raise at a student
            return _fail(f"{Cap} could not be checked ({type(exc).__name__}). Write it as a "
                         "sympy formula in the exercise's symbols.", status="invalid")

    def _judge(self, answer, what, Cap, deadline):
        if deadline is None:
            deadline = time.perf_counter() + TIME_BUDGET
        points = self.points
        points.deadline = deadline
        rtol, shape = self.rtol, self.shape
        by_name = self.symbols
        known_funcs = set(self.functions)
        funcs_by_name = {(str(f.func), f.args): f for f in known_funcs}
        names = set(by_name) | {str(f.func) for f in known_funcs}
        ans, problem = _as_sympy(answer, Cap, known=names)
        if problem:
            return _fail(problem, status="invalid")
        if _count_nodes(ans, MAX_NODES) > MAX_NODES:
            return _fail(f"{Cap} is very large (more than {MAX_NODES} operations). Simplify it "
                         "(or write it out by hand) before checking.", status="invalid",
                         diagnosis="too large")
        if _shape(ans) == (1, 1) and shape == ():
            ans = ans[0]
        if shape == (1, 1) and _shape(ans) == ():
            ans = sp.Matrix([[ans]])
        if _shape(ans) != shape:
            if _shape(ans) != () and shape != () and _shape(ans) == shape[::-1]:
                return _fail(f"{Cap} is {_describe_shape(_shape(ans))}, but "
                             f"{_describe_shape(shape)} is expected: transpose it.",
                             status="invalid", diagnosis="transposed shape")
            return _fail(f"{Cap} is {_describe_shape(_shape(ans))}, but "
                         f"{_describe_shape(shape)} is expected.", status="invalid",
                         diagnosis="wrong shape")
        ans = _normalize(ans, by_name, funcs_by_name)
        numeric = self.numeric
        ans_symbols, ans_funcs = _unknowns(ans)
        allowed = set(by_name.values())
        strangers = ans_symbols - allowed
        strange_funcs = {f for f in ans_funcs
                         if (f.expr if isinstance(f, sp.Derivative) else f) not in known_funcs}
        # leaves of the answer that the points lack: a rate the expected answer does not
        # use (values of their own, varying like a coordinate), unknown symbols, functions
        env = dict(points.env)
        rng = random.Random(self.seed + 1)
        extra = sorted((f for f in ans_funcs if f not in env and f not in strange_funcs),
                       key=str)
        for f in extra:
            env[f] = np.array([rng.choice([-1, 1]) * rng.uniform(0.2, 1.6)
                               for _ in range(points.n)], dtype=complex)
        for s in sorted(strangers, key=str):
            env[s] = points.draw(s, rng)
        for f in sorted(strange_funcs, key=str):
            env[f] = np.array([rng.choice([-1, 1]) * rng.uniform(0.2, 1.6)
                               for _ in range(points.n)], dtype=complex)
        a_vals = points.values(ans, env)
        if strangers or strange_funcs:
            # a symbol that cancels (t in sin(t)**2 + cos(t)**2) is no mistake: vary it alone
            env2 = dict(env)
            rng2 = random.Random(self.seed + 2)
            for s in sorted(strangers, key=str):
                env2[s] = points.draw(s, rng2)
            for f in sorted(strange_funcs, key=str):
                env2[f] = np.array([rng2.choice([-1, 1]) * rng2.uniform(0.2, 1.6)
                                    for _ in range(points.n)], dtype=complex)
            if not (np.all(np.isfinite(a_vals)) and _close(points.values(ans, env2), a_vals,
                                                            1e-9)):
                unknown = sorted({s.name for s in strangers} | {
                    str(f.expr if isinstance(f, sp.Derivative) else f) for f in strange_funcs})
                if numeric:
                    return _fail(f"{Cap} uses {', '.join(unknown)}: this exercise wants a "
                                 "number: put in the given values.", status="invalid",
                                 diagnosis="unknown symbol")
                return _fail(f"{Cap} uses {', '.join(unknown)}, which this exercise does not "
                             f"know. The exercise's symbols are {self.listed}.",
                             status="invalid", diagnosis="unknown symbol")
        e_vals = self.e_vals
        if not np.all(np.isfinite(a_vals)):
            return _fail(f"{Cap} gives NaN or infinity at ordinary values of its symbols "
                         "(a division by zero, or a number too large for floating point?).",
                         diagnosis="not finite")
        if _close(a_vals, e_vals, rtol):
            return Feedback(True, "Correct.")
        parts = a_vals.shape[1]
        column = shape != () and shape[1] == 1 and shape[0] > 1
        groups = [[k] for k in range(parts)] if column else [list(range(parts))]
        moving = self.moving
        up_to_sign, up_to_factor = self.up_to_sign, self.up_to_factor

        def scaled(values):
            """Whether the answer is `values` times an accepted factor, equation by equation."""
            if up_to_factor and moving and _factors(a_vals, values, groups,
                                                     points.half) is not None:
                return True
            return up_to_sign and all(_close(a_vals[:, g], values[:, g], rtol) or _close(
                a_vals[:, g], -values[:, g], rtol) for g in groups)

        def matches(values):
            return _close(a_vals, values, rtol) or scaled(values)

        parameters = self.parameters
        if scaled(e_vals):
            flipped = [not _close(a_vals[:, g], e_vals[:, g], rtol) for g in groups]
            if all(_close(a_vals[:, g], -e_vals[:, g], rtol)
                   for g, f in zip(groups, flipped) if f):
                if len(groups) == 1 or all(flipped):
                    return Feedback(True, "Correct (written with the opposite overall sign, "
                                          "which is the same equation).")
                rows = ", ".join(str(k + 1) for k, f in enumerate(flipped) if f)
                return Feedback(True, f"Correct (row {rows} written with the opposite sign, "
                                      "which is the same equation).")
            f = _factors(a_vals, e_vals, [list(range(parts))], points.half)
            factor = _factor_text(f[:, 0], points, parameters) if f is not None else None
            words = _factor_words(factor).replace("you ", "") if factor is not None else \
                "times a constant factor"
            return Feedback(True, f"Correct ({words}: a constant factor, free of the "
                                  "coordinates and their rates, gives the same equation).")
        ok = _entry_close(a_vals, e_vals, rtol)
        if up_to_sign:
            ok = ok | _entry_close(a_vals, -e_vals, rtol) if column else max(
                ok, _entry_close(a_vals, -e_vals, rtol), key=np.sum)
        right = int(np.sum(ok)) if parts > 1 else 0
        score_text = f" Score: {right}/{parts}." if parts > 1 else ""

        def fail(message, diagnosis):
            return Feedback(False, message + score_text, status="incorrect",
                            score=right / parts if parts > 1 else 0.0, diagnosis=diagnosis)

        for hint, w in self.wrong:  # the exercise's own words, as they are
            if matches(w):
                return Feedback(False, f"Not yet: {hint}", status="incorrect",
                                score=right / parts if parts > 1 else 0.0, diagnosis=hint)
        if not numeric and not (ans_symbols or ans_funcs):
            # no score: entries that happen to match are numbers, not the formula asked for
            kind = "holds numbers only" if parts > 1 else "is a number"
            return Feedback(False, f"Not yet: {what} {kind}; the exercise asks for a formula "
                            f"in {self.listed}.", status="incorrect", score=0.0,
                            diagnosis="number for a formula")
        nonzero = np.max(np.abs(e_vals)) > 0
        if nonzero and _close(a_vals, -e_vals, rtol):
            return fail("Not yet: the sign of your whole answer is flipped.", "sign")
        for factor, words in [(2, "twice"), (0.5, "half")]:
            if nonzero and matches(factor * e_vals):
                where = "" if numeric else " everywhere"
                return fail(f"Not yet: {what} is {words} the right value{where} (a missing or "
                            "extra factor ½?).", "factor 2")
        if numeric:
            return _number_fail(a_vals, e_vals, self.wrong, points, what, fail)
        if self.transposed is not None and matches(self.transposed):
            return fail("Not yet: your matrix is the transpose of the right one (rows and "
                        "columns swapped): row i belongs to joint i, and column j multiplies "
                        "the j-th rate.", "transposed")
        for diagnosis, message, values in self.generic:
            if self.deadline is not None and time.perf_counter() > deadline:
                break
            try:
                if callable(values):
                    values = values()
                elif not isinstance(values, np.ndarray):
                    values = points.fast_values(values)
            except Exception:  # a candidate that cannot be evaluated quickly is skipped
                continue
            if np.all(np.isfinite(values)) and not _close(values, e_vals, rtol) \
                    and matches(values):
                # a generic diagnosis is inferred, not listed: it says so
                return fail(f"Not yet: {what} differs from the right answer; it looks as if "
                            f"{message}", diagnosis)
        whole = _factors(a_vals, e_vals, [list(range(parts))], points.half) if moving else None
        if whole is not None:
            factor = _factor_text(whole[:, 0], points, parameters)
            if factor is not None and up_to_sign and factor.could_extract_minus_sign():
                factor = -factor  # the sign is free here: only the size is the slip
            if factor is not None:  # a factor like 1.001 is a near miss, not a slip to name
                return fail(f"Not yet: {_factor_words(factor)}: the exercise asks for the "
                            "expression itself, not a multiple of it.", "constant factor")
        if parts > 1:
            flip = up_to_sign and np.sum(_entry_close(a_vals, -e_vals, rtol)) > np.sum(
                _entry_close(a_vals, e_vals, rtol))
            right, details = _entry_details(a_vals, -e_vals if flip else e_vals, shape, rtol)
            bad = parts - right
            return fail(f"Not yet: {bad} of {parts} entries differ from the right answer: "
                        f"{'; '.join(details[:6])}.", "entries")
        return fail(f"Not yet: {what} differs from the right answer at ordinary values of the "
                    "symbols.", None)


def _encode_values(values):
    """A complex array as data: base64 of its float64 real (and imaginary) parts."""
    import base64
    values = np.asarray(values, dtype=complex)
    data = {"shape": list(values.shape),
            "re": base64.b64encode(np.ascontiguousarray(values.real, "<f8").tobytes()).decode()}
    if np.any(values.imag):
        data["im"] = base64.b64encode(np.ascontiguousarray(values.imag, "<f8").tobytes()).decode()
    return data


def _decode_values(data, n=None):
    import base64
    shape = tuple(int(x) for x in data["shape"])
    re_part = np.frombuffer(base64.b64decode(data["re"]), dtype="<f8").reshape(shape)
    out = re_part.astype(complex)
    if "im" in data:
        out = out + 1j * np.frombuffer(base64.b64decode(data["im"]), dtype="<f8").reshape(shape)
    if n is not None and shape[0] != n:
        raise ValueError(f"values for {n} points expected, got {shape[0]}")
    return out


ROUNDED = 0.01
"""A number within this relative difference of a value is read as that value, rounded."""


def _number_fail(a_vals, e_vals, wrong, points, what, fail):
    """The feedback for a wrong number: rounded (close but not exact), or plainly off."""
    def off(values):
        scale = np.max(np.abs(values))
        return np.max(np.abs(a_vals - values)) / scale if scale > 0 else np.inf

    rounded = ("but not exact: use the value Python computes, unrounded (do not type in a "
               "rounded number).")
    difference = off(e_vals)
    if difference < ROUNDED:
        return fail(f"Not yet: close ({100 * difference:.2g} % off) {rounded}", "rounded")
    for hint, w in wrong:
        if off(w) < ROUNDED:
            return fail(f"Not yet: {hint} (Your number is also rounded: use the value Python "
                        "computes.)", hint)
    if off(-e_vals) < ROUNDED:
        return fail("Not yet: the sign of your number is flipped, and it is rounded: use the "
                    "value Python computes.", "sign")
    return fail(f"Not yet: {what} is not the right number.", None)
