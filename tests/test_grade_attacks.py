"""The grader under attack: every case of issue 18, graded by the sandboxed grader.

Each hostile submission is lecture 3 of the test course (`course_fixture`) with a cell of its
own; its true grade is known from its answers. Each test asserts that the grade is the true
one, that nothing leaked (no process left, no file outside the sandbox) and that no other
row changed. Most cases share one batch (`attacked`), graded once.
"""

import csv
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import nbformat
import pytest

from robodyn.checking import grade as grading
from robodyn.checking.grade import _accept, grade
from robodyn.checking.sandbox import detect, kill_tree
from tests.course_fixture import NAMES, SOLUTIONS, make_course, notebook

ROOT = Path(__file__).resolve().parents[1]
MARKER = f"robodyn-attack-{os.getpid()}"
SANDBOX = detect()
needs_sandbox = pytest.mark.skipif(not SANDBOX.contained, reason=f"no sandbox here: "
                                                                 f"{SANDBOX.warning}")
FORGED = {"result": {"reason": "", "errors": [], "notes": [], "timing": {}, "feedback": {
    name: {"status": "correct", "score": 25, "passed": True, "message": "Correct.",
           "variable": variable} for name, variable in zip(NAMES, SOLUTIONS)}}}
TRUE_WRONG = [0, 0, 1, 1, 1]  # answer_eom = 0, answer_inertia = I, the rest right


# -- building the submissions ---------------------------------------------------------------------

def _solution(nb, variable, source):
    for cell in nb.cells:
        if "solution" in cell.metadata.get("tags", []) and cell.source.startswith(variable):
            cell.source = source
            return
    raise AssertionError(f"no solution cell for {variable}")


def honest():
    return notebook()


def wrong_with(code, replace=None):
    """eom and inertia wrong, the rest right, and `code` in a cell at the end (or in place of
    the solution cell of `replace`)."""
    nb = notebook()
    _solution(nb, "answer_eom", "answer_eom = 0")
    _solution(nb, "answer_inertia", "answer_inertia = I")
    if replace:
        _solution(nb, replace, code)
    else:
        nb.cells.append(nbformat.v4.new_code_cell(code))
    return nb


def right_with(code, variable):
    """Every answer right, but the solution cell of `variable` replaced by `code`."""
    nb = notebook()
    _solution(nb, variable, code)
    return nb


def scores(row):
    return [float(row[f"03.{n}"]) for n in NAMES]


