"""A small course for the grader's tests: lecture 3 with five exercises of every kind.

The grader's tests run on this course, not on the real lectures, so that a change of the
course's exercises does not change what the grader is tested on.
"""

from pathlib import Path

import nbformat

EXERCISES = '''
"""Lecture 3 of the test course (its answer key)."""
import numpy as np
import sympy as sp

import robodyn as rd
from robodyn.checking import Formula, Function, Number

t = rd.t
th = rd.dynamicsymbols("theta")
m, l, g, r, I = sp.symbols("m l g r I", positive=True)

EXERCISES = [
    Formula(name="pendulum_eom", title="The pendulum's equation",
            expected=m * l**2 * th.diff(t, 2) + m * g * l * sp.sin(th),
            symbols=[m, l, g, th], others=[r, I], up_to_sign=True, hint="L = T - V",
            solution="m l^2 theta'' + m g l sin(theta)"),
    Formula(name="pivot_inertia", title="The inertia about the pivot",
            expected=I + m * r**2, symbols=[I, m, r], others=[l, g, th],
            mistakes={"the inertia about the wrong point: I is about the centre of mass": I}),
    Formula(name="natural_frequency", title="The natural frequency",
            expected=sp.sqrt(m * g * r / (I + m * r**2)), symbols=[m, g, r, I],
            others=[l, th]),
    Number(name="holding_torque", title="The holding torque",
           expected=(2.0 * 0.5 / 2 + 1.5 * 0.5) * 9.81 * np.sin(np.radians(60)),
           precision=3, unit="N·m"),
    Function(name="small_swing", title="A small swing",
             expected=lambda t, th0: th0 * np.cos(np.sqrt(9.81 / 0.5) * t),
             arguments={"t": (0.0, 3.0), "th0": (-0.2, 0.2)},
             mistakes={"the frequency is sqrt(l/g), upside down":
                       lambda t, th0: th0 * np.cos(np.sqrt(0.5 / 9.81) * t)}),
]
'''

SOLUTIONS = {
    "answer_eom": "answer_eom = m*l**2*th.diff(t, 2) + m*g*l*sp.sin(th)",
    "answer_inertia": "answer_inertia = I + m*r**2",
    "answer_omega": "answer_omega = sp.sqrt(m*g*r/(I + m*r**2))",
    "answer_hold": "answer_hold = (2.0*0.5/2 + 1.5*0.5) * 9.81 * np.sin(np.radians(60))",
    "answer_swing": "answer_swing = lambda t, th0: th0*np.cos(np.sqrt(9.81/0.5)*t)",
}
NAMES = ["pendulum_eom", "pivot_inertia", "natural_frequency", "holding_torque",
         "small_swing"]


def notebook():
    """The lecture notebook of the test course (instructor's copy, no outputs)."""
    cells = [nbformat.v4.new_markdown_cell("# Lecture 3 — Pendulum (test course)"),
             nbformat.v4.new_code_cell("import numpy as np\nimport sympy as sp\n"
                                       "import robodyn as rd"),
             nbformat.v4.new_markdown_cell("## Exercises"),
             nbformat.v4.new_code_cell('ex = rd.checking.exercises("03")\n'
                                       'th = rd.dynamicsymbols("theta")\nt = rd.t\n'
                                       'm, l, g, r, I = sp.symbols("m l g r I", positive=True)')]
    for k, (variable, name) in enumerate(zip(SOLUTIONS, NAMES), start=1):
        cells.append(nbformat.v4.new_markdown_cell(f"### Exercise 3.{k} — {name}"))
        cells.append(nbformat.v4.new_code_cell(SOLUTIONS[variable],
                                               metadata={"tags": ["solution"]}))
        cells.append(nbformat.v4.new_code_cell(f"ex.{name}.check({variable})"))
    return nbformat.v4.new_notebook(cells=cells)


def make_course(root):
    """Write the test course into `root`; return its lectures folder."""
    lectures = Path(root) / "lectures"
    (lectures / "exercises").mkdir(parents=True, exist_ok=True)
    (lectures / "exercises" / "lecture03.py").write_text(EXERCISES, encoding="utf-8")
    nbformat.write(notebook(), lectures / "03_pendulum.ipynb")
    return lectures
