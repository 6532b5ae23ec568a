"""Batch grading of submitted notebooks: ``python -m robodyn.grade subs/*.ipynb --out grades.csv``.

How a submission is graded, and why a submission can neither forge its grade nor touch
anything else:

1. The grader reads the notebook as data (no student code runs): a file that is not a
   valid notebook gets a row with the reason and zero, and so does every other file given
   (a hidden one, or one that is not a notebook: "skipped"). A file given twice is graded
   once. The lecture it is graded as is the one its own file says (the exercises its check
   cells name and the answer variables it assigns, else its ``exercises("NN")`` call, else
   its file name); ``--lecture`` stands in for a notebook that names none. Every
   disagreement is noted in the row.
2. A worker server, started once per batch, forks a fresh worker for every submission
   (`robodyn.checking.worker`). The worker runs the notebook in a fresh kernel, *in a
   sandbox* (`robodyn.checking.sandbox`): its own PID, mount, network and IPC namespaces,
   a new root holding only the Python installation and the library (read-only), a
   size-limited tmpfs for HOME, the working folder (a copy of the submission) and /tmp, an
   unprivileged user of its own (or a user namespace without capabilities), limits on
   memory, CPU time, processes and file size, and no network: it talks to the worker over
   unix sockets. It cannot see the course (the key), the grade files, the other
   submissions or any process of the grader's; when the run ends, its whole namespace is
   killed, so nothing it started survives, however it detached. Where the machine allows
   no namespaces, the sandbox is weaker, and the grader says so at the start, in every row
   (the ``sandbox`` column) and in the report: as root, a user of its own and the limits
   ("user"); otherwise the limits only ("none").
3. Cells run one by one with a time limit each (and one for the notebook). With every
   cell's request goes a user expression that hands back the answer variables as *data*
   (numbers and strings as text, sympy objects as ``sympy.srepr`` strings, a function as
   its values at the grader's arguments, anything else as its kind), so the answers are
   taken after every cell: an endless loop, a crash or a dead kernel later on costs only
   what came after. A cell that overruns is interrupted; one that ignores its interrupt
   gets its kernel killed, and the answers taken so far count. What the notebook prints is
   not kept (and not read past ``--output`` bytes). Which variables: the grader's answer
   key (exercise -> variable), built from the instructor's lecture notebooks (their
   ``ex.<name>.check(<variable>)`` cells), so a submission that deletes its check cells is
   graded all the same.
4. The worker (not the kernel) rebuilds the answers *without executing them*: the srepr
   strings are parsed with Python's ``ast`` and rebuilt from a whitelist of sympy classes
   (literal arguments only; no names, attributes or calls outside the whitelist; size
   limits), then checked against the full answer key: the course's exercise files
   (``lectures/exercises/lectureNN.py``), compiled in the worker before the notebook runs
   at fresh random points seeded per submission (the seed is reported in the row). So an
   answer fitted to the student edition's fingerprint points does not pass. A function
   answer is called in the kernel at the grader's arguments (which are not secret), and
   only its values come back. Whatever the student's code did to ``rd.checking`` in the
   kernel (monkeypatching it to always pass, say) has no effect: the kernel only ever hands
   over answer values, and a value earns points only by being right.
5. The worker sends one result over a pipe only it and the grader hold; the grader accepts
   exactly one well-formed result from a worker that exited normally (anything else: "not
   graded", with the true reason), caps every exercise's score at its point, and writes
   the CSV and the JSON report afresh after every submission (atomic replace), from its
   own memory. Bytecode caches planted beside the library are never used (the worker
   server and the kernels read bytecode from the grader's own cache, and a planted cache
   of the library stops the batch before it starts); the exercise files' hashes are taken
   at the start, and a worker refuses a key that changed.
6. Nothing graded is lost: Ctrl-C or SIGTERM stops starting submissions, kills the ones
   running (with their kernels) and writes every row finished; ``--resume`` then grades
   only the submissions whose content (by hash) has no row yet. A rerun refuses to replace
   an earlier CSV unless asked (``--resume`` or ``--overwrite``). Cells of the CSV that a
   spreadsheet would read as a formula are neutralized.

Limits: the sandbox holds what a submission can do through the operating system on this
machine, as far as Linux namespaces and resource limits do; it is not a virtual machine. A
kernel exploit, or a denial of service that the limits do not cover (the machine's shared
CPU, say), needs a container or a machine of its own per submission: see
``--export-gradescope``.

Example:
    >>> from robodyn.checking.grade import parse_srepr
    >>> parse_srepr("Mul(Integer(2), Symbol('m', positive=True))")
    2*m
"""

from __future__ import annotations

import argparse
import ast
import csv
import hashlib
import io
import json
import os
import queue
import re
import secrets
import select
import shutil
import signal
import stat
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

__all__ = ["answer_key", "grade", "main", "parse_srepr", "decode"]

DEFAULT_CELL_TIMEOUT = 60.0
DEFAULT_NOTEBOOK_TIMEOUT = 300.0
DEFAULT_MEMORY = 4 * 2**30  # bytes of address space of a kernel
DEFAULT_PROCESSES = 256  # processes and threads of a kernel's user
DEFAULT_FILE_SIZE = 128 * 2**20  # bytes: the largest file a kernel may write
DEFAULT_DISK = 512 * 2**20  # bytes: HOME, /tmp and /dev/shm of a kernel together
DEFAULT_OUTPUT = 16 * 2**20  # bytes of a notebook's output that the grader reads
_STARTUP = 60.0  # seconds for a kernel to start
_CHECK_BUDGET = 120.0  # seconds for a worker to check the answers
_INTERRUPT_GRACE = 3.0  # seconds a cell gets to stop after its interrupt
_WORKER_MEMORY = 3 * 2**30  # bytes of address space a worker may add to the server's
_MAX_RESULT = 64 * 2**20  # bytes a worker may send

_CHECK = re.compile(r"\bex\s*\.\s*([A-Za-z_]\w*)\s*\.\s*check\s*\(\s*([A-Za-z_]\w*)\s*\)")
_LECTURE = re.compile(r"exercises\s*\(\s*[\"']?(\d{1,2})[\"']?\s*\)")


# -- the answer key -------------------------------------------------------------------------

def _code_cells(nb):
    return [c for c in nb.get("cells", []) if c.get("cell_type") == "code"]


def _source(cell):
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else str(src)


def _lecture_of(nb):
    """The lecture numbers a notebook asks its exercises of (``exercises("03")``)."""
    found = []
    for cell in _code_cells(nb):
        for number in _LECTURE.findall(_source(cell)):
            if number.zfill(2) not in found:
                found.append(number.zfill(2))
    return found


_ASSIGNED = re.compile(r"^([A-Za-z_]\w*)\s*=(?!=)", re.MULTILINE)


def _checks_of(nb):
    """{exercise name: variable} from the ``ex.<name>.check(<variable>)`` cells.

    When an exercise is checked on several variables (a worked wrong example first, then
    the answer), the variable assigned in a ``solution`` (or ``placeholder``) cell wins.
    """
    answers = set()
    for cell in _code_cells(nb):
        tags = cell.get("metadata", {}).get("tags", [])
        if "solution" in tags or "placeholder" in tags:
            answers.update(_ASSIGNED.findall(_source(cell)))
    key = {}
    for cell in _code_cells(nb):
        for name, variable in _CHECK.findall(_source(cell)):
            if name not in key or (variable in answers and key[name] not in answers):
                key[name] = variable
    return key


def _default_lectures_dir():
    here = Path(__file__).resolve()
    for candidate in [Path.cwd() / "lectures", here.parents[3] / "lectures"]:
        if candidate.is_dir():
            return candidate
    return None