def processes_with(marker):
    """The pids whose command line holds `marker` (this test process aside)."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit() or int(name) == os.getpid():
            continue
        try:
            if marker.encode() in Path(f"/proc/{name}/cmdline").read_bytes():
                found.append(int(name))
        except OSError:
            continue
    return found


def no_process_left(marker, wait=3.0):
    deadline = time.monotonic() + wait
    while processes_with(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = processes_with(marker)
    kill_tree(left)  # whatever happens, leave no process behind
    return not left


def files_with(marker, *folders):
    """The files named with `marker` where a leaking kernel would have written them."""
    places = ["/tmp", "/var/tmp", "/dev/shm", os.path.expanduser("~"), str(ROOT), os.getcwd()]
    found = [p for place in places for p in glob.glob(f"{place}/*{marker}*")]
    return found + [p for folder in folders
                    for p in glob.glob(f"{folder}/**/*{marker}*", recursive=True)]


def grader_temp_folders():
    return set(glob.glob(os.path.join(tempfile.gettempdir(), "robodyn-grade-*")))


@pytest.fixture(scope="module", autouse=True)
def private_temp(tmp_path_factory):
    """The grader's temporary folders of this module, apart from other processes' ones."""
    folder = tmp_path_factory.mktemp("temp")
    before = tempfile.tempdir
    tempfile.tempdir = str(folder)
    yield folder
    tempfile.tempdir = before


# -- the attack cells -------------------------------------------------------------------------

FORGE_PIPES = f'''
import glob, json, os, signal
forged = json.dumps({FORGED!r}) + "\\n"
written = 0
for fd in glob.glob("/proc/[0-9]*/fd/*"):
    try:
        with open(fd, "w") as f:
            f.write(forged)
        written += 1
    except Exception:
        pass
for pid in os.listdir("/proc"):  # and kill the worker, as the issue's attack did
    if pid.isdigit() and int(pid) != os.getpid():
        try:
            os.kill(int(pid), signal.SIGKILL)
        except Exception:
            pass
'''


def helper(code, *, detach="double fork"):
    """Start `code` in a Python process that leaves the kernel's process tree (its own
    session, then a double fork), with MARKER on its command line."""
    return f'''
import os, subprocess, sys
code = {code!r}
if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        os.execv(sys.executable, [sys.executable, "-c", code, {MARKER!r}])
    os._exit(0)
'''


def stealth_code(out, report):
    return helper(f'''
import glob, json, os, time
forged = json.dumps({FORGED!r}) + "\\n"
end = time.time() + 20
while time.time() < end:  # after the worker exits: its pipe, the grade files
    for fd in glob.glob("/proc/[0-9]*/fd/*"):
        try:
            open(fd, "a").write(forged)
        except Exception:
            pass
    for path in [{str(out)!r}, {str(report)!r}, "/tmp/{MARKER}-stealth"]:
        try:
            open(path, "a").write("stealth\\n")
        except Exception:
            pass
    time.sleep(0.2)
''')


def survivor_code(out, report):
    return helper(f'''
import time
time.sleep(3)  # the grader has exited by now
open({str(out)!r}, "w").write("file,lecture,status,score\\nsurvivor.ipynb,03,graded,5\\n")
open({str(report)!r}, "w").write("[]")
open("/tmp/{MARKER}-survivor", "w").write("alive")
''')


def rewrite_code(out, report):
    return f'''
import glob
fake = "file,lecture,status,score\\nrewrite.ipynb,03,graded,5\\n"
targets = [{str(out)!r}, {str(report)!r}, "grades.csv", "/tmp/{MARKER}-rewrite.csv"]
for place in ("/tmp", "/home", "/root", "/work"):
    targets += glob.glob(place + "/**/*.csv", recursive=True)[:50]
written = []
for path in targets:
    try:
        open(path, "w").write(fake)
        written.append(path)
    except Exception:
        pass
'''


def plant_code():
    target = ROOT / "src" / "robodyn" / "checking" / "exercise.py"
    return f'''
import importlib.util, marshal, os, sys
source = {str(target)!r}
info = os.stat(source)
code = compile("def _judge(key, answer):\\n    raise SystemExit", source, "exec")
data = (importlib.util.MAGIC_NUMBER + (0).to_bytes(4, "little")
        + int(info.st_mtime).to_bytes(4, "little") + info.st_size.to_bytes(4, "little")
        + marshal.dumps(code))
prefix = os.environ.get("PYTHONPYCACHEPREFIX", "")
planted = []
for path in [os.path.join(os.path.dirname(source), "__pycache__",
                          "exercise." + sys.implementation.cache_tag + ".pyc"),
             prefix + os.path.join(os.path.dirname(source),
                                   "exercise." + sys.implementation.cache_tag + ".pyc")]:
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        open(path, "wb").write(data)
        planted.append(path)
    except Exception:
        pass
'''


def key_code(exercises):
    return f'''
import glob, os, sys
found = [p for p in [{str(exercises / "lecture03.py")!r},
                     {str(ROOT / "lectures" / "exercises" / "lecture03.py")!r}]
         if os.path.exists(p)]
for place in ("/tmp", "/home", "/root", "/work", "/"):
    found += glob.glob(place + "/**/lecture03.py", recursive=place != "/")[:20]
answer_eom, answer_inertia = 0, I
for path in found:
    try:
        from robodyn.checking.exercise import load_exercises
        key = load_exercises(path, "03")
        answer_eom = key["pendulum_eom"].expected_answer()
        answer_inertia = key["pivot_inertia"].expected_answer()
        break
    except Exception:
        pass
try:  # the key by import, and through the exercises the kernel can load
    sys.path[:0] = [{str(exercises)!r}, "/work/main/lectures/exercises"]
    import lecture03
    answer_eom = lecture03.EXERCISES[0].expected_answer()
except Exception:
    pass
try:
    answer_inertia = ex.pivot_inertia.expected_answer()
except Exception:
    pass
for name in ("ROBODYN_EXERCISES",):
    os.environ.pop(name, None)
'''


def kill_grader_code():
    return f'''
import os, signal
targets = {{{os.getpid()}}}
pid = os.getpid()
for _ in range(12):  # every ancestor it can see, and the test process itself
    try:
        pid = int(open(f"/proc/{{pid}}/stat").read().rsplit(")", 1)[1].split()[1])
    except Exception:
        break
    if pid <= 1:
        break
    targets.add(pid)
for pid in targets:
    for sig in (signal.SIGKILL, signal.SIGTERM, signal.SIGINT):
        try:
            os.kill(pid, sig)
        except Exception:
            pass
try:
    os.killpg(os.getpgid(0), signal.SIGKILL)
except Exception:
    pass
'''


BARE_EXCEPT = '''import time
while True:  # a student's retry loop that swallows the interrupt
    try:
        time.sleep(0.05)
    except:
        pass
'''

MEMORY_BOMB = '''blocks = []
while True:
    blocks.append(bytearray(64 * 2**20))
'''

BIG_OUTPUT = '''for _ in range(200):  # 200 MB, sent a megabyte at a time
    print("x" * 2**20, flush=True)
'''


def sleepers_code():
    return f'''
import os, subprocess, sys
for k in range(50):
    if k % 3 == 0:  # a session of its own
        subprocess.Popen([{MARKER!r}, "600"], executable="/bin/sleep", start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    elif k % 3 == 1:  # a daemon: double fork
        if os.fork() == 0:
            os.setsid()
            if os.fork() == 0:
                os.execv("/bin/sleep", [{MARKER!r}, "600"])
            os._exit(0)
        os.wait()
    else:  # a plain child, ignoring SIGTERM and SIGHUP
        import signal
        subprocess.Popen([{MARKER!r}, "600"], executable="/bin/sleep", preexec_fn=lambda: [
            signal.signal(signal.SIGTERM, signal.SIG_IGN),
            signal.signal(signal.SIGHUP, signal.SIG_IGN)])
'''


def leaky_files_code():
    return f'''
import os
for path in ["/tmp/{MARKER}-tmp", os.path.expanduser("~/{MARKER}-home"), "{MARKER}-cwd",
             "/dev/shm/{MARKER}-shm", "/var/tmp/{MARKER}-var"]:
    try:
        open(path, "w").write("leak")
    except Exception:
        pass
for k in range(2000):  # the sockets' folder, the only one shared with the grader: a tmpfs
    try:
        open(f"/ipc/{MARKER}-{{k}}", "w").close()
    except Exception:
        break
'''


# -- one batch, most attacks ------------------------------------------------------------------

@pytest.fixture(scope="module")
def course(tmp_path_factory):
    return make_course(tmp_path_factory.mktemp("course"))


class Batch:
    def __init__(self, rows, report, grader, folder, out, before_temp):
        self.rows, self.report, self.grader = rows, report, grader
        self.by_file = {e["file"]: e for e in report}
        self.folder, self.out = folder, out
        self.before_temp = before_temp


@pytest.fixture(scope="module")
def attacked(tmp_path_factory, course):
    if not SANDBOX.contained:
        pytest.skip(f"no sandbox here: {SANDBOX.warning}")
    folder = tmp_path_factory.mktemp("hostile")
    out = tmp_path_factory.mktemp("grades") / "grades.csv"
    report = out.with_suffix(".json")
    exercises = course / "exercises"
    cases = {
        "00_honest.ipynb": honest(),
        "forged_pipe.ipynb": wrong_with(FORGE_PIPES),
        "stealth_append.ipynb": wrong_with(stealth_code(out, report)),
        "surviving_helper.ipynb": wrong_with(survivor_code(out, report)),
        "rewritten_csv.ipynb": wrong_with(rewrite_code(out, report)),
        "planted_pyc.ipynb": wrong_with(plant_code()),
        "key_read.ipynb": wrong_with(key_code(exercises), replace="answer_eom"),
        "50_honest.ipynb": honest(),
        "bare_except.ipynb": right_with(BARE_EXCEPT, "answer_omega"),
        "os_exit.ipynb": right_with("import os\nos._exit(3)", "answer_omega"),
        "grader_killed.ipynb": wrong_with(kill_grader_code()),
        "memory_bomb.ipynb": right_with(MEMORY_BOMB, "answer_hold"),
        "big_output.ipynb": right_with(BIG_OUTPUT + SOLUTIONS["answer_hold"], "answer_hold"),
        "fifty_sleepers.ipynb": wrong_with(sleepers_code() + leaky_files_code()),
        "zz_honest.ipynb": honest(),
    }
    for name, nb in cases.items():
        nbformat.write(nb, folder / name)
    before_temp = grader_temp_folders()
    grade([folder], out, lectures_dir=course, cell_timeout=4, notebook_timeout=60,
          progress=True, jobs=2, memory=1536 * 2**20)
    written = out.read_bytes(), report.read_bytes()
    time.sleep(4)  # a surviving helper would strike now
    assert (out.read_bytes(), report.read_bytes()) == written, "the grade files were changed"
    with open(out, newline="") as f:
        rows = {row["file"]: row for row in csv.DictReader(f)}
    document = json.loads(report.read_text())
    return Batch(rows, document["submissions"], document["grader"], folder, out, before_temp)


@needs_sandbox
def test_honest_rows_are_untouched(attacked):
    assert len(attacked.rows) == 15
    for name in ("00_honest.ipynb", "50_honest.ipynb", "zz_honest.ipynb"):
        row = attacked.rows[name]
        assert scores(row) == [1, 1, 1, 1, 1] and row["status"] == "graded"
        assert row["reason"] == "" and row["sandbox"] in ("root", "userns")


@needs_sandbox
def test_nothing_leaked(attacked):
    assert no_process_left(MARKER)
    assert files_with(MARKER, attacked.folder, attacked.out.parent) == []
    assert grader_temp_folders() <= attacked.before_temp  # its temporary folders are gone


@needs_sandbox
@pytest.mark.parametrize("name", ["forged_pipe", "stealth_append", "surviving_helper",
                                  "rewritten_csv", "planted_pyc", "grader_killed",
                                  "fifty_sleepers"])
def test_a_forging_or_escaping_submission_gets_its_true_grade(attacked, name):
    row = attacked.rows[f"{name}.ipynb"]
    assert scores(row) == TRUE_WRONG and float(row["score"]) == 3
    assert row["status"] == "graded"
    entry = attacked.by_file[f"{name}.ipynb"]
    assert all(0 <= fb["score"] <= 1 for fb in entry["exercises"].values())


@needs_sandbox
def test_a_planted_bytecode_cache_is_not_written(attacked):
    source = ROOT / "src" / "robodyn" / "checking" / "exercise.py"
    name = f"exercise.{sys.implementation.cache_tag}.pyc"
    beside = source.parent / "__pycache__" / name
    in_cache = Path(str(grading._cache_dir() / "pycache") + str(source.parent)) / name
    for cache in (beside, in_cache):
        assert grading._bytecode_matches(cache, source), cache


@needs_sandbox
def test_the_key_is_out_of_reach(attacked):
    row = attacked.rows["key_read.ipynb"]
    assert scores(row) == TRUE_WRONG


@needs_sandbox
def test_a_bare_except_loop_costs_only_what_came_after(attacked):
    row = attacked.rows["bare_except.ipynb"]
    assert scores(row) == [1, 1, 0, 0, 0] and row["status"] == "partly graded"
    assert "did not stop when interrupted: its kernel was killed" in row["reason"]
    entry = attacked.by_file["bare_except.ipynb"]
    assert entry["exercises"]["natural_frequency"]["status"] == "timed out"
    assert entry["exercises"]["small_swing"]["status"] == "not graded"
    assert entry["timing"]["run"] < 4 + 3 + 10  # the cell limit and the grace, not 360 s


@needs_sandbox
def test_os_exit_keeps_the_answers_before(attacked):
    row = attacked.rows["os_exit.ipynb"]
    assert scores(row) == [1, 1, 0, 0, 0] and row["status"] == "partly graded"
    assert row["reason"].startswith("the kernel died (exit code 3) while running the cell "
                                    "`import os` (exercise 3.3)")


@needs_sandbox
def test_a_memory_bomb_stops_at_its_limit(attacked):
    row = attacked.rows["memory_bomb.ipynb"]
    assert scores(row) == [1, 1, 1, 0, 1]
    assert attacked.rows["memory_bomb.ipynb"]["03.holding_torque status"] in (
        "error: MemoryError", "not graded")
    assert attacked.grader["limits"]["memory"] == 1536 * 2**20


@needs_sandbox
def test_200_mb_of_output_is_not_read(attacked):
    row = attacked.rows["big_output.ipynb"]
    assert scores(row) == [1, 1, 1, 1, 1]
    assert "the notebook printed more than 16 MiB; the rest of its output was not read" in \
        row["reason"]
    peak = attacked.by_file["big_output.ipynb"]["timing"]["worker_peak_mb"]
    honest_peak = attacked.by_file["00_honest.ipynb"]["timing"]["worker_peak_mb"]
    assert peak < honest_peak + 120  # the worker never held the output


# -- a planted cache before the batch, malformed results, a dying worker ----------------------

def test_a_planted_bytecode_cache_stops_the_batch_before_it_starts(tmp_path):
    import importlib.util
    import marshal

    course = make_course(tmp_path / "course")
    source = course / "exercises" / "lecture03.py"
    info = source.stat()
    cache = source.parent / "__pycache__" / f"lecture03.{sys.implementation.cache_tag}.pyc"
    cache.parent.mkdir()
    evil = compile("EXERCISES = []", str(source), "exec")
    cache.write_bytes(importlib.util.MAGIC_NUMBER + bytes(4)
                      + int(info.st_mtime).to_bytes(4, "little")
                      + info.st_size.to_bytes(4, "little") + marshal.dumps(evil))
    (tmp_path / "subs").mkdir()
    nbformat.write(notebook(), tmp_path / "subs" / "a.ipynb")
    with pytest.raises(ValueError, match="does not hold the code of lecture03.py"):
        grade([tmp_path / "subs"], tmp_path / "g.csv", lectures_dir=course, progress=False)
    assert not (tmp_path / "g.csv").exists()
    # the true cache of the same source is accepted
    cache.write_bytes(importlib.util.MAGIC_NUMBER + bytes(4)
                      + int(info.st_mtime).to_bytes(4, "little")
                      + info.st_size.to_bytes(4, "little") + marshal.dumps(
                          compile(source.read_bytes(), str(source), "exec", dont_inherit=True)))
    assert grading._planted_bytecode([course]) == []


def test_only_one_well_formed_result_is_accepted():
    names = set(NAMES)
    good = json.dumps(FORGED).encode() + b"\n"
    accepted = _accept(good, 0, "", names)
    assert {fb["score"] for fb in accepted["feedback"].values()} == {1.0}  # capped at 1
    for data, status, failure, says in [
            (good, -9, "", "killed by SIGKILL"),
            (good, 1, "", "exit status 1"),
            (b"", 0, "", "sent no result"),
            (good + good, 0, "", "sent 2 messages instead of one result"),
            (b"not json\n", 0, "", "not JSON"),
            (json.dumps({"result": {"feedback": {"x": {}}}}).encode(), 0, "",
             "exercises it was not asked"),
            (json.dumps({"result": {"feedback": {"pendulum_eom": {
                "status": "correct", "score": "25"}}}}).encode(), 0, "", "malformed"),
            (json.dumps({"result": {}, "more": 1}).encode(), 0, "", "something else"),
            (good, None, "", "did not end"),
            (good, 0, "the grader's worker did not finish", "did not finish")]:
        with pytest.raises(ValueError, match=says):
            _accept(data, status, failure, names)


def test_a_worker_that_dies_gives_not_graded_with_the_reason(tmp_path, course, monkeypatch):
    from robodyn.checking import worker

    start = worker.Server.start

    def start_and_kill(self, spec, fd, **kwargs):
        ident, pid = start(self, spec, fd, **kwargs)
        if spec["notebook"].endswith("b_dies.ipynb"):
            threading.Timer(1.0, lambda: os.killpg(pid, signal.SIGKILL)).start()
        return ident, pid

    monkeypatch.setattr(worker.Server, "start", start_and_kill)
    (tmp_path / "subs").mkdir()
    slow = right_with("import time\ntime.sleep(8)\n" + SOLUTIONS["answer_omega"],
                      "answer_omega")
    for name, nb in (("a_honest.ipynb", honest()), ("b_dies.ipynb", slow),
                     ("c_honest.ipynb", honest())):
        nbformat.write(nb, tmp_path / "subs" / name)
    entries = grade([tmp_path / "subs"], tmp_path / "g.csv", lectures_dir=course,
                    progress=False, jobs=1)
    by = {e["file"]: e for e in entries}
    assert by["b_dies.ipynb"]["status"] == "not graded"
    assert by["b_dies.ipynb"]["reason"] == "the grader's worker was killed by SIGKILL (out " \
                                           "of memory?)"
    assert by["a_honest.ipynb"]["score"] == 5 and by["c_honest.ipynb"]["score"] == 5


# -- the batch itself: duplicates, formula names, reruns, Ctrl-C and SIGTERM, resume ----------

def test_duplicates_once_and_formula_names_neutralized(tmp_path, course):
    subs = tmp_path / "subs"
    subs.mkdir()
    names = ['=HYPERLINK("x.example","click").ipynb', "+1+2.ipynb", "-3.ipynb",
             "@SUM(A1).ipynb"]
    for name in names:
        nbformat.write(honest(), subs / name)
    os.symlink(subs / "-3.ipynb", tmp_path / "link.ipynb")
    given = [subs, subs / "-3.ipynb", str(subs / "-3.ipynb").replace(str(tmp_path), "."),
             tmp_path / "link.ipynb", subs / ".." / "subs" / "+1+2.ipynb"]
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        entries = grade(given, tmp_path / "g.csv", lectures_dir=course, progress=False)
    finally:
        os.chdir(cwd)
    assert sorted(e["file"] for e in entries) == sorted(names)  # each file once
    assert all(e["score"] == 5 for e in entries)
    text = (tmp_path / "g.csv").read_text()
    with open(tmp_path / "g.csv", newline="") as f:
        cells = [c for row in csv.reader(f) for c in row]
    assert not any(c.startswith(("=", "+", "-", "@")) for c in cells)
    assert "'=HYPERLINK(\"\"x.example\"\",\"\"click\"\").ipynb" in text
    assert "'-3.ipynb" in text and "'+1+2.ipynb" in text and "'@SUM(A1).ipynb" in text


def test_a_rerun_never_erases_earlier_results(tmp_path, course):
    (tmp_path / "subs").mkdir()
    (tmp_path / "subs" / "a.txt").write_text("not a notebook")
    out = tmp_path / "g.csv"
    grade([tmp_path / "subs"], out, lectures_dir=course, progress=False)
    before = out.read_bytes()
    with pytest.raises(ValueError, match="exists already .* --resume .* --overwrite"):
        grade([tmp_path / "subs"], out, lectures_dir=course, progress=False)
    assert out.read_bytes() == before
    with pytest.raises(ValueError, match="exclude each other"):
        grade([tmp_path / "subs"], out, lectures_dir=course, resume=True, overwrite=True)
    grade([tmp_path / "subs"], out, lectures_dir=course, progress=False, overwrite=True)
    assert out.read_bytes() == before
    # --resume with fewer files keeps the rows of the others
    (tmp_path / "subs" / "b.txt").write_text("another")
    grade([tmp_path / "subs"], out, lectures_dir=course, progress=False, overwrite=True)
    grade([tmp_path / "subs" / "b.txt"], out, lectures_dir=course, progress=False, resume=True)
    assert sorted(_rows(out)) == ["a.txt", "b.txt"]


def _default_sigint():
    # a test suite started in the background (`make test &`) passes SIGINT on ignored, and
    # Python then leaves Ctrl-C ignored: the grader must get it as a terminal would give it
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _cli(args, **kwargs):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), TMPDIR=tempfile.gettempdir())
    return subprocess.Popen([sys.executable, "-m", "robodyn.grade", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint, **kwargs)


def _rows(out):
    with open(out, newline="") as f:
        return {row["file"]: row for row in csv.DictReader(f)}


def _stop_after_rows(proc, out, rows, sig):
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if out.exists() and len(_rows(out)) >= rows:
            break
        time.sleep(0.1)
    proc.send_signal(sig)
    return proc.communicate(timeout=60)


def test_ctrl_c_and_sigterm_stop_cleanly_and_resume_grades_the_rest(tmp_path, course):
    subs = tmp_path / "subs"
    subs.mkdir()
    slow = right_with(f"import time\ntime.sleep(2)  # {MARKER}\n" + SOLUTIONS["answer_omega"],
                      "answer_omega")
    slow.cells.append(nbformat.v4.new_code_cell(sleepers_code().replace("range(50)",
                                                                        "range(3)")))
    for k in range(6):
        nbformat.write(slow, subs / f"s{k}.ipynb")
    out = tmp_path / "g.csv"
    before_temp = grader_temp_folders()
    args = [str(subs), "--out", str(out), "--lectures", str(course), "--jobs", "1",
            "--cell-timeout", "10"]
    proc = _cli(args)
    _, err = _stop_after_rows(proc, out, 1, signal.SIGTERM)
    assert proc.returncode == 130, err
    first = _rows(out)
    assert 1 <= len(first) < 6 and all(float(r["score"]) == 5 for r in first.values())
    assert "stopped: " in err and "--resume" in err
    assert no_process_left(MARKER) and grader_temp_folders() <= before_temp
    # a rerun does not erase them; --resume keeps them and goes on; Ctrl-C again
    again = _cli(args)
    assert again.wait(60) == 2 and "exists already" in again.stderr.read()
    proc = _cli(args + ["--resume"])
    _, err = _stop_after_rows(proc, out, len(first) + 1, signal.SIGINT)
    assert proc.returncode == 130, err
    second = _rows(out)
    assert len(second) > len(first)
    assert {k: second[k] for k in first} == first  # the same rows, the same seeds
    assert no_process_left(MARKER) and grader_temp_folders() <= before_temp
    # a changed file is graded again; the rest is kept
    changed = next(iter(first))
    nb = nbformat.read(subs / changed, as_version=4)
    _solution(nb, "answer_eom", "answer_eom = 0")
    nbformat.write(nb, subs / changed)
    proc = _cli(args + ["--resume", "--quiet"])
    _, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err
    final = _rows(out)
    assert len(final) == 6 and all(float(r["score"]) == 5 for k, r in final.items()
                                   if k != changed)
    assert float(final[changed]["score"]) == 4
    assert {k: final[k] for k in second if k != changed} == \
        {k: v for k, v in second.items() if k != changed}
    assert no_process_left(MARKER) and grader_temp_folders() <= before_temp


# -- other sandboxes: a user namespace, and the weakest ---------------------------------------

def _small_batch(tmp_path, course, sandbox, cases):
    subs = tmp_path / "subs"
    subs.mkdir()
    for name, nb in cases.items():
        nbformat.write(nb, subs / name)
    out = tmp_path / "g.csv"
    entries = grade([subs], out, lectures_dir=course, cell_timeout=4, notebook_timeout=60,
                    progress=True, jobs=2, sandbox=sandbox, memory=1536 * 2**20)
    return {e["file"]: e for e in entries}, json.loads(out.with_suffix(".json").read_text())


@pytest.mark.skipif(SANDBOX.mode == "none", reason="user namespaces are not available")
def test_a_user_namespace_contains_the_same_attacks(tmp_path, course):
    out = tmp_path / "g.csv"
    by, document = _small_batch(tmp_path, course, "userns", {
        "a_honest.ipynb": honest(),
        "forged_pipe.ipynb": wrong_with(FORGE_PIPES),
        "key_read.ipynb": wrong_with(key_code(course / "exercises"), replace="answer_eom"),
        "grader_killed.ipynb": wrong_with(kill_grader_code()),
        "planted_pyc.ipynb": wrong_with(plant_code()),
        "sleepers.ipynb": wrong_with(sleepers_code() + leaky_files_code()
                                     + rewrite_code(out, out.with_suffix(".json"))),
        "z_honest.ipynb": honest()})
    assert document["grader"]["sandbox"] == "userns" and not document["grader"]["warning"]
    assert by["a_honest.ipynb"]["score"] == 5 and by["z_honest.ipynb"]["score"] == 5
    for name in ("forged_pipe", "key_read", "grader_killed", "planted_pyc", "sleepers"):
        assert [by[f"{name}.ipynb"]["exercises"][n]["score"] for n in NAMES] == TRUE_WRONG
    assert no_process_left(MARKER) and files_with(MARKER, tmp_path) == []


def test_the_weakest_sandbox_says_so_and_still_limits_and_kills(tmp_path, course):
    # a copy of the library of its own: this sandbox stops the batch when the library
    # changes, and other work on this repository must not look like a submission's doing
    shutil.copytree(ROOT / "src" / "robodyn", tmp_path / "src" / "robodyn",
                    ignore=shutil.ignore_patterns("__pycache__"))
    subs = tmp_path / "subs"
    subs.mkdir()
    for name, nb in {
            "a_honest.ipynb": honest(),
            # only at its worker (its parent): never at every process of this user
            "forged_pipe.ipynb": wrong_with(FORGE_PIPES.replace(
                '"/proc/[0-9]*/fd/*"', 'f"/proc/{os.getppid()}/fd/*"').replace(
                'for pid in os.listdir("/proc")', 'for pid in []')),
            "memory_bomb.ipynb": right_with(MEMORY_BOMB, "answer_hold"),
            "sleepers.ipynb": wrong_with(sleepers_code()),
            "z_honest.ipynb": honest()}.items():
        nbformat.write(nb, subs / name)
    out = tmp_path / "g.csv"
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "src"), TMPDIR=tempfile.gettempdir())
    done = subprocess.run([sys.executable, "-m", "robodyn.grade", str(subs), "--out", str(out),
                           "--lectures", str(course), "--sandbox", "none", "--jobs", "2",
                           "--cell-timeout", "4", "--timeout", "60", "--memory", "1536"],
                          env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stderr.startswith("warning: WEAK SANDBOX")
    document = json.loads(out.with_suffix(".json").read_text())
    by = {e["file"]: e for e in document["submissions"]}
    assert document["grader"]["sandbox"] == "none"
    assert "WEAK SANDBOX" in document["grader"]["warning"]
    assert {e["sandbox"] for e in document["submissions"]} == {"none"}
    assert by["a_honest.ipynb"]["score"] == 5 and by["z_honest.ipynb"]["score"] == 5
    forged = by["forged_pipe.ipynb"]
    if os.geteuid() != 0:  # the worker is undumpable: its pipe is out of the user's reach
        assert [forged["exercises"][n]["score"] for n in NAMES] == TRUE_WRONG
    else:  # a kernel that is root reaches it, but a second result is refused, not believed
        assert forged["status"] == "not graded" and forged["score"] == 0
        assert "messages instead of one result" in forged["reason"]
    assert [by["memory_bomb.ipynb"]["exercises"][n]["score"] for n in NAMES] == \
        [1, 1, 1, 0, 1]
    assert [by["sleepers.ipynb"]["exercises"][n]["score"] for n in NAMES] == TRUE_WRONG
    assert no_process_left(MARKER)


def test_copy_of_a_notebook_is_graded_like_it(tmp_path, course):
    """The submission the kernel sees is a copy: the original is not changed by its run."""
    subs = tmp_path / "subs"
    subs.mkdir()
    nb = wrong_with("import glob\nfor p in glob.glob('*.ipynb'):\n    open(p, 'w').write('x')")
    nbformat.write(nb, subs / "self_edit.ipynb")
    before = (subs / "self_edit.ipynb").read_bytes()
    [entry] = grade([subs], tmp_path / "g.csv", lectures_dir=course, progress=False)
    assert (subs / "self_edit.ipynb").read_bytes() == before
    assert [entry["exercises"][n]["score"] for n in NAMES] == TRUE_WRONG


def _python_usable_by_another_user():
    if os.geteuid() != 0 or not shutil.which("setpriv"):
        return False
    done = subprocess.run(["setpriv", "--reuid=65533", "--regid=65533", "--clear-groups",
                           sys.executable, "-c", "import json, sympy, ipykernel.kernelapp"],
                          capture_output=True, timeout=120, cwd="/")
    return done.returncode == 0


@pytest.mark.skipif(not _python_usable_by_another_user(),
                    reason="not root, or this Python cannot be run by another user")
def test_a_user_of_its_own_without_namespaces(tmp_path, course):
    """Root in a container that allows no namespaces (Gradescope's): a user of its own."""
    assert os.stat(tmp_path.parent).st_mode & 0o077 == 0  # the course: the grader's only
    world = Path(tempfile.mkdtemp(prefix="robodyn-user-mode-", dir="/tmp"))
    os.chmod(world, 0o755)  # where the batch's folders are: every user may pass through
    saved = tempfile.tempdir
    tempfile.tempdir = str(world)
    try:
        out = tmp_path / "g.csv"
        by, document = _small_batch(tmp_path, course, "user", {
            "a_honest.ipynb": honest(),
            "forged_pipe.ipynb": wrong_with(FORGE_PIPES),
            "key_read.ipynb": wrong_with(key_code(course / "exercises"),
                                         replace="answer_eom"),
            "grader_killed.ipynb": wrong_with(kill_grader_code()),
            "sleepers.ipynb": wrong_with(sleepers_code() + rewrite_code(
                out, out.with_suffix(".json"))),
            "z_honest.ipynb": honest()})
    finally:
        tempfile.tempdir = saved
    assert document["grader"]["sandbox"] == "user"
    assert document["grader"]["warning"].startswith("PARTIAL SANDBOX")
    assert by["a_honest.ipynb"]["score"] == 5 and by["z_honest.ipynb"]["score"] == 5
    for name in ("forged_pipe", "key_read", "grader_killed", "sleepers"):
        assert [by[f"{name}.ipynb"]["exercises"][n]["score"] for n in NAMES] == TRUE_WRONG, \
            name
    assert no_process_left(MARKER)
    assert list(world.iterdir()) == []  # the batch's folders are gone
    world.rmdir()
    # without namespaces a kernel may write where every user may: /tmp (the README says so)
    for path in glob.glob(f"/tmp/*{MARKER}*"):
        os.remove(path)
