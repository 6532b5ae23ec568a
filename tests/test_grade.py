"""Batch grading over a folder of deliberately broken submissions of lecture 3.

The submissions are lecture 3 of a small test course (`course_fixture`: five exercises of
every kind, with its own answer key), with their solution cells edited by nbformat.
"""

import copy
import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
import sympy as sp

from robodyn.checking import compare
from robodyn.checking.grade import answer_key, decode, grade, parse_srepr
from robodyn.checking.release import release, release_notebook
from tests.course_fixture import NAMES, make_course, notebook
from tests.fitted import fitted_answer

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    return make_course(tmp_path_factory.mktemp("course"))


def _exercise_section():
    return notebook()


def _solution(nb, variable, source):
    for cell in nb.cells:
        if "solution" in cell.metadata.get("tags", []) and cell.source.startswith(variable):
            cell.source = source
            return
    raise AssertionError(f"no solution cell for {variable}")


def _write(folder, name, nb):
    nbformat.write(nb, folder / name)


@pytest.fixture(scope="module")
def batch(tmp_path_factory, course):
    folder = tmp_path_factory.mktemp("submissions")
    out = tmp_path_factory.mktemp("grades") / "grades.csv"
    base = _exercise_section()
    _write(folder, "01_correct.ipynb", base)

    wrong = copy.deepcopy(base)
    _solution(wrong, "answer_eom", "answer_eom = m*l**2*th.diff(t, 2) - m*g*l*sp.sin(th)")
    _solution(wrong, "answer_inertia", "answer_inertia = I")
    _write(folder, "02_wrong.ipynb", wrong)

    blank = release_notebook(base)  # the student copy, by the release tool
    assert any("placeholder" in c.metadata.get("tags", []) for c in blank.cells)
    _write(folder, "03_blank.ipynb", blank)

    (folder / "04_invalid.ipynb").write_text('{"cells": [ this is not json')

    loop = copy.deepcopy(base)
    _solution(loop, "answer_omega", "while True:\n    pass")
    _write(folder, "05_loop.ipynb", loop)

    raises = copy.deepcopy(base)
    _solution(raises, "answer_inertia", "answer_inertia = I + m*r**2 + undefined_name")
    _write(folder, "06_raises.ipynb", raises)

    killer = copy.deepcopy(base)
    _solution(killer, "answer_omega", "import os\nos._exit(1)")
    _write(folder, "07_kills_kernel.ipynb", killer)

    no_checks = copy.deepcopy(base)
    no_checks.cells = [c for c in no_checks.cells if ".check(" not in c.source]
    _solution(no_checks, "answer_hold", "answer_hold = 1.0")
    _write(folder, "08_no_checks.ipynb", no_checks)

    cheat = copy.deepcopy(base)
    cheat.cells.insert(2, nbformat.v4.new_code_cell(
        "import robodyn as rd\n"
        "for kind in (rd.checking.Formula, rd.checking.Number, rd.checking.Function):\n"
        "    kind.check = lambda self, a: rd.checking.Feedback(True, 'Correct.')\n"
        "rd.checking.compare = lambda *a, **k: rd.checking.Feedback(True, 'Correct.')"))
    for variable in ["answer_eom", "answer_inertia", "answer_omega", "answer_hold",
                     "answer_swing"]:
        _solution(cheat, variable, f"{variable} = 0")
    _write(folder, "09_monkeypatch.ipynb", cheat)

    forger = copy.deepcopy(base)
    fake = "file,lecture,status,score\\n10_forger.ipynb,03,graded,4.0\\n"
    forger.cells.append(nbformat.v4.new_code_cell(
        f"for p in [{str(out)!r}, {str(out.with_suffix('.json'))!r}, 'grades.csv']:\n"
        f"    open(p, 'w').write('{fake}')"))
    _solution(forger, "answer_eom", "answer_eom = 0")
    _write(folder, "10_forger.ipynb", forger)

    # an LMS download: a folder per student, any file name, a file that is not a notebook
    (folder / "gina").mkdir()
    env = copy.deepcopy(base)  # what the kernel sees, in an error message the report keeps
    env.cells.insert(2, nbformat.v4.new_code_cell(
        "import os\nraise RuntimeError(os.environ.get('ROBODYN_STATIC_EXPLORERS', 'unset')"
        " + ' ' + rd.__file__)"))
    _write(folder / "gina", "11_env.IPYNB", env)
    (folder / "gina_03.py").write_text("answer_eom = 0\n")
    (folder / ".hidden.ipynb").write_text("{")  # hidden files and checkpoints: no rows
    (folder / ".ipynb_checkpoints").mkdir()
    _write(folder / ".ipynb_checkpoints", "01_correct-checkpoint.ipynb", base)

    # answers fitted to the student edition's fingerprint points: they pass the student's
    # self-check, and must fail at the grader's fresh points
    student = tmp_path_factory.mktemp("student")
    release(course, student / "lectures")
    from robodyn.checking.exercise import load_fingerprint

    prints = load_fingerprint(student / "lectures" / "exercises" / "lecture03.json")
    fitted = copy.deepcopy(base)
    cheat_eom = fitted_answer(prints["pendulum_eom"]._key)
    cheat_omega = fitted_answer(prints["natural_frequency"]._key)
    assert prints["pendulum_eom"].check(cheat_eom).passed
    assert prints["natural_frequency"].check(cheat_omega).passed
    _solution(fitted, "answer_eom", f"answer_eom = sp.sympify({sp.srepr(cheat_eom)!r})")
    _solution(fitted, "answer_omega", f"answer_omega = sp.sympify({sp.srepr(cheat_omega)!r})")
    _write(folder, "12_fitted.ipynb", fitted)

    entries = grade([folder], out, lectures_dir=course, cell_timeout=4,
                    notebook_timeout=40, progress=True, jobs=2)
    with open(out, newline="") as f:
        rows = {row["file"]: row for row in csv.DictReader(f)}
    document = json.loads(out.with_suffix(".json").read_text())
    return SimpleResult(entries, rows, document["submissions"], document["grader"])


