"""Every exercise of the course, in the instructor's copy and in the student edition.

For each exercise of every lecture (lectures added later are covered too): its right
answer, two equivalent rewrites of it, every known mistake and a few generic slips are
checked both with the full key (the instructor's exercise file) and with the student
edition's fingerprint: the verdicts and messages are the same, the right answers pass and
each known mistake is named. An answer fitted to the fingerprint's points passes the
self-check but fails at fresh points, as the grader draws them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from robodyn.checking import NOT_ATTEMPTED, Choice, Formula, Function, Number
from robodyn.checking.exercise import fingerprint, load_exercises, load_fingerprint
from tests.fitted import fitted_answer

LECTURES = Path(__file__).resolve().parents[1] / "lectures"
FILES = sorted((LECTURES / "exercises").glob("lecture[0-9][0-9].py"))
EXERCISES = [exercise for path in FILES for exercise in load_exercises(path).values()]


@pytest.fixture(scope="module")
def student(tmp_path_factory):
    """{(lecture, name): the student edition's exercise}, from fingerprints on disk."""
    folder = tmp_path_factory.mktemp("fingerprints")
    found = {}
    for path in FILES:
        target = folder / f"{path.stem}.json"
        target.write_text(json.dumps(fingerprint(path)), encoding="utf-8")
        for name, exercise in load_fingerprint(target).items():
            found[(path.stem[-2:], name)] = exercise
    return found


def _rewrites(expected):
    """Two equivalent rewrites of a formula: expanded, and with its trigonometry rewritten."""
    if isinstance(expected, (list, tuple)):
        expected = sp.Matrix(expected)

    def trig(e):
        return sp.expand_trig(e).rewrite(sp.exp).rewrite(sp.cos)

    if isinstance(expected, sp.MatrixBase):
        return [expected.applyfunc(sp.expand), expected.applyfunc(trig)]
    return [sp.expand(expected), trig(expected)]


def _corpus(exercise):
    """[(label, answer, must pass?, hint the message must hold or None)]."""
    items = []
    if isinstance(exercise, Formula):
        expected = exercise.expected_answer()
        items.append(("right", expected, True, None))
        items += [(f"rewrite {k}", r, True, None) for k, r in enumerate(_rewrites(expected))]
        matrix = sp.Matrix(expected) if isinstance(expected, (list, tuple)) else expected
        items += [("negated", -matrix, exercise.up_to_sign, None),
                  ("doubled", 2 * matrix, exercise.up_to_factor, None)]
        g = next((s for s in (matrix.free_symbols if hasattr(matrix, "free_symbols") else ())
                  if s.name == "g"), None)
        if g is not None:
            items.append(("gravity flipped", matrix.subs(g, -g), False, None))
    elif isinstance(exercise, Number):
        x, p = float(exercise.expected_answer()), exercise.precision
        items += [("right", x, True, None),
                  ("rounded", float(f"{x:.{p}g}"), True, None),
                  ("computed anew", x * (1 + 1e-12), True, None),
                  ("negated", -x, False, None),
                  ("in degrees", math.degrees(x), False, None)]
        if p > 1:
            items.append(("too coarse", float(f"{x:.{p - 1}g}"), False, None))
        last = 10 ** (math.floor(math.log10(abs(x))) - p + 1)
        items.append(("one off in the last figure", float(f"{x:.{p}g}") + last, False, None))
    elif isinstance(exercise, Function):
        fn = exercise.expected
        items += [("right", fn, True, None),
                  ("wrapped", lambda *a: 1.0 * np.asarray(fn(*a)), True, None),
                  ("via numpy", np.vectorize(fn), True, None),
                  ("negated", lambda *a: -np.asarray(fn(*a)), False, None)]
    elif isinstance(exercise, Choice):
        expected = list(exercise.expected)
        items += [("right", expected, True, None),
                  ("upper case", [e.upper() for e in expected], True, None),
                  ("a tuple", tuple(expected), True, None),
                  ("all the first option", [exercise.options[0]] * len(expected),
                   expected == [exercise.options[0]] * len(expected), None)]
    mistakes = getattr(exercise, "mistake_answers", lambda: {})()
    items += [(f"mistake {k}", wrong, False, hint) for k, (hint, wrong) in
              enumerate(mistakes.items())]
    items += [("None", None, False, None), ("placeholder", NOT_ATTEMPTED, False, None),
              ("text", "x + y", False, None), ("a dict", {"a": 1}, False, None)]
    return items


@pytest.mark.parametrize("exercise", EXERCISES, ids=lambda e: f"{e.lecture}.{e.name}")
def test_the_student_edition_gives_the_instructors_verdicts(exercise, student):
    assert exercise.name.isidentifier() and exercise.title and exercise.hint()
    assert exercise.solution(), "every exercise has a worked solution for the instructor"
    mine = student[(exercise.lecture, exercise.name)]
    assert mine.solution() == "The worked solution is kept by the instructor."
    for label, answer, should_pass, hint in _corpus(exercise):
        full, print_ = exercise.check(answer), mine.check(answer)
        assert full.diagnosis != "misconfigured", full.message
        assert (full.passed, full.status, full.message) == \
            (print_.passed, print_.status, print_.message), label
        assert full.passed == should_pass, (label, full.message)
        if hint is not None:
            assert hint in full.message, (label, full.message)
        if label in ("None", "placeholder"):
            assert full.status == "not attempted"
        if label in ("text", "a dict"):
            assert full.status == "invalid", (label, full.message)


@pytest.mark.parametrize("exercise", [e for e in EXERCISES if isinstance(e, Formula)],
                         ids=lambda e: f"{e.lecture}.{e.name}")
def test_an_answer_fitted_to_the_fingerprint_fails_at_fresh_points(exercise, student):
    mine = student[(exercise.lecture, exercise.name)]
    cheat = fitted_answer(mine._key)
    assert mine.check(cheat).passed  # the self-check cannot tell
    for seed in (1, 2):  # the grader's fresh points can
        assert not exercise.compile(seed).judge(cheat).passed


def test_every_lecture_with_exercises_has_at_least_four_or_three_for_lecture_one():
    by_lecture = {}
    for exercise in EXERCISES:
        by_lecture.setdefault(exercise.lecture, []).append(exercise)
    assert sorted(by_lecture) == [f"{k:02d}" for k in range(1, 7)] + sorted(
        k for k in by_lecture if int(k) > 6)
    for lecture, items in by_lecture.items():
        assert len(items) >= (3 if lecture == "01" else 4), lecture
    assert sum(isinstance(e, Number) for e in EXERCISES) >= 4
