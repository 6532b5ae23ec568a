"""The student-release tool: placeholders, cleared outputs, refusals, runnable copies, and
the student repository it writes, which holds no answer key."""

import ast
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
import sympy as sp
from nbclient import NotebookClient
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

from robodyn.checking.release import (
    PLACEHOLDER_TAG,
    SOLUTION_TAG,
    ReleaseError,
    assigned_names,
    release,
    release_notebook,
)

ROOT = Path(__file__).resolve().parent.parent
LECTURES = ROOT / "lectures"
SOL = {"tags": [SOLUTION_TAG]}


def _out(text):
    return new_output("execute_result", data={"text/plain": text}, execution_count=1)


def small_notebook():
    cells = [
        new_markdown_cell("# Lecture 9\n\n**Exercise 9.1** Double w."),
        new_code_cell("import robodyn as rd\nw = 3", outputs=[], execution_count=1),
        new_code_cell("answer_w = 2 * w\nanswer_v: int = w + 1", metadata=SOL,
                      outputs=[_out("6")], execution_count=2),
        new_code_cell("print(answer_w)", outputs=[_out("[PASS] Correct.")], execution_count=3),
        new_code_cell("w + 1", outputs=[_out("4")], execution_count=4),
    ]
    return new_notebook(cells=cells)


def test_solution_becomes_marked_placeholder():
    nb = small_notebook()
    out = release_notebook(nb)
    sol = out.cells[2]
    assert sol.source == ("answer_w = rd.checking.NOT_ATTEMPTED  # your answer here\n"
                          "answer_v = rd.checking.NOT_ATTEMPTED  # your answer here")
    assert sol.metadata["tags"] == [PLACEHOLDER_TAG]
    assert sol.outputs == [] and sol.execution_count is None
    check = out.cells[3]
    assert check.source == "print(answer_w)" and check.outputs == []
    # everything else is kept, and the input is not changed
    assert out.cells[0] == nb.cells[0] and out.cells[1] == nb.cells[1]
    assert out.cells[4].outputs == nb.cells[4].outputs
    assert nb.cells[2].source.startswith("answer_w = 2 * w")
    assert nb.cells[2].metadata["tags"] == [SOLUTION_TAG]


def test_other_tags_are_kept():
    nb = small_notebook()
    nb.cells[2].metadata["tags"] = ["nbval-ignore-output", SOLUTION_TAG]
    assert release_notebook(nb).cells[2].metadata["tags"] == ["nbval-ignore-output",
                                                              PLACEHOLDER_TAG]


def test_a_cell_that_does_not_use_the_answer_keeps_its_outputs():
    nb = small_notebook()
    nb.cells[3].source = "w * 10"
    assert release_notebook(nb).cells[3].outputs == nb.cells[3].outputs


@pytest.mark.parametrize("source, words", [
    ("answer = 1\nprint(answer)", "line 2 is 'print(answer)'"),
    ("answer += 1", "only assignments"),
    ("ex.answer = 1", "plain names only"),
    ("answer = (", "not valid Python"),
    ("", "is empty"),
])
def test_a_solution_cell_that_is_not_only_assignments_is_refused(source, words):
    nb = small_notebook()
    nb.cells[2].source = source
    with pytest.raises(ReleaseError, match="lecture09.ipynb, cell 3") as info:
        release_notebook(nb, name="lecture09.ipynb")
    assert words in str(info.value)


def test_a_markdown_cell_tagged_solution_is_refused():
    nb = small_notebook()
    nb.cells[0].metadata["tags"] = [SOLUTION_TAG]
    with pytest.raises(ReleaseError, match="cell 1: only code cells"):
        release_notebook(nb)


def test_assigned_names_tuple_and_order():
    assert assigned_names("b = 1\na, (c, b) = 2, (3, 4)") == ["b", "a", "c"]


