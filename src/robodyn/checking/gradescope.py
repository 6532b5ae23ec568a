"""The grader as a Gradescope autograder: ``python -m robodyn.grade --export-gradescope DIR
--lecture 3`` writes one, ready to zip and upload.

Gradescope builds an image from the autograder once (``setup.sh``, as root) and then grades
every submission in a container of its own: it puts the student's files in
``/autograder/submission``, runs ``/autograder/run_autograder`` and collects
``/autograder/results/results.json``. The autograder written here holds:

* ``setup.sh``: Python, util-linux and robodyn's own requirements (the versions of the
  instructor's machine, pinned in ``requirements.txt``);
* ``run_autograder``: runs this module's `run` on the submission;
* ``robodyn/``: the library (its ``src`` and ``pyproject.toml``);
* ``course/``: the key (the lecture's exercise file), the answer variables read from the
  instructor's notebook (``answer_variables.json``) and the settings (``settings.json``).

Inside the container the submission is graded as on a laptop (`robodyn.checking.grade`: its
kernel sandboxed as far as the container allows, its answers checked at fresh points), and
the result is written as Gradescope's results.json: one test per exercise, with its score,
its status and the grader's feedback, and the row's reason as the output.

Example:
    >>> from robodyn.checking.gradescope import results_json
    >>> entry = {"lecture": "03", "score": 1.0, "max_score": 1, "reason": "", "seed": 7,
    ...          "status": "graded", "sandbox": "root", "file": "a.ipynb",
    ...          "exercises": {"x": {"score": 1.0, "status": "correct", "message": "Correct."}}}
    >>> results_json(entry, {"x": "The x"})["tests"][0]["status"]
    'passed'
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import stat
import sys
import tempfile
from pathlib import Path

__all__ = ["export", "run", "results_json", "warm"]

# what a kernel and the grader import, beyond robodyn's own dependencies
_GRADING_PACKAGES = ["sympy", "numpy", "scipy", "matplotlib", "ipywidgets", "ipykernel",
                     "ipython", "jupyter_client", "nbformat", "pyzmq"]

SETUP = """#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image.
set -euo pipefail
apt-get update
apt-get install -y --no-install-recommends python3 python3-venv python3-pip util-linux
python3 -m venv /autograder/venv
/autograder/venv/bin/pip install --upgrade pip
/autograder/venv/bin/pip install -r /autograder/source/requirements.txt
# the key and the settings: readable by root only (a kernel runs as another user)
chmod -R go-rwx /autograder/source/course
# the bytecode the kernels read (and cannot write), made once for every submission
ROBODYN_GRADER_CACHE=/autograder/cache PYTHONPATH=/autograder/source/robodyn/src \
    /autograder/venv/bin/python -m robodyn.checking.gradescope --warm
"""

RUN = """#!/usr/bin/env bash
# Gradescope runs this for every submission: /autograder/submission -> results/results.json.
# ROBODYN_AUTOGRADER_ROOT and ROBODYN_AUTOGRADER_PYTHON stand in for /autograder and its
# Python (to try the autograder outside Gradescope).
set -euo pipefail
ROOT="${ROBODYN_AUTOGRADER_ROOT:-/autograder}"
PYTHON="${ROBODYN_AUTOGRADER_PYTHON:-$ROOT/venv/bin/python}"
SOURCE="$ROOT/source"
export PYTHONPATH="$SOURCE/robodyn/src${PYTHONPATH:+:$PYTHONPATH}"
export ROBODYN_GRADER_CACHE="${ROBODYN_GRADER_CACHE:-$ROOT/cache}"
cd "$ROOT"
exec "$PYTHON" -m robodyn.checking.gradescope --root "$ROOT"
"""


def _requirements():
    """Robodyn's requirements for grading, pinned at the versions installed here."""
    from importlib import metadata

    lines = ["# robodyn's own requirements for grading (the instructor's versions)"]
    for name in _GRADING_PACKAGES:
        try:
            lines.append(f"{name}=={metadata.version(name)}")
        except metadata.PackageNotFoundError:
            lines.append(name)
    return "\n".join(lines) + "\n"