def answer_key(lectures_dir=None):
    """{lecture: {exercise: variable}} from the instructor's lecture notebooks.

    Example:
        >>> key = answer_key("lectures")            # doctest: +SKIP
        >>> key["03"]["pendulum_eom"]               # doctest: +SKIP
        'answer_eom'
    """
    import nbformat

    if lectures_dir is None:
        lectures_dir = _default_lectures_dir()
        if lectures_dir is None:
            return {}
    folder = Path(lectures_dir)
    if not folder.is_dir():
        raise ValueError(f"lectures_dir must be a folder of lecture notebooks, got {folder!s}")
    key = {}
    for path in sorted(folder.glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        lectures = _lecture_of(nb) or [path.name[:2]]
        for name, variable in _checks_of(nb).items():
            key.setdefault(lectures[0], {}).setdefault(name, variable)
    return key



# -- answers as data: the grader's side (the kernel's side is in robodyn.checking.worker) ----

_MAX_SREPR = 2_000_000
_MAX_AST_NODES = 200_000
_STRING_ARGS = {"Symbol", "Dummy", "Function", "Float", "Str"}


def _whitelist():
    import sympy as sp
    from sympy.core.function import FunctionClass

    allowed = {}
    for name in dir(sp):
        obj = getattr(sp, name)
        if isinstance(obj, type) and issubclass(obj, (sp.Basic, sp.MatrixBase)):
            allowed[name] = obj
        elif isinstance(obj, FunctionClass):
            allowed[name] = obj
    for name in ("MutableDenseMatrix", "ImmutableDenseMatrix", "Function", "Symbol", "Dummy",
                 "Tuple", "Str"):
        obj = getattr(sp, name, None) or getattr(sp.core.symbol, name, None)
        if obj is not None:
            allowed[name] = obj
    singletons = {"pi": sp.pi, "E": sp.E, "I": sp.I, "oo": sp.oo, "zoo": sp.zoo,
                  "nan": sp.nan, "EulerGamma": sp.EulerGamma, "GoldenRatio": sp.GoldenRatio,
                  "true": sp.true, "false": sp.false, "Catalan": sp.Catalan}
    return allowed, singletons


_ALLOWED = None


def parse_srepr(text):
    """Rebuild a sympy object from its ``srepr`` without executing anything.

    Only calls of whitelisted sympy classes (and of functions made by ``Function('f')``)
    with literal arguments are accepted; anything else (names, attributes, subscripts,
    lambdas, comprehensions, other calls) raises ValueError, and nothing is evaluated on
    the way (``sympy.evaluate(False)``: an srepr is already in canonical form, so the
    object comes back equal, and ``Pow(Integer(10), Integer(10**9))`` costs nothing).
    Why not ``eval`` with a
    restricted namespace: ``eval`` still allows attribute access (``().__class__``...),
    from which arbitrary code is reachable; an AST walker that only knows calls of
    sympy classes has nothing to escape through. Why not ``sympy.parse_expr``: it
    evaluates its input with ``eval`` too.

    Example:
        >>> parse_srepr("Symbol('x', real=True)").is_real
        True
        >>> parse_srepr("__import__('os')")
        Traceback (most recent call last):
        ...
        ValueError: __import__ is not an allowed sympy class
    """
    global _ALLOWED
    if not isinstance(text, str):
        raise TypeError(f"text must be a str (an srepr), got {type(text).__name__}")
    if len(text) > _MAX_SREPR:
        raise ValueError(f"the srepr has {len(text)} characters; at most {_MAX_SREPR} are read")
    if _ALLOWED is None:
        _ALLOWED = _whitelist()
    allowed, singletons = _ALLOWED
    tree = ast.parse(text, mode="eval")
    if sum(1 for _ in ast.walk(tree)) > _MAX_AST_NODES:
        raise ValueError("the srepr is too large")
    from sympy.core.function import UndefinedFunction

    def build(node):
        if isinstance(node, ast.Constant):
            if isinstance(node.value, (str, int, float, complex, bool)) or node.value is None:
                return node.value
            raise ValueError(f"constant {node.value!r} is not allowed")
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)) \
                and isinstance(node.operand, ast.Constant) \
                and isinstance(node.operand.value, (int, float)):
            value = node.operand.value
            return -value if isinstance(node.op, ast.USub) else value
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [build(e) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.Name):
            if node.id in singletons:
                return singletons[node.id]
            raise ValueError(f"{node.id} is not an allowed sympy name")
        if isinstance(node, ast.Call):
            if isinstance(node.func, ast.Name):
                if node.func.id not in allowed:
                    raise ValueError(f"{node.func.id} is not an allowed sympy class")
                func, name = allowed[node.func.id], node.func.id
            elif isinstance(node.func, ast.Call):
                func, name = build(node.func), "Function"
                if not isinstance(func, UndefinedFunction):
                    raise ValueError("only a Function('f') may be called with arguments")
                name = "applied function"
            else:
                raise ValueError(f"{type(node.func).__name__} calls are not allowed")
            args = [build(a) for a in node.args]
            kwargs = {}
            for kw in node.keywords:
                if kw.arg is None:
                    raise ValueError("**kwargs are not allowed")
                kwargs[kw.arg] = build(kw.value)
            if name not in _STRING_ARGS and any(isinstance(a, str) for a in args):
                raise ValueError(f"{name} may not take a string argument")
            if any(isinstance(v, str) for v in kwargs.values()):
                raise ValueError("string keyword arguments are not allowed")
            return func(*args, **kwargs)
        raise ValueError(f"{type(node).__name__} is not allowed in an srepr")

    import sympy as sp

    with sp.evaluate(False):  # the srepr is canonical already; nothing to compute (10**10**9)
        return build(tree.body)


class _Unreadable:
    """Stands for a value the grader could not rebuild; checks report it as invalid."""

    def __init__(self, what):
        self.what = what

    def __repr__(self):
        return f"<{self.what}>"


def decode(data):
    """A dumped answer (a dict from the kernel) -> the value to check; never executes code.

    Example:
        >>> decode({"kind": "float", "value": "2.5"})
        2.5
        >>> decode({"kind": "function"})()   # a stand-in: checks say "is a function"
    """
    from .compare import NOT_ATTEMPTED

    kind = data.get("kind") if isinstance(data, dict) else None
    try:
        if kind == "none" or kind == "missing":
            return None
        if kind == "not attempted":
            return NOT_ATTEMPTED
        if kind == "ellipsis":
            return Ellipsis
        if kind == "bool":
            return bool(data["value"])
        if kind == "str":
            return str(data["value"])
        if kind == "int":
            return int(str(data["value"])[:5000])
        if kind == "float":
            return float(data["value"])
        if kind == "complex":
            return complex(float(data["value"][0]), float(data["value"][1]))
        if kind == "sympy":
            return parse_srepr(data["srepr"])
        if kind in ("list", "tuple"):
            items = [decode(x) for x in data["items"]]
            return items if kind == "list" else tuple(items)
        if kind == "array":
            import numpy as np
            return np.array(decode(data["items"]), dtype=object)
        if kind == "dict":
            return {}
        if kind == "function":
            from .exercise import EvaluatedFunction
            if "values" in data:
                import numpy as np
                values = [np.array([complex(float(re_), float(im)) for re_, im in row])
                          for row in data["values"][:1000]]
                return EvaluatedFunction(values=values)
            if "error" in data:
                return EvaluatedFunction(error=str(data["error"])[:80],
                                         at=[float(v) for v in data.get("at", [])][:10])
            return lambda *args, **kwargs: None
    except Exception:
        return _Unreadable("an answer the grader could not read back")
    return _Unreadable(f"a {data.get('type', 'value')}" if isinstance(data, dict) else "value")


# -- the cells and what they answer -----------------------------------------------------------

def _first_line(text, limit=160):
    text = str(text).strip().splitlines()[0] if str(text).strip() else ""
    return text[:limit]


_HEADING = re.compile(r"^#{1,6}\s*(.*)$", re.MULTILINE)
_EXERCISE_NUMBER = re.compile(r"^Exercise\s+(\d+(?:\.\d+)*)", re.IGNORECASE)


