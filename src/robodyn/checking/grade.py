"""Batch grading of submitted notebooks: ``python -m robodyn.grade subs/*.ipynb --out grades.csv``.

How a submission is graded, and why a submission cannot forge its grade:

1. The grader reads the notebook as data (no student code runs): a file that is not a
   valid notebook gets a row with the reason and zero.
2. A fresh worker process (``python -m robodyn.checking.grade --worker``) executes the
   notebook in a fresh kernel with nbclient, cell by cell, with a per-cell time limit
   (the kernel is interrupted, the run goes on) and a whole-notebook limit; the parent
   also kills the worker (and its kernel) when it overruns. A cell that raises is
   recorded and the run goes on; a kernel that dies ends the run with that reason. The
   worker and kernel import this grader's own library and run with
   ROBODYN_STATIC_EXPLORERS=1 (no ipywidgets, whose comms can hang nbclient).
3. In that same kernel the grader appends one cell of its own, which writes the values
   of the answer variables to a file of a random name as *data*: numbers and strings as
   text, sympy objects as ``sympy.srepr`` strings, anything else as its kind ("a function",
   "a dict"). Which variables: the grader's answer key (exercise -> variable), built from
   the instructor's lecture notebooks (their ``ex.<name>.check(<variable>)`` cells), so a
   submission that deletes its check cells is graded all the same.
4. The worker (not the kernel) reads that file back *without executing it*: the srepr
   strings are parsed with Python's ``ast`` and rebuilt from a whitelist of sympy classes
   (literal arguments only; no names, attributes or calls outside the whitelist; size
   limits), then checked against the full answer key: the course's exercise files
   (``lectures/exercises/lectureNN.py``), compiled in the worker before the notebook runs
   at fresh random points seeded per submission (the seed is reported in the row). So an
   answer fitted to the student edition's fingerprint points does not pass. A function
   answer is called in the kernel at the grader's arguments (which are not secret), and
   only its values come back. Whatever the student's code did to ``rd.checking`` in the kernel
   (monkeypatching it to always pass, say) has no effect: the kernel only ever hands over
   answer values, and a value earns points only by being right.
5. The parent writes the CSV and the JSON report again after every submission (atomic
   replace), from its own memory; if a submission changed those files while it ran, the
   row says so and the files are rewritten. So nothing graded is lost, and a
   submission cannot change another's grades. The answer key is loaded in the worker
   before the notebook runs, and the parent checks after every submission that the
   library's files (the grader and its key) are unchanged; if not, it grades nothing
   more and says why.

Limits: student code runs as the instructor's user. The grader defends against what a
notebook can do from Python (monkeypatching, forged outputs, writing the grade files,
rewriting the library); a determined attack on the operating system level (signalling
or tracing the grader's processes) needs an OS sandbox: run the grader as a separate
user or in a container.

Example:
    >>> from robodyn.checking.grade import parse_srepr
    >>> parse_srepr("Mul(Integer(2), Symbol('m', positive=True))")
    2*m
"""

from __future__ import annotations

import argparse
import ast
import csv
import io
import json
import os
import re
import secrets
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

__all__ = ["answer_key", "grade", "main", "parse_srepr", "decode"]

DEFAULT_CELL_TIMEOUT = 60.0
DEFAULT_NOTEBOOK_TIMEOUT = 300.0
_STARTUP_GRACE = 60.0  # seconds for the worker to start its kernel and check the answers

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


# -- answers as data: the kernel's side (this source is sent to the kernel) -------------------

