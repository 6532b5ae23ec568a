"""Exercises as course content: how they are defined, checked, and fingerprinted.

The library holds only this machinery. The exercises themselves (expected answer, known
mistakes and their diagnoses, hint, worked solution, precision, admissible ranges) are
course content: they live beside the lectures, in ``lectures/exercises/lectureNN.py``,
a module that defines a list ``EXERCISES`` of the four kinds below:

- `Formula`: a sympy expression, column or matrix, checked at random admissible points;
- `Number`: a float, accepted to its stated number of significant figures;
- `Function`: a Python function of numbers, checked at random arguments in their ranges;
- `Choice`: a list of words picked from a fixed set of options.

Every kind compiles into a *key* at a seed: the values of the expected answer and of
each known mistake at random admissible points (numbers: salted hashes of the rounded
value), and the texts of the hints. A check judges an answer against the key only, so
the student edition, which carries the keys as data (a fingerprint file,
``lectureNN.json``, made by ``python -m robodyn.release``) instead of the exercise file,
gives the same verdicts and names the same mistakes as the instructor's copy. The grader
compiles the full key again at fresh points, seeded per submission, so an answer fitted
to the fingerprint's points passes a self-check but not the grade.

Example:
    >>> import sympy as sp
    >>> m, g, l = sp.symbols("m g l", positive=True)
    >>> ex = Formula(name="weight_torque", title="The weight's torque",
    ...              expected=m * g * l, symbols=[m, g, l])
    >>> ex.check(l * g * m).passed, ex.check(-m * g * l).message
    (True, 'Not yet: the sign of your whole answer is flipped.')
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import json
import math
import numbers
import os
import random
import re
import secrets
import sys
from pathlib import Path

import numpy as np
import sympy as sp

from .compare import (
    NOT_ATTEMPTED,
    Feedback,
    FormulaKey,
    _decode_values,
    _encode_values,
    _Misconfigured,
)

__all__ = ["Formula", "Number", "Function", "Choice", "ExerciseError", "exercises",
           "EvaluatedFunction",
           "load_exercises", "load_fingerprint", "fingerprint", "exercise_seed",
           "find_exercise_file", "UNITS", "FINGERPRINT_FORMAT"]

FINGERPRINT_FORMAT = "robodyn-fingerprint"
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class ExerciseError(ValueError):
    """An exercise (or an exercise file) set up wrongly: names the file and the exercise."""


def exercise_seed(lecture, name) -> int:
    """The seed of an exercise's self-check points: fixed by its lecture and name, so the
    instructor's copy and the student edition check at the same points.

    Example:
        >>> exercise_seed("03", "period") == exercise_seed("03", "period")
        True
    """
    digest = hashlib.sha256(f"robodyn:{lecture}:{name}".encode()).hexdigest()
    return int(digest[:8], 16)


def _a(noun):
    """'a float', 'an int'."""
    return f"{'an' if noun[:1].lower() in 'aeiou' else 'a'} {noun}"


def _not_attempted(answer):
    return answer is None or answer is Ellipsis or answer is NOT_ATTEMPTED


def _fail(message, status="incorrect", score=0.0, diagnosis=None):
    return Feedback(False, message, status=status, score=score, diagnosis=diagnosis)


_NOT_ATTEMPTED = "Not attempted yet: replace the placeholder with your answer."


def _value(spec):
    """A value, or the value a zero-argument function returns (built lazily)."""
    return spec() if callable(spec) else spec


# -- the kinds of exercise -----------------------------------------------------------------


class _Exercise:
    """What every kind shares: names, texts, where it comes from, and its cached key."""

    kind = "exercise"

    def __init__(self, name, title, hint="", solution=""):
        if not isinstance(name, str) or not _NAME.match(name):
            raise ExerciseError(f"an exercise's name must be a Python identifier, got {name!r}")
        self.name, self.title = name, str(title)
        self.hint_text, self.solution_text = str(hint), str(solution)
        self.lecture, self.source = "", "<no file>"
        self._key = None

    def __repr__(self):  # never the answer, hint or solution
        return f"<exercise {self.lecture or '??'}.{self.name}: {self.title}>"

    def where(self):
        return f"{self.source}, exercise {self.name!r}"

    def compile(self, seed):
        """The key at `seed` (an ExerciseError that names the exercise if it cannot be made)."""
        try:
            return self._compile(int(seed))
        except ExerciseError:
            raise
        except Exception as exc:
            detail = str(exc).splitlines()[0][:200] if str(exc) else ""
            raise ExerciseError(f"{self.where()}: its key cannot be made "
                                f"({type(exc).__name__}{': ' + detail if detail else ''})"
                                ) from None

    def key(self):
        """The key of the self-check (at `exercise_seed`), made once."""
        if self._key is None:
            self._key = self.compile(exercise_seed(self.lecture, self.name))
        return self._key

    def check(self, answer) -> Feedback:
        """Check an answer; never raises. Shows as a pass or fail in the notebook."""
        if _not_attempted(answer):
            return _fail(_NOT_ATTEMPTED, status="not attempted")
        try:
            key = self.key()
        except ExerciseError as exc:
            return _fail(f"This exercise is set up wrongly ({exc}): it cannot judge any "
                         "answer. Please tell the instructor.", status="invalid",
                         diagnosis="misconfigured")
        return _judge(key, answer, self.hint_text)

    def hint(self) -> str:
        """A nudge towards the answer."""
        return self.hint_text or "No hint for this one: re-read the derivation above."

    def solution(self) -> str:
        """The worked solution (the instructor's copy)."""
        return self.solution_text


def _judge(key, answer, hint=""):
    try:
        feedback = key.judge(answer)
    except Exception as exc:  # a defect of ours must not look like the student's
        return _fail(f"The checker could not check this answer ({type(exc).__name__}); "
                     "please tell the instructor.", status="invalid")
    if isinstance(key, ChoiceKey) and feedback.status == "incorrect" and hint:
        # a count of wrong items alone does not say why: the rule does
        feedback.message = f"{feedback.message} {hint}"
    return feedback


class Formula(_Exercise):
    """An exercise whose answer is a formula: a sympy expression, a column or a matrix.

    Args:
        name, title: the attribute name (``ex.<name>``) and a short title.
        expected: the right answer (or a function of no arguments returning it); it must
            hold at least one symbol (a bare number is a `Number`).
        mistakes: {hint: wrong answer} (or a function returning it): known slips, each
            with a hint that explains the physics without showing the answer.
        symbols: the exercise's own symbols, as the notebook defines them; others: those
            the notebook defines for its other exercises (an answer may use them).
        ranges: {symbol name: (low, high)}: admissible values where the defaults (positive
            symbols in 0.6..2.2, coordinates ±0.2..1.6) do not fit.
        up_to_sign, up_to_factor: an equation (= 0) may have its sides swapped, or be any
            constant multiple (see `compare`).
        hint, solution: the texts of ``hint()`` and ``solution()``.

    Example:
        >>> import sympy as sp
        >>> x = sp.Symbol("x")
        >>> Formula(name="double", title="Twice x", expected=2 * x,
        ...         mistakes={"that is x squared": x**2}).check(x**2).message
        'Not yet: that is x squared'
    """

    kind = "formula"

    def __init__(self, name, title, expected, mistakes=None, symbols=None, others=None,
                 ranges=None, up_to_sign=False, up_to_factor=False, hint="", solution="",
                 rtol=1e-8, samples=8):
        super().__init__(name, title, hint, solution)
        self.expected, self.mistakes = expected, mistakes
        self.symbols, self.others, self.ranges = symbols, others, ranges
        self.up_to_sign, self.up_to_factor = bool(up_to_sign), bool(up_to_factor)
        self.rtol, self.samples = rtol, samples

    def expected_answer(self):
        return _value(self.expected)

    def mistake_answers(self):
        return dict(_value(self.mistakes) or {})

    def _compile(self, seed):
        expected = self.expected_answer()
        mistakes = self.mistake_answers()
        ranges = _value(self.ranges) or {}
        for name, span in ranges.items():
            if not (isinstance(span, (tuple, list)) and len(span) == 2
                    and all(isinstance(v, numbers.Real) for v in span) and span[0] < span[1]):
                raise ExerciseError(f"{self.where()}: ranges[{name!r}] must be (low, high) "
                                    f"with low < high, got {span!r}")
        try:
            key = FormulaKey.build(expected, mistakes, self.up_to_sign, self.rtol,
                                   self.samples, seed, _value(self.symbols), self.up_to_factor,
                                   _value(self.others), ranges=ranges)
        except _Misconfigured as exc:
            raise ExerciseError(f"{self.where()}: {exc}") from None
        if key.dropped:  # compare skips them; an exercise must not lose one unseen
            raise ExerciseError(f"{self.where()}: the mistake {str(key.dropped[0])[:50]!r}... "
                                "is not a formula of the expected answer's shape")
        if key.numeric:
            raise ExerciseError(f"{self.where()}: the expected answer is a bare number; make "
                                "it a Number with a precision, or it would be readable in "
                                "the student edition")
        return key


# -- numbers, to a stated precision --------------------------------------------------------

UNITS = {
    "": [],
    "rad": [("degrees", 180 / math.pi, "radians")],
    "rad/s": [("rpm", 60 / (2 * math.pi), "rad/s"), ("Hz", 1 / (2 * math.pi), "rad/s"),
              ("degrees per second", 180 / math.pi, "rad/s")],
    "rad/s²": [("degrees per second squared", 180 / math.pi, "rad/s²")],
    "Hz": [("rad/s", 2 * math.pi, "Hz")],
    "s": [("ms", 1000.0, "s"), ("minutes", 1 / 60, "s")],
    "m": [("mm", 1000.0, "m"), ("cm", 100.0, "m")],
    "m/s": [("km/h", 3.6, "m/s")],
    "N": [("kN", 1e-3, "N")],
    "N·m": [("N·mm", 1000.0, "N·m")],
    "J": [("kJ", 1e-3, "J")],
    "W": [("kW", 1e-3, "W")],
    "kg": [("g", 1000.0, "kg")],
    "kg·m²": [("g·m²", 1000.0, "kg·m²"), ("kg·cm²", 1e4, "kg·m²")],
}
"""The units a Number may state, each with the slips it diagnoses: (the other unit, the
factor that turns a value in the asked unit into it, the asked unit)."""

_NOISE = 1e-9  # relative: a computed value may differ by this from the key's


def _rounded(x, figures):
    """x rounded to `figures` significant figures, as canonical text ('1.06e+01')."""
    text = f"{x:.{figures - 1}e}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _figures(x):
    """How many significant figures a number as typed carries (10.62 -> 4, 11 -> 2,
    1100 -> 2; a computed float has up to 17)."""
    text = repr(float(x)).lower()
    if "e" in text:
        mantissa = text.split("e")[0]
    else:
        mantissa = text
    digits = mantissa.replace("-", "").replace(".", "").lstrip("0")
    if "." not in mantissa or mantissa.endswith(".0"):
        digits = digits.rstrip("0")
    return max(len(digits), 1)


class _Hashes:
    """Salted hashes of rounded values: what the student edition keeps of a number."""

    def __init__(self, salt):
        self.salt = salt

    def of(self, text, figures):
        return hashlib.sha256(f"{self.salt}|{figures}|{text}".encode()).hexdigest()[:24]

    def variants(self, x, figures):
        """The hashes of x and of x within the noise of a computation, at `figures`."""
        return sorted({self.of(_rounded(x * (1 + s * _NOISE), figures), figures)
                       for s in (-1, 0, 1)})


def _as_number(answer):
    """(float, None) or (None, message) for an answer that should be a number."""
    if isinstance(answer, bool):
        return None, "Your answer is True/False, but a number is expected."
    if isinstance(answer, str):
        return None, ("Your answer is a string (text in quotes): write the number itself, "
                      "without quotes.")
    if isinstance(answer, (list, tuple, np.ndarray, sp.MatrixBase)):
        flat = np.asarray(answer, dtype=object).ravel() if not isinstance(
            answer, sp.MatrixBase) else list(answer)
        if len(flat) != 1:
            return None, (f"Your answer holds {len(flat)} values, but a single number is "
                          "expected.")
        answer = flat[0]
    if isinstance(answer, dict):
        return None, "Your answer is a dict, but a single number is expected."
    if isinstance(answer, sp.Basic):
        if getattr(answer, "free_symbols", None):
            names = ", ".join(sorted(s.name for s in answer.free_symbols))
            return None, (f"Your answer still holds {names}: this exercise wants a number: "
                          "put in the given values.")
        try:
            answer = complex(answer)
        except (TypeError, ValueError):
            return None, "Your answer is not a number."
    if isinstance(answer, complex) or isinstance(answer, np.complexfloating):
        if answer.imag != 0:
            return None, "Your answer is a complex number; the exercise asks for a real one."
        answer = answer.real
    if not isinstance(answer, (numbers.Real, np.integer, np.floating)):
        return None, f"Your answer is {_a(type(answer).__name__)}, but a number is expected."
    value = float(answer)
    if not math.isfinite(value):
        return None, "Your answer is NaN or infinite, but a finite number is expected."
    return value, None


class NumberKey:
    """The key of a Number: salted hashes of the expected value rounded to the stated
    precision (and near it), and of each known wrong value; no readable number."""

    def __init__(self, precision, unit, salt, accept, coarse, finer, wrong, sign):
        self.precision, self.unit, self.salt = precision, unit, salt
        self.accept, self.coarse, self.finer = accept, coarse, finer
        self.wrong, self.sign = wrong, sign
        self.hashes = _Hashes(salt)

    @classmethod
    def build(cls, expected, precision, unit, mistakes, salt):
        hashes = _Hashes(salt)
        p = precision
        accept = hashes.variants(expected, p)
        coarse = {k: hashes.variants(expected, k) for k in range(1, p)}
        finer = {k: hashes.variants(expected, k) for k in range(p + 1, p + 4)}
        wrong = []
        for hint, value in mistakes.items():
            wrong.append([hint, hashes.variants(value, p)])
        for other, factor, asked in UNITS[unit]:
            wrong.append([f"your number is right, but in {other}; the exercise asks for "
                          f"{asked}.", hashes.variants(expected * factor, p)])
        for factor, words in ((2.0, "twice"), (0.5, "half")):
            wrong.append([f"your number is {words} the right value (a missing or extra "
                          "factor ½?).", hashes.variants(expected * factor, p)])
        sign = hashes.variants(-expected, p)
        return cls(p, unit, salt, accept, coarse, finer, wrong, sign)

    def to_data(self, encode=None):
        return {"precision": self.precision, "unit": self.unit, "salt": self.salt,
                "accept": self.accept, "coarse": {str(k): v for k, v in self.coarse.items()},
                "finer": {str(k): v for k, v in self.finer.items()}, "wrong": self.wrong,
                "sign": self.sign}

    @classmethod
    def from_data(cls, data, decode=None):
        precision = int(data["precision"])
        unit = str(data["unit"])
        if unit not in UNITS or precision < 1:
            raise ValueError("bad precision or unit")
        return cls(precision, unit, str(data["salt"]), list(data["accept"]),
                   {int(k): list(v) for k, v in data["coarse"].items()},
                   {int(k): list(v) for k, v in data["finer"].items()},
                   [[str(h), list(v)] for h, v in data["wrong"]], list(data["sign"]))

    def _is(self, value, figures, hashes):
        return self.hashes.of(_rounded(value, figures), figures) in hashes

    def judge(self, answer, what="your answer"):
        value, problem = _as_number(answer)
        if problem:
            return _fail(problem, status="invalid")
        p = self.precision
        unit = f", in {self.unit}" if self.unit else ""
        given = _figures(value)
        asked = f"{p} significant figure{'s' if p > 1 else ''}"
        if self._is(value, p, self.accept):
            return Feedback(True, f"Correct (to {asked}{unit}).")
        if given < p:
            for k in range(given, p):
                if self._is(value, k, self.coarse[k]):
                    return _fail(f"Not yet: right as far as it goes, but rounded too coarsely "
                                 f"({given} significant figure{'s' if given > 1 else ''}): "
                                 f"give {asked}{unit}.", diagnosis="too coarse")
        if given > p:
            # more figures than asked, right at their own precision (a value on a rounding
            # boundary of the asked precision, 10.65 for 10.6499...)
            k = min(given, p + 3)
            if self._is(value, k, self.finer[k]):
                return Feedback(True, f"Correct (to {asked}{unit}).")
        for hint, hashes in self.wrong:
            if self._is(value, p, hashes):
                return _fail(f"Not yet: {hint}", diagnosis=hint)
        if self._is(value, p, self.sign):
            return _fail("Not yet: the sign of your number is flipped.", diagnosis="sign")
        if p > 1 and self._is(value, p - 1, self.coarse[p - 1]):
            return _fail(f"Not yet: close: right to {p - 1} significant figure"
                         f"{'s' if p > 2 else ''}, but not to {p}. Compute the value in Python "
                         "with the data given, rather than typing in a rounded number from "
                         "along the way.", diagnosis="close")
        return _fail(f"Not yet: {what} is not the right number (to {asked}{unit}).")


class Number(_Exercise):
    """An exercise whose answer is a number, accepted to `precision` significant figures.

    Args:
        expected: the right value (or a function of no arguments returning it).
        precision: the significant figures the task asks for (say so in its text).
        unit: the unit the task asks for, one of `UNITS`: a value in a related unit
            (degrees for radians, rpm for rad/s ...) is then diagnosed as such.
        mistakes: {hint: wrong value} (or a function returning it).

    Example:
        >>> ex = Number(name="g_moon", title="g on the Moon", expected=1.6249,
        ...             precision=3, unit="m/s")
        >>> ex.check(1.62).passed, ex.check(1.63).passed
        (True, False)
    """

    kind = "number"

    def __init__(self, name, title, expected, precision, unit="", mistakes=None, hint="",
                 solution=""):
        super().__init__(name, title, hint, solution)
        if isinstance(precision, bool) or not isinstance(precision, int) or \
                not 1 <= precision <= 12:
            raise ExerciseError(f"exercise {name!r}: precision must be a whole number of "
                                f"significant figures from 1 to 12, got {precision!r}")
        if unit not in UNITS:
            raise ExerciseError(f"exercise {name!r}: unit must be one of "
                                f"{', '.join(repr(u) for u in UNITS)}, got {unit!r}")
        self.expected, self.precision, self.unit, self.mistakes = \
            expected, precision, unit, mistakes

    def expected_answer(self):
        return _value(self.expected)

    def mistake_answers(self):
        return dict(_value(self.mistakes) or {})

    def _compile(self, seed):
        value, problem = _as_number(self.expected_answer())
        if problem or value == 0:
            raise ExerciseError(f"{self.where()}: the expected answer must be a nonzero "
                                "finite number")
        mistakes = {}
        for hint, wrong in self.mistake_answers().items():
            number, problem = _as_number(wrong)
            if problem:
                raise ExerciseError(f"{self.where()}: the mistake {hint[:40]!r}... is not a "
                                    "number")
            mistakes[str(hint)] = number
        salt = hashlib.sha256(f"salt:{seed}:{self.lecture}:{self.name}:"
                              f"{secrets.token_hex(8)}".encode()).hexdigest()[:16]
        return NumberKey.build(value, self.precision, self.unit, mistakes, salt)


# -- functions -----------------------------------------------------------------------------


def _call(fn, args):
    """fn(*args) as a 1-D float array; raises what fn raises."""
    with np.errstate(all="ignore"):
        out = fn(*args)
    if isinstance(out, sp.Basic) and not isinstance(out, sp.MatrixBase):
        out = complex(out)
    array = np.asarray(out, dtype=complex).ravel()
    return array


class EvaluatedFunction:
    """A function answer as the grader receives it: its values at the grader's arguments
    (computed in the student's kernel), or the error it raised there."""

    def __init__(self, values=None, error=None, at=None):
        self.values, self.error, self.at = values, error, at or []

    def __repr__(self):
        return "<a function, evaluated>"


class FunctionKey:
    """The key of a Function: its arguments at random points in their ranges, and the
    values there of the expected function and of each known wrong one."""

    def __init__(self, arguments, inputs, expected, wrong, rtol):
        self.arguments, self.inputs = arguments, inputs
        self.expected, self.wrong, self.rtol = expected, wrong, rtol

    @classmethod
    def build(cls, expected_fn, arguments, mistakes, rtol, seed, samples=12):
        rng = random.Random(seed)
        names = list(arguments)
        inputs = np.array([[rng.uniform(*arguments[a]) for a in names]
                           for _ in range(samples)], dtype=float)
        expected = np.array([_call(expected_fn, row) for row in inputs])
        if expected.dtype == object or not np.all(np.isfinite(expected)):
            raise ValueError("the expected function is not finite at its own points")
        wrong = []
        for hint, fn in mistakes.items():
            values = np.array([_call(fn, row) for row in inputs])
            if values.shape != expected.shape or not np.all(np.isfinite(values)):
                # a mistake that cannot be told at the points would be dropped unseen
                raise ValueError(f"the mistake {str(hint)[:50]!r}... is not finite, or not of "
                                 "the expected function's size, at the points")
            wrong.append((hint, values))
        return cls({a: list(map(float, arguments[a])) for a in names}, inputs, expected,
                   wrong, rtol)

    def to_data(self, encode):
        return {"arguments": self.arguments, "inputs": encode(self.inputs),
                "expected": encode(self.expected),
                "wrong": [[h, encode(v)] for h, v in self.wrong], "rtol": self.rtol}

    @classmethod
    def from_data(cls, data, decode):
        inputs = decode(data["inputs"]).real
        expected = decode(data["expected"], len(inputs))
        wrong = [(str(h), decode(v, len(inputs))) for h, v in data["wrong"]]
        return cls({str(a): list(r) for a, r in data["arguments"].items()}, inputs, expected,
                   wrong, float(data["rtol"]))

    def _close(self, a, b):
        scale = np.max(np.abs(b)) if b.size else 0.0
        return a.shape == b.shape and bool(np.all(np.abs(a - b) <= self.rtol * max(scale, 1e-300)
                                                  + 1e-12))

    def judge(self, answer, what="your answer"):
        names = list(self.arguments)
        call = f"({', '.join(names)})"
        if isinstance(answer, EvaluatedFunction):
            return self._judge_values(answer, names)
        if isinstance(answer, (sp.Basic, numbers.Number, str, list, tuple, dict)) or \
                not callable(answer):
            return _fail(f"Your answer is {_a(type(answer).__name__)}, but a Python function "
                         f"of {call} is expected, e.g. lambda {', '.join(names)}: ...",
                         status="invalid", diagnosis="not a function")
        try:
            inspect.signature(answer).bind(*names)
        except TypeError:
            return _fail(f"Your function does not take the arguments {call} in that order "
                         f"(one number each).", status="invalid", diagnosis="arguments")
        except ValueError:  # no signature to read (a builtin): just call it
            pass
        values = []
        for row in self.inputs:
            where = ", ".join(f"{a} = {v:.3g}" for a, v in zip(names, row))
            try:
                values.append(_call(answer, [float(v) for v in row]))
            except Exception as exc:
                return _fail(f"Your function raised {type(exc).__name__} at {where}: it must "
                             "return a number for every admissible argument.",
                             status="invalid", diagnosis="raised")
        return self._compare(values)

    def _judge_values(self, answer, names):
        if answer.error is not None:
            where = ", ".join(f"{a} = {v:.3g}" for a, v in zip(names, answer.at))
            return _fail(f"Your function raised {answer.error} at {where}: it must return a "
                         "number for every admissible argument.", status="invalid",
                         diagnosis="raised")
        if len(answer.values or []) != len(self.inputs):
            return _fail("Your function could not be evaluated at every test point.",
                         status="invalid", diagnosis="raised")
        return self._compare(list(answer.values))

    def _compare(self, values):
        try:
            values = np.array(values)
        except ValueError:
            return _fail("Your function returns results of different sizes for different "
                         "arguments.", status="invalid", diagnosis="wrong shape")
        if values.dtype == object or values.shape != self.expected.shape:
            size = self.expected.shape[1]
            return _fail(f"Your function returns {values.shape[-1] if values.ndim > 1 else '?'}"
                         f" value(s), but {size} {'is' if size == 1 else 'are'} expected.",
                         status="invalid", diagnosis="wrong shape")
        if not np.all(np.isfinite(values)):
            return _fail("Your function returns NaN or infinity at ordinary arguments.",
                         diagnosis="not finite")
        if self._close(values, self.expected):
            return Feedback(True, "Correct.")
        for hint, wrong in self.wrong:
            if self._close(values, wrong):
                return _fail(f"Not yet: {hint}", diagnosis=hint)
        if self._close(values, -self.expected):
            return _fail("Not yet: the sign of your function's value is flipped.",
                         diagnosis="sign")
        for factor, words in ((2, "twice"), (0.5, "half")):
            if self._close(values, factor * self.expected):
                return _fail(f"Not yet: your function gives {words} the right value (a "
                             "missing or extra factor ½?).", diagnosis="factor 2")
        ok = np.all(np.abs(values - self.expected) <= self.rtol * np.max(
            np.abs(self.expected)) + 1e-12, axis=1)
        if np.any(ok):
            return _fail(f"Not yet: your function is right at {int(np.sum(ok))} of "
                         f"{len(ok)} test points, but not at the others.",
                         score=0.0, diagnosis="partly")
        return _fail("Not yet: your function's values differ from the right ones.")


class Function(_Exercise):
    """An exercise whose answer is a Python function of numbers.

    Args:
        expected: the right function (it takes the `arguments`, in their order).
        arguments: {name: (low, high)}: each argument and its admissible range, in the
            order the function takes them.
        mistakes: {hint: wrong function} (or a function returning it).
        rtol: the relative tolerance on the values.

    Example:
        >>> ex = Function(name="square", title="x squared", expected=lambda x: x * x,
        ...               arguments={"x": (-2.0, 2.0)})
        >>> ex.check(lambda x: x**2).passed
        True
    """

    kind = "function"

    def __init__(self, name, title, expected, arguments, mistakes=None, rtol=1e-6, hint="",
                 solution="", samples=12):
        super().__init__(name, title, hint, solution)
        if not callable(expected):
            raise ExerciseError(f"exercise {name!r}: expected must be a function")
        if not isinstance(arguments, dict) or not arguments:
            raise ExerciseError(f"exercise {name!r}: arguments must be a dict "
                                "{name: (low, high)}")
        self.expected, self.arguments, self.mistakes = expected, arguments, mistakes
        self.rtol, self.samples = rtol, samples

    def _compile(self, seed):
        for arg, span in self.arguments.items():
            if not (isinstance(span, (tuple, list)) and len(span) == 2 and span[0] < span[1]):
                raise ExerciseError(f"{self.where()}: arguments[{arg!r}] must be (low, high)")
        return FunctionKey.build(self.expected, self.arguments, dict(_value(self.mistakes) or {}),
                                 self.rtol, seed, self.samples)


# -- choices -------------------------------------------------------------------------------


class ChoiceKey:
    """The key of a Choice: per item, a salted hash of the right option."""

    def __init__(self, options, salt, items):
        self.options, self.salt, self.items = options, salt, items

    def _hash(self, k, option):
        return hashlib.sha256(f"{self.salt}|{k}|{option}".encode()).hexdigest()[:24]

    @classmethod
    def build(cls, options, expected, salt):
        self = cls(list(options), salt, [])
        self.items = [self._hash(k, e) for k, e in enumerate(expected)]
        return self

    def to_data(self, encode=None):
        return {"options": self.options, "salt": self.salt, "items": self.items}

    @classmethod
    def from_data(cls, data, decode=None):
        return cls([str(o) for o in data["options"]], str(data["salt"]),
                   [str(h) for h in data["items"]])

    def judge(self, answer, what="your answer"):
        n = len(self.items)
        words = " or ".join(repr(o) for o in self.options)
        shape = f"write a list of {n} words, one per item in order, each {words}"
        if isinstance(answer, np.ndarray):
            answer = answer.tolist()
        if isinstance(answer, str):
            return _fail(f"Your answer is a single string; {shape}.", status="invalid",
                         diagnosis="wrong shape")
        if not isinstance(answer, (list, tuple)):
            return _fail(f"Your answer is {_a(type(answer).__name__)}; {shape}.",
                         status="invalid", diagnosis="wrong shape")
        if len(answer) != n:
            return _fail(f"Your answer has {len(answer)} entries, but there are {n} items: "
                         "give one word per item, in order.", status="invalid",
                         diagnosis="wrong shape")
        picked = []
        for k, entry in enumerate(answer, start=1):
            word = entry.strip().lower() if isinstance(entry, str) else None
            match = [o for o in self.options if word is not None and o.lower() == word]
            if not match:
                return _fail(f"Entry {k} of your answer is {entry!r}; each entry must be one "
                             f"of {words} (in quotes).", status="invalid",
                             diagnosis="unknown word")
            picked.append(match[0])
        ok = [self._hash(k, w) == h for k, (w, h) in enumerate(zip(picked, self.items))]
        right = sum(ok)
        if right == n:
            return Feedback(True, "Correct.")
        if right == 0:
            return _fail("Not yet: every item is answered wrongly.", diagnosis="all wrong")
        if len(set(picked)) == 1:
            return _fail(f"Not yet: you answered {picked[0]!r} for every item, but they are "
                         "not all of one kind.", score=right / n, diagnosis="all the same")
        wrong = [str(k + 1) for k, good in enumerate(ok) if not good]
        return _fail(f"Not yet: {len(wrong)} of the {n} items {'is' if len(wrong) == 1 else 'are'}"
                     " answered wrongly.", score=right / n, diagnosis="some wrong")


class Choice(_Exercise):
    """An exercise whose answer is a list of words, each one of `options`.

    Example:
        >>> ex = Choice(name="kinds", title="Which kind?", options=("forward", "inverse"),
        ...             expected=["forward", "inverse"])
        >>> ex.check(["forward", "inverse"]).passed, ex.check(["inverse", "forward"]).passed
        (True, False)
    """

    kind = "choice"

    def __init__(self, name, title, options, expected, hint="", solution=""):
        super().__init__(name, title, hint, solution)
        options = tuple(options)
        if len(options) < 2 or not all(isinstance(o, str) and o for o in options):
            raise ExerciseError(f"exercise {name!r}: options must be two or more words")
        self.options, self.expected = options, expected

    def _compile(self, seed):
        expected = list(_value(self.expected))
        bad = [e for e in expected if e not in self.options]
        if not expected or bad:
            raise ExerciseError(f"{self.where()}: every expected entry must be one of the "
                                "options")
        salt = hashlib.sha256(f"salt:{seed}:{self.name}:{secrets.token_hex(8)}".encode()
                              ).hexdigest()[:16]
        return ChoiceKey.build(self.options, expected, salt)


_KEYS = {"formula": FormulaKey, "number": NumberKey, "function": FunctionKey,
         "choice": ChoiceKey}


# -- fingerprints: the student edition's keys ---------------------------------------------


class _Fingerprinted:
    """An exercise of the student edition: its key as data, its hint; no answer."""

    def __init__(self, lecture, name, title, kind, hint, key, source):
        self.lecture, self.name, self.title, self.kind = lecture, name, title, kind
        self.hint_text, self._key, self.source = hint, key, source

    def __repr__(self):
        return f"<exercise {self.lecture}.{self.name}: {self.title}>"

    def check(self, answer) -> Feedback:
        """Check an answer; never raises."""
        if _not_attempted(answer):
            return _fail(_NOT_ATTEMPTED, status="not attempted")
        return _judge(self._key, answer, self.hint_text)

    def hint(self) -> str:
        return self.hint_text or "No hint for this one: re-read the derivation above."

    def solution(self) -> str:
        return "The worked solution is kept by the instructor."


class _Broken:
    """An exercise that could not be loaded: every check says why, naming the file."""

    def __init__(self, name, problem):
        self.name, self.problem = name, problem

    def __repr__(self):
        return f"<exercise {self.name}: not available>"

    def check(self, answer) -> Feedback:
        return _fail(f"This exercise cannot be checked: {self.problem}. Please tell the "
                     "instructor.", status="invalid", diagnosis="misconfigured")

    def hint(self) -> str:
        return f"No hint: {self.problem}."

    def solution(self) -> str:
        return f"No solution: {self.problem}."


class Exercises:
    """The exercises of one lecture, as attributes (``ex.period.check(T)``); an unknown
    name, or a lecture whose file could not be loaded, gives an exercise whose check says
    what is wrong instead of raising."""

    def __init__(self, lecture, items, problem=None, source=None):
        self._lecture, self._items, self._problem = lecture, dict(items), problem
        self._source = source

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        items = self.__dict__.get("_items", {})
        if name in items:
            return items[name]
        if self._problem:
            return _Broken(name, self._problem)
        known = ", ".join(sorted(items)) or "none"
        return _Broken(name, f"lecture {self._lecture} has no exercise named {name!r} "
                             f"(its exercises: {known})")

    def __dir__(self):
        return sorted(self._items)

    def __iter__(self):
        return iter(self._items.values())

    def __len__(self):
        return len(self._items)

    def __repr__(self):
        if self._problem:
            return f"<exercises of lecture {self._lecture}: not available ({self._problem})>"
        return f"<exercises of lecture {self._lecture}: {', '.join(self._items)}>"


def _lecture_id(lecture):
    if isinstance(lecture, bool) or not isinstance(lecture, (int, str, np.integer)):
        raise TypeError(f"lecture must be a number like 3 or '03', got {lecture!r}")
    text = str(int(lecture)) if isinstance(lecture, (int, np.integer)) else lecture.strip()
    if not text.isdigit() or not 0 < int(text) < 100:
        raise ValueError(f"lecture must be a number from 1 to 99 like 3 or '03', "
                         f"got {lecture!r}")
    return f"{int(text):02d}"


def _search_dirs(start=None):
    """Where exercise files are looked for: $ROBODYN_EXERCISES, else exercises/ and
    lectures/exercises/ in the working directory and each folder above it."""
    env = os.environ.get("ROBODYN_EXERCISES")
    if env:
        return [Path(env)]
    here = Path(start or os.getcwd()).resolve()
    dirs = []
    for folder in [here, *here.parents]:
        dirs += [folder / "exercises", folder / "lectures" / "exercises"]
    return dirs


def find_exercise_file(lecture, start=None):
    """The exercise file of a lecture: the key (``lectureNN.py``) where there is one, else
    the fingerprint (``lectureNN.json``); None when there is neither.

    Example:
        >>> find_exercise_file(3, start="/nonexistent") is None
        True
    """
    lecture = _lecture_id(lecture)
    for folder in _search_dirs(start):
        for suffix in (".py", ".json"):
            path = folder / f"lecture{lecture}{suffix}"
            if path.is_file():
                return path
    return None


def load_exercises(path, lecture=None):
    """The exercises an exercise file (``lectureNN.py``) defines, as {name: exercise}.

    Raises ExerciseError, naming the file (and the exercise), when the file cannot be
    run, defines no list EXERCISES, or holds something else than exercises.

    Example:
        >>> load_exercises("lectures/exercises/lecture03.py")   # doctest: +SKIP
        {'hoop_eom': <exercise 03.hoop_eom: ...>, ...}
    """
    path = Path(path)
    lecture = lecture or re.sub(r"\D", "", path.stem)[-2:].zfill(2)
    module_name = f"_robodyn_course_exercises_{lecture}_{abs(hash(str(path.resolve())))}"
    try:
        spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except FileNotFoundError:
        raise ExerciseError(f"{path}: no such exercise file") from None
    except Exception as exc:
        line = ""
        tb = exc.__traceback__
        while tb is not None:  # the last line of the file itself that the error went through
            if Path(tb.tb_frame.f_code.co_filename).resolve() == path.resolve():
                line = f", line {tb.tb_lineno}"
            tb = tb.tb_next
        if isinstance(exc, SyntaxError):
            line = f", line {exc.lineno}"
        detail = str(exc).splitlines()[0][:160] if str(exc) else ""
        raise ExerciseError(f"{path}{line}: the exercise file fails to run "
                            f"({type(exc).__name__}: {detail})") from None
    items = getattr(module, "EXERCISES", None)
    if not isinstance(items, (list, tuple)):
        raise ExerciseError(f"{path}: an exercise file must define a list EXERCISES")
    found = {}
    for k, item in enumerate(items):
        if not isinstance(item, _Exercise):
            raise ExerciseError(f"{path}: EXERCISES[{k}] is a {type(item).__name__}, not a "
                                "Formula, Number, Function or Choice")
        if item.name in found:
            raise ExerciseError(f"{path}: two exercises are named {item.name!r}")
        item.lecture, item.source = lecture, str(path)
        found[item.name] = item
    return found


def fingerprint(path, lecture=None) -> dict:
    """The student edition's fingerprint of an exercise file: per exercise its kind, title,
    hint and key at the self-check seed (values at random points, salted hashes); no
    formula, no readable number, no worked solution. ExerciseError if a key cannot be made.

    Example:
        >>> data = fingerprint("lectures/exercises/lecture03.py")   # doctest: +SKIP
    """
    found = load_exercises(path, lecture)
    lecture = lecture or next(iter(found.values())).lecture if found else (lecture or "00")
    out = []
    for item in found.values():
        key = item.key()
        try:
            data = key.to_data(_encode_values)
        except Exception as exc:
            raise ExerciseError(f"{item.where()}: its key cannot be written as a fingerprint "
                                f"({type(exc).__name__})") from None
        out.append({"name": item.name, "title": item.title, "kind": item.kind,
                    "hint": item.hint_text, "key": data})
    return {"format": FINGERPRINT_FORMAT, "version": 1, "lecture": lecture, "exercises": out}


def load_fingerprint(path, lecture=None):
    """The exercises of a fingerprint file, as {name: exercise}; ExerciseError, naming the
    file (and the exercise), when it is missing or corrupt."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ExerciseError(f"{path}: no such fingerprint file") from None
    except (OSError, ValueError) as exc:
        raise ExerciseError(f"{path}: the fingerprint file is not readable JSON "
                            f"({type(exc).__name__})") from None
    if not isinstance(data, dict) or data.get("format") != FINGERPRINT_FORMAT or \
            not isinstance(data.get("exercises"), list):
        raise ExerciseError(f"{path}: not a robodyn fingerprint file")
    lecture = lecture or str(data.get("lecture", "??"))
    found = {}
    for k, item in enumerate(data["exercises"]):
        name = item.get("name", f"#{k + 1}") if isinstance(item, dict) else f"#{k + 1}"
        try:
            kind = _KEYS[item["kind"]]
            key = kind.from_data(item["key"], _decode_values)
            found[str(name)] = _Fingerprinted(lecture, str(name), str(item["title"]),
                                              item["kind"], str(item.get("hint", "")), key,
                                              str(path))
        except Exception as exc:
            found[str(name)] = _Broken(str(name), f"{path}, exercise {name!r}: its fingerprint "
                                                  f"is corrupt ({type(exc).__name__})")
    return found


def exercises(lecture) -> Exercises:
    """The exercises of one lecture, as attributes: ``exercises("03").period.check(T)``.

    `lecture` is the number, as "03" or 3. They are read from the course's exercise files
    (``lectures/exercises/lectureNN.py``, or the student edition's ``lectureNN.json``),
    found from the working directory (see `find_exercise_file`) or in the folder
    $ROBODYN_EXERCISES. A missing or broken file does not raise: each check then says
    what is wrong.

    Example:
        >>> ex = exercises("03")              # doctest: +SKIP
        >>> ex.hoop_eom.check(None).status    # doctest: +SKIP
        'not attempted'
    """
    lecture = _lecture_id(lecture)
    path = find_exercise_file(lecture)
    if path is None:
        places = " or ".join(str(d) for d in _search_dirs()[:2])
        return Exercises(lecture, {}, problem=f"no exercise file for lecture {lecture} was "
                                              f"found (looked in {places} and above)")
    try:
        items = load_fingerprint(path, lecture) if path.suffix == ".json" else \
            load_exercises(path, lecture)
    except ExerciseError as exc:
        return Exercises(lecture, {}, problem=str(exc), source=path)
    return Exercises(lecture, items, source=path)


def _main(argv=None):  # pragma: no cover - a maintainer's helper
    """python -m robodyn.checking.exercise FILE: print the fingerprint's size per exercise."""
    for path in argv or sys.argv[1:]:
        data = fingerprint(path)
        for item in data["exercises"]:
            print(f"{path}: {item['name']}: {len(json.dumps(item['key'])) / 1024:.1f} kB")


if __name__ == "__main__":  # pragma: no cover
    _main()
