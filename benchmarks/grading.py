"""What grading a class costs: the grader beside the notebook's own run in a fresh kernel.

    .venv/bin/python benchmarks/grading.py            # lecture 3 of the course, 50 submissions
    .venv/bin/python benchmarks/grading.py --count 10 --course fixture

Prints, for one lecture notebook with every answer filled in:

* the notebook's own run: a fresh kernel started, every code cell run (its reply awaited,
  its output not read) and the kernel stopped, no grader (the median of three runs); and
  the same with nbclient, which also keeps every output;
* the grader, one submission at a time (``--jobs 1``): the time per submission once the
  worker server runs, and what that costs beyond the notebook's own run (the goal: at most
  1.5 s), with the start of the worker server (once per batch) apart;
* a batch of ``--count`` submissions at ``--jobs`` (default: the number of cores): its
  throughput, and its peak memory (the proportional set size of the grader and every
  process under it, sampled every 0.2 s, so shared pages count once).

It times what an instructor runs (`robodyn.checking.grade.grade`, its set-up included); it
is a script that prints figures, not a test.
"""

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "src"))


def course_and_notebook(which, folder):
    """(lectures folder, the instructor's notebook of lecture 3) of the course chosen."""
    import nbformat

    if which == "fixture":
        from tests.course_fixture import make_course, notebook

        lectures = make_course(folder)
        return lectures, notebook()
    lectures = ROOT / "lectures"
    path = next(lectures.glob("03_*.ipynb"))
    return lectures, nbformat.read(path, as_version=4)


def own_run(nb, cwd, repeats=3):
    """Seconds nbclient takes to run `nb` in a fresh kernel (the median of `repeats`), with
    the same bytecode cache and settings as the grader's kernels, so that only the grader's
    own work is the difference."""
    import copy

    from nbclient import NotebookClient

    from robodyn.checking.grade import _cache_dir

    saved = dict(os.environ)
    os.environ.update(PYTHONPYCACHEPREFIX=str(_cache_dir() / "pycache"), MPLBACKEND="Agg",
                      ROBODYN_STATIC_EXPLORERS="1", OPENBLAS_NUM_THREADS="1",
                      PYDEVD_DISABLE_FILE_VALIDATION="1")
    plain, client, cpu = [], [], []
    try:
        for _ in range(repeats):
            started, used = time.perf_counter(), _cpu()
            _plain_run(nb, cwd)
            plain.append(time.perf_counter() - started)
            cpu.append(_cpu() - used)
            started = time.perf_counter()
            NotebookClient(copy.deepcopy(nb), kernel_name="python3", timeout=600,
                           extra_arguments=["--IPKernelApp.log_level=CRITICAL"],
                           resources={"metadata": {"path": str(cwd)}}).execute()
            client.append(time.perf_counter() - started)
    finally:
        os.environ.clear()
        os.environ.update(saved)
    return statistics.median(plain), statistics.median(client), statistics.median(cpu)