_DUMP_CELL = r'''
def __robodyn_grader_dump(path, names, calls=None):
    import json as _json
    import numbers as _numbers
    import sympy as _sympy
    try:
        import numpy as _np
    except Exception:
        _np = None

    def enc(v, depth=0):
        if depth > 6:
            return {"kind": "other", "type": "deeply nested"}
        if v is None:
            return {"kind": "none"}
        if v is Ellipsis:
            return {"kind": "ellipsis"}
        if type(v).__name__ == "_NotAttempted":
            return {"kind": "not attempted"}
        if isinstance(v, bool):
            return {"kind": "bool", "value": v}
        if isinstance(v, str):
            return {"kind": "str", "value": v[:2000]}
        if isinstance(v, (_sympy.Basic, _sympy.MatrixBase)):
            text = _sympy.srepr(v)
            if len(text) > 2000000:
                return {"kind": "other", "type": "too large"}
            return {"kind": "sympy", "srepr": text}
        if _np is not None and isinstance(v, _np.ndarray):
            if v.size > 2000:
                return {"kind": "other", "type": "too large"}
            return {"kind": "array", "items": enc(v.tolist(), depth + 1)}
        if _np is not None and isinstance(v, _np.generic):
            v = v.item()
        if isinstance(v, bool):
            return {"kind": "bool", "value": v}
        if isinstance(v, int):
            return {"kind": "int", "value": str(v)} if abs(v) < 10 ** 4000 else \
                {"kind": "float", "value": "inf" if v > 0 else "-inf"}
        if isinstance(v, float):
            return {"kind": "float", "value": repr(v)}
        if isinstance(v, complex):
            return {"kind": "complex", "value": [repr(v.real), repr(v.imag)]}
        if isinstance(v, _numbers.Number):
            try:
                return {"kind": "float", "value": repr(float(v))}
            except Exception:
                return {"kind": "other", "type": type(v).__name__}
        if isinstance(v, (list, tuple)):
            if len(v) > 2000:
                return {"kind": "other", "type": "too large"}
            return {"kind": "list" if isinstance(v, list) else "tuple",
                    "items": [enc(x, depth + 1) for x in v]}
        if isinstance(v, dict):
            return {"kind": "dict"}
        if callable(v):
            return {"kind": "function"}
        return {"kind": "other", "type": type(v).__name__}

    def called(fn, inputs):
        # a function answer is handed over as its values at the grader's inputs (plain
        # numbers); the kernel never sees what they are compared with
        values = []
        for row in inputs:
            try:
                result = fn(*row)
                if _np is not None:
                    result = _np.asarray(result, dtype=complex).ravel()
                    values.append([[float(z.real), float(z.imag)] for z in result[:50]])
                else:
                    values.append([[float(result), 0.0]])
            except BaseException as exc:
                return {"kind": "function", "error": type(exc).__name__, "at": list(row)}
        return {"kind": "function", "values": values}

    space = globals()
    out = {}
    for name in names:
        if name not in space:
            out[name] = {"kind": "missing"}
            continue
        try:
            value = space[name]
            if calls and name in calls and callable(value) and not isinstance(
                    value, (_sympy.Basic, _sympy.MatrixBase)):
                out[name] = called(value, calls[name])
            else:
                out[name] = enc(value)
        except Exception as exc:
            out[name] = {"kind": "other", "type": type(exc).__name__}
    with open(path, "w", encoding="utf-8") as f:
        f.write(_json.dumps(out))
'''


# -- answers as data: the grader's side -----------------------------------------------------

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


# -- the worker: runs one submission, checks its answers ------------------------------------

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