def _cell_owners(cells, key):
    """{cell index: (exercise whose answer the cell should define, or None; label)}.

    A code cell should define an exercise's answer when it assigns its variable, or when it
    is a ``solution``/``placeholder`` cell before that exercise's check (a student may have
    replaced the assignment by anything). The label is what messages call the cell.
    """
    by_variable = {variable: name for name, variable in key.items()}
    owners, pending, number = {}, [], None
    for index, cell in enumerate(cells):
        source = _source(cell)
        if cell.get("cell_type") == "markdown":
            for title in _HEADING.findall(source):  # the heading in force names the exercise
                found = _EXERCISE_NUMBER.match(title.strip())
                number = found.group(1) if found else None
            continue
        if cell.get("cell_type") != "code":
            continue
        owner = next((by_variable[v] for v in _ASSIGNED.findall(source) if v in by_variable),
                     None)
        tags = cell.get("metadata", {}).get("tags", [])
        if owner is None and ("solution" in tags or "placeholder" in tags):
            pending.append(index)
        checked = [name for name, _ in _CHECK.findall(source) if name in key]
        if checked:
            for waiting in pending:
                owners[waiting] = (checked[0], owners[waiting][1])
            pending = []
        owners[index] = (owner, _label(source, number or owner or (checked or [None])[0]))
    return owners


def _label(source, exercise):
    """"the cell `answer_eom = ...` (exercise 3.1)": its first line, and its exercise."""
    line = next((text.strip() for text in source.splitlines() if text.strip()), "")
    if len(line) > 40:
        line = line[:39].rstrip() + "…"
    return f"the cell `{line}`" + (f" (exercise {exercise})" if exercise else "")



def _check_with(key, answer):
    """The feedback of a key on a decoded answer; never raises."""
    from .compare import Feedback
    from .exercise import _judge, _not_attempted

    if _not_attempted(answer):
        return Feedback(False, "Not attempted.", status="not attempted")
    return _judge(key, answer)


def _missing(name, variable, errors):
    """Status and message of an answer variable that is not defined: why, if a cell says."""
    failed = next((e for e in errors if e.get("exercise") == name), None)
    if failed is None:
        return {"status": "not attempted",
                "message": f"No answer: the variable {variable} is not defined in the notebook."}
    if failed["error"] == "timeout":
        return {"status": "timed out",
                "message": f"No answer: {failed['where']} {failed['message']}, so {variable} "
                           "is not defined."}
    if failed["error"] == "kernel died":
        return {"status": "error: kernel died",
                "message": f"No answer: {failed['message']} while running {failed['where']}, "
                           f"so {variable} is not defined."}
    return {"status": f"error: {failed['error']}",
            "message": f"No answer: {failed['where']} raised {failed['error']} "
                       f"({failed['message']}), so {variable} is not defined."}



def _course_exercises(lecture, exercises_dir):
    """{name: exercise} of a lecture, from the course's exercise file (the full key);
    ValueError with the file's name when it is missing or broken."""
    from .exercise import ExerciseError, load_exercises

    path = Path(exercises_dir) / f"lecture{lecture}.py"
    if not path.is_file():
        raise ValueError(f"no exercise file {path} (the answer key of lecture {lecture}; "
                         "pass --exercises)")
    before = sys.dont_write_bytecode  # no bytecode of the key anywhere a kernel might read
    sys.dont_write_bytecode = True
    try:
        return load_exercises(path, lecture)
    except ExerciseError as exc:
        raise ValueError(str(exc)) from None
    finally:
        sys.dont_write_bytecode = before



def _changes_checker(nb):
    """Whether a code cell assigns to the checker: ``ex.x.check = ...``,
    ``rd.checking.compare = ...``, or ``setattr`` on them.

    Read from the source (no kernel needed). It misses a disguised change, which is fine:
    the note only tells the instructor; a change never affects the grade either way.
    """
    def checker(node):
        dotted = ast.unparse(node)
        return (isinstance(node, ast.Attribute) and node.attr == "check") or \
            "checking" in dotted.split(".")

    for cell in _code_cells(nb):  # IPython magics and shell lines are not Python
        lines = ["" if line.lstrip().startswith(("%", "!")) else line
                 for line in _source(cell).splitlines()]
        try:
            tree = ast.parse("\n".join(lines))
        except (SyntaxError, ValueError):
            continue
        for node in ast.walk(tree):
            targets = (node.targets if isinstance(node, ast.Assign) else
                       [node.target] if isinstance(node, (ast.AugAssign, ast.AnnAssign)) else [])
            if any(isinstance(t, ast.Attribute) and checker(t) for t in targets):
                return True
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
                    and node.func.id == "setattr" and len(node.args) >= 2 \
                    and (checker(node.args[0]) or ast.unparse(node.args[1]) == "'check'"):
                return True
    return False



# -- which lecture a notebook is -------------------------------------------------------------

def _lecture_for(nb, path, lecture, key, exists=lambda lecture: True):
    """(lecture, notes, refusal): the lecture a submission is graded as, as its file says.

    Its exercises (the names its check cells give and the answer variables it assigns,
    matched against the instructor's key) decide; else its ``exercises("NN")`` call; else
    its file name (``03_pendulum.ipynb``). `lecture` (``--lecture``) stands in for a notebook
    that names none, and for one that names a lecture the course has no exercise file of
    (`exists` tells). Every disagreement becomes a note for the row.
    """
    sources = [_source(c) for c in _code_cells(nb)]
    checked = {name for s in sources for name, _ in _CHECK.findall(s)}
    assigned = {name for s in sources for name in _ASSIGNED.findall(s)}
    scores = {lec: 2 * len(checked & set(mapping)) + len(assigned & set(mapping.values()))
              for lec, mapping in key.items()}
    best = max(scores.values(), default=0)
    by_content = [lec for lec, score in scores.items() if score == best and best > 0]
    by_call = _lecture_of(nb)
    name = Path(path).name
    by_name = name[:2] if name[:2].isdigit() else None
    notes, own, why = [], None, ""
    if len(by_content) == 1:
        own, why = by_content[0], "its exercises"
    elif len(by_call) == 1:
        own, why = by_call[0], f'its exercises("{by_call[0]}") call'
    elif by_name and (not by_call or by_name in by_call):
        own, why = by_name, "its file name"
    if own is None:
        if lecture:
            if by_call:
                notes.append(f"the notebook asks for the exercises of several lectures "
                             f"({', '.join(by_call)}); graded as lecture {lecture} (--lecture)")
            else:
                notes.append(f"the notebook names no lecture; graded as lecture {lecture} "
                             "(--lecture)")
            return lecture, notes, None
        if by_call:
            return None, notes, (f"asks for several lectures {by_call} (pass --lecture)")
        return None, notes, "could not tell which lecture this is (pass --lecture)"
    if by_call and own not in by_call:
        calls = ", ".join(f'exercises("{n}")' for n in by_call)
        notes.append(f"its {calls} call names another lecture than {why}: graded as lecture "
                     f"{own}")
    if lecture and own != lecture:
        if not exists(own):
            notes.append(f"this notebook is lecture {own}'s ({why}), which has no exercise "
                         f"file: graded as lecture {lecture} (--lecture)")
            return lecture, notes, None
        notes.append(f"this notebook is lecture {own}'s ({why}), not lecture {lecture}'s "
                     f"(--lecture): graded as lecture {own}")
    return own, notes, None


# -- rows and files --------------------------------------------------------------------------

STOPPED = ("not graded: the grader's library files were changed during the batch (by a "
           "submission that ran before or at the same time)")
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r", "\n", "\uff1d", "\uff0b", "\uff0d", "\uff20")


def _entry(path, label, lecture, reason, max_score=0):
    """The report entry of a submission, before (or without) running it."""
    return {"submission": str(path), "file": label, "lecture": lecture or "",
            "status": "not graded", "reason": reason, "score": 0.0, "max_score": max_score,
            "exercises": {}, "errors": [], "seed": "", "sha256": "", "sandbox": ""}


def _safe(value):
    """A CSV cell that a spreadsheet will not read as a formula (OWASP's advice: a leading
    quote before = + - @ tab and carriage return)."""
    if isinstance(value, str) and value.startswith(_FORMULA_START):
        return "'" + value
    return value


