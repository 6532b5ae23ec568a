"""The exercise registry: every checked exercise of the course, by lecture.

An exercise knows its right answer and the known wrong ones; the notebook only
calls ``ex.<name>.check(answer)``, so the expected answer never appears in a
student's copy.

Example:
    >>> import robodyn as rd
    >>> ex = rd.checking.exercises("02")
    >>> ex.spring_mass_eom.check(None).status
    'not attempted'
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from types import SimpleNamespace

from .compare import Feedback, compare

__all__ = ["Exercise", "exercises", "register", "all_exercises", "own_symbols"]

_REGISTRY: dict[str, dict[str, Exercise]] = {}
_LECTURE_MODULES = {"01": "lecture01", "02": "lecture02", "03": "lecture03", "04": "lecture04",
                    "05": "lecture05", "06": "lecture06"}


@dataclass
class Exercise:
    """One checked exercise.

    Args:
        lecture: the lecture number as two digits, e.g. "03".
        name: a Python identifier, the attribute name in the registry.
        title: a short title.
        expected: a function of no arguments returning the right answer
            (built lazily, so importing the registry stays cheap).
        mistakes: a function returning {hint: wrong answer} for known mistakes.
        hint_text: a nudge that does not give the answer away.
        solution_text: the worked solution (for the instructor's copy).
        up_to_sign: accept the answer with the opposite overall sign.
        up_to_factor: the answer is an equation (= 0): accept any nonzero constant
            multiple of it (see `compare`); leave it off where the exercise asks for a
            particular expression (a torque, d/dt ∂L/∂q̇ − ∂L/∂q).
        check_fn: a custom check(answer) -> Feedback, for answers that are not
            formulas (numbers with a tolerance, functions); replaces compare.
        symbols: a function returning the symbols the notebook defines for the
            exercise (an answer may use them; any other symbol that changes the
            value is reported as unknown, and these are named in that message).
            By default, the symbols of the expected answer and of the mistakes.
        other_symbols: a function returning the symbols the notebook defines for its
            other exercises: an answer may use them (it is then an ordinary wrong
            answer), but they are not listed as this exercise's.

    Example:
        >>> import sympy as sp
        >>> x = sp.Symbol('x')
        >>> e = Exercise("99", "double", "Twice x", expected=lambda: 2*x,
        ...              mistakes=lambda: {"that is x squared": x**2})
        >>> print(e.check(x**2))
        [FAIL] Not yet: that is x squared
    """

    lecture: str
    name: str
    title: str
    # not in the repr: typing `ex` in a cell must not print the answers (they ship with
    # the library all the same, so graded work relies on the grader, not on secrecy)
    expected: object = field(default=None, repr=False)
    mistakes: object = field(default=None, repr=False)
    hint_text: str = field(default="", repr=False)
    solution_text: str = field(default="", repr=False)
    up_to_sign: bool = False
    rtol: float = 1e-8
    check_fn: object = field(default=None, repr=False)
    symbols: object = field(default=None, repr=False)
    up_to_factor: bool = False
    other_symbols: object = field(default=None, repr=False)

    def check(self, answer) -> Feedback:
        """Check an answer; never raises. Shows as a pass or fail in the notebook."""
        try:
            if self.check_fn is not None:
                return self.check_fn(answer)
            wrong = self.mistakes() if self.mistakes else None
            known = self.symbols() if self.symbols else None
            others = self.other_symbols() if self.other_symbols else None
            return compare(answer, self.expected(), mistakes=wrong, up_to_sign=self.up_to_sign,
                           rtol=self.rtol, symbols=known, up_to_factor=self.up_to_factor,
                           others=others)
        except Exception as exc:  # a defect of ours must not look like the student's
            return Feedback(False, f"The checker could not check this answer "
                                   f"({type(exc).__name__}); please tell the instructor.",
                            status="invalid")

    def hint(self) -> str:
        """A nudge towards the answer."""
        return self.hint_text or "No hint for this one: re-read the derivation above."

    def solution(self) -> str:
        """The worked solution (instructor's copy)."""
        return self.solution_text


def own_symbols(notebook_symbols, names):
    """``symbols=`` and ``other_symbols=`` for an exercise: of the symbols a notebook
    defines (a function returning them), those named in `names` ("m k") are the
    exercise's own, and the rest belong to its other exercises."""
    mine = set(names.split())
    return {"symbols": lambda: [s for s in notebook_symbols() if str(s) in mine],
            "other_symbols": lambda: [s for s in notebook_symbols() if str(s) not in mine]}


def register(exercise: Exercise) -> Exercise:
    """Add an exercise to the registry (called by the lecture modules)."""
    _REGISTRY.setdefault(exercise.lecture, {})[exercise.name] = exercise
    return exercise


def _load(lecture):
    module = _LECTURE_MODULES.get(lecture)
    if module is None:
        raise ValueError(f"lecture must be one of {sorted(_LECTURE_MODULES)}, got {lecture!r}")
    importlib.import_module(f".{module}", __package__)
    return _REGISTRY.get(lecture, {})


def exercises(lecture) -> SimpleNamespace:
    """The exercises of one lecture, as attributes: ``exercises("03").period.check(T)``.

    `lecture` is the number, as "03" or 3.
    """
    if isinstance(lecture, int) and not isinstance(lecture, bool):
        lecture = f"{lecture:02d}"
    if not isinstance(lecture, str):
        raise TypeError(f"lecture must be a number like 3 or '03', got {lecture!r}")
    return SimpleNamespace(**_load(lecture.zfill(2)))


def all_exercises() -> list[Exercise]:
    """Every registered exercise of every lecture."""
    for lecture in _LECTURE_MODULES:
        _load(lecture)
    return [ex for lec in sorted(_REGISTRY) for ex in _REGISTRY[lec].values()]