def export(folder, lecture, lectures_dir=None, exercises_dir=None, cell_timeout=None,
           notebook_timeout=None):
    """Write a Gradescope autograder for `lecture` into `folder` (created; it must not hold
    files yet); return its path.

    Example:
        >>> export("autograder", lecture=3)   # doctest: +SKIP
        PosixPath('autograder')
    """
    from .grade import (
        DEFAULT_CELL_TIMEOUT,
        DEFAULT_NOTEBOOK_TIMEOUT,
        _course_exercises,
        _default_lectures_dir,
        answer_key,
    )

    if lecture is None or not str(lecture).strip().isdigit():
        raise ValueError(f"--export-gradescope needs --lecture, a number like 3 or 03 (the "
                         f"lecture of the assignment), got {lecture!r}")
    lecture = str(int(str(lecture).strip())).zfill(2)
    if lectures_dir is None:
        lectures_dir = _default_lectures_dir()
    if exercises_dir is None:
        exercises_dir = Path(lectures_dir) / "exercises" if lectures_dir else Path("exercises")
    exercises_dir = Path(exercises_dir)
    source = exercises_dir / f"lecture{lecture}.py"
    registry = _course_exercises(lecture, exercises_dir)  # refuses a missing or broken key
    variables = answer_key(lectures_dir).get(lecture, {}) if lectures_dir else {}
    folder = Path(folder)
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise ValueError(f"{folder} exists and is not an empty folder: the autograder is "
                         "written into a new one")
    package = Path(__file__).resolve().parents[1]
    repository = package.parents[1]
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copytree(package, folder / "robodyn" / "src" / "robodyn",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    if (repository / "pyproject.toml").is_file():
        shutil.copyfile(repository / "pyproject.toml", folder / "robodyn" / "pyproject.toml")
    course = folder / "course"
    (course / "exercises").mkdir(parents=True)
    shutil.copyfile(source, course / "exercises" / source.name)
    (course / "answer_variables.json").write_text(
        json.dumps({lecture: variables}, indent=1), encoding="utf-8")
    settings = {"lecture": lecture,
                "cell_timeout": float(cell_timeout or DEFAULT_CELL_TIMEOUT),
                "notebook_timeout": float(notebook_timeout or DEFAULT_NOTEBOOK_TIMEOUT),
                "titles": {name: item.title for name, item in registry.items()}}
    (course / "settings.json").write_text(json.dumps(settings, indent=1), encoding="utf-8")
    (folder / "requirements.txt").write_text(_requirements(), encoding="utf-8")
    for name, text in (("setup.sh", SETUP), ("run_autograder", RUN)):
        path = folder / name
        path.write_text(text, encoding="utf-8")
        path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return folder


def results_json(entry, titles):
    """Gradescope's results.json of one grader entry: a test per exercise (score, max_score,
    status, the grader's feedback as output), the row's reason as the output."""
    lecture = entry.get("lecture") or ""
    tests = []
    for k, (name, fb) in enumerate(entry.get("exercises", {}).items(), start=1):
        number = f"{int(lecture)}.{k}" if lecture.isdigit() else str(k)
        title = titles.get(name, name)
        tests.append({"name": f"Exercise {number}: {title} ({name})",
                      "score": float(fb["score"]), "max_score": 1.0,
                      "status": "passed" if fb["score"] >= 1 else "failed",
                      "output": f"{fb['status']}: {fb.get('message', '')}".strip(),
                      "visibility": "visible"})
    lines = [f"{entry.get('file', '')}: {entry.get('score', 0):g}/{entry.get('max_score', 0)} "
             f"({entry.get('status', '')})"]
    if entry.get("reason"):
        lines.append(entry["reason"])
    if entry.get("seed") != "":
        lines.append(f"Graded at fresh random points (seed {entry.get('seed')}).")
    result = {"score": float(entry.get("score", 0.0)), "output": "\n".join(lines),
              "tests": tests, "visibility": "visible", "stdout_visibility": "hidden",
              "extra_data": {"seed": entry.get("seed"), "sandbox": entry.get("sandbox"),
                             "status": entry.get("status")}}
    if not tests:
        result["tests"] = [{"name": "The notebook", "score": 0.0,
                            "max_score": float(entry.get("max_score") or len(titles) or 1),
                            "status": "failed", "output": entry.get("reason", ""),
                            "visibility": "visible"}]
    return result


def run(root="/autograder"):
    """Grade the submission in ``root/submission``; write ``root/results/results.json``."""
    from .grade import grade

    root = Path(root)
    course = root / "source" / "course"
    settings = json.loads((course / "settings.json").read_text(encoding="utf-8"))
    variables = json.loads((course / "answer_variables.json").read_text(encoding="utf-8"))
    titles = settings.get("titles", {})
    results = root / "results"
    results.mkdir(parents=True, exist_ok=True)
    lecture = settings["lecture"]
    notebooks = sorted(p for p in (root / "submission").rglob("*.ipynb")
                       if not any(part.startswith(".") for part in
                                  p.relative_to(root / "submission").parts))
    if not notebooks:
        found = sorted(p.name for p in (root / "submission").rglob("*") if p.is_file())
        entry = {"lecture": lecture, "score": 0.0, "max_score": len(titles), "seed": "",
                 "reason": "no notebook (.ipynb) was submitted" + (
                     f"; found {', '.join(found)}" if found else ""), "exercises": {},
                 "file": "", "status": "not graded"}
        (results / "results.json").write_text(json.dumps(results_json(entry, titles)))
        return entry
    chosen = next((p for p in notebooks if p.name.startswith(lecture)), notebooks[0])
    with tempfile.TemporaryDirectory(prefix="robodyn-gradescope-") as tmp:
        [entry] = grade([chosen], Path(tmp) / "grades.csv", lecture=lecture,
                        exercises_dir=course / "exercises", lectures_dir=course,
                        answer_variables=variables, cell_timeout=settings["cell_timeout"],
                        notebook_timeout=settings["notebook_timeout"], progress=True)
    if len(notebooks) > 1:
        others = ", ".join(p.name for p in notebooks if p != chosen)
        entry["reason"] = "; ".join(x for x in (entry["reason"], (
            f"graded {chosen.name}; the other notebooks were not graded: {others}")) if x)
    (results / "results.json").write_text(json.dumps(results_json(entry, titles), indent=1),
                                          encoding="utf-8")
    return entry


def warm():
    """Fill the grader's bytecode cache (``$ROBODYN_GRADER_CACHE``) once, readable by every
    user: what the worker server and a kernel import. `setup.sh` runs it."""
    import subprocess

    from .grade import _cache_dir

    cache = _cache_dir()
    for folder in (cache / "pycache", cache / "matplotlib"):
        folder.mkdir(parents=True, exist_ok=True)
    for folder in (cache, cache.parent):
        try:
            folder.chmod(0o755)
        except OSError:
            pass
    env = dict(os.environ, PYTHONPYCACHEPREFIX=str(cache / "pycache"), MPLBACKEND="Agg",
               MPLCONFIGDIR=str(cache / "matplotlib"))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    subprocess.run([sys.executable, "-c", "from robodyn.checking import worker; "
                    "worker._preload()"], env=env, check=True)
    return cache


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m robodyn.checking.gradescope",
                                     description="Grade a Gradescope submission (run by "
                                                 "run_autograder).")
    parser.add_argument("--root", default=os.environ.get("ROBODYN_AUTOGRADER_ROOT",
                                                         "/autograder"))
    parser.add_argument("--warm", action="store_true", help="fill the bytecode cache (run "
                                                            "by setup.sh) and grade nothing")
    args = parser.parse_args(argv)
    if args.warm:
        print(f"filled the bytecode cache {warm()}", file=sys.stderr)
        return 0
    entry = run(args.root)
    print(f"{entry.get('file', '')}: {entry.get('score', 0):g}/{entry.get('max_score', 0)}",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