def _rows(entries):
    columns = ["file", "lecture", "status", "score", "max_score", "reason", "seed", "sandbox",
               "path"]
    exercise_columns = []
    for e in entries:
        for name in e["exercises"]:
            col = f"{e['lecture']}.{name}"
            if col not in exercise_columns:
                exercise_columns.append(col)
    rows = []
    for e in entries:
        row = {c: e.get(c, "") for c in columns}
        row["path"] = e["submission"]
        for name, fb in e["exercises"].items():
            row[f"{e['lecture']}.{name}"] = fb["score"]
            row[f"{e['lecture']}.{name} status"] = fb["status"]
        rows.append({k: _safe(v) for k, v in row.items()})
    # each exercise's status beside its score: a 0 may be incorrect, not attempted or an error
    paired = [c for col in exercise_columns for c in (col, f"{col} status")]
    return [_safe(c) for c in columns + paired], rows


def _write(out, report, entries, grader):
    """Write the CSV and the JSON report afresh (atomic replace); return their bytes."""
    columns, rows = _rows(entries)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, restval="")
    writer.writeheader()
    writer.writerows(rows)
    document = {"grader": grader, "submissions": entries}
    written = {}
    for path, text in ((out, buffer.getvalue()),
                       (report, json.dumps(document, indent=1, ensure_ascii=False))):
        tmp = Path(f"{path}.tmp-{os.getpid()}-{threading.get_ident()}")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
        written[str(path)] = text.encode("utf-8")
    return written


def _package_files(exercises_dir=None):
    package = Path(__file__).resolve().parents[1]
    files = [(package, p) for p in sorted(package.rglob("*.py"))]
    files += [(package, p) for p in sorted(package.rglob("__pycache__/*.pyc"))]
    if exercises_dir is not None and Path(exercises_dir).is_dir():
        files += [(Path(exercises_dir), p) for p in sorted(Path(exercises_dir).glob("*.py"))]
    return files


def _library_digest(exercises_dir=None):
    """A hash of the robodyn package's files (the grader's code and its bytecode caches) and
    of the course's exercise files (the answer key)."""
    digest = hashlib.sha256()
    for root, path in _package_files(exercises_dir):
        digest.update(str(path.relative_to(root)).encode())
        try:
            digest.update(path.read_bytes())
        except OSError:
            digest.update(b"<unreadable>")
    return digest.hexdigest()


def _bytecode_matches(cache, source):
    """Whether the bytecode cache `cache` may be used for `source`: True when Python would
    not use it (stale, another magic number) or when it holds the code `source` compiles to;
    False for a cache that Python would use but that holds other code (a planted one)."""
    import importlib.util
    import marshal

    try:
        data = Path(cache).read_bytes()
        info = Path(source).stat()
    except OSError:
        return True  # no source: Python does not use the cache
    if len(data) < 16 or data[:4] != importlib.util.MAGIC_NUMBER:
        return True
    flags = int.from_bytes(data[4:8], "little")
    if flags == 0 and (int.from_bytes(data[8:12], "little") != int(info.st_mtime) & 0xFFFFFFFF
                       or int.from_bytes(data[12:16], "little") != info.st_size & 0xFFFFFFFF):
        return True  # stale: Python compiles the source instead
    name = Path(cache).name
    optimize = 2 if ".opt-2." in name else 1 if ".opt-1." in name else 0
    try:
        return marshal.loads(data[16:]) == compile(Path(source).read_bytes(), str(source),
                                                   "exec", dont_inherit=True,
                                                   optimize=optimize)
    except Exception:  # noqa: BLE001 - unreadable is not the source's code either
        return False


def _planted_bytecode(folders):
    """The bytecode caches in `folders` (``__pycache__`` beside their sources) that Python
    would use but that do not hold the code of their source: [(cache, source)]."""
    tag = sys.implementation.cache_tag
    found = []
    for folder in folders:
        for cache in sorted(Path(folder).rglob(f"__pycache__/*.{tag}*.pyc")):
            source = cache.parent.parent / f"{cache.name.split('.')[0]}.py"
            if not _bytecode_matches(cache, source):
                found.append((cache, source))
    return found


def _submissions(paths):
    """[(path, name for its row, why it is skipped or None)]: the files given, and every file
    in the folders given, each file once.

    Folders are read with their subfolders (an LMS download has one per student). Every file
    gets a row: a hidden file (or one in a hidden folder, ``.ipynb_checkpoints``) is skipped
    with a row that says so, and so is a file that is not a notebook. A file given twice (by
    two paths, or a path and its folder) is graded once. A folder with no visible file is
    refused: it is almost always a mistyped or wrong folder, and an empty grades file would
    look like success.
    """
    found, seen = [], set()

    def add(path, label, skip=None):
        try:
            info = path.stat()
            identity = (info.st_dev, info.st_ino)
        except OSError:
            identity = os.path.realpath(path)
        if identity in seen:
            return
        seen.add(identity)
        found.append((path, label, skip))

    for p in map(Path, paths):
        if not p.is_dir():
            add(p, p.name, "a hidden file, skipped" if p.name.startswith(".") else None)
            continue
        files = sorted(q for q in p.rglob("*") if q.is_file())
        hidden = [q for q in files if any(part.startswith(".")
                                          for part in q.relative_to(p).parts)]
        if len(hidden) == len(files):
            raise ValueError(f"the folder {p} has no files to grade")
        for q in files:
            add(q, q.relative_to(p).as_posix(), "a hidden file, skipped" if q in hidden
                else None)
    return found


def _file_hash(path):
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ""


# -- the batch: the sandbox, the worker server, one thread per running submission -------------

def _cache_dir():
    base = os.environ.get("ROBODYN_GRADER_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "robodyn-grader")
    return Path(base) / f"{sys.implementation.cache_tag}"


def _readable_by_all(folder):
    """Whether every user may enter `folder` and its parents (and read `folder`), and only
    its owner, this grader, may change it (or the parents it has yet to create)."""
    path = Path(folder).resolve()
    for part in [path, *path.parents]:
        if not part.exists():
            continue
        info = part.stat()
        need = stat.S_IXOTH | (stat.S_IROTH if part == path else 0)
        if info.st_mode & need != need or (part == path and (
                info.st_uid != os.geteuid() or info.st_mode & (stat.S_IWGRP | stat.S_IWOTH))):
            return False
    return True


def _pth_paths(site):
    """The folders that a site-packages folder's .pth files add (editable installs)."""
    found = []
    for pth in Path(site).glob("*.pth"):
        try:
            lines = pth.read_text(encoding="utf-8", errors="replace").splitlines()
        except OSError:
            continue
        for line in lines:
            line = line.strip()
            if line and not line.startswith(("#", "import")) and os.path.isdir(line):
                found.append(os.path.realpath(line))
    return found


def _visible_paths(hidden):
    """(read-only paths, masked paths) of a kernel's new root: the system folders, the Python
    installation and the library, and, where one of those holds something to hide, that."""
    import sysconfig

    src = str(Path(__file__).resolve().parents[2])
    paths = ["/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32", "/etc"]
    for p in (sys.prefix, sys.base_prefix, sys.exec_prefix, sys.base_exec_prefix,
              os.path.dirname(os.path.realpath(sys.executable)), src):
        paths.append(os.path.realpath(p))
    for name in ("stdlib", "platstdlib", "purelib", "platlib"):
        site = sysconfig.get_paths().get(name)
        if site:
            paths.append(os.path.realpath(site))
            paths += _pth_paths(site)
    kept = []
    for p in paths:
        if not os.path.exists(p) and not os.path.islink(p):
            continue
        if any(h == p or h.startswith(p.rstrip("/") + "/") and p != "/" and
               not p.startswith(("/usr", "/etc")) for h in hidden):
            continue  # it would show the course or the grades: left out
        if p not in kept:
            kept.append(p)
    masked = [h for h in hidden if any(h.startswith(p.rstrip("/") + "/") for p in kept)]
    return kept, masked


def _sandbox_uid(slot):
    """A uid of its own for the kernels of job slot `slot` (root only): one below nobody's,
    counting down, skipping the users the system has."""
    import pwd

    taken = {u.pw_uid for u in pwd.getpwall()}
    uid, k = 65533, -1
    while True:
        if uid not in taken:
            k += 1
            if k == slot:
                return uid
        uid -= 1


class _Batch:
    """What the submissions of one batch share: the limits, the sandbox, the worker server."""

    def __init__(self, *, sandbox, limits, cell_timeout, notebook_timeout, python, key,
                 exercises_dir, hashes, seed, hidden, progress):
        self.sandbox, self.limits, self.key = sandbox, limits, key
        self.cell_timeout, self.notebook_timeout = cell_timeout, notebook_timeout
        self.python, self.exercises_dir, self.hashes, self.seed = python, exercises_dir, \
            hashes, seed
        self.progress = progress
        self.tmp = Path(tempfile.mkdtemp(prefix="robodyn-grade-"))
        self.stopping = threading.Event()
        self.lock = threading.Lock()
        self.server = None
        self.running = {}  # worker pid -> submission
        self.registries = {}
        self.counter = 0
        self.ro, self.masked = _visible_paths(hidden + [str(self.tmp)])
        # the bytecode cache the kernels read and cannot write: the grader's own where a
        # kernel's user can read it but not change it, else a fresh one for the batch
        cache = _cache_dir()
        if sandbox.mode == "none" or (sandbox.mode == "user" and not _readable_by_all(cache)):
            cache = self.tmp / "cache"
        self.pycache, self.mpl = cache / "pycache", cache / "matplotlib"
        for folder in (self.pycache, self.mpl):
            folder.mkdir(parents=True, exist_ok=True)
            os.chmod(folder, 0o755)
        if sandbox.contained:
            self.ro.append(str(self.pycache))
        if sandbox.mode == "user":  # its user reaches its own folders in it, and no others
            os.chmod(self.tmp, 0o711)
        self.setpriv = shutil.which("setpriv")

    # the worker server

    def _server_env(self):
        src = str(Path(__file__).resolve().parents[2])
        env = {k: v for k, v in os.environ.items()
               if k not in ("PYTHONDONTWRITEBYTECODE", "PYTHONSTARTUP", "PYTHONINSPECT")}
        env.update(PYTHONPATH=os.pathsep.join([src] + [
            str(Path(p).resolve()) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep)
            if p]), PYTHONPYCACHEPREFIX=str(self.pycache), MPLCONFIGDIR=str(self.mpl),
            MPLBACKEND="Agg", ROBODYN_STATIC_EXPLORERS="1", OPENBLAS_NUM_THREADS="1",
            OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", PYDEVD_DISABLE_FILE_VALIDATION="1",
            JUPYTER_PLATFORM_DIRS="1")
        return env

    def server_for_use(self):
        from .worker import Server

        with self.lock:
            if self.server is not None and self.server.alive():
                return self.server
            if self.server is not None:
                self.server.close()
            log = open(os.open(self.tmp / "server.log", os.O_WRONLY | os.O_CREAT |
                               os.O_APPEND, 0o600), "ab")
            server = Server(self.python, self._server_env(), log, cwd=str(self.tmp))
            log.close()
            self.server = server
            deadline = time.monotonic() + 300
            while not server.wait_ready(0.25) and time.monotonic() < deadline and \
                    server.alive():
                if self.stopping.is_set():
                    raise _Cancelled()
            if not server.wait_ready(0):
                self.server = None
                server.close()
                tail = (self.tmp / "server.log").read_bytes()[-400:].decode(errors="replace")
                line = next((x for x in reversed(tail.splitlines()) if x.strip()), "")
                raise RuntimeError(f"the grader's worker server did not start ({line})")
            return server

    def kernel_env(self):
        src = str(Path(__file__).resolve().parents[2])
        venv_bin = os.path.dirname(self.python)
        env = {"PATH": f"{venv_bin}:/usr/local/bin:/usr/bin:/bin", "LANG": "C.UTF-8",
               "LC_ALL": "C.UTF-8", "USER": "student", "LOGNAME": "student",
               "PYTHONPATH": src, "PYTHONDONTWRITEBYTECODE": "1", "PYTHONNOUSERSITE": "1",
               "PYTHONPYCACHEPREFIX": str(self.pycache), "ROBODYN_STATIC_EXPLORERS": "1",
               "MPLBACKEND": "Agg", "MPLCONFIGDIR": "/home/student/.config/matplotlib",
               "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
               "NUMEXPR_NUM_THREADS": "1", "PYDEVD_DISABLE_FILE_VALIDATION": "1",
               "JUPYTER_PLATFORM_DIRS": "1", "TMPDIR": "/tmp"}
        return env

    def registry(self, lecture):
        """{name: exercise} of a lecture (loaded once per batch); ValueError if none."""
        with self.lock:
            if lecture not in self.registries:
                try:
                    self.registries[lecture] = _course_exercises(lecture, self.exercises_dir)
                except ValueError as exc:
                    self.registries[lecture] = exc
            found = self.registries[lecture]
        if isinstance(found, ValueError):
            raise found
        return found

    def stop(self):
        """Ctrl-C: start nothing more, and kill the workers running (with their kernels)."""
        self.stopping.set()
        with self.lock:
            pids = list(self.running)
        for pid in pids:
            _kill_worker(pid)

    def close(self):
        if self.server is not None:
            self.server.close()
        shutil.rmtree(self.tmp, ignore_errors=True)


def _kill_worker(pid):
    """SIGKILL a worker's process group (the worker and, in a sandbox, its `unshare`)."""
    for target in (lambda: os.killpg(pid, signal.SIGKILL), lambda: os.kill(pid, signal.SIGKILL)):
        try:
            target()
        except OSError:
            pass


class _Cancelled(Exception):
    pass


def _run_worker(batch, spec, slot):
    """Run one worker; (its messages, its exit status, why it failed or "")."""
    from .worker import Server  # noqa: F401 - imported with the server

    server = batch.server_for_use()
    read_end, write_end = os.pipe()
    try:
        ident, pid = server.start(spec, write_end, worker_memory=_WORKER_MEMORY)
    finally:
        os.close(write_end)
    with batch.lock:
        batch.running[pid] = spec["notebook"]
    limit = (_STARTUP + batch.notebook_timeout + 2 * (batch.cell_timeout + _INTERRUPT_GRACE)
             + _CHECK_BUDGET)
    deadline = time.monotonic() + limit
    data, failure = bytearray(), ""
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                failure = (f"the grader's worker did not finish within {limit:g} s and was "
                           "killed")
                _kill_worker(pid)
                break
            if batch.stopping.is_set():
                _kill_worker(pid)
                raise _Cancelled()
            ready, _, _ = select.select([read_end], [], [], min(left, 0.25))
            if not ready:
                continue
            chunk = os.read(read_end, 1 << 16)
            if not chunk:
                break
            data += chunk
            if len(data) > _MAX_RESULT:
                failure = "the grader's worker sent more than a result and was killed"
                _kill_worker(pid)
                break
        status = server.exit_status(ident, 30)
        if status is None:
            _kill_worker(pid)
            status = server.exit_status(ident, 10)
    finally:
        os.close(read_end)
        with batch.lock:
            batch.running.pop(pid, None)
    if batch.stopping.is_set() and not failure and status not in (0,):
        raise _Cancelled()
    return bytes(data), status, failure


_EXERCISE_STATUSES = {"correct", "incorrect", "invalid", "not attempted", "timed out",
                      "not graded"}


