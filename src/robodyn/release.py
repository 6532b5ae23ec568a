"""Write the student copies of lecture notebooks: ``python -m robodyn.release``.

Cells tagged ``solution`` become ``answer = rd.checking.NOT_ATTEMPTED`` placeholders
(tagged ``placeholder``), their outputs and those of the check cells after them are
cleared; everything else is kept. See ``robodyn.checking.release``.

Example (shell):
    python -m robodyn.release lectures/ --out _build/student/lectures
"""

from __future__ import annotations

import argparse
import sys

from .checking.release import ReleaseError, release

__all__ = ["main"]


def main(argv=None) -> int:
    """Run the release tool; returns the exit code (0 done, 2 refused)."""
    parser = argparse.ArgumentParser(
        prog="python -m robodyn.release",
        description="Write student copies of lecture notebooks: solution cells replaced by "
                    "marked placeholders, their outputs and their check cells' outputs "
                    "cleared, everything else kept.")
    parser.add_argument("source", help="a notebook (.ipynb) or a folder of notebooks")
    parser.add_argument("--out", required=True,
                        help="the folder to write the student copies to (not the input, "
                             "not inside it, not containing it)")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing when done")
    args = parser.parse_args(argv)
    try:
        written = release(args.source, args.out)
    except ReleaseError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    if not args.quiet:
        for path in written:
            print(f"released {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
