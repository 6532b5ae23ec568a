"""Sphinx extension of the course book: exercise solutions folded behind "Show solution".

The notebooks stay plain Jupyter: an exercise is a markdown cell whose text names it
"Exercise N.k" (N the lecture number), then one code cell tagged ``solution``, then
the check cell. When the book reads a lecture, this extension gives every
``solution`` cell the myst-nb tag ``hide-input`` and the prompt "Show solution", so
the page shows a folded toggle in its place. It also checks the convention: a
solution cell without an "Exercise N.k" task before it, or exercises not numbered
N.1, N.2, ... in order, is a build warning (an error under ``-W``).

The student build does not rely on this: it builds from the output of
``python -m robodyn.release``, where the solutions are gone.

Enabled in _config.yml:
    sphinx:
      local_extensions: {solutions: book/_ext}
"""

from __future__ import annotations

import json
import re

from sphinx.util import logging

logger = logging.getLogger(__name__)

SOLUTION_TAG = "solution"
PROMPTS = {"code_prompt_show": "Show solution", "code_prompt_hide": "Hide solution"}
_EXERCISE = re.compile(r"Exercise\s+(\d+)\.(\d+)")
_LECTURE = re.compile(r"(?:^|/)(\d+)_[^/]*$")


def fold_solutions(nb: dict, docname: str) -> int:
    """Tag the solution cells of a notebook (a dict, changed in place) to be folded.

    Returns the number of solution cells; warns where the convention is broken.

    Example:
        >>> nb = {"cells": [{"cell_type": "markdown", "source": "**Exercise 3.1** Do it."},
        ...                 {"cell_type": "code", "source": "a = 1",
        ...                  "metadata": {"tags": ["solution"]}}]}
        >>> fold_solutions(nb, "lectures/03_x")
        1
        >>> nb["cells"][1]["metadata"]["tags"]
        ['solution', 'hide-input']
    """
    match = _LECTURE.search(docname)
    lecture = int(match.group(1)) if match else None
    task, expected_k, count = None, 1, 0
    for index, cell in enumerate(nb.get("cells", []), start=1):
        source = cell.get("source", "")
        source = "".join(source) if isinstance(source, list) else source
        metadata = cell.setdefault("metadata", {})
        tags = metadata.setdefault("tags", [])
        if cell.get("cell_type") == "markdown":
            numbers = _EXERCISE.findall(source)
            if numbers:
                task = numbers[0]
            continue
        if SOLUTION_TAG not in tags:
            continue
        count += 1
        where = f"{docname}, cell {index}"
        if task is None:
            logger.warning(f"{where}: a 'solution' cell without an 'Exercise N.k' task "
                           f"in a markdown cell before it", location=docname)
        else:
            n, k = int(task[0]), int(task[1])
            if (lecture is not None and n != lecture) or k != expected_k:
                logger.warning(f"{where}: the exercise before this solution is numbered "
                               f"{n}.{k}, expected {lecture}.{expected_k}", location=docname)
            expected_k = k + 1
        task = None  # one solution cell per task
        if "hide-input" not in tags:
            tags.append("hide-input")
        metadata.setdefault("mystnb", {}).update(PROMPTS)
    return count


def _source_read(app, docname, source):
    path = str(app.env.doc2path(docname))
    if not path.endswith(".ipynb"):
        return
    nb = json.loads(source[0])
    if fold_solutions(nb, docname):
        source[0] = json.dumps(nb)


def setup(app):
    app.connect("source-read", _source_read)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "0.1"}