def test_release_a_file_and_a_folder(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    nbformat.write(small_notebook(), src / "09_x.ipynb")
    (src / "notes.md").write_text("not a notebook")
    written = release(src, tmp_path / "out")
    assert written == [tmp_path / "out" / "09_x.ipynb"]
    back = nbformat.read(written[0], as_version=4)
    assert back.cells[2].metadata["tags"] == [PLACEHOLDER_TAG]
    assert release(src / "09_x.ipynb", tmp_path / "one") == [tmp_path / "one" / "09_x.ipynb"]


@pytest.mark.parametrize("case", ["same", "inside", "contains", "file-parent"])
def test_refuses_to_write_over_its_input(tmp_path, case):
    src = tmp_path / "lectures"
    src.mkdir()
    nbformat.write(small_notebook(), src / "09_x.ipynb")
    before = (src / "09_x.ipynb").read_bytes()
    source, out = {"same": (src, src), "inside": (src, src / "student"),
                   "contains": (src, tmp_path), "file-parent": (src / "09_x.ipynb", src)}[case]
    with pytest.raises(ReleaseError, match="overwrite the instructor's notebooks"):
        release(source, out)
    assert sorted(p.name for p in src.iterdir()) == ["09_x.ipynb"]
    assert (src / "09_x.ipynb").read_bytes() == before


def test_refuses_missing_and_non_notebook_input(tmp_path):
    with pytest.raises(ReleaseError, match="does not exist"):
        release(tmp_path / "nope", tmp_path / "out")
    (tmp_path / "a.md").write_text("# hi")
    with pytest.raises(ReleaseError, match="is not a notebook"):
        release(tmp_path / "a.md", tmp_path / "out")
    (tmp_path / "b.ipynb").write_text("{ not json")
    with pytest.raises(ReleaseError, match="not a readable Jupyter notebook"):
        release(tmp_path / "b.ipynb", tmp_path / "out")
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ReleaseError, match="holds no notebooks"):
        release(empty, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "robodyn.release", *args], cwd=cwd,
                          capture_output=True, text=True)


def test_cli_refusals_exit_2_without_traceback(tmp_path):
    src = tmp_path / "lectures"
    src.mkdir()
    nbformat.write(small_notebook(), src / "09_x.ipynb")
    for args in (["lectures", "--out", "lectures/student"], ["missing", "--out", "out"],
                 ["lectures", "--out", "."]):
        done = _cli(*args, cwd=tmp_path)
        assert done.returncode == 2, args
        assert "error:" in done.stderr and "Traceback" not in done.stderr, done.stderr
    done = _cli("lectures", "--out", "student", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "wrote student/09_x.ipynb" in done.stdout
    assert _cli("--help", cwd=tmp_path).returncode == 0
    # an answer key that cannot be fingerprinted is refused, and nothing is written
    (src / "exercises").mkdir()
    (src / "exercises" / "lecture09.py").write_text(
        "import sympy as sp\nfrom robodyn.checking import Formula\n"
        "EXERCISES = [Formula(name='w', title='w', expected=sp.Integer(6))]\n")
    done = _cli("lectures", "--out", "student2", cwd=tmp_path)
    assert done.returncode == 2 and "cannot fingerprint" in done.stderr, done.stderr
    assert "bare number" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "student2").exists()
    (src / "exercises" / "lecture09.py").write_text("EXERCISES = [1/0]\n")
    done = _cli("lectures", "--out", "student2", cwd=tmp_path)
    assert done.returncode == 2 and "lecture09.py, line 1" in done.stderr, done.stderr
    assert "ZeroDivisionError" in done.stderr and "Traceback" not in done.stderr


# The real course: the student repository, its notebooks run on fingerprints alone.

@pytest.fixture(scope="module")
def student_repo(tmp_path_factory):
    out = tmp_path_factory.mktemp("student") / "course-student"
    release(ROOT, out)
    return out


