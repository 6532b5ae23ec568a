"""Every exercise asks for something the page has not computed.

Each instructor notebook is run cell by cell (in this process, with the static explorers),
and just before each solution cell its exercise's check is handed every value the page
has computed so far: every variable of the namespace, the entries of its lists, tuples,
dicts and matrices, the fields (mass_matrix, coriolis_matrix, gravity_vector,
equations_of_motion, energy, lagrangian, and their entries) of every robodyn system there,
and those of every ready model of `rd.models` built with its defaults. None may pass. And
no stored output above a solution cell (text or LaTeX) prints the expected answer.
"""

from __future__ import annotations

import inspect
import os
import re
import types
from pathlib import Path

import nbformat
import pytest
import sympy as sp

import robodyn as rd
from robodyn.checking.exercise import Formula, Number, load_exercises

LECTURES = Path(__file__).resolve().parents[1] / "lectures"
NOTEBOOKS = sorted(LECTURES.glob("[0-9][0-9]_*.ipynb"))
FIELDS = ("mass_matrix", "coriolis_matrix", "gravity_vector", "equations_of_motion", "energy",
          "lagrangian")
_CHECK = re.compile(r"\bex\s*\.\s*([A-Za-z_]\w*)\s*\.\s*check\s*\(\s*([A-Za-z_]\w*)\s*\)")


def _exercise_cells(nb):
    """[(index of a solution cell, exercise name)] from the check cell after each."""
    found = []
    for i, cell in enumerate(nb.cells):
        if "solution" not in cell.metadata.get("tags", []):
            continue
        after = next((c for c in nb.cells[i + 1:] if c.cell_type == "code"), None)
        match = _CHECK.search(after.source) if after is not None else None
        assert match, f"solution cell {i} has no check cell `ex.<name>.check(...)` after it"
        found.append((i, match.group(1)))
    return found


def _fields(system):
    out = []
    for name in FIELDS:
        try:
            value = getattr(system, name)
        except Exception:  # a field a system cannot give is no candidate
            continue
        out.append(value)
        if isinstance(value, sp.MatrixBase):
            out.extend(list(value))
    return out


def _ready_models():
    values = []
    for name, fn in inspect.getmembers(rd.models, inspect.isfunction):
        if name.startswith("_") or fn.__module__ != rd.models.__name__:
            continue
        try:
            model = fn()
        except TypeError:  # needs arguments: not a one-call ready model
            continue
        if isinstance(model, rd.LagrangianSystem):
            values.extend(_fields(model))
        elif isinstance(model, (sp.Basic, sp.MatrixBase, list, tuple)):
            values.append(model)
    return values


def _candidates(namespace):
    """Every value of the namespace, their entries, and the fields of robodyn systems."""
    out = []

    def add(value, depth=0):
        if isinstance(value, (types.ModuleType, type)) or depth > 2:
            return
        if isinstance(value, rd.LagrangianSystem):
            out.extend(_fields(value))
            return
        out.append(value)
        if isinstance(value, (list, tuple)) and len(value) <= 400:
            for item in value:
                add(item, depth + 1)
        elif isinstance(value, dict) and len(value) <= 400:
            for item in value.values():
                add(item, depth + 1)
        elif isinstance(value, sp.MatrixBase) and len(value) <= 400:
            out.extend(list(value))
            if value.cols > 1:
                out.extend(value.col(j) for j in range(value.cols))
                out.extend(value.row(i) for i in range(value.rows))

    for name, value in list(namespace.items()):
        if not name.startswith("_"):
            add(value)
    return out


def _run_probe(path, monkeypatch):
    """{exercise: [repr of each candidate that passed]} for one notebook."""
    import matplotlib

    matplotlib.use("Agg")
    from IPython.display import display

    monkeypatch.chdir(path.parent)
    monkeypatch.setenv("ROBODYN_STATIC_EXPLORERS", "1")
    nb = nbformat.read(path, as_version=4)
    solutions = dict(_exercise_cells(nb))
    models = _ready_models()
    namespace = {"__name__": "__main__", "display": display}
    passed = {}
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        if index in solutions:
            exercise = getattr(namespace["ex"], solutions[index])
            hits = []
            for value in _candidates(namespace) + models:
                try:
                    if exercise.check(value).passed:
                        hits.append(repr(value)[:120])
                except Exception as exc:  # the check must never raise
                    hits.append(f"the check raised {type(exc).__name__} on {value!r:.80}")
            passed[solutions[index]] = hits
        source = "\n".join("" if line.lstrip().startswith(("%", "!")) else line
                           for line in cell.source.splitlines())
        exec(compile(source, f"{path.name}, cell {index}", "exec"), namespace)
        import matplotlib.pyplot as plt

        plt.close("all")
    return passed


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_value_of_the_page_passes_an_exercise(path, monkeypatch):
    passed = _run_probe(path, monkeypatch)
    assert passed, f"{path.name} has no exercises"
    bad = {name: hits for name, hits in passed.items() if hits}
    assert not bad, f"{path.name}: values already on the page pass: {bad}"


