"""The student release: the course with the solutions and the answer key taken out.

``python -m robodyn.release --out student/`` (run in the course's folder) writes the whole
student repository, ready to push as it is:

- ``lectures/``: the notebooks, solution cells replaced by placeholders (below);
- ``lectures/exercises/lectureNN.json``: in place of each exercise file ``lectureNN.py``
  (the key), its fingerprint: per exercise the values of the expected answer and of each
  known mistake at random admissible points, salted hashes for numbers, the hint and the
  diagnosis texts; no formula, no readable number, no worked solution. A key that cannot
  be fingerprinted is refused;
- ``src/robodyn/`` (the library, which holds no course key), ``pyproject.toml``,
  ``requirements.txt``, and what the student edition of the book is built from
  (``_config.yml``, ``_toc.yml``, ``book/``), with a README and a Makefile of its own.

A code cell tagged ``solution`` holds only assignments (``answer_x = <expr>``). In
the student copy it becomes one placeholder line per assigned name,
``answer_x = rd.checking.NOT_ATTEMPTED  # your answer here``, tagged ``placeholder``
(instead of ``solution``) so that a grader can find it, with no outputs. The check
cell that follows it (the next code cell, when it uses one of those names) loses its
outputs too: they show the pass of the instructor's answer. Everything else is kept
as it is. The released notebook still runs top to bottom; its checks then answer
"not attempted".

Given a folder of notebooks instead of the course's folder, it writes only the released
notebooks (and the fingerprints of the folder's ``exercises/``); given one notebook, only
that notebook.

Example:
    >>> import nbformat
    >>> from robodyn.checking.release import release_notebook
    >>> nb = nbformat.v4.new_notebook(cells=[
    ...     nbformat.v4.new_code_cell("answer_w = 2*w", metadata={"tags": ["solution"]})])
    >>> release_notebook(nb).cells[0].source
    'answer_w = rd.checking.NOT_ATTEMPTED  # your answer here'
"""

from __future__ import annotations

import ast
import copy
import json
import shutil
from pathlib import Path

import nbformat

__all__ = ["SOLUTION_TAG", "PLACEHOLDER_TAG", "ReleaseError", "release_notebook", "release",
           "placeholder_source", "STUDENT_FILES"]

SOLUTION_TAG = "solution"
PLACEHOLDER_TAG = "placeholder"
_PLACEHOLDER_LINE = "{} = rd.checking.NOT_ATTEMPTED  # your answer here"


class ReleaseError(ValueError):
    """Input the release tool cannot work on (says which file and cell, and why)."""


def _target_names(target, where):
    if isinstance(target, ast.Name):
        return [target.id]
    if isinstance(target, (ast.Tuple, ast.List)):
        return [name for elt in target.elts for name in _target_names(elt, where)]
    raise ReleaseError(f"{where}: a solution cell may assign plain names only "
                       f"(`answer = ...`), not {ast.unparse(target)!r}")


def assigned_names(source: str, where: str = "solution cell") -> list[str]:
    """The names a solution cell assigns, in order; ReleaseError if it does more.

    Example:
        >>> assigned_names("a = 1\\nb, c = 2, 3")
        ['a', 'b', 'c']
    """
    try:
        tree = ast.parse(source)
    except SyntaxError as exc:
        raise ReleaseError(f"{where}: the solution cell is not valid Python "
                           f"(line {exc.lineno}: {exc.msg})") from None
    names: list[str] = []
    for node in tree.body:
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets = [node.target]
        else:
            raise ReleaseError(f"{where}: a solution cell may hold only assignments "
                               f"`name = ...`, but line {node.lineno} is "
                               f"{ast.unparse(node).splitlines()[0]!r}")
        for target in targets:
            names += [n for n in _target_names(target, where) if n not in names]
    if not names:
        raise ReleaseError(f"{where}: the solution cell is empty; it must assign the answer")
    return names


def placeholder_source(names) -> str:
    """The student's placeholder lines for the assigned names."""
    return "\n".join(_PLACEHOLDER_LINE.format(name) for name in names)


def _uses(source: str, names) -> bool:
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return False
    return any(isinstance(node, ast.Name) and node.id in names for node in ast.walk(tree))