def _run_worker(spec_path):
    """Execute one notebook (spec: JSON with notebook, lecture, variables, limits, paths)."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import DeadKernelError

    spec = json.loads(Path(spec_path).read_text())
    channel = os.fdopen(int(spec["result_fd"]), "w")  # a pipe the kernel does not inherit
    # the answer key is read and compiled at this submission's fresh points before any
    # student code runs: a notebook that rewrites files on disk cannot change what its own
    # answers are checked against
    from .exercise import ExerciseError, FunctionKey, load_exercises

    registry = load_exercises(spec["exercise_file"], spec["lecture"])
    keys, broken = {}, {}
    for name, exercise in registry.items():
        try:
            keys[name] = exercise.compile(spec["seed"])
        except ExerciseError as exc:
            broken[name] = str(exc)
    calls = {spec["key"][name]: key.inputs.tolist() for name, key in keys.items()
             if isinstance(key, FunctionKey) and name in spec["key"]}
    result = {"errors": [], "reason": "", "feedback": {}}

    def tell(message):
        channel.write(json.dumps(message) + "\n")
        channel.flush()

    nb = nbformat.read(spec["notebook"], as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    dump = nbformat.v4.new_code_cell(
        _DUMP_CELL + f"\n__robodyn_grader_dump({spec['dump']!r}, {spec['variables']!r}, "
                     f"{calls!r})\n")
    client = NotebookClient(
        nb, timeout=spec["cell_timeout"], kernel_name="python3", allow_errors=True,
        interrupt_on_timeout=True, record_timing=False,
        error_on_timeout={"ename": "CellTimeoutError",
                          "evalue": f"the cell ran longer than {spec['cell_timeout']:g} s",
                          "traceback": []},
        resources={"metadata": {"path": spec["workdir"]}})
    deadline = time.monotonic() + spec["notebook_timeout"]
    student_cells = list(nb.cells)
    owners = _cell_owners(student_cells, spec["key"])
    nb.cells.append(dump)
    dead = False
    try:
        with client.setup_kernel():
            pid = getattr(getattr(client.km, "provisioner", None), "pid", None)
            if pid:
                tell({"kernel_pid": int(pid)})
            for index, cell in enumerate(student_cells):
                if cell.cell_type != "code":
                    continue
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    result["reason"] = (f"the notebook ran longer than "
                                        f"{spec['notebook_timeout']:g} s; stopped at "
                                        f"{owners[index][1]}")
                    break
                client.timeout = max(1, int(min(spec["cell_timeout"], remaining)))
                started = time.monotonic()
                try:
                    client.execute_cell(cell, index)
                except DeadKernelError:
                    dead = True
                    result["reason"] = f"the kernel died while running {owners[index][1]}"
                    break
                where = {"cell": index + 1, "exercise": owners[index][0],
                         "where": owners[index][1]}
                if time.monotonic() - started >= 0.95 * client.timeout:
                    result["errors"].append({**where, "error": "timeout",
                                             "message": f"ran longer than {client.timeout} s "
                                                        "and was interrupted"})
                    continue
                for out in cell.get("outputs", []):
                    if out.get("output_type") == "error":
                        result["errors"].append({**where, "error": out.get("ename"),
                                                 "message": _first_line(out.get("evalue", ""))})
            if not dead:
                client.timeout = max(1, int(spec["cell_timeout"]))
                try:
                    client.execute_cell(dump, len(nb.cells) - 1)
                except DeadKernelError:
                    dead = True
                    result["reason"] = "the kernel died while the grader read the answers"
    except DeadKernelError:
        result["reason"] = result["reason"] or "the kernel died"
        dead = True
    except Exception as exc:  # the kernel would not start, or nbclient failed
        result["reason"] = f"the notebook could not be run ({type(exc).__name__}: " \
                           f"{_first_line(exc)})"
        dead = True
    answers = {}
    if Path(spec["dump"]).exists() and not dead:
        try:
            if Path(spec["dump"]).stat().st_size > 64 * _MAX_SREPR:
                raise ValueError("too large")
            answers = json.loads(Path(spec["dump"]).read_text(encoding="utf-8"))
        except Exception:
            result["reason"] = result["reason"] or "the answers could not be read back"
    elif not dead:
        result["reason"] = result["reason"] or "the grader's cell did not run to the end"
    if not isinstance(answers, dict):
        answers = {}
    result["answers_read"] = bool(answers)
    # check with the grader's own key, in this process (never in the kernel)
    for name, variable in spec["key"].items():
        key = keys.get(name)
        if name in broken:
            result["feedback"][name] = {"status": "not graded", "score": 0.0, "passed": False,
                                        "message": f"the exercise is set up wrongly: "
                                                   f"{broken[name]}", "variable": variable}
            continue
        if key is None:
            continue
        if not answers:
            fb = {"status": "not graded", "score": 0.0, "passed": False,
                  "message": result["reason"] or "not graded"}
        else:
            data = answers.get(variable, {"kind": "missing"})
            if not isinstance(data, dict):
                data = {"kind": "other", "type": "value"}
            answer = decode(data)
            feedback = _check_with(key, answer)
            fb = {"status": feedback.status, "score": float(feedback.score),
                  "passed": bool(feedback.passed), "message": feedback.message}
            if data.get("kind") == "missing":
                fb.update(_missing(name, variable, result["errors"]))
        fb["variable"] = variable
        result["feedback"][name] = fb
    tell({"result": result})
    channel.close()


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
    return {"status": f"error: {failed['error']}",
            "message": f"No answer: {failed['where']} raised {failed['error']} "
                       f"({failed['message']}), so {variable} is not defined."}


# -- the parent: one worker per submission, rows written as they come ------------------------

def _read_messages(fd, messages):
    """Collect the worker's JSON lines from the result pipe until it closes."""
    with os.fdopen(fd, "r", encoding="utf-8", errors="replace") as pipe:
        for line in pipe:
            try:
                message = json.loads(line)
            except ValueError:
                continue
            if isinstance(message, dict):
                messages.append(message)


