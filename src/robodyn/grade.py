"""Batch grading from the command line: ``python -m robodyn.grade subs/*.ipynb --out grades.csv``.

The logic lives in `robodyn.checking.grade`; see its docstring for how a submission is run
and why it cannot forge its grade. ``python -m robodyn.grade --help`` lists the options.

Example:
    >>> from robodyn.grade import main
    >>> main(["submissions/", "--out", "grades.csv"])   # doctest: +SKIP
"""

import sys

from .checking.grade import grade, main

__all__ = ["grade", "main"]

if __name__ == "__main__":
    sys.exit(main())