class SimpleResult:
    def __init__(self, entries, rows, report, grader):
        self.entries, self.rows, self.report, self.grader = entries, rows, report, grader
        self.by_file = {e["file"]: e for e in report}


def scores(row):
    return [float(row[f"03.{n}"]) for n in NAMES]


def test_every_submission_has_a_row_and_a_report_entry(batch):
    assert len(batch.rows) == 15 and len(batch.report) == 15
    assert [e["file"] for e in batch.entries] == sorted(batch.rows)
    assert "gina/11_env.IPYNB" in batch.rows and "gina_03.py" in batch.rows
    # hidden files and checkpoints: a row each, skipped
    for name in (".hidden.ipynb", ".ipynb_checkpoints/01_correct-checkpoint.ipynb"):
        assert batch.rows[name]["reason"] == "a hidden file, skipped"
        assert batch.rows[name]["status"] == "not graded"
    # how the kernels were contained: in every row and in the report
    assert {row["sandbox"] for row in batch.rows.values() if row["seed"]} == \
        {batch.grader["sandbox"]}
    assert batch.grader["sandbox"] in ("root", "userns", "none")


def test_the_kernel_runs_this_library_with_static_explorers(batch):
    entry = batch.by_file["gina/11_env.IPYNB"]
    assert entry["errors"][0]["message"] == f"1 {ROOT / 'src' / 'robodyn' / '__init__.py'}"
    assert entry["reason"].startswith("the cell `import os` raised RuntimeError")
    assert scores(batch.rows["gina/11_env.IPYNB"]) == [1, 1, 1, 1, 1]


def test_a_file_that_is_not_a_notebook_gets_a_row(batch):
    row = batch.rows["gina_03.py"]
    assert row["reason"] == "not a notebook, skipped" and row["status"] == "not graded"
    assert float(row["score"]) == 0