def _kill_group(pid):
    """End a process group this grader started (the worker's, or its kernel's session)."""
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError, OSError):
        pass


def _worker_env():
    """The environment of a worker and so of its kernel.

    The grader's own ``src`` goes first on PYTHONPATH: the worker runs in a temporary
    folder, where a relative PYTHONPATH (or none) would import some other installed robodyn.
    ROBODYN_STATIC_EXPLORERS=1 makes ``rd.widgets.explore`` create no ipywidgets: their
    comms can hang nbclient (jupyter/nbclient#312), and a grader needs no sliders.
    """
    src = str(Path(__file__).resolve().parents[2])
    # the others as the parent meant them, not relative to the worker's folder
    paths = [src] + [str(Path(p).resolve())
                     for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return dict(os.environ, PYTHONPATH=os.pathsep.join(paths), ROBODYN_STATIC_EXPLORERS="1")


def _course_exercises(lecture, exercises_dir):
    """{name: exercise} of a lecture, from the course's exercise file (the full key);
    ValueError with the file's name when it is missing or broken."""
    from .exercise import ExerciseError, load_exercises

    path = Path(exercises_dir) / f"lecture{lecture}.py"
    if not path.is_file():
        raise ValueError(f"no exercise file {path} (the answer key of lecture {lecture}; "
                         "pass --exercises)")
    try:
        return load_exercises(path, lecture)
    except ExerciseError as exc:
        raise ValueError(str(exc)) from None


def _grade_one(path, lecture, key, cell_timeout, notebook_timeout, python, exercises_dir,
               seed=None):
    """Grade one submission; returns the report entry (a dict). Never raises."""
    import nbformat

    entry = _not_run(path, lecture, "", exercises_dir)
    if not Path(path).is_file():
        entry["reason"] = "no such file"
        return entry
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
    asked = _lecture_of(nb)  # the lectures whose exercises the notebook asks for
    if lecture and asked and lecture not in asked:
        own = ", ".join(asked)
        notes.append(f"this notebook asks for the exercises of lecture {own}, not {lecture}: "
                     "check --lecture")
    if not lecture:
        found = asked or ([Path(path).name[:2]] if Path(path).name[:2].isdigit() else [])
        if len(found) != 1:
            entry["reason"] = ("could not tell which lecture this is (pass --lecture)"
                               if not found else f"asks for several lectures {found} "
                               "(pass --lecture)")
            return entry
        lecture = found[0]
    entry["lecture"] = lecture
    try:
        registry = _course_exercises(lecture, exercises_dir)
    except (ValueError, TypeError) as exc:
        entry["reason"] = str(exc)
        return entry
    # fresh points for every submission, seeded and reported: an answer fitted to the
    # student edition's fingerprint points does not pass here
    seed = secrets.randbits(31) if seed is None else int(seed)
    entry["seed"] = seed
    exercise_key = dict(key.get(lecture, {}))
    for name, variable in _checks_of(nb).items():  # only for exercises the key lacks
        exercise_key.setdefault(name, variable)
    exercise_key = {n: v for n, v in exercise_key.items() if n in registry}
    missing = [n for n in registry if n not in exercise_key]
    entry["max_score"] = len(registry)
    for name in missing:
        entry["exercises"][name] = {"status": "not graded", "score": 0.0, "passed": False,
                                    "message": "the grader has no answer variable for it"}
    with tempfile.TemporaryDirectory(prefix="robodyn-grade-") as tmp:
        tag = secrets.token_hex(8)
        workdir = Path(tmp) / "work"
        workdir.mkdir()
        read_end, write_end = os.pipe()
        spec = {"notebook": str(Path(path).resolve()), "lecture": lecture, "key": exercise_key,
                "exercise_file": str(Path(exercises_dir, f"lecture{lecture}.py").resolve()),
                "seed": seed,
                "variables": sorted(set(exercise_key.values())),
                "cell_timeout": float(cell_timeout), "notebook_timeout": float(notebook_timeout),
                "workdir": str(workdir), "dump": str(Path(tmp) / f"answers-{tag}.json"),
                "result_fd": write_end}
        spec_path = Path(tmp) / "spec.json"
        spec_path.write_text(json.dumps(spec))
        messages = []
        with open(Path(tmp) / "worker.log", "wb") as log:
            proc = subprocess.Popen([python, "-m", "robodyn.checking.grade", "--worker",
                                     str(spec_path)], stdin=subprocess.DEVNULL,
                                    stdout=subprocess.DEVNULL, stderr=log,
                                    pass_fds=(write_end,), start_new_session=True, cwd=tmp,
                                    env=_worker_env())
            os.close(write_end)
            reader = threading.Thread(target=_read_messages, args=(read_end, messages),
                                      daemon=True)
            reader.start()
            try:
                proc.wait(timeout=notebook_timeout + _STARTUP_GRACE)
            except subprocess.TimeoutExpired:
                entry["reason"] = f"the notebook ran longer than {notebook_timeout:g} s"
                _kill_group(proc.pid)
                proc.wait()
                for message in messages:  # the worker's kernel, which it could not end
                    if isinstance(message.get("kernel_pid"), int):
                        _kill_group(message["kernel_pid"])
            reader.join(timeout=5)
        results = [m["result"] for m in messages if isinstance(m.get("result"), dict)]
        result = results[-1] if results else {}
        err = (Path(tmp) / "worker.log").read_bytes()[-2000:]
    if not result and not entry["reason"]:
        entry["reason"] = ("the grader failed on this notebook: "
                           + _first_line((err or b"").decode(errors="replace")[-400:]))
    entry["reason"] = entry["reason"] or result.get("reason", "")
    entry["errors"] = result.get("errors", [])
    for name in registry:
        fb = result.get("feedback", {}).get(name)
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
        what = (f"ran longer than the {cell_timeout:g} s limit" if first["error"] == "timeout"
                else f"raised {first['error']}")
        entry["reason"] = (f"{first.get('where') or 'cell ' + str(first['cell'])} {what}"
                           + (f" (and {more} more errors)" if more else ""))
    entry["reason"] = "; ".join([entry["reason"]] * bool(entry["reason"]) + notes)
    return entry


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


STOPPED = ("not graded: the grader's library files were changed during the batch (by a "
           "submission that ran before or at the same time)")


def _not_run(path, lecture, reason, exercises_dir=None):
    """The entry of a submission that is not run (its max_score is its lecture's, if known)."""
    return {"submission": str(path), "file": Path(path).name, "lecture": lecture or "",
            "status": "not graded", "reason": reason, "score": 0.0,
            "max_score": _max_score(lecture, exercises_dir), "exercises": {}, "errors": [],
            "seed": ""}


def _max_score(lecture, exercises_dir):
    try:
        return len(_course_exercises(lecture, exercises_dir)) if lecture and exercises_dir \
            else 0
    except (ValueError, TypeError):
        return 0


def _rows(entries):
    columns = ["file", "lecture", "status", "score", "max_score", "reason", "seed", "path"]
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
        rows.append(row)
    # each exercise's status beside its score: a 0 may be incorrect, not attempted or an error
    paired = [c for col in exercise_columns for c in (col, f"{col} status")]
    return columns + paired, rows


def _write(out, report, entries):
    """Write the CSV and the JSON report afresh (atomic replace); return their bytes."""
    columns, rows = _rows(entries)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, restval="")
    writer.writeheader()
    writer.writerows(rows)
    written = {}
    for path, text in ((out, buffer.getvalue()),
                       (report, json.dumps(entries, indent=1, ensure_ascii=False))):
        tmp = Path(f"{path}.tmp-{os.getpid()}")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
        written[str(path)] = Path(path).read_bytes()
    return written