@pytest.fixture(scope="module")
def released_lectures(student_repo):
    runs = {}
    env = dict(os.environ, ROBODYN_STATIC_EXPLORERS="1")
    env.pop("ROBODYN_EXERCISES", None)
    for path in sorted((student_repo / "lectures").glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        NotebookClient(nb, timeout=300, kernel_name="python3",
                       resources={"metadata": {"path": str(path.parent)}}).execute(env=env)
        runs[path.name] = nb
    return runs


def test_the_student_repository_is_complete(student_repo):
    for name in ("README.md", "Makefile", "pyproject.toml", "requirements.txt", "_config.yml",
                 "_toc.yml", "book/intro.md", "src/robodyn/__init__.py",
                 "src/robodyn/checking/exercise.py"):
        assert (student_repo / name).is_file(), name
    prints = sorted(p.name for p in (student_repo / "lectures" / "exercises").iterdir())
    keys = sorted(p.stem + ".json" for p in (LECTURES / "exercises").glob("lecture*.py"))
    assert prints == keys and prints
    assert not list(student_repo.rglob("__pycache__")) and not list(student_repo.rglob("*.pyc"))


def _key_texts():
    """Every text of the answer key that must not be in the student repository."""
    from sympy.physics.vector.printing import vlatex

    from robodyn.checking.exercise import Formula, Function, Number, load_exercises

    texts = {}
    for path in sorted((LECTURES / "exercises").glob("lecture*.py")):
        for exercise in load_exercises(path).values():
            where = f"{exercise.lecture}.{exercise.name}"
            if len(exercise.solution_text) >= 12:
                texts[exercise.solution_text] = f"{where}: the worked solution"
            if isinstance(exercise, Formula):
                expected = exercise.expected_answer()
                items = [expected] + (list(sp.Matrix(expected)) if isinstance(
                    expected, (sp.MatrixBase, list, tuple)) else [])
                for item in items:
                    if len(str(item)) < 8:  # an entry like 0, 1 or m2 is no key
                        continue
                    for text in (str(item), sp.srepr(item), sp.latex(item), vlatex(item)):
                        if len(text) >= 10:
                            texts[text] = f"{where}: the expected formula"
            elif isinstance(exercise, Number):
                x = float(exercise.expected_answer())
                for k in range(exercise.precision + 1, 16):
                    texts[f"{x:.{k}g}"] = f"{where}: the expected number"
                texts[repr(x)] = f"{where}: the expected number"
            elif isinstance(exercise, Function):
                texts[exercise.name + " = lambda"] = f"{where}: the function"
    for nb_path in sorted(LECTURES.glob("*.ipynb")):
        nb = nbformat.read(nb_path, as_version=4)
        for cell in nb.cells:
            if SOLUTION_TAG in cell.metadata.get("tags", []):
                texts[cell.source] = f"{nb_path.name}: a solution cell"
                for node in ast.parse(cell.source).body:  # each answer, as it is written
                    value = ast.get_source_segment(cell.source, node.value)
                    if len(value) >= 12:
                        texts[value] = f"{nb_path.name}: an answer of a solution cell"
    return texts


def test_the_student_repository_holds_no_key(student_repo):
    texts = _key_texts()
    assert len(texts) > 50
    numbers = {t for t, why in texts.items() if why.endswith("number")}
    files = [p for p in student_repo.rglob("*") if p.is_file()]
    assert len(files) > 20
    for path in files:
        content = path.read_bytes().decode("utf-8", errors="ignore")
        for text, why in texts.items():
            if text in numbers:
                found = re.search(rf"(?<![\d.]){re.escape(text)}(?!\d)", content)
            else:
                found = text in content
            assert not found, f"{path.relative_to(student_repo)} holds {why}: {text[:80]!r}"


def test_the_student_library_defines_no_course_key(student_repo):
    probe = (
        "import importlib, json, pkgutil, sys\n"
        "import robodyn\n"
        "from robodyn.checking.exercise import _Exercise\n"
        "assert robodyn.__file__.startswith(sys.argv[1]), robodyn.__file__\n"
        "names = [m.name for m in pkgutil.walk_packages(robodyn.__path__, 'robodyn.')]\n"
        "found = []\n"
        "for name in names:\n"
        "    if name.endswith(('__main__', '.grade', '.release')):\n"
        "        continue\n"
        "    module = importlib.import_module(name)\n"
        "    found += [f'{name}.{k}' for k, v in vars(module).items()\n"
        "              if isinstance(v, _Exercise) or (isinstance(v, list) and v and\n"
        "                                              isinstance(v[0], _Exercise))]\n"
        "assert not [n for n in names if 'lecture' in n], names\n"
        "ex = robodyn.checking.exercises('03')\n"
        "kinds = sorted({type(e).__name__ for e in ex})\n"
        "print(json.dumps({'found': found, 'kinds': kinds, 'source': str(ex._source)}))\n")
    env = dict(os.environ, PYTHONPATH=str(student_repo / "src"))
    env.pop("ROBODYN_EXERCISES", None)
    done = subprocess.run([sys.executable, "-c", probe, str(student_repo / "src")],
                          cwd=student_repo / "lectures", env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["found"] == [] and result["kinds"] == ["_Fingerprinted"]
    assert result["source"].endswith("lecture03.json")


def test_every_lecture_is_released(released_lectures):
    assert sorted(released_lectures) == sorted(p.name for p in LECTURES.glob("*.ipynb"))


def test_released_lectures_run_and_checks_say_not_attempted(released_lectures):
    for name, nb in released_lectures.items():
        original = nbformat.read(LECTURES / name, as_version=4)
        n_solutions = sum(SOLUTION_TAG in c.metadata.get("tags", []) for c in original.cells)
        assert n_solutions >= 1, f"{name} has no exercise solution cells"
        placeholders = [i for i, c in enumerate(nb.cells)
                        if PLACEHOLDER_TAG in c.metadata.get("tags", [])]
        assert len(placeholders) == n_solutions, name
        for i, cell in enumerate(nb.cells):
            assert SOLUTION_TAG not in cell.metadata.get("tags", []), (name, i)
            errors = [o for o in cell.get("outputs", []) if o.output_type == "error"]
            assert not errors, (name, i, errors)
        for i in placeholders:
            check = nb.cells[i + 1]
            text = "".join(o.get("data", {}).get("text/plain", "") + o.get("text", "")
                           for o in check.outputs)
            assert "not attempted" in text.lower(), (name, i + 1, check.source, text)


# The book's solution folding (book/_ext/solutions.py) works from the same tag.

def _solutions_extension(monkeypatch):
    import importlib.util
    path = LECTURES.parent / "book" / "_ext" / "solutions.py"
    spec = importlib.util.spec_from_file_location("book_solutions", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    warnings = []
    monkeypatch.setattr(module.logger, "warning", lambda msg, **kw: warnings.append(msg))
    return module, warnings


def test_book_folds_solution_cells_behind_show_solution(monkeypatch):
    ext, warnings = _solutions_extension(monkeypatch)
    nb = {"cells": [{"cell_type": "markdown", "source": "**Exercise 9.1** Double w."},
                    {"cell_type": "code", "source": "a = 1", "metadata": {"tags": ["solution"]}},
                    {"cell_type": "code", "source": "check(a)", "metadata": {}}]}
    assert ext.fold_solutions(nb, "lectures/09_x") == 1
    assert nb["cells"][1]["metadata"]["tags"] == ["solution", "hide-input"]
    assert nb["cells"][1]["metadata"]["mystnb"]["code_prompt_show"] == "Show solution"
    assert nb["cells"][2]["metadata"].get("tags") == []
    assert warnings == []


@pytest.mark.parametrize("task, expected", [
    ("Some text without a number.", "without an 'Exercise N.k' task"),
    ("**Exercise 8.1** wrong lecture", "numbered 8.1, expected 9.1"),
    ("**Exercise 9.2** skipped 9.1", "numbered 9.2, expected 9.1"),
])
def test_book_warns_when_the_exercise_convention_is_broken(monkeypatch, task, expected):
    ext, warnings = _solutions_extension(monkeypatch)
    nb = {"cells": [{"cell_type": "markdown", "source": task},
                    {"cell_type": "code", "source": "a = 1", "metadata": {"tags": ["solution"]}}]}
    ext.fold_solutions(nb, "lectures/09_x")
    assert len(warnings) == 1 and expected in warnings[0]


def test_every_lecture_follows_the_exercise_convention(monkeypatch):
    ext, warnings = _solutions_extension(monkeypatch)
    for path in sorted(LECTURES.glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        assert ext.fold_solutions(nb, f"lectures/{path.stem}") >= 1, path.name
        release_notebook(nb, name=path.name)  # every solution cell is releasable
    assert warnings == []


def test_the_student_repository_may_go_into_the_build_folder_but_not_over_the_course(tmp_path):
    course = tmp_path / "course"
    for sub in ("lectures/exercises", "src/robodyn", "book"):
        (course / sub).mkdir(parents=True)
    nbformat.write(small_notebook(), course / "lectures" / "09_x.ipynb")
    (course / "src" / "robodyn" / "__init__.py").write_text("")
    (course / "book" / "intro.md").write_text("# Intro")
    for name in ("pyproject.toml", "requirements.txt", "_config.yml", "_toc.yml"):
        (course / name).write_text("title: x\n")
    written = release(course, course / "_build" / "student-src")
    assert course / "_build" / "student-src" / "lectures" / "09_x.ipynb" in written
    for bad in (course, tmp_path, course / "lectures" / "s", course / "book" / "s"):
        with pytest.raises(ReleaseError):
            release(course, bad)