def _accept(data, status, failure, names):
    """The worker's result, if it is one well-formed result from a worker that exited
    normally; else ValueError with the true reason."""
    if failure:
        raise ValueError(failure)
    if status is None:
        raise ValueError("the grader's worker did not end")
    if status != 0:
        if status < 0:
            name = signal.Signals(-status).name if -status in signal.Signals._value2member_map_ \
                else f"signal {-status}"
            why = " (out of memory?)" if name == "SIGKILL" else ""
            raise ValueError(f"the grader's worker was killed by {name}{why}")
        raise ValueError(f"the grader's worker failed (exit status {status})")
    lines = [x for x in bytes(data).split(b"\n") if x.strip()]
    if len(lines) != 1:
        raise ValueError("the grader's worker sent no result" if not lines else
                         f"the grader's worker sent {len(lines)} messages instead of one result")
    try:
        message = json.loads(lines[0])
    except ValueError:
        raise ValueError("the grader's worker sent a result that is not JSON") from None
    result = message.get("result") if isinstance(message, dict) and len(message) == 1 else None
    if not isinstance(result, dict):
        raise ValueError("the grader's worker sent something else than a result")

    def text(x):
        if not isinstance(x, str):
            raise ValueError("the grader's worker sent a malformed result")
        return x[:4000]

    reason = text(result.get("reason", ""))
    notes = [text(n) for n in result.get("notes", [])][:20]
    errors = []
    for e in result.get("errors", [])[:1000]:
        if not isinstance(e, dict) or not isinstance(e.get("cell"), int):
            raise ValueError("the grader's worker sent a malformed result")
        errors.append({"cell": e["cell"], "exercise": e.get("exercise") if isinstance(
            e.get("exercise"), str) else None, "where": text(e.get("where", "")),
            "error": text(e.get("error", "")), "message": text(e.get("message", ""))})
    feedback = {}
    given = result.get("feedback", {})
    if not isinstance(given, dict) or any(n not in names for n in given):
        raise ValueError("the grader's worker sent feedback on exercises it was not asked")
    for name, fb in given.items():
        if not isinstance(fb, dict):
            raise ValueError("the grader's worker sent a malformed result")
        status_text = text(fb.get("status", ""))
        score = fb.get("score")
        if status_text not in _EXERCISE_STATUSES and not status_text.startswith("error: ") \
                or isinstance(score, bool) or not isinstance(score, (int, float)) \
                or score != score:
            raise ValueError("the grader's worker sent a malformed result")
        feedback[name] = {"status": status_text, "score": min(max(float(score), 0.0), 1.0),
                          "passed": bool(fb.get("passed")) and float(score) >= 1.0,
                          "message": text(fb.get("message", "")),
                          "variable": text(fb.get("variable", ""))}
    timing = result.get("timing") if isinstance(result.get("timing"), dict) else {}
    timing = {k: round(float(v), 3) for k, v in timing.items()
              if isinstance(k, str) and isinstance(v, (int, float)) and not isinstance(v, bool)}
    return {"reason": reason, "notes": notes, "errors": errors, "feedback": feedback,
            "timing": timing}


def _grade_one(path, label, lecture, batch, slot):
    """Grade one submission; returns the report entry (a dict). Raises only _Cancelled."""
    import nbformat

    entry = _entry(path, label, lecture, "", _max_score(lecture, batch))
    entry["sandbox"] = batch.sandbox.mode
    if not Path(path).is_file():
        entry["reason"] = "no such file"
        return entry
    entry["sha256"] = _file_hash(path)
    if Path(path).suffix.lower() != ".ipynb":
        entry["reason"] = "not a notebook, skipped"
        return entry
    try:
        nb = nbformat.read(path, as_version=4)
        if not isinstance(nb, dict) or "cells" not in nb:
            raise ValueError("no cells")
    except Exception as exc:
        entry["reason"] = f"not a valid notebook ({type(exc).__name__}: {_first_line(exc, 80)})"
        return entry
    notes = []
    if _changes_checker(nb):
        notes.append("the submission changed the checker (no effect on the grade)")
    own, lecture_notes, refusal = _lecture_for(
        nb, path, lecture, batch.key,
        lambda lec: Path(batch.exercises_dir, f"lecture{lec}.py").is_file())
    notes += lecture_notes
    if refusal:
        entry["reason"] = "; ".join([refusal] + notes)
        return entry
    entry["lecture"] = own
    try:
        registry = batch.registry(own)
    except ValueError as exc:
        entry["reason"] = "; ".join([str(exc)] + notes)
        entry["max_score"] = 0
        return entry
    # fresh points for every submission, seeded and reported: an answer fitted to the
    # student edition's fingerprint points does not pass here
    seed = secrets.randbits(31) if batch.seed is None else int(batch.seed)
    entry["seed"] = seed
    exercise_key = dict(batch.key.get(own, {}))
    for name, variable in _checks_of(nb).items():  # only for exercises the key lacks
        exercise_key.setdefault(name, variable)
    exercise_key = {n: v for n, v in exercise_key.items() if n in registry}
    entry["max_score"] = len(registry)
    for name in registry:
        if name not in exercise_key:
            entry["exercises"][name] = {"status": "not graded", "score": 0.0, "passed": False,
                                        "message": "the grader has no answer variable for it"}
    exercise_file = str(Path(batch.exercises_dir, f"lecture{own}.py").resolve())
    with batch.lock:
        batch.counter += 1
        box = batch.tmp / f"s{batch.counter}"
    limits = dict(batch.limits)
    spec = {"notebook": str(Path(path).resolve()), "lecture": own, "key": exercise_key,
            "variables": sorted(set(exercise_key.values())), "exercise_file": exercise_file,
            "exercise_hash": batch.hashes.get(exercise_file, ""), "seed": seed,
            "cell_timeout": float(batch.cell_timeout),
            "notebook_timeout": float(batch.notebook_timeout),
            "interrupt_grace": _INTERRUPT_GRACE, "startup_timeout": _STARTUP,
            "sandbox": batch.sandbox.mode, "unshare": batch.sandbox.unshare,
            "setpriv": batch.setpriv, "python": batch.python, "ro": batch.ro,
            "mask": batch.masked, "limits": limits, "kernel_env": batch.kernel_env(),
            "mpl_cache": str(batch.mpl), "box": str(box),
            "uid": _sandbox_uid(slot) if batch.sandbox.separate_user else 0}
    try:
        data, status, failure = _run_worker(batch, spec, slot)
        result = _accept(data, status, failure, set(registry))
    except _Cancelled:
        raise
    except (ValueError, OSError, RuntimeError) as exc:
        result = {"reason": str(exc), "notes": [], "errors": [], "feedback": {}, "timing": {}}
    finally:
        shutil.rmtree(box, ignore_errors=True)
    entry["reason"] = result["reason"]
    entry["errors"] = result["errors"]
    entry["timing"] = result["timing"]
    notes = result["notes"] + notes
    for name in registry:
        fb = result["feedback"].get(name)
        if fb is None and name not in entry["exercises"]:
            fb = {"status": "not graded", "score": 0.0, "passed": False,
                  "message": entry["reason"] or "not graded"}
        if fb is not None:
            entry["exercises"][name] = fb
    entry["score"] = round(sum(fb["score"] for fb in entry["exercises"].values()), 4)
    graded = [fb for fb in entry["exercises"].values() if fb["status"] != "not graded"]
    entry["status"] = ("graded" if len(graded) == len(registry) else
                       "partly graded" if graded else "not graded")
    if entry["errors"] and not entry["reason"]:
        first = entry["errors"][0]
        more = len(entry["errors"]) - 1
        what = (f"ran longer than the {batch.cell_timeout:g} s limit"
                if first["error"] == "timeout" else f"raised {first['error']}")
        entry["reason"] = (f"{first.get('where') or 'cell ' + str(first['cell'])} {what}"
                           + (f" (and {more} more errors)" if more else ""))
    entry["reason"] = "; ".join([entry["reason"]] * bool(entry["reason"]) + notes)
    return entry


def _max_score(lecture, batch):
    try:
        return len(batch.registry(lecture)) if lecture else 0
    except (ValueError, TypeError):
        return 0