def _library_digest(exercises_dir=None):
    """A hash of the robodyn package's source files (the grader's code) and of the course's
    exercise files (the answer key)."""
    import hashlib

    digest = hashlib.sha256()
    package = Path(__file__).resolve().parents[1]
    files = [(package, p) for p in sorted(package.rglob("*.py"))]
    if exercises_dir is not None and Path(exercises_dir).is_dir():
        files += [(Path(exercises_dir), p) for p in sorted(Path(exercises_dir).glob("*.py"))]
    for root, path in files:
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _submissions(paths):
    """[(path, name for its row)]: the files given, and every file in the folders given.

    Folders are read with their subfolders (an LMS download has one per student), and a file
    that is not a notebook gets a row too, so that nothing handed in vanishes; hidden files
    and folders (``.ipynb_checkpoints``) are left out. A folder with no file is refused: it
    is almost always a mistyped or wrong folder, and an empty grades file would look like
    success.
    """
    found = []
    for p in map(Path, paths):
        if not p.is_dir():
            found.append((p, p.name))
            continue
        files = sorted(q for q in p.rglob("*") if q.is_file() and
                       not any(part.startswith(".") for part in q.relative_to(p).parts))
        if not files:
            raise ValueError(f"the folder {p} has no files to grade")
        found.extend((q, q.relative_to(p).as_posix()) for q in files)
    return found