def _printed_forms(expected):
    """The ways a page prints a formula: str, LaTeX (with the mechanics' dots), expanded."""
    from sympy.physics.vector.printing import vlatex

    forms = set()
    items = [expected]
    if isinstance(expected, sp.MatrixBase):
        items += [e for e in expected if len(str(e)) >= 12]
    for item in items:
        for variant in (item, sp.expand(item) if not isinstance(item, sp.MatrixBase)
                        else item.applyfunc(sp.expand)):
            for text in (str(variant), sp.latex(variant), vlatex(variant)):
                if len(text) >= 12:
                    forms.add(text)
    return forms


def _number_forms(value, precision):
    return {f"{value:.{k}g}" for k in range(max(precision, 3), 13)} | {repr(float(value))}


def _output_text(cell):
    texts = []
    for out in cell.get("outputs", []):
        if "text" in out:
            texts.append(out["text"])
        for kind in ("text/plain", "text/latex", "text/markdown", "text/html"):
            data = out.get("data", {}).get(kind)
            if data:
                texts.append(data if isinstance(data, str) else "".join(data))
    return "\n".join(texts)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_output_above_a_solution_prints_its_answer(path):
    nb = nbformat.read(path, as_version=4)
    exercises = load_exercises(LECTURES / "exercises" / f"lecture{path.name[:2]}.py")
    for index, name in _exercise_cells(nb):
        exercise = exercises[name]
        above = "\n".join(_output_text(c) for c in nb.cells[:index] if c.cell_type == "code")
        if isinstance(exercise, Formula):
            for form in _printed_forms(exercise.expected_answer()):
                assert form not in above, f"{path.name}: {name}'s answer is printed above: {form}"
        elif isinstance(exercise, Number):
            for form in _number_forms(exercise.expected_answer(), exercise.precision):
                assert not re.search(rf"(?<![\d.]){re.escape(form)}(?!\d)", above), \
                    f"{path.name}: {name}'s number {form} is printed above its solution"


def test_every_lecture_has_exercises_of_every_kind_somewhere():
    kinds = {}
    for path in sorted((LECTURES / "exercises").glob("lecture[0-9][0-9].py")):
        for exercise in load_exercises(path).values():
            kinds.setdefault(type(exercise).__name__, []).append(exercise.name)
    total = sum(len(v) for v in kinds.values())
    assert total >= 22, kinds
    assert {"Formula", "Number", "Function", "Choice"} <= set(kinds), kinds
    assert os.path.isdir(LECTURES / "exercises")
    for path in NOTEBOOKS:
        assert (LECTURES / "exercises" / f"lecture{path.name[:2]}.py").is_file(), path.name


def test_the_probe_catches_a_value_of_the_page(monkeypatch, tmp_path):
    """The probe can fail: an exercise whose answer the page has computed is caught."""
    x = sp.Symbol("x")
    cells = [nbformat.v4.new_code_cell("import sympy as sp\nimport robodyn as rd\n"
                                       "x = sp.Symbol('x')\ndone = [2*x, 3]\n"
                                       "ex = rd.checking.exercises('09')"),
             nbformat.v4.new_code_cell("answer = 2*x", metadata={"tags": ["solution"]}),
             nbformat.v4.new_code_cell("ex.double.check(answer)")]
    nb = nbformat.v4.new_notebook(cells=cells)
    (tmp_path / "exercises").mkdir()
    (tmp_path / "exercises" / "lecture09.py").write_text(
        "import sympy as sp\nfrom robodyn.checking import Formula\nx = sp.Symbol('x')\n"
        "EXERCISES = [Formula(name='double', title='2x', expected=2*x)]\n")
    nbformat.write(nb, tmp_path / "09_probe.ipynb")
    passed = _run_probe(tmp_path / "09_probe.ipynb", monkeypatch)
    assert passed["double"] and "2*x" in passed["double"][0]
    assert x.name == "x"