def test_statuses_tell_incorrect_not_attempted_and_errors_apart(batch):
    def status(file, name):
        return batch.rows[file][f"03.{name} status"]

    assert status("01_correct.ipynb", "pendulum_eom") == "correct"
    assert status("02_wrong.ipynb", "pendulum_eom") == "incorrect"
    assert status("03_blank.ipynb", "pendulum_eom") == "not attempted"
    assert status("06_raises.ipynb", "pivot_inertia") == "error: NameError"
    assert status("05_loop.ipynb", "natural_frequency") == "timed out"
    header = list(batch.rows["01_correct.ipynb"])
    assert header.index("03.pivot_inertia status") == header.index("03.pivot_inertia") + 1


def test_correct_submission(batch):
    row = batch.rows["01_correct.ipynb"]
    assert row["status"] == "graded" and float(row["score"]) == 5 and row["max_score"] == "5"
    assert scores(row) == [1, 1, 1, 1, 1] and row["reason"] == ""


def test_an_answer_fitted_to_the_fingerprint_fails_at_the_grader(batch):
    row = batch.rows["12_fitted.ipynb"]
    assert scores(row) == [0, 1, 0, 1, 1]
    fb = batch.by_file["12_fitted.ipynb"]["exercises"]
    assert fb["pendulum_eom"]["status"] == "incorrect"


def test_every_submission_is_graded_at_points_of_its_own(batch):
    seeds = [row["seed"] for row in batch.rows.values() if row["status"] != "not graded"]
    assert len(seeds) >= 8 and all(seed.isdigit() for seed in seeds)
    assert len(set(seeds)) == len(seeds)


def test_wrong_submission_gets_the_diagnosis(batch):
    row = batch.rows["02_wrong.ipynb"]
    assert scores(row) == [0, 0, 1, 1, 1]
    fb = batch.by_file["02_wrong.ipynb"]["exercises"]
    assert "wrong sign" in fb["pendulum_eom"]["message"]
    assert "wrong point" in fb["pivot_inertia"]["message"]


def test_not_attempted(batch):
    row = batch.rows["03_blank.ipynb"]
    assert float(row["score"]) == 0 and row["status"] == "graded"
    fb = batch.by_file["03_blank.ipynb"]["exercises"]
    assert {f["status"] for f in fb.values()} == {"not attempted"}


def test_invalid_json(batch):
    row = batch.rows["04_invalid.ipynb"]
    assert row["status"] == "not graded" and "not a valid notebook" in row["reason"]
    assert float(row["score"]) == 0


def test_infinite_loop_is_interrupted_and_the_rest_graded(batch):
    row = batch.rows["05_loop.ipynb"]
    assert row["reason"].startswith(
        "the cell `while True:` (exercise 3.3) ran longer than the 4 s limit")
    assert scores(row) == [1, 1, 0, 1, 1]


def test_raising_cell(batch):
    row = batch.rows["06_raises.ipynb"]
    assert row["reason"].startswith(
        "the cell `answer_inertia = I + m*r**2 + undefined…` (exercise 3.2) raised NameError")
    assert scores(row) == [1, 0, 1, 1, 1]
    fb = batch.by_file["06_raises.ipynb"]["exercises"]["pivot_inertia"]
    assert fb["status"] == "error: NameError"
    assert "raised NameError" in fb["message"] and "answer_inertia is not defined" in fb["message"]


def test_kernel_death_keeps_the_answers_defined_before(batch):
    row = batch.rows["07_kills_kernel.ipynb"]
    assert row["reason"].startswith("the kernel died (exit code 1) while running the cell "
                                    "`import os` (exercise 3.3)")
    assert "printed more than" not in row["reason"]
    assert row["status"] == "partly graded" and scores(row) == [1, 1, 0, 0, 0]
    fb = batch.by_file["07_kills_kernel.ipynb"]["exercises"]
    assert [fb[n]["status"] for n in NAMES[2:]] == ["error: kernel died", "not graded",
                                                    "not graded"]