def _cpu():
    """CPU seconds of this process and of its children that ended (and theirs)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def _plain_run(nb, cwd):
    """Start a kernel, run every code cell, waiting for each reply (outputs not read), stop
    it: the notebook's own run, nothing of a grader's."""
    from jupyter_client import KernelManager

    km = KernelManager(kernel_name="python3")
    km.start_kernel(cwd=str(cwd), extra_arguments=["--IPKernelApp.log_level=CRITICAL"])
    kc = km.client()
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=120)
        for cell in nb.cells:
            if cell.cell_type == "code" and cell.source.strip():
                msg_id = kc.execute(cell.source, allow_stdin=False)
                while True:
                    reply = kc.get_shell_msg(timeout=600)
                    if reply["parent_header"].get("msg_id") == msg_id:
                        break
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def _pss_kib(pid):
    try:
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return 0


class PeakMemory:
    """The peak total PSS of this process and all its descendants, sampled in a thread."""

    def __init__(self, interval=0.2):
        from robodyn.checking.sandbox import descendants

        self.descendants, self.interval = descendants, interval
        self.peak_kib, self._stop = 0, threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        me = os.getpid()
        while not self._stop.is_set():
            total = sum(_pss_kib(p) for p in [me, *self.descendants([me])])
            self.peak_kib = max(self.peak_kib, total)
            self._stop.wait(self.interval)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def grade_batch(lectures, nb, count, jobs, folder):
    """(wall seconds, entries, peak MiB) of grading `count` copies of `nb` at `jobs`."""
    import nbformat

    from robodyn.checking.grade import grade

    subs = folder / f"subs-{count}-{jobs}"
    subs.mkdir()
    for k in range(count):
        nbformat.write(nb, subs / f"student{k:03d}.ipynb")
    with PeakMemory() as memory:
        started, used = time.perf_counter(), _cpu()
        entries = grade([subs], folder / f"grades-{count}-{jobs}.csv", lectures_dir=lectures,
                        lecture="03", jobs=jobs, progress=False)
        wall, cpu = time.perf_counter() - started, _cpu() - used
    return wall, entries, memory.peak_kib / 1024, cpu


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=50, help="submissions in the batch")
    parser.add_argument("--jobs", type=int, default=None, help="default: the number of cores")
    parser.add_argument("--course", choices=["course", "fixture"], default="course",
                        help="lecture 3 of the course, or of the tests' small course")
    args = parser.parse_args(argv)
    from robodyn.checking.sandbox import detect

    jobs = args.jobs or len(os.sched_getaffinity(0))
    folder = Path(tempfile.mkdtemp(prefix="robodyn-bench-grading-"))
    try:
        lectures, nb = course_and_notebook(args.course, folder / "course")
        sandbox = detect()
        print(f"lecture 3 of the {'course' if args.course == 'course' else 'test course'}; "
              f"sandbox: {sandbox.mode}; {len(os.sched_getaffinity(0))} cores")
        # one at a time: the server's start apart, then the time per submission (the first
        # batch also fills the grader's bytecode cache, which the baseline then uses too)
        wall1, entries1, _, cpu1 = grade_batch(lectures, nb, 1, 1, folder)
        wall4, entries4, _, cpu4 = grade_batch(lectures, nb, 6, 1, folder)
        own, with_nbclient, own_cpu = own_run(nb, folder)
        print(f"the notebook's own run in a fresh kernel: {own:6.2f} s, {own_cpu:.2f} s of CPU "
              f"(the cells and their replies only; nbclient, keeping every output: "
              f"{with_nbclient:.2f} s)")
        per, per_cpu = (wall4 - wall1) / 5, (cpu4 - cpu1) / 5
        server = wall1 - per
        scores = {e["score"] for e in entries1 + entries4}
        print(f"grader, one at a time: {per:6.2f} s per submission, {per - own:+.2f} s beyond "
              f"the notebook's own run (goal: at most +1.5 s); {per_cpu:.2f} s of CPU, "
              f"{per_cpu - own_cpu:+.2f} s beyond its own; the worker server starts in "
              f"{server:.2f} s and {cpu1 - per_cpu:.2f} s of CPU, once per batch (scores "
              f"{sorted(scores)})")
        timing = entries4[-1].get("timing", {})
        parts = ", ".join(f"{k} {v:.2f} s" for k, v in timing.items() if k != "worker_peak_mb")
        print(f"  inside a worker: {parts}; worker peak {timing.get('worker_peak_mb', 0):.0f} "
              f"MiB")
        wall, entries, peak, cpu = grade_batch(lectures, nb, args.count, jobs, folder)
        graded = sum(e["status"] == "graded" for e in entries)
        print(f"batch of {args.count} at --jobs {jobs}: {wall:6.1f} s, "
              f"{wall / args.count:.2f} s per submission ({args.count / wall * 60:.1f} per "
              f"minute), {cpu / args.count:.2f} s of CPU each, {graded} graded; peak memory "
              f"{peak:.0f} MiB (PSS of the grader and all under it)")
        # the scaling: the batch's rate beside one at a time, and the most jobs can give
        print(f"  {per / (wall / args.count):.2f}x the rate of one at a time, with {jobs} jobs "
              f"on {len(os.sched_getaffinity(0))} cores (the ideal: "
              f"{min(jobs, len(os.sched_getaffinity(0)))}x)")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