def _number(name, value, integer=False, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0 or \
            (integer and not isinstance(value, int)):
        kind = "a positive whole number" if integer else "a positive number"
        raise ValueError(f"{name} must be {kind}, got {value!r}")
    return value


def _previous(report, out):
    """The entries of an earlier run's report, {file label: entry}; {} if there is none."""
    try:
        document = json.loads(Path(report).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    except (OSError, ValueError) as exc:
        raise ValueError(f"--resume: the report {report} cannot be read "
                         f"({type(exc).__name__}); the rows of {out} cannot be kept") from None
    entries = document.get("submissions") if isinstance(document, dict) else None
    if not isinstance(entries, list):
        raise ValueError(f"--resume: {report} is not a grader's report")
    return {e["file"]: e for e in entries if isinstance(e, dict) and "file" in e}


def grade(submissions, out, report=None, lecture=None, lectures_dir=None,
          cell_timeout=DEFAULT_CELL_TIMEOUT, notebook_timeout=DEFAULT_NOTEBOOK_TIMEOUT,
          progress=True, python=None, jobs=None, exercises_dir=None, seed=None, resume=False,
          overwrite=False, memory=DEFAULT_MEMORY, cpu=None, processes=DEFAULT_PROCESSES,
          file_size=DEFAULT_FILE_SIZE, output=DEFAULT_OUTPUT, disk=DEFAULT_DISK,
          sandbox="auto", answer_variables=None):
    """Grade notebooks (files or folders of them); write `out` (CSV) and `report` (JSON).

    `jobs` submissions run at the same time (default: the number of cores), each in its own
    worker and sandboxed kernel (`sandbox`: "auto", the strongest this machine allows, or
    "root", "userns", "user", "none"). The limits of a kernel: `memory` (bytes of address space),
    `cpu` (seconds; default the notebook's time limit plus a minute), `processes`,
    `file_size` and `disk` (bytes), and `output` (bytes of output read). The answers are
    checked against the course's exercise files (`exercises_dir`, default
    ``<lectures_dir>/exercises``) at fresh random points, seeded per submission (`seed`
    fixes them) and reported in the row. The files are written afresh after every
    submission; an existing `out` is kept unless `resume` (keep its rows whose files are
    unchanged, grade the rest) or `overwrite`. Returns the report entries, one dict per
    submission, in their order. On KeyboardInterrupt the running submissions are killed, the
    files written with every finished row, and the interrupt raised again.
    `answer_variables` ({lecture: {exercise: variable}}) stands in for the instructor's
    notebooks (`answer_key`), as in an exported autograder.

    Example:
        >>> grade(["submissions/"], "grades.csv", lecture="03")   # doctest: +SKIP
    """
    from . import sandbox as sandboxing

    if isinstance(submissions, (str, os.PathLike)):
        submissions = [submissions]
    if not isinstance(submissions, (list, tuple)):
        raise TypeError(f"submissions must be a list of paths, got {type(submissions).__name__}")
    for name, value in (("cell_timeout", cell_timeout), ("notebook_timeout", notebook_timeout)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
            raise ValueError(f"{name} must be a positive number of seconds, got {value!r}")
    if jobs is None:
        jobs = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else \
            (os.cpu_count() or 1)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be a positive whole number, got {jobs!r}")
    limits = {"memory": _number("memory", memory, True),
              "cpu": _number("cpu", cpu, allow_none=True) or notebook_timeout + 60,
              "nproc": _number("processes", processes, True),
              "fsize": _number("file_size", file_size, True),
              "disk": _number("disk", disk, True), "output": _number("output", output, True)}
    if sandbox not in ("auto",) + sandboxing.MODES:
        raise ValueError(f"sandbox must be 'auto', 'root', 'userns', 'user' or 'none', got "
                         f"{sandbox!r}")
    if resume and overwrite:
        raise ValueError("resume and overwrite exclude each other: keep the earlier rows, or "
                         "replace them")
    if lectures_dir is None:
        lectures_dir = _default_lectures_dir()
    if exercises_dir is None:
        exercises_dir = Path(lectures_dir) / "exercises" if lectures_dir else Path("exercises")
    exercises_dir = Path(exercises_dir)
    if not exercises_dir.is_dir():
        raise ValueError(f"the folder of exercise files {exercises_dir} does not exist (the "
                         "course's answer key: pass --exercises or --lectures)")
    if lecture is not None:
        if not str(lecture).strip().isdigit():
            raise ValueError(f"--lecture must be a number like 3 or 03, got {lecture!r}")
        lecture = str(int(str(lecture).strip())).zfill(2)
        _course_exercises(lecture, exercises_dir)  # refused here, not once per submission
    out = Path(out)
    report = Path(report) if report else out.with_suffix(".json")
    files = _submissions(submissions)
    if not resume and not overwrite:
        for target in (out, report):
            if target.exists():
                raise ValueError(f"{target} exists already (an earlier run's grades): pass "
                                 "--resume to keep its rows and grade the rest, or "
                                 "--overwrite to grade everything afresh")
    previous = _previous(report, out) if resume else {}
    for target in (out, report):
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"cannot create the folder {target.parent} for {target.name} "
                             f"({exc.strerror or type(exc).__name__})") from None
    planted = _planted_bytecode([Path(__file__).resolve().parents[1], exercises_dir])
    if planted:
        cache, source = planted[0]
        raise ValueError(f"the bytecode cache {cache} does not hold the code of {source.name} "
                         "(planted?): delete the __pycache__ folders of the library and the "
                         "exercises, and grade again")
    chosen = sandboxing.detect() if sandbox == "auto" else sandboxing.Sandbox(
        sandbox, sandboxing.detect().unshare or shutil.which("unshare"))
    if chosen.separate_user and os.geteuid() != 0:
        raise ValueError(f"sandbox={chosen.mode!r} needs the grader to run as root")
    if chosen.contained and not chosen.unshare:
        raise ValueError(f"sandbox={chosen.mode!r} needs util-linux `unshare`")
    if not chosen.contained and not chosen.warning:
        chosen.warning = sandboxing.warning_for(chosen.mode, f"--sandbox {chosen.mode}")
    key = answer_key(lectures_dir) if answer_variables is None else {
        str(lec): dict(names) for lec, names in dict(answer_variables).items()}
    if progress:
        if chosen.warning:
            print(f"warning: {chosen.warning}", file=sys.stderr, flush=True)
        else:
            print(f"sandbox: {chosen.mode} ({chosen.describe()}); {jobs} at a time",
                  file=sys.stderr, flush=True)
        if not key:
            print("warning: no instructor lecture notebooks found (pass --lectures): the "
                  "answer variables are read from each submission's own check cells",
                  file=sys.stderr)
    hashes = {str(p.resolve()): _file_hash(p) for p in exercises_dir.glob("lecture*.py")}
    hidden = [str(Path(p).resolve()) for p in
              {exercises_dir, lectures_dir or exercises_dir, out.parent, report.parent,
               Path.cwd(), *(Path(p).resolve().parent for p, _, _ in files),
               *(Path(p).resolve() for p in submissions)}]
    grader = {"sandbox": chosen.mode, "contained": chosen.describe(),
              "warning": chosen.warning, "jobs": jobs, "limits": limits,
              "cell_timeout": cell_timeout, "notebook_timeout": notebook_timeout}
    library = _library_digest(exercises_dir) if chosen.mode == "none" else None
    order = {label: k for k, (_, label, _) in enumerate(files)}
    paths = {label: p for p, label, _ in files}
    entries, state = {}, {"stopped": None, "written": None, "done": 0}
    for label, e in previous.items():  # kept: an earlier run graded this very content,
        if label not in paths or (e.get("sha256") and e["sha256"] == _file_hash(paths[label])):
            entries[label] = e  # or a file this run was not given
    todo = [(p, label, skip) for p, label, skip in files if label not in entries]
    slots = queue.Queue()
    for k in range(jobs):
        slots.put(k)

    def ordered():
        return sorted(entries.values(), key=lambda e: order.get(e["file"], len(order)))

    def save():
        state["written"] = _write(out, report, ordered(), grader)

    def run(path, label, skip):
        if batch.stopping.is_set():
            raise _Cancelled()
        if skip:
            entry = _entry(path, label, lecture, skip, _max_score(lecture, batch))
            entry["sha256"] = _file_hash(path)
            return entry
        if library is not None and not state["stopped"] and \
                _library_digest(exercises_dir) != library:
            state["stopped"] = STOPPED
        if state["stopped"]:  # the grader's own files changed: grade nothing more
            return _entry(path, label, lecture, state["stopped"], _max_score(lecture, batch))
        slot = slots.get()
        try:
            entry = _grade_one(path, label, lecture, batch, slot)
        except _Cancelled:
            raise
        except Exception as exc:  # a defect of the grader: this row says so, the batch goes on
            entry = _entry(path, label, lecture, f"the grader failed on this notebook "
                                                 f"({type(exc).__name__}: {_first_line(exc)})",
                           _max_score(lecture, batch))
        finally:
            slots.put(slot)
        if library is not None and _library_digest(exercises_dir) != library:
            state["stopped"] = STOPPED
            entry["reason"] = "; ".join(x for x in (entry["reason"], (
                "the grader's library files changed while this submission ran; the batch "
                "was stopped")) if x)
        return entry

    def record(entry):
        with batch.lock:
            now = {}
            for target in (out, report):  # did anything else touch the grades?
                try:
                    now[str(target)] = Path(target).read_bytes()
                except OSError:
                    now[str(target)] = None
            touched = state["written"] is not None and now != state["written"]
            entries[entry["file"]] = entry
            if touched:
                entry["reason"] = "; ".join(x for x in (entry["reason"], (
                    "the grade files were changed by something else while this submission "
                    "ran (restored)")) if x)
            save()
            state["done"] += 1
        if progress:
            score = f"{entry['score']:g}/{entry['max_score']}"
            why = f" ({entry['reason']})" if entry["reason"] else ""
            print(f"[{state['done']}/{len(todo)}] {entry['file']}: {score}{why}",
                  file=sys.stderr, flush=True)

    if previous or not todo:
        save()
    batch = _Batch(sandbox=chosen, limits=limits, cell_timeout=cell_timeout,
                   notebook_timeout=notebook_timeout, python=python or sys.executable,
                   key=key, exercises_dir=exercises_dir, hashes=hashes, seed=seed,
                   hidden=hidden, progress=progress)
    pool, futures = ThreadPoolExecutor(max_workers=jobs), []
    try:
        futures = [pool.submit(run, *item) for item in todo]
        for future in as_completed(futures):
            try:
                entry = future.result()
            except _Cancelled:
                continue
            record(entry)
    except BaseException:  # Ctrl-C, SIGTERM: kill what runs, keep what is finished
        batch.stop()
        pool.shutdown(wait=True, cancel_futures=True)
        for future in futures:
            if future.done() and not future.cancelled() and future.exception() is None:
                entry = future.result()
                if entry["file"] not in entries:
                    record(entry)
        with batch.lock:
            save()
        if progress:
            left = len(files) - len(entries)
            print(f"stopped: {len(entries)} of {len(files)} submissions have a row; "
                  f"{left} not graded yet (run again with --resume to grade them)",
                  file=sys.stderr, flush=True)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        batch.close()
    return ordered()


def _megabytes(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of megabytes, got {text!r}") \
            from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of megabytes, got {text}")
    return int(value * 2**20)


def main(argv=None):
    """The command line: ``python -m robodyn.grade --help``."""
    parser = argparse.ArgumentParser(
        prog="python -m robodyn.grade",
        description="Grade submitted lecture notebooks: each runs in a fresh kernel in a "
                    "sandbox of its own; its answers are checked by the grader's own answer "
                    "key. Writes one CSV row per submission (and a JSON report with every "
                    "exercise's message) as each submission finishes.")
    parser.add_argument("submissions", nargs="*", help="notebooks, or folders of notebooks")
    parser.add_argument("--out", help="the CSV file to write")
    parser.add_argument("--report", help="the JSON report (default: the CSV's name with .json)")
    parser.add_argument("--lecture", help="the lecture of a notebook that names none, e.g. 03 "
                                          "(default: read from each submission)")
    parser.add_argument("--lectures", help="the folder of instructor lecture notebooks the "
                                           "answer key is built from (default: ./lectures)")
    parser.add_argument("--exercises", help="the folder of the course's exercise files, the "
                                            "answer key (default: <lectures>/exercises)")
    parser.add_argument("--seed", type=int, help="the seed of the grader's random points "
                                                 "(default: fresh for every submission)")
    parser.add_argument("--cell-timeout", type=float, default=DEFAULT_CELL_TIMEOUT,
                        help=f"seconds per cell (default {DEFAULT_CELL_TIMEOUT:g})")
    parser.add_argument("--timeout", type=float, default=DEFAULT_NOTEBOOK_TIMEOUT,
                        help=f"seconds per notebook (default {DEFAULT_NOTEBOOK_TIMEOUT:g})")
    parser.add_argument("--jobs", type=int, default=None,
                        help="submissions graded at the same time (default: the number of "
                             "cores)")
    parser.add_argument("--resume", action="store_true",
                        help="keep the rows of an earlier run whose files are unchanged (by "
                             "hash) and grade the rest")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the grades of an earlier run")
    parser.add_argument("--memory", type=_megabytes, default=DEFAULT_MEMORY,
                        help=f"MB of address space per kernel (default "
                             f"{DEFAULT_MEMORY // 2**20})")
    parser.add_argument("--cpu", type=float, default=None,
                        help="seconds of CPU time per kernel (default: --timeout plus 60)")
    parser.add_argument("--processes", type=int, default=DEFAULT_PROCESSES,
                        help=f"processes and threads per kernel (default {DEFAULT_PROCESSES})")
    parser.add_argument("--file-size", type=_megabytes, default=DEFAULT_FILE_SIZE,
                        help=f"MB: the largest file a kernel may write (default "
                             f"{DEFAULT_FILE_SIZE // 2**20})")
    parser.add_argument("--disk", type=_megabytes, default=DEFAULT_DISK,
                        help=f"MB of a kernel's HOME, /tmp and /dev/shm together (default "
                             f"{DEFAULT_DISK // 2**20})")
    parser.add_argument("--output", type=_megabytes, default=DEFAULT_OUTPUT,
                        help=f"MB of a notebook's output the grader reads; the rest is dropped "
                             f"(default {DEFAULT_OUTPUT // 2**20})")
    parser.add_argument("--sandbox", choices=["auto", "root", "userns", "user", "none"],
                        default="auto", help="how kernels are contained (default: the "
                                             "strongest this machine allows)")
    parser.add_argument("--export-gradescope", metavar="DIR",
                        help="write a Gradescope autograder for --lecture into DIR (and grade "
                             "nothing)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)
    if args.export_gradescope:
        from .gradescope import export

        try:
            written = export(args.export_gradescope, lecture=args.lecture,
                             lectures_dir=args.lectures, exercises_dir=args.exercises,
                             cell_timeout=args.cell_timeout, notebook_timeout=args.timeout)
        except (ValueError, TypeError, OSError) as exc:
            print(f"{parser.prog}: error: {exc}", file=sys.stderr)
            return 2
        if not args.quiet:
            print(f"wrote the Gradescope autograder {written}", file=sys.stderr)
        return 0
    if not args.submissions or not args.out:
        parser.error("the submissions and --out are required (or --export-gradescope DIR)")

    def terminate(signum, frame):  # SIGTERM: as Ctrl-C
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        entries = grade(args.submissions, args.out, report=args.report, lecture=args.lecture,
                        lectures_dir=args.lectures, cell_timeout=args.cell_timeout,
                        notebook_timeout=args.timeout, progress=not args.quiet,
                        jobs=args.jobs, exercises_dir=args.exercises, seed=args.seed,
                        resume=args.resume, overwrite=args.overwrite, memory=args.memory,
                        cpu=args.cpu, processes=args.processes, file_size=args.file_size,
                        output=args.output, disk=args.disk, sandbox=args.sandbox)
    except (ValueError, TypeError, OSError) as exc:  # one line: the usage would bury it
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    graded = sum(e["status"] == "graded" for e in entries)
    print(f"{len(entries)} submissions, {graded} fully graded; wrote {args.out}",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