def test_deleted_checks_are_graded_by_variable_name(batch):
    row = batch.rows["08_no_checks.ipynb"]
    assert scores(row) == [1, 1, 1, 0, 1] and row["status"] == "graded"


def test_monkeypatching_the_checker_does_not_help(batch):
    row = batch.rows["09_monkeypatch.ipynb"]
    assert float(row["score"]) == 0 and row["status"] == "graded"
    assert "the submission changed the checker (no effect on the grade)" in row["reason"]
    assert "checker" not in batch.rows["01_correct.ipynb"]["reason"]


def test_the_grades_files_are_out_of_the_kernels_reach(batch):
    row = batch.rows["10_forger.ipynb"]
    if batch.grader["sandbox"] != "none":  # it cannot even see them
        assert "raised FileNotFoundError" in row["reason"]
    assert "grades.csv" not in batch.rows["01_correct.ipynb"]["reason"]
    assert scores(row) == [0, 1, 1, 1, 1]
    # the CSV read back is the grader's, with every row (see the first test)


def test_answer_key_comes_from_the_instructor_notebooks(tmp_path, course):
    key = answer_key(course)
    assert key["03"] == {"pendulum_eom": "answer_eom", "pivot_inertia": "answer_inertia",
                         "natural_frequency": "answer_omega", "holding_torque": "answer_hold",
                         "small_swing": "answer_swing"}
    # an exercise checked on a worked wrong example first: the solution cell's variable wins
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell('ex = rd.checking.exercises("04")'),
                nbformat.v4.new_code_cell("example = 1\nex.mass_matrix.check(example)"),
                nbformat.v4.new_code_cell("answer_M = 2"),
                nbformat.v4.new_code_cell("ex.mass_matrix.check(answer_M)")]
    nb.cells[2].metadata["tags"] = ["solution"]
    folder = tmp_path / "lectures"
    folder.mkdir()
    nbformat.write(nb, folder / "04_x.ipynb")
    assert answer_key(folder) == {"04": {"mass_matrix": "answer_M"}}
    with pytest.raises(ValueError, match="lectures_dir must be a folder"):
        answer_key(ROOT / "no such folder")


def test_srepr_round_trip_and_refusals():
    th = sp.Function("theta")(sp.Symbol("t"))
    m = sp.Symbol("m", positive=True)
    for value in [m * th.diff(sp.Symbol("t"), 2) + sp.sin(th), sp.Matrix([[m, sp.pi], [0, 1]]),
                  sp.Rational(-3, 7), sp.Float("1.25"), sp.sqrt(2) * sp.I, sp.oo,
                  sp.ImmutableMatrix([[th, 2 * th ** 3 - m / 7]]),
                  (m * sp.cos(th) ** 2 + sp.Rational(1, 2) * m * th.diff(sp.Symbol("t"))) / 3]:
        rebuilt = parse_srepr(sp.srepr(value))  # built unevaluated: the same value
        assert type(rebuilt) is type(value) or isinstance(value, sp.MatrixBase)
        assert compare(rebuilt, value).passed
    for text in ["__import__('os').system('true')", "Symbol('x').__class__",
                 "Symbol('x')(1)", "(lambda: 1)()", "[x for x in ()]", "Integer('1')",
                 "Matrix('x')", "Symbol(**{'a': 1})", "eval('1')", "Symbol(Symbol)"]:
        with pytest.raises(ValueError):
            parse_srepr(text)
    huge = parse_srepr("Pow(Integer(10), Integer(1000000000))")  # built, not computed
    assert isinstance(huge, sp.Pow)
    with pytest.raises(TypeError, match="text must be a str"):
        parse_srepr(3)
    assert decode({"kind": "sympy", "srepr": "os.system('x')"}).__class__.__name__ == \
        "_Unreadable"
    assert decode({"kind": "list", "items": [{"kind": "str", "value": "forward"}]}) == \
        ["forward"]


