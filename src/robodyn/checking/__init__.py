"""Exercise checking: answer equivalence, diagnosis of common mistakes, fingerprints,
the exercise API, the student release and the batch grader.

The exercises themselves are course content, kept beside the lectures
(``lectures/exercises/lectureNN.py``); see `robodyn.checking.exercise`.

Example:
    >>> import sympy as sp, robodyn as rd
    >>> x = sp.Symbol('x')
    >>> rd.checking.compare(2*x, x + x).passed
    True
"""

from .compare import NOT_ATTEMPTED, Feedback, compare
from .exercise import Choice, ExerciseError, Exercises, Formula, Function, Number, exercises

__all__ = ["Feedback", "compare", "NOT_ATTEMPTED", "Formula", "Number", "Function", "Choice",
           "Exercises", "ExerciseError", "exercises"]
