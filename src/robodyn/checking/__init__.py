"""Exercise checking: answer equivalence, known-mistake hints, the exercise registry.

Example:
    >>> import sympy as sp, robodyn as rd
    >>> x = sp.Symbol('x')
    >>> rd.checking.compare(2*x, x + x).passed
    True
"""

from .compare import NOT_ATTEMPTED, Feedback, compare
from .registry import Exercise, all_exercises, exercises, register

__all__ = ["Feedback", "compare", "NOT_ATTEMPTED", "Exercise", "exercises", "register",
           "all_exercises"]