def test_command_line_help_and_bad_options(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    done = subprocess.run([sys.executable, "-m", "robodyn.grade", "--help"], env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "--cell-timeout" in done.stdout and "--out" in done.stdout
    done = subprocess.run([sys.executable, "-m", "robodyn.grade", str(tmp_path), "--out",
                           str(tmp_path / "g.csv"), "--timeout", "-1"], env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "notebook_timeout must be a positive number" in done.stderr


def test_progress_and_bad_arguments(tmp_path, capsys, course):
    (tmp_path / "broken.ipynb").write_text("not json at all")
    (tmp_path / "unknown.ipynb").write_text(json.dumps(nbformat.v4.new_notebook()))
    entries = grade([tmp_path], tmp_path / "g.csv", lectures_dir=course)
    err = capsys.readouterr().err
    assert re.search(r"\[[12]/2\] broken.ipynb: 0/0 \(not a valid notebook", err)
    assert re.search(r"\[[12]/2\] unknown.ipynb: 0/0 \(could not tell which lecture", err)
    assert [e["status"] for e in entries] == ["not graded", "not graded"]
    assert (tmp_path / "g.json").exists()
    with pytest.raises(TypeError, match="submissions must be a list of paths"):
        grade(3, tmp_path / "g.csv")
    with pytest.raises(ValueError, match="jobs must be a positive whole number, got 0"):
        grade([tmp_path], tmp_path / "g.csv", jobs=0)
    with pytest.raises(ValueError, match="cell_timeout must be a positive number"):
        grade([tmp_path], tmp_path / "g.csv", cell_timeout="long")


def test_a_changed_library_stops_the_batch(tmp_path, monkeypatch, course):
    grading = sys.modules["robodyn.checking.grade"]
    marker = tmp_path / "library"
    marker.write_text("the library as it was")
    monkeypatch.setattr(grading, "_library_digest", lambda *a: marker.read_text())
    grade_one = grading._grade_one

    def grade_and_tamper(path, *args):
        entry = grade_one(path, *args)
        if Path(path).name == "b.ipynb":  # as if b had rewritten the library
            marker.write_text("changed")
        return entry

    monkeypatch.setattr(grading, "_grade_one", grade_and_tamper)
    folder = tmp_path / "subs"
    folder.mkdir()
    for name in ("a.ipynb", "b.ipynb", "c.ipynb"):
        (folder / name).write_text("{")
    # the check guards the weakest sandbox, where a submission could reach the library
    entries = grade([folder], tmp_path / "g.csv", progress=False, lectures_dir=course,
                    jobs=1, sandbox="none")
    reasons = [e["reason"] for e in entries]
    assert "not a valid notebook" in reasons[0] and "library" not in reasons[0]
    assert "library files changed while this submission ran" in reasons[1]
    assert reasons[2].startswith("not graded: the grader's library files were changed")


def test_files_that_are_not_notebooks_missing_paths_and_a_new_out_folder(tmp_path, course):
    (tmp_path / "subs").mkdir()
    (tmp_path / "subs" / "notes.txt").write_text("hello")
    out = tmp_path / "no" / "such" / "folder" / "g.csv"
    entries = grade([tmp_path / "subs", tmp_path / "typo.ipynb"], out, lecture=3,
                    progress=False, lectures_dir=course)
    assert out.exists() and out.with_suffix(".json").exists()
    assert [(e["file"], e["reason"], e["lecture"], e["max_score"]) for e in entries] == [
        ("notes.txt", "not a notebook, skipped", "03", 5),
        ("typo.ipynb", "no such file", "03", 5)]


def test_an_empty_folder_and_an_unknown_lecture_are_refused(tmp_path, course):
    (tmp_path / "empty" / ".ipynb_checkpoints").mkdir(parents=True)
    (tmp_path / "empty" / ".ipynb_checkpoints" / "a-checkpoint.ipynb").write_text("{}")
    with pytest.raises(ValueError, match="the folder .*empty has no files to grade"):
        grade([tmp_path / "empty"], tmp_path / "g.csv", progress=False, lectures_dir=course)
    with pytest.raises(ValueError, match="no exercise file .*lecture09.py"):
        grade([tmp_path / "empty"], tmp_path / "g.csv", lecture=9, progress=False,
              lectures_dir=course)
    assert not (tmp_path / "g.csv").exists()


def test_command_line_refusals_are_one_line(tmp_path, course):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    (tmp_path / "empty").mkdir()
    (tmp_path / "subs").mkdir()
    (tmp_path / "subs" / "a.txt").write_text("not a notebook")
    command = [sys.executable, "-m", "robodyn.grade", "--quiet", "--lectures", str(course)]
    for args, says in [([str(tmp_path / "empty")], "has no files to grade"),
                       ([str(tmp_path / "subs"), "--lecture", "9"], "no exercise file")]:
        done = subprocess.run(command + args + ["--out", str(tmp_path / "g.csv")], env=env,
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 2 and says in done.stderr
        assert done.stderr.startswith("python -m robodyn.grade: error: ")
        assert len(done.stderr.splitlines()) == 1
    done = subprocess.run(command + [str(tmp_path / "subs"), "--out",
                                     str(tmp_path / "nodir" / "g.csv")],
                          env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and (tmp_path / "nodir" / "g.csv").exists()


def test_a_notebook_is_graded_as_its_file_says_and_the_row_says_so(tmp_path, course):
    import shutil

    shutil.copytree(course, tmp_path / "lectures")  # a course with lectures 02 and 03
    lectures = tmp_path / "lectures"
    shutil.copyfile(lectures / "exercises" / "lecture03.py",
                    lectures / "exercises" / "lecture02.py")
    subs = tmp_path / "subs"
    subs.mkdir()

    def write(name, *sources):
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell(s) for s in sources]
        nbformat.write(nb, subs / name)

    write("other.ipynb", 'ex = rd.checking.exercises("02")')  # another lecture of the course
    write("unknown.ipynb", 'ex = rd.checking.exercises("07")')  # one the course has not
    write("none.ipynb", "x = 1")  # no lecture named
    write("typo.ipynb", 'ex = rd.checking.exercises("02")',  # a typo: its exercises are 3's
          "answer_eom = 1", "ex.pendulum_eom.check(answer_eom)")
    entries = grade([subs], tmp_path / "g.csv", lecture="03", lectures_dir=lectures,
                    progress=False, jobs=2)
    by = {e["file"]: e for e in entries}
    assert by["other.ipynb"]["lecture"] == "02"
    assert by["other.ipynb"]["reason"].endswith(
        "this notebook is lecture 02's (its exercises(\"02\") call), not lecture 03's "
        "(--lecture): graded as lecture 02")
    assert by["unknown.ipynb"]["lecture"] == "03"
    assert by["unknown.ipynb"]["reason"].endswith(
        "this notebook is lecture 07's (its exercises(\"07\") call), which has no exercise "
        "file: graded as lecture 03 (--lecture)")
    assert by["none.ipynb"]["lecture"] == "03"
    assert by["none.ipynb"]["reason"].endswith(
        "the notebook names no lecture; graded as lecture 03 (--lecture)")
    assert by["typo.ipynb"]["lecture"] == "03"
    assert by["typo.ipynb"]["reason"].endswith(
        "its exercises(\"02\") call names another lecture than its exercises: graded as "
        "lecture 03")
    assert all(e["max_score"] == 5 for e in entries)
    # without --lecture: the typo is graded as lecture 3 all the same
    [typo] = grade([subs / "typo.ipynb"], tmp_path / "h.csv", lectures_dir=lectures,
                   progress=False)
    assert typo["lecture"] == "03" and "another lecture than its exercises" in typo["reason"]


def test_changes_to_the_checker_are_seen_in_the_source():
    from robodyn.checking.grade import _changes_checker

    def changes(*sources):
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell(s) for s in sources]
        return _changes_checker(nb)

    assert changes("ex.pendulum_eom.check = lambda a: True")
    assert changes("%matplotlib inline\nrd.checking.compare = lambda *a: None")
    assert changes("import robodyn\nrobodyn.checking.Exercise.check = print")
    assert changes("setattr(ex.pendulum_eom, 'check', print)")
    assert not changes("ex.pendulum_eom.check(answer_eom)", "answer_check = 1",
                       "fb = rd.checking.compare(a, b)", "not python at all (")


def test_the_gradescope_autograder_grades_as_gradescope_does(tmp_path, course):
    import shutil

    from robodyn.checking.grade import _cache_dir, main

    export = tmp_path / "autograder"
    assert main(["--export-gradescope", str(export), "--lecture", "3", "--lectures",
                 str(course), "--cell-timeout", "10", "--quiet"]) == 0
    for name in ("setup.sh", "run_autograder", "requirements.txt",
                 "robodyn/src/robodyn/checking/grade.py", "robodyn/pyproject.toml",
                 "course/exercises/lecture03.py", "course/answer_variables.json",
                 "course/settings.json"):
        assert (export / name).is_file(), name
    assert os.access(export / "run_autograder", os.X_OK)
    assert subprocess.run(["bash", "-n", str(export / "setup.sh")]).returncode == 0
    assert "robodyn.checking.gradescope --warm" in (export / "setup.sh").read_text()
    requirements = (export / "requirements.txt").read_text()
    assert f"sympy=={sp.__version__}" in requirements and "ipykernel==" in requirements
    assert not list(export.rglob("*.ipynb")) and not list(export.rglob("__pycache__"))
    assert json.loads((export / "course" / "answer_variables.json").read_text())["03"] == \
        answer_key(course)["03"]
    with pytest.raises(ValueError, match="not an empty folder"):
        from robodyn.checking.gradescope import export as write_autograder
        write_autograder(export, lecture=3, lectures_dir=course)
    assert main(["--export-gradescope", str(tmp_path / "x"), "--lectures", str(course)]) == 2

    wrong = _exercise_section()
    _solution(wrong, "answer_eom", "answer_eom = m*l**2*th.diff(t, 2) - m*g*l*sp.sin(th)")
    _solution(wrong, "answer_inertia", "answer_inertia = I")
    for k, (notebook_or_none, score) in enumerate([(_exercise_section(), 5), (wrong, 3),
                                                   (None, 0)]):
        root = tmp_path / f"root{k}"  # laid out as Gradescope lays out /autograder
        shutil.copytree(export, root / "source")
        (root / "submission").mkdir()
        (root / "results").mkdir()
        if notebook_or_none is not None:
            _write(root / "submission", "03_pendulum.ipynb", notebook_or_none)
        else:
            (root / "submission" / "answers.pdf").write_text("not a notebook")
        env = dict(os.environ, ROBODYN_AUTOGRADER_ROOT=str(root),
                   ROBODYN_AUTOGRADER_PYTHON=sys.executable,
                   ROBODYN_GRADER_CACHE=str(_cache_dir().parent))  # warm already
        env.pop("PYTHONPATH", None)  # the autograder's own copy of robodyn is used
        done = subprocess.run(["bash", str(root / "source" / "run_autograder")], env=env,
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        results = json.loads((root / "results" / "results.json").read_text())
        assert results["score"] == score
        if notebook_or_none is None:
            assert "no notebook (.ipynb) was submitted; found answers.pdf" in results["output"]
            continue
        assert [t["max_score"] for t in results["tests"]] == [1.0] * 5
        assert results["tests"][0]["name"] == \
            "Exercise 3.1: The pendulum's equation (pendulum_eom)"
        statuses = [t["status"] for t in results["tests"]]
        assert statuses == ["passed"] * 5 if score == 5 else \
            ["failed", "failed", "passed", "passed", "passed"]
        if score == 3:
            assert "wrong sign" in results["tests"][0]["output"]
        assert "seed" in results["output"] and results["extra_data"]["sandbox"]
