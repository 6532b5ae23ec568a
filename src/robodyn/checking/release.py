"""The student release: lecture notebooks with the solutions taken out.

A code cell tagged ``solution`` holds only assignments (``answer_x = <expr>``). In
the student copy it becomes one placeholder line per assigned name,
``answer_x = rd.checking.NOT_ATTEMPTED  # your answer here``, tagged ``placeholder``
(instead of ``solution``) so that a grader can find it, with no outputs. The check
cell that follows it (the next code cell, when it uses one of those names) loses its
outputs too: they show the pass of the instructor's answer. Everything else is kept
as it is. The released notebook still runs top to bottom; its checks then answer
"not attempted".

Example:
    >>> import nbformat
    >>> from robodyn.checking.release import release_notebook
    >>> nb = nbformat.v4.new_notebook(cells=[
    ...     nbformat.v4.new_code_cell("answer_w = 2*w", metadata={"tags": ["solution"]})])
    >>> release_notebook(nb).cells[0].source
    'answer_w = rd.checking.NOT_ATTEMPTED  # your answer here'

From the shell: ``python -m robodyn.release lectures/ --out _build/student``.
"""

from __future__ import annotations

import ast
import copy
from pathlib import Path

import nbformat

__all__ = ["SOLUTION_TAG", "PLACEHOLDER_TAG", "ReleaseError", "release_notebook", "release",
           "placeholder_source"]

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


def release(src, out) -> list[Path]:
    """Write the student copies of a notebook or of a folder's notebooks into `out`.

    Returns the written paths. Refuses (ReleaseError) a missing input, a file that
    is not a notebook, a folder without notebooks, and an `out` that is the input,
    lies inside it or contains it, so the instructor's copy is never overwritten.

    Example:
        >>> release("lectures", "_build/student/lectures")   # doctest: +SKIP
        [PosixPath('_build/student/lectures/01_why_dynamics.ipynb'), ...]
    """
    src, out = Path(src), Path(out)
    if not src.exists():
        raise ReleaseError(f"the input {src} does not exist")
    if src.is_dir():
        sources = sorted(src.glob("*.ipynb"))
        if not sources:
            raise ReleaseError(f"the folder {src} holds no notebooks (*.ipynb)")
    elif src.suffix != ".ipynb":
        raise ReleaseError(f"the input {src} is not a notebook (*.ipynb) or a folder")
    else:
        sources = [src]
    s, o = src.resolve(), out.resolve()
    if o == s or s in o.parents or o in s.parents:
        relation = "is" if o == s else "lies inside" if s in o.parents else "contains"
        raise ReleaseError(f"--out {out} {relation} the input {src}: the release would "
                           f"overwrite the instructor's notebooks; choose another folder")
    if out.exists() and not out.is_dir():
        raise ReleaseError(f"--out {out} is a file, not a folder")
    released = [(path, release_notebook(_read(path), name=str(path))) for path in sources]
    out.mkdir(parents=True, exist_ok=True)  # only once every notebook released cleanly
    written = []
    for path, nb in released:
        target = out / path.name
        nbformat.write(nb, target)
        written.append(target)
    return written
