"""Run a probe in a Python of its own: what a notebook's first cell, or a student's new
interpreter, has loaded and prints cannot leak in from the test session's imports."""

import subprocess
import sys


def run_fresh(code):
    """Run `code` with `python -c` in a new interpreter; its standard output (it must
    succeed: else the assertion shows what it wrote to standard error)."""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout
