"""Execute lecture notebooks top to bottom in a fresh kernel and store their outputs.

Usage: python tools/run_notebooks.py lectures/*.ipynb

This is how the committed outputs are made (nbval then checks that a fresh run
still gives exactly them). Widget state is not stored: the book shows the
explorer's static PNG instead (the state nbclient records is dropped before saving).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient


def run(path: Path) -> float:
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        cell.metadata.pop("execution", None)  # timing stamps would differ on every run
    nb.metadata.pop("widgets", None)
    start = time.perf_counter()
    NotebookClient(nb, timeout=300, kernel_name="python3", store_widget_state=True,
                   record_timing=False,
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    elapsed = time.perf_counter() - start
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = _merge_streams(cell.outputs)
    nbformat.write(nb, path)
    return elapsed


def _merge_streams(outputs):
    """Join consecutive prints to the same stream: a busy kernel may send one print in
    pieces, which the book would show as separate blocks (nbval joins them too)."""
    merged = []
    for out in outputs:
        if (out.output_type == "stream" and merged and merged[-1].output_type == "stream"
                and merged[-1].name == out.name):
            merged[-1].text += out.text
        else:
            merged.append(out)
    return merged


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for arg in sys.argv[1:]:
        print(f"{arg}: {run(Path(arg)):.1f} s")