def grade(submissions, out, report=None, lecture=None, lectures_dir=None,
          cell_timeout=DEFAULT_CELL_TIMEOUT, notebook_timeout=DEFAULT_NOTEBOOK_TIMEOUT,
          progress=True, python=None, jobs=1, exercises_dir=None, seed=None):
    """Grade notebooks (files or folders of them); write `out` (CSV) and `report` (JSON).

    `jobs` submissions run at the same time (each in its own worker and kernel). The
    files are written afresh after every submission. The answers are checked against the
    course's exercise files (`exercises_dir`, default ``<lectures_dir>/exercises``) at fresh
    random points, seeded per submission (`seed` fixes them, for a re-run) and reported in
    the row. Returns the report entries, one dict per submission, in their order.

    Example:
        >>> grade(["submissions/"], "grades.csv", lecture="03")   # doctest: +SKIP
    """
    if isinstance(submissions, (str, os.PathLike)):
        submissions = [submissions]
    if not isinstance(submissions, (list, tuple)):
        raise TypeError(f"submissions must be a list of paths, got {type(submissions).__name__}")
    for name, value in (("cell_timeout", cell_timeout), ("notebook_timeout", notebook_timeout)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
            raise ValueError(f"{name} must be a positive number of seconds, got {value!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be a positive whole number, got {jobs!r}")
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
    for target in (out, report):
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"cannot create the folder {target.parent} for {target.name} "
                             f"({exc.strerror or type(exc).__name__})") from None
    key = answer_key(lectures_dir)
    if not key and progress:
        print("warning: no instructor lecture notebooks found (pass --lectures): the answer "
              "variables are read from each submission's own check cells", file=sys.stderr)
    labels = {str(p): label for p, label in files}
    files = [p for p, _ in files]
    python = python or sys.executable
    entries, written = {}, _write(out, report, [])
    running, suspects = set(), {}
    library = _library_digest(exercises_dir)
    stopped = None
    order = {str(p): k for k, p in enumerate(files)}

    lock = threading.Lock()

    def ordered():
        return sorted(entries.values(), key=lambda e: order[e["submission"]])

    def note(entry, text):
        entry["reason"] = f"{entry['reason']}; {text}" if entry["reason"] else text

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {}

        def run(path):
            nonlocal stopped, written
            if not stopped and _library_digest(exercises_dir) != library:
                stopped = STOPPED
            if stopped:  # the grader's own files changed: grade nothing more
                return _not_run(path, lecture, stopped, exercises_dir)
            running.add(str(path))
            try:
                entry = _grade_one(path, lecture, key, cell_timeout, notebook_timeout, python,
                                   exercises_dir, seed)
            except Exception as exc:  # a defect of the grader: this row says so, the batch goes on
                entry = _not_run(path, lecture, f"the grader failed on this notebook "
                                                f"({type(exc).__name__}: {_first_line(exc)})",
                                 exercises_dir)
            finally:
                with lock:
                    # checked as soon as the submission ends, so with one job at a time
                    # the note goes to the one that did it; with several, to all running
                    others = running - {str(path)}
                    if _library_digest(exercises_dir) != library:
                        stopped = STOPPED
                        for other in running:
                            suspects.setdefault(other, "the grader's library files changed "
                                                       "while this submission ran; the "
                                                       "batch was stopped")
                    changed = []
                    for target in (out, report):  # did a submission touch the grades?
                        try:
                            now = Path(target).read_bytes()
                        except OSError:
                            now = None
                        if now != written[str(target)]:
                            changed.append(Path(target).name)
                    if changed:
                        text = (f"{' and '.join(changed)} changed while this submission "
                                "ran (restored)" if others else
                                f"the submission changed {' and '.join(changed)} (restored)")
                        for other in running:
                            suspects.setdefault(other, text)
                        written = _write(out, report, ordered())
                    running.discard(str(path))
            return entry

        for path in files:
            futures[pool.submit(run, path)] = str(path)
        for done, future in enumerate(as_completed(futures), start=1):
            path = futures[future]
            entry = future.result()
            entry["file"] = labels[path]  # its path inside the folder given
            with lock:
                if path in suspects:
                    note(entry, suspects.pop(path))
                entries[path] = entry
                written = _write(out, report, ordered())
            if progress:
                score = f"{entry['score']:g}/{entry['max_score']}"
                why = f" ({entry['reason']})" if entry["reason"] else ""
                print(f"[{done}/{len(files)}] {entry['file']}: {score}{why}",
                      file=sys.stderr, flush=True)
    return ordered()