def release_notebook(nb, name: str = "notebook"):
    """The student copy of a notebook (a new NotebookNode; `nb` is not changed).

    `name` is used in error messages. Raises ReleaseError if a solution cell is not
    a code cell holding only assignments.

    Example:
        >>> import nbformat
        >>> nb = nbformat.v4.new_notebook(cells=[
        ...     nbformat.v4.new_code_cell("a = 1", metadata={"tags": ["solution"]}),
        ...     nbformat.v4.new_code_cell("check(a)")])
        >>> [c.metadata["tags"] for c in release_notebook(nb).cells[:1]]
        [['placeholder']]
    """
    out = copy.deepcopy(nb)
    pending: list[str] = []  # names of the last solution cell, until its check cell is seen
    for index, cell in enumerate(out.cells, start=1):
        tags = list(cell.get("metadata", {}).get("tags", []))
        where = f"{name}, cell {index}"
        if SOLUTION_TAG in tags:
            if cell.cell_type != "code":
                raise ReleaseError(f"{where}: only code cells may be tagged {SOLUTION_TAG!r} "
                                   f"(this is a {cell.cell_type} cell)")
            names = assigned_names(cell.source, where)
            cell.source = placeholder_source(names)
            cell.outputs, cell.execution_count = [], None
            cell.metadata["tags"] = [t for t in tags if t != SOLUTION_TAG] + [PLACEHOLDER_TAG]
            cell.metadata.pop("execution", None)
            pending = names
        elif cell.cell_type == "code" and pending:
            if _uses(cell.source, pending):  # the check cell: it shows the instructor's pass
                cell.outputs, cell.execution_count = [], None
                cell.metadata.pop("execution", None)
            pending = []
    return out


def _read(path: Path):
    try:
        return nbformat.read(path, as_version=4)
    except Exception as exc:  # not JSON, not a notebook
        raise ReleaseError(f"{path} is not a readable Jupyter notebook "
                           f"({type(exc).__name__}: {str(exc).splitlines()[0][:120]})") from None


STUDENT_FILES = ("pyproject.toml", "requirements.txt", "_config.yml", "_toc.yml")
"""The course's own files the student repository gets as they are (besides ``book/``)."""

_STUDENT_README = """# {title} — student edition

The lecture notebooks of the course, with the library they use.

Install (Python 3.10+), then open the lectures:

    python3 -m venv .venv
    .venv/bin/pip install -r requirements.txt
    .venv/bin/jupyter lab lectures      # or: make lab

Each lecture ends with exercises. Write your answer in the cell that says
`# your answer here` and run the check cell after it: it tells you whether your
answer is right and, for the usual mistakes, what went wrong; `ex.<name>.hint()`
gives a nudge. The checks work offline from fingerprints of the answers
(`lectures/exercises/*.json`); they hold no answers. Your grade comes from the
instructor's grader, which checks your notebook at other points.

Build the course pages: `make book` (into `_build/html`).
"""

_STUDENT_MAKEFILE = """# The student edition: `make book` builds the pages, `make lab`
# opens the lectures.
VENV  := .venv
PY    := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: book lab

$(STAMP): requirements.txt pyproject.toml
\ttest -x $(PY) || python3 -m venv $(VENV)
\t$(PY) -m pip install --quiet -r requirements.txt
\ttouch $(STAMP)

book: $(STAMP)
\t$(VENV)/bin/jupyter-book build . -n --keep-going

lab: $(STAMP)
\t$(PY) -m pip install --quiet jupyterlab
\t$(VENV)/bin/jupyter lab lectures
"""


def _guard(src, out):
    s, o = Path(src).resolve(), Path(out).resolve()
    if o == s or s in o.parents or o in s.parents:
        relation = "is" if o == s else "lies inside" if s in o.parents else "contains"
        raise ReleaseError(f"--out {out} {relation} the input {src}: the release would "
                           f"overwrite the instructor's notebooks; choose another folder")
    if Path(out).exists() and not Path(out).is_dir():
        raise ReleaseError(f"--out {out} is a file, not a folder")


def _fingerprints(exercises_dir):
    """{file name: JSON text} of the fingerprints of a folder's exercise files."""
    from .exercise import ExerciseError, fingerprint

    found = {}
    for path in sorted(Path(exercises_dir).glob("lecture[0-9][0-9].py")):
        try:
            data = fingerprint(path, path.stem[-2:])
        except ExerciseError as exc:
            raise ReleaseError(f"cannot fingerprint the answer key: {exc}") from None
        found[path.stem + ".json"] = json.dumps(data, ensure_ascii=False, indent=0)
    return found


def _is_project(folder: Path) -> bool:
    return (folder / "lectures").is_dir() and not any(folder.glob("*.ipynb"))


