"""Write the student edition of the course: ``python -m robodyn.release --out student/``.

Run in the course's folder, it writes the whole student repository: the lectures with
their solution cells replaced by placeholders, a fingerprint of each exercise file in
place of the answer key, the library, and what the student book is built from. Given a
folder of notebooks or one notebook, it writes only those. See
``robodyn.checking.release``.

Example (shell):
    python -m robodyn.release --out _build/student-src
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
        description="Write the student edition of the course: the lectures with their "
                    "solution cells replaced by marked placeholders (their outputs and their "
                    "check cells' outputs cleared), fingerprints in place of the answer key, "
                    "the library and the book's sources: a repository ready to push.")
    parser.add_argument("source", nargs="?", default=".",
                        help="the course's folder (default: .), or a folder of notebooks, "
                             "or one notebook")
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
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