def main(argv=None):
    """The command line: ``python -m robodyn.grade --help``."""
    parser = argparse.ArgumentParser(
        prog="python -m robodyn.grade",
        description="Grade submitted lecture notebooks: each runs in a fresh kernel in its own "
                    "process; its answers are checked by the grader's own answer key. Writes "
                    "one CSV row per submission (and a JSON report with every exercise's "
                    "message) as each submission finishes.")
    parser.add_argument("submissions", nargs="+", help="notebooks, or folders of notebooks")
    parser.add_argument("--out", required=True, help="the CSV file to write")
    parser.add_argument("--report", help="the JSON report (default: the CSV's name with .json)")
    parser.add_argument("--lecture", help="the lecture number, e.g. 03 (default: read from "
                                          "each submission's exercises(\"NN\") call)")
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
    parser.add_argument("--jobs", type=int, default=1,
                        help="submissions graded at the same time (default 1)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)
    try:
        entries = grade(args.submissions, args.out, report=args.report, lecture=args.lecture,
                        lectures_dir=args.lectures, cell_timeout=args.cell_timeout,
                        notebook_timeout=args.timeout, progress=not args.quiet,
                        jobs=args.jobs, exercises_dir=args.exercises, seed=args.seed)
    except (ValueError, TypeError, OSError) as exc:  # one line: the usage would bury it
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    graded = sum(e["status"] == "graded" for e in entries)
    print(f"{len(entries)} submissions, {graded} fully graded; wrote {args.out}",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        _run_worker(sys.argv[2])
    else:
        sys.exit(main())