def release(src, out) -> list[Path]:
    """Write the student edition of the course (a folder holding ``lectures/``), of a
    folder of notebooks, or of one notebook into `out`. Returns the written paths.

    Refuses (ReleaseError) a missing input, a file that is not a notebook, a folder
    without notebooks, an exercise file whose key cannot be fingerprinted, and an `out`
    that is the input, lies inside it or contains it, so the instructor's copy is never
    overwritten. Nothing is written unless everything could be released.

    Example:
        >>> release(".", "student")   # doctest: +SKIP
        [PosixPath('student/lectures/01_why_dynamics.ipynb'), ...]
    """
    src, out = Path(src), Path(out)
    if not src.exists():
        raise ReleaseError(f"the input {src} does not exist")
    if src.is_dir() and _is_project(src):
        return _release_project(src, out)
    if src.is_dir():
        sources = sorted(src.glob("*.ipynb"))
        if not sources:
            raise ReleaseError(f"the folder {src} holds no notebooks (*.ipynb)")
    elif src.suffix != ".ipynb":
        raise ReleaseError(f"the input {src} is not a notebook (*.ipynb) or a folder")
    else:
        sources = [src]
    _guard(src, out)
    released = [(path, release_notebook(_read(path), name=str(path))) for path in sources]
    prints = _fingerprints(src / "exercises") if src.is_dir() else {}
    out.mkdir(parents=True, exist_ok=True)  # only once every notebook released cleanly
    written = []
    for path, nb in released:
        target = out / path.name
        nbformat.write(nb, target)
        written.append(target)
    if prints:
        (out / "exercises").mkdir(exist_ok=True)
        for name, text in prints.items():
            target = out / "exercises" / name
            target.write_text(text, encoding="utf-8")
            written.append(target)
    return written


def _release_project(project: Path, out: Path) -> list[Path]:
    """The whole student repository of the course in `project` (see the module's doc)."""
    lectures = project / "lectures"
    package = project / "src" / "robodyn"
    missing = [str(p) for p in (package, *(project / f for f in STUDENT_FILES))
               if not p.exists()]
    if missing:
        raise ReleaseError(f"{project} is not a complete course folder: missing "
                           f"{', '.join(missing)}")
    # the student repository may sit inside the course's folder (the book build puts it in
    # _build/), but never over it or inside what it copies
    o, p = out.resolve(), project.resolve()
    if o == p or o in p.parents:
        _guard(project, out)
    for inner in (lectures, package, project / "book"):
        if o == inner.resolve() or inner.resolve() in o.parents:
            raise ReleaseError(f"--out {out} lies inside {inner}, which the release copies: "
                               "choose another folder")
    if out.exists() and not out.is_dir():
        raise ReleaseError(f"--out {out} is a file, not a folder")
    sources = sorted(lectures.glob("*.ipynb"))
    if not sources:
        raise ReleaseError(f"the folder {lectures} holds no notebooks (*.ipynb)")
    released = [(path, release_notebook(_read(path), name=str(path))) for path in sources]
    prints = _fingerprints(lectures / "exercises")
    keys = sorted(p.name for p in package.rglob("lecture[0-9][0-9].py"))
    if keys:
        raise ReleaseError(f"the library {package} holds exercise files ({', '.join(keys)}): "
                           "an answer key belongs in lectures/exercises, not in the library")
    if out.exists():
        shutil.rmtree(out / "lectures", ignore_errors=True)
        shutil.rmtree(out / "src", ignore_errors=True)
        shutil.rmtree(out / "book", ignore_errors=True)
    written = []
    (out / "lectures" / "exercises").mkdir(parents=True, exist_ok=True)
    for path, nb in released:
        target = out / "lectures" / path.name
        nbformat.write(nb, target)
        written.append(target)
    for name, text in prints.items():
        target = out / "lectures" / "exercises" / name
        target.write_text(text, encoding="utf-8")
        written.append(target)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", ".*")
    shutil.copytree(package, out / "src" / "robodyn", ignore=ignore)
    shutil.copytree(project / "book", out / "book", ignore=ignore)
    for name in STUDENT_FILES:
        shutil.copy2(project / name, out / name)
    title = "The course"
    for line in (project / "_config.yml").read_text(encoding="utf-8").splitlines():
        if line.startswith("title:"):
            title = line.split(":", 1)[1].strip().strip("\"'")
    (out / "README.md").write_text(_STUDENT_README.format(title=title), encoding="utf-8")
    (out / "Makefile").write_text(_STUDENT_MAKEFILE, encoding="utf-8")
    (out / ".gitignore").write_text(".venv/\n_build/\n__pycache__/\n", encoding="utf-8")
    written += [out / "src" / "robodyn", out / "book", *(out / f for f in STUDENT_FILES),
                out / "README.md", out / "Makefile"]
    return written
