"""The grader's worker: one submission run in a sandboxed kernel, its answers checked.

The batch grader (`robodyn.checking.grade`) starts one *server* per batch (``python -m
robodyn.checking.worker --serve FD``), which imports the grader's library, jupyter_client and
sympy once and then forks a fresh *worker* for every submission (a fork costs milliseconds;
a fresh interpreter with these imports, a second or two). A worker:

1. compiles the answer key (the course's exercise file, whose hash must be the one the batch
   started with) at this submission's fresh points, before any student code runs;
2. starts the kernel in the sandbox (`robodyn.checking.sandbox`), connected over unix sockets
   in a folder of its own, and defines one function of the grader's in it;
3. runs the notebook's code cells one by one, each with a time limit; with every cell's
   request goes a *user expression* that returns the answer variables as data (numbers and
   strings as text, sympy objects as ``srepr``, a function as its values at the grader's
   arguments). So the answers are taken after every cell: a later endless loop, a crash or a
   dead kernel costs only what came after. A cell that overruns is interrupted (SIGINT); one
   that does not stop within a few seconds gets its kernel killed, and the answers taken so
   far count;
4. kills the kernel's namespace (every process the submission started dies with it), then
   rebuilds the answers from the data without executing anything and checks them with its
   own key, in its own process;
5. sends one result (a JSON line) to the grader over a pipe that only the grader and this
   worker hold, and exits.

The notebook's outputs are not kept: what the kernel prints is counted (up to a limit, then
no longer read) and dropped.

Example:
    >>> from robodyn.checking.worker import encode_answers_source
    >>> "def __robodyn_grader_dump" in encode_answers_source(["answer_x"], {})
    True
"""

from __future__ import annotations

import ast
import json
import os
import select
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from . import sandbox as _sandbox

__all__ = ["encode_answers_source", "Server", "run"]

DUMP_NAME = "__robodyn_grader_dump"
_MAX_DUMP = 16 * 2**20  # characters of answers data one snapshot may send
_MAX_MESSAGE = 64 * 2**20  # bytes: a larger message from the kernel is dropped by zmq

# -- the kernel's side: one function, defined in the kernel, called after every cell ----------

_DUMP_SOURCE = r'''
def __robodyn_grader_dump(full=False, _names=NAMES, _calls=CALLS, _seen={}, _slow=set()):
    import json as _json
    import numbers as _numbers
    import time as _time
    import sympy as _sympy
    try:
        import numpy as _np
    except Exception:
        _np = None
    _missing = object()
    _immutable = (int, float, complex, str, bytes, bool, type(None), _sympy.Basic)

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
        values, started = [], _time.monotonic()
        for row in inputs:
            if _time.monotonic() - started > 10:
                return {"kind": "function", "error": "TooSlow", "at": list(row)}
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
    for name in _names:
        value = space.get(name, _missing)
        if value is _missing:
            if full or _seen.get(name, None) is not _missing:
                out[name] = {"kind": "missing"}
            _seen[name] = _missing
            continue
        if not full and _seen.get(name, _missing) is value and (
                isinstance(value, _immutable) or (name in _calls and callable(value))
                or name in _slow):
            continue  # unchanged since the last snapshot (a slow one: the last one tells)
        started = _time.monotonic()
        try:
            if name in _calls and callable(value) and not isinstance(
                    value, (_sympy.Basic, _sympy.MatrixBase)):
                out[name] = called(value, _calls[name])
            else:
                out[name] = enc(value)
        except Exception as exc:
            out[name] = {"kind": "other", "type": type(exc).__name__}
        if _time.monotonic() - started > 0.05:
            _slow.add(name)
        _seen[name] = value
    return _json.dumps(out)
'''


def encode_answers_source(names, calls):
    """The source of the grader's function in the kernel, for these answer variables and the
    arguments (plain numbers) at which function answers are called."""
    return (_DUMP_SOURCE.replace("NAMES", repr(sorted(names)), 1)
            .replace("CALLS", repr(dict(calls)), 1))


# -- the kernel, driven over its sockets -------------------------------------------------------

class _Outcome:
    def __init__(self, status, ename="", evalue="", expressions=None, elapsed=0.0):
        self.status, self.ename, self.evalue = status, ename, evalue
        self.expressions, self.elapsed = expressions or {}, elapsed


class Kernel:
    """One kernel in its sandbox, driven with the Jupyter protocol over unix sockets."""

    def __init__(self, spec, box):
        self.spec, self.box = spec, Path(box)
        self.proc = None
        self.output_bytes = 0
        self.output_stopped = False
        self.oversized = False
        self.ready = False
        self._stderr = b""

    # starting and stopping

    def start(self, startup_timeout):
        import zmq
        from jupyter_client.connect import write_connection_file
        from jupyter_client.session import Session

        spec = self.spec
        sandbox = _sandbox.Sandbox(spec["sandbox"], spec.get("unshare"))
        ipc = self.box / "ipc"
        ipc.mkdir(mode=0o700)
        root = self.box / "root"
        root.mkdir(mode=0o700)
        home = self.box / "home"
        uid = gid = 0
        if sandbox.separate_user:
            uid, gid = spec["uid"], spec["uid"]
        if sandbox.mode == "root":
            if getattr(self, "private_mounts", False):  # the sockets' folder: a small tmpfs
                _sandbox._mount("tmpfs", str(ipc), "tmpfs", _sandbox.MS_NOSUID |
                                _sandbox.MS_NODEV | _sandbox.MS_NOEXEC,
                                f"size=1m,nr_inodes=64,mode=0700,uid={uid},gid={gid}")
            os.chown(ipc, uid, gid)
        else:  # no namespaces: a folder of the grader's, the kernel's user's own
            home.mkdir(mode=0o700)
            if sandbox.mode == "user":
                os.chown(ipc, uid, gid)
                os.chown(home, uid, gid)
                os.chmod(self.box, 0o711)
        connection_file, info = write_connection_file(
            str(self.box / "connection.json"), transport="ipc", ip=str(ipc / "k"))
        self.info = info
        limits = spec["limits"]
        env = dict(spec["kernel_env"])
        copies = [[spec["notebook"], Path(spec["notebook"]).name]]
        if spec.get("mpl_cache") and Path(spec["mpl_cache"]).is_dir():
            copies.append([spec["mpl_cache"], ".config/matplotlib"])
        config = {"mode": sandbox.mode, "root": str(root), "ro": spec["ro"], "ipc": str(ipc),
                  "connection_file": connection_file, "uid": uid, "gid": gid,
                  "limits": limits, "env": env, "copy": copies, "home": str(home),
                  "argv": [spec["python"], "-m", "ipykernel_launcher", "-f",
                           "{connection_file}", "--HistoryManager.hist_file=:memory:",
                           "--IPKernelApp.log_level=CRITICAL"]}
        if not sandbox.contained:
            env.update(MPLCONFIGDIR=str(home / ".config" / "matplotlib"), TMPDIR=str(home))
        command = sandbox.command(spec["python"], config)
        if sandbox.contained and spec.get("setpriv"):  # `unshare` dies with this worker
            command = [spec["setpriv"], "--pdeathsig", "KILL", *command]
        self.proc = subprocess.Popen(command, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     cwd=str(self.box), close_fds=True,
                                     env={"PATH": os.environ.get("PATH", "/usr/bin:/bin"),
                                          "LANG": "C.UTF-8"})
        threading.Thread(target=self._read_stderr, daemon=True).start()
        self.session = Session(key=info["key"].encode(), signature_scheme=info[
            "signature_scheme"], username="grader")
        self.context = zmq.Context()
        self.context.setsockopt(zmq.MAXMSGSIZE, _MAX_MESSAGE)
        self.context.setsockopt(zmq.LINGER, 0)

        def url(port):
            return f"ipc://{info['ip']}-{info[port]}"

        self.shell = self.context.socket(zmq.DEALER)
        self.shell.connect(url("shell_port"))
        self.iopub = self.context.socket(zmq.SUB)
        self.iopub.setsockopt(zmq.MAXMSGSIZE, min(int(limits["output"]) + 2**16, _MAX_MESSAGE))
        self.iopub.setsockopt(zmq.SUBSCRIBE, b"")
        self.iopub.connect(url("iopub_port"))
        # a message over the size limit makes zmq drop the connection: seen here (and told
        # from a kernel's death by the kernel living on)
        self.monitor = self.iopub.get_monitor_socket(zmq.EVENT_DISCONNECTED)
        self._dropped = False
        deadline = time.monotonic() + startup_timeout
        while True:  # kernel_info until it answers
            msg_id = self.session.send(self.shell, "kernel_info_request", {})["header"]["msg_id"]
            got = self._reply(msg_id, min(1.0, max(0.05, deadline - time.monotonic())))
            if got is not None:
                self.ready = True
                break
            if not self.alive():
                raise RuntimeError(self.death())
            if time.monotonic() > deadline:
                raise RuntimeError(f"the kernel did not start within {startup_timeout:g} s")

    def _read_stderr(self):
        try:
            while True:
                chunk = self.proc.stderr.read1(4096) if hasattr(self.proc.stderr, "read1") \
                    else self.proc.stderr.read(4096)
                if not chunk:
                    return
                self._stderr = (self._stderr + chunk)[-4000:]
        except (OSError, ValueError):
            return

    def alive(self):
        return self.proc is not None and self.proc.poll() is None

    def death(self):
        """Why the kernel is gone: its exit status and the sandbox's own message, if any."""
        code = self.proc.poll() if self.proc else None
        line = next((x for x in reversed(self._stderr.decode(errors="replace").splitlines())
                     if x.startswith("robodyn sandbox:")), "")
        if line and not self.ready:  # once the kernel runs, its stderr is the student's
            return line[len("robodyn sandbox: "):]
        if code is None:
            return "the kernel stopped answering"
        if code < 0 or code > 128:
            number = -code if code < 0 else code - 128
            name = signal.Signals(number).name if number in signal.Signals._value2member_map_ \
                else f"signal {number}"
            why = {"SIGKILL": ": killed, out of memory?", "SIGXCPU": ": its CPU time limit",
                   "SIGXFSZ": ": its file size limit", "SIGSEGV": ": a crash"}.get(name, "")
            return f"the kernel died ({name}{why})"
        return f"the kernel died (exit code {code})"

    def kernel_pid(self):
        """The kernel's pid as this process sees it (the sandbox's first process)."""
        if self.proc is None:
            return None
        if self.spec["sandbox"] in ("user", "none"):  # the kernel is this worker's child
            return self.proc.pid
        if getattr(self, "_kernel_pid", None):
            return self._kernel_pid
        # setpriv execs unshare, which forks the namespace's first process: its only child
        children = [pid for pid, parent in _sandbox._processes().items()
                    if parent == self.proc.pid]
        if len(children) == 1:
            self._kernel_pid = children[0]
        return getattr(self, "_kernel_pid", None)

    def _signal_kernel(self, sig):
        """Send `sig` to the kernel, if it is still the child of the process this worker
        started (a pid is never signalled after it could have been reused)."""
        pid = self.kernel_pid()
        if not pid or self.proc.poll() is not None:
            return
        if pid != self.proc.pid and _sandbox._processes().get(pid) != self.proc.pid:
            return
        try:
            os.kill(pid, sig)
        except OSError:
            pass

    def interrupt(self):
        self._signal_kernel(signal.SIGINT)

    def kill(self):
        """Kill the kernel and, with it, every process of its sandbox."""
        if self.proc is None:
            return
        if self.spec["sandbox"] in ("user", "none"):  # the whole tree, adopted ones too
            if self.proc.poll() is None:
                try:  # its session (it made one), then every descendant left
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except OSError:
                    pass
                _sandbox.kill_tree([self.proc.pid], adopted_by=os.getpid())
            else:
                _sandbox.kill_tree(adopted_by=os.getpid())
        else:
            # the namespace's first process (when it dies, the host kills all the others),
            # and `unshare`, whose death kills that process too (its parent-death signal)
            self._signal_kernel(signal.SIGKILL)
            try:
                self.proc.kill()
            except OSError:
                pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            _sandbox.kill_tree([self.proc.pid])
            self.proc.wait()

    def close(self):
        self.kill()
        for sock in ("shell", "iopub", "monitor"):
            s = getattr(self, sock, None)
            if s is not None:
                s.close(linger=0)
        if getattr(self, "context", None) is not None:
            self.context.term()

    # messages

    def _drain_iopub(self):
        import zmq

        while not self.output_stopped:
            try:
                frames = self.iopub.recv_multipart(zmq.NOBLOCK, copy=False)
            except zmq.Again:
                return
            self.output_bytes += sum(len(f) for f in frames)
            if self.output_bytes > self.spec["limits"]["output"]:
                self.output_stopped = True  # no longer read: the kernel's PUB socket drops it
                self.iopub.close(linger=0)
                self.monitor.close(linger=0)

    def _reply(self, msg_id, timeout):
        """The shell reply to `msg_id`, or None after `timeout` seconds."""
        import zmq

        deadline = time.monotonic() + timeout
        poller = zmq.Poller()
        poller.register(self.shell, zmq.POLLIN)
        if not self.output_stopped:
            poller.register(self.iopub, zmq.POLLIN)
            poller.register(self.monitor, zmq.POLLIN)
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            events = dict(poller.poll(int(min(left, 0.5) * 1000) + 1))
            if not self.output_stopped and self.monitor in events:
                self.monitor.recv_multipart()
                self._dropped = True
            if not self.output_stopped and self.iopub in events:
                self._drain_iopub()
                if self.output_stopped:
                    poller.unregister(self.iopub)
                    poller.unregister(self.monitor)
            if self.shell in events:
                frames = self.shell.recv_multipart()
                try:
                    _, frames = self.session.feed_identities(frames)
                    msg = self.session.deserialize(frames)
                except Exception:
                    continue  # not a message of this kernel's session
                if msg.get("parent_header", {}).get("msg_id") == msg_id:
                    return msg
            elif not events and not self.alive():
                return None

    def run(self, code, timeout, grace, expressions=None, silent=False):
        """Run `code`; the outcome: "ok", "error", "timeout" (interrupted, and it stopped),
        "killed" (it did not stop after its interrupt: the kernel was killed) or "dead"."""
        started = time.monotonic()
        content = {"code": code, "silent": silent, "store_history": not silent,
                   "user_expressions": expressions or {}, "allow_stdin": False,
                   "stop_on_error": False}
        msg_id = self.session.send(self.shell, "execute_request", content)["header"]["msg_id"]
        reply = self._reply(msg_id, timeout)
        status = None
        if reply is None and self.alive():
            self.interrupt()
            reply = self._reply(msg_id, grace)
            status = "timeout"
            if reply is None and self.alive():
                self.kill()
                return _Outcome("killed", elapsed=time.monotonic() - started)
        if reply is None:
            return _Outcome("dead", elapsed=time.monotonic() - started)
        if self._dropped and not self.output_stopped and self.alive():
            self.oversized = self.output_stopped = True  # a message over the limit: no more
            self.iopub.close(linger=0)
            self.monitor.close(linger=0)
        body = reply.get("content", {})
        if status is None:
            status = "ok" if body.get("status") == "ok" else "error"
        return _Outcome(status, str(body.get("ename", ""))[:200],
                        str(body.get("evalue", ""))[:2000], body.get("user_expressions"),
                        time.monotonic() - started)


def _answers_from(expressions):
    """The answers data in a user expression's reply (the repr of a JSON string), or None."""
    value = (expressions or {}).get("answers")
    if not isinstance(value, dict) or value.get("status") != "ok":
        return None
    text = value.get("data", {}).get("text/plain") if isinstance(value.get("data"), dict) \
        else None
    if not isinstance(text, str) or len(text) > _MAX_DUMP:
        return None
    try:
        data = json.loads(ast.literal_eval(text))  # a string literal: nothing is executed
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return None
    return data if isinstance(data, dict) else None


# -- the worker -----------------------------------------------------------------------------------

def _hash_file(path):
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def run(spec, channel_fd):
    """Grade one submission (spec: a dict from the grader) and write its result to
    `channel_fd`: one JSON line ``{"result": {...}}``."""
    channel = os.fdopen(channel_fd, "w", encoding="utf-8")
    try:
        result = _grade(spec)
    except Exception as exc:  # a defect of the grader: this row says so
        from .grade import _first_line

        result = {"errors": [], "feedback": {}, "notes": [], "answers_read": False,
                  "reason": f"the grader failed on this notebook ({type(exc).__name__}: "
                            f"{_first_line(exc)})", "timing": {}}
    channel.write(json.dumps({"result": result}) + "\n")
    channel.flush()
    channel.close()


def _grade(spec):
    import nbformat

    from .exercise import ExerciseError, FunctionKey, load_exercises
    from .grade import _cell_owners, _check_with, _first_line, _missing, decode

    clock = time.monotonic()
    timing = {}
    result = {"errors": [], "reason": "", "feedback": {}, "notes": [], "timing": timing}
    # the key, compiled at this submission's fresh points before any student code runs
    if _hash_file(spec["exercise_file"]) != spec["exercise_hash"]:
        result["reason"] = ("the exercise file changed on disk after the batch started; "
                            "grade again with the file you mean")
        result["answers_read"] = False
        return result
    registry = load_exercises(spec["exercise_file"], spec["lecture"])
    keys, broken = {}, {}
    for name, exercise in registry.items():
        try:
            keys[name] = exercise.compile(spec["seed"])
        except ExerciseError as exc:
            broken[name] = str(exc)
    calls = {spec["key"][name]: key.inputs.tolist() for name, key in keys.items()
             if isinstance(key, FunctionKey) and name in spec["key"]}
    timing["key"] = time.monotonic() - clock

    nb = nbformat.read(spec["notebook"], as_version=4)
    cells = list(nb.cells)
    owners = _cell_owners(cells, spec["key"])
    answers, taken = {}, False
    source = encode_answers_source(spec["variables"], calls)
    expressions = {"answers": f"{DUMP_NAME}()"}
    cell_timeout, grace = float(spec["cell_timeout"]), float(spec["interrupt_grace"])
    deadline = time.monotonic() + float(spec["notebook_timeout"])
    box = Path(spec["box"])
    box.mkdir(mode=0o700)
    kernel = Kernel(spec, box)
    kernel.private_mounts = _PRIVATE_MOUNTS["on"]
    dead = False
    ended, cut = len(cells), False  # where the run ended, and whether before the end

    def take(outcome):
        nonlocal taken
        data = _answers_from(outcome.expressions)
        if data is not None:
            answers.update(data)
            taken = True
        return data is not None

    try:
        clock = time.monotonic()
        try:
            kernel.start(float(spec["startup_timeout"]))
        except Exception as exc:
            result["reason"] = f"the notebook could not be run ({_first_line(exc)})"
            dead = True
        timing["start"] = time.monotonic() - clock
        clock = time.monotonic()
        if not dead:
            defined = kernel.run(source, cell_timeout, grace, silent=True)
            if defined.status != "ok":
                dead = True
                result["reason"] = (f"the grader could not set up the kernel "
                                    f"({defined.status}: {defined.ename})")
        for index, cell in enumerate(cells):
            if dead or cell.get("cell_type") != "code" or not str(cell.get("source", "")).strip():
                continue
            where = {"cell": index + 1, "exercise": owners[index][0], "where": owners[index][1]}
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                result["reason"] = (f"the notebook ran longer than "
                                    f"{float(spec['notebook_timeout']):g} s; stopped at "
                                    f"{owners[index][1]}")
                cut, ended = True, index - 1
                break
            ended = index
            limit = min(cell_timeout, remaining)
            text = cell.source if isinstance(cell.source, str) else "".join(cell.source)
            outcome = kernel.run(text, limit, grace, expressions)
            if outcome.status in ("ok", "error", "timeout") and not take(outcome):
                # after an error no expression is evaluated, and a submission may have
                # deleted or broken the grader's function: define it again, take the answers
                again = kernel.run(source, cell_timeout, grace, expressions, silent=True)
                if again.status in ("killed", "dead"):
                    outcome = again
                else:
                    take(again)
            if outcome.status == "error":
                result["errors"].append({**where, "error": outcome.ename or "Error",
                                         "message": _first_line(outcome.evalue)})
            elif outcome.status == "timeout":
                result["errors"].append({**where, "error": "timeout",
                                         "message": f"ran longer than {limit:g} s and was "
                                                    "interrupted"})
            if outcome.status == "killed":
                result["errors"].append({**where, "error": "timeout",
                                         "message": f"ran longer than {limit:g} s and did not "
                                                    "stop when interrupted"})
                result["reason"] = (f"{owners[index][1]} ran longer than {limit:g} s and did "
                                    f"not stop when interrupted: its kernel was killed")
                dead = True
            elif outcome.status == "dead":
                death = kernel.death()
                result["errors"].append({**where, "error": "kernel died", "message": death})
                result["reason"] = f"{death} while running {owners[index][1]}"
                dead = True
        if not dead:  # the final state, every answer taken afresh
            final = kernel.run(source + f"\n{DUMP_NAME}_final = 1", cell_timeout, grace,
                               {"answers": f"{DUMP_NAME}(full=True)"}, silent=True)
            if not take(final) and final.status in ("killed", "dead"):
                result["reason"] = result["reason"] or (
                    "the kernel died while the grader read the answers"
                    if final.status == "dead" else
                    "the grader's reading of the answers did not finish (an answer function "
                    "that does not return?)")
        timing["run"] = time.monotonic() - clock
    finally:
        clock = time.monotonic()
        kernel.close()
        timing["stop"] = time.monotonic() - clock
        if kernel.output_stopped or kernel.oversized:
            limit = _sandbox.human_bytes(int(spec["limits"]["output"]))
            result["notes"].append(f"the notebook printed more than {limit}; the rest of its "
                                   "output was not read")
    if dead and taken:
        result["notes"].append("the answers defined before that point are graded")
    result["answers_read"] = taken
    clock = time.monotonic()
    # check with the grader's own key, in this process (never in the kernel)
    for name, variable in spec["key"].items():
        if name in broken:
            result["feedback"][name] = {"status": "not graded", "score": 0.0, "passed": False,
                                        "message": f"the exercise is set up wrongly: "
                                                   f"{broken[name]}", "variable": variable}
            continue
        key = keys.get(name)
        if key is None:
            continue
        data = answers.get(variable)
        unreached = (dead or cut) and not any(i <= ended for i, (o, _) in owners.items()
                                              if o == name)
        if not taken:
            fb = {"status": "not graded", "score": 0.0, "passed": False,
                  "message": result["reason"] or "not graded"}
        elif unreached and (data is None or data.get("kind") == "missing"):
            fb = {"status": "not graded", "score": 0.0, "passed": False,
                  "message": f"No answer before the run ended: {result['reason']}."}
        else:
            data = data if isinstance(data, dict) else {"kind": "missing"}
            feedback = _check_with(key, decode(data))
            fb = {"status": feedback.status, "score": float(feedback.score),
                  "passed": bool(feedback.passed), "message": feedback.message}
            if data.get("kind") == "missing":
                fb.update(_missing(name, variable, result["errors"]))
        fb["variable"] = variable
        result["feedback"][name] = fb
    timing["check"] = time.monotonic() - clock
    import resource

    timing["worker_peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return result


# -- the server: forks one worker per submission ---------------------------------------------

_WARM_KERNEL = """
from ipykernel.kernelapp import IPKernelApp
app = IPKernelApp.instance()
app.initialize(["--HistoryManager.hist_file=:memory:", "--IPKernelApp.log_level=CRITICAL"])
import numpy, sympy, scipy.integrate, robodyn
robodyn.dynamicsymbols("q")
try:
    import matplotlib.pyplot, robodyn.plotting
except Exception:
    pass
import os
os._exit(0)
"""


def _warm_kernel_cache(python):
    """Start a kernel once, without a notebook, so that the bytecode of everything a kernel
    imports at its start (and of sympy, numpy, scipy, matplotlib, robodyn) is in the
    grader's cache, which the sandboxed kernels read but cannot write. Trusted code only."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="robodyn-warm-") as tmp:
        env = dict(os.environ, JUPYTER_RUNTIME_DIR=tmp, IPYTHONDIR=tmp, HOME=tmp)
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        try:
            subprocess.run([python, "-c", _WARM_KERNEL], env=env, cwd=tmp, timeout=300,
                           stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
        except (OSError, subprocess.SubprocessError):
            pass  # only slower kernels


def _preload(warm_kernels=True):
    """Import what every worker needs once, in the server (and warm the kernels' cache)."""
    import importlib

    for name in ["robodyn", "robodyn.checking.grade", "robodyn.checking.exercise", "nbformat",
                 "jupyter_client.session", "jupyter_client.connect", "zmq", "sympy", "numpy"]:
        importlib.import_module(name)
    from .grade import _whitelist

    _whitelist()
    import robodyn

    robodyn.dynamicsymbols("q")  # sympy.physics, which an exercise file's symbols need
    if warm_kernels:
        _warm_kernel_cache(sys.executable)
    sys.dont_write_bytecode = True  # no bytecode of the key (or of anything else) from here on


def serve(fd, grader=None):
    """The server loop: requests arrive on the unix socket `fd` (a JSON spec with the result
    pipe's write end passed along); each is run in a forked worker. `grader`: the pid of the
    grader, whose death ends the server."""
    sock = socket.socket(fileno=fd)
    try:
        _sandbox.prctl(_sandbox.PR_SET_PDEATHSIG, signal.SIGKILL)  # dies with the grader
    except OSError:
        pass
    if grader is not None and os.getppid() != grader:
        os._exit(0)  # the grader died before the signal was set
    _sandbox.set_undumpable()
    _sandbox.set_subreaper()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the grader decides what Ctrl-C does
    _preload(warm_kernels=os.environ.get("ROBODYN_GRADER_WARM", "1") == "1")
    sock.sendall(json.dumps({"ready": os.getpid()}).encode())
    workers = {}
    last_scan = time.monotonic()
    while True:
        readable, _, _ = select.select([sock], [], [], 0.25)
        if readable:
            try:
                data, fds, _, _ = socket.recv_fds(sock, 1 << 20, 4)
            except OSError:
                data, fds = b"", []
            if not data:
                break  # the grader is gone
            try:
                request = json.loads(data)
                pid = os.fork()
            except Exception as exc:  # noqa: BLE001
                for f in fds:
                    os.close(f)
                sock.sendall(json.dumps({"id": None, "error": str(exc)}).encode())
                continue
            if pid == 0:
                _child(sock, request, fds)
            for f in fds:
                os.close(f)
            workers[pid] = request.get("id")
            sock.sendall(json.dumps({"id": request.get("id"), "pid": pid}).encode())
        ended = False
        while True:
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                break
            if pid == 0:
                break
            if pid in workers:
                ended = True
                code = os.waitstatus_to_exitcode(status)
                sock.sendall(json.dumps({"id": workers.pop(pid), "pid": pid,
                                         "exit": code}).encode())
        if ended or time.monotonic() - last_scan > 2:  # orphans of dead workers: kill them
            last_scan = time.monotonic()
            _sandbox.kill_tree(adopted_by=os.getpid(), keep=set(workers))
    _sandbox.kill_tree(list(workers), adopted_by=os.getpid())
    os._exit(0)


_PRIVATE_MOUNTS = {"on": False}


def _private_mounts():
    """Give this worker a mount namespace of its own (root, while it has one thread), so that
    what it mounts (the kernel's sockets' folder, a small tmpfs: a kernel cannot fill the
    host's disk through it) is seen by it and its kernel only, and vanishes with them."""
    try:
        if _sandbox._libc().unshare(0x00020000) != 0:  # CLONE_NEWNS
            return False
        _sandbox._mount(None, "/", None, _sandbox.MS_REC | _sandbox.MS_PRIVATE)
        return True
    except (OSError, AttributeError):
        return False


def _child(sock, request, fds):
    code = 70
    try:
        sock.close()
        if request.get("spec", {}).get("sandbox") == "root" and os.geteuid() == 0:
            _PRIVATE_MOUNTS["on"] = _private_mounts()
        os.setsid()  # a process group of its own: the grader kills it (and `unshare`) at once
        try:
            _sandbox.prctl(_sandbox.PR_SET_PDEATHSIG, signal.SIGKILL)
        except OSError:
            pass
        _sandbox.set_undumpable()
        _sandbox.set_subreaper()
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        memory = request.get("worker_memory")
        if memory:  # beyond what the server holds already (shared with it)
            import resource

            size = 0
            for line in Path("/proc/self/status").read_text().splitlines():
                if line.startswith("VmSize:"):
                    size = int(line.split()[1]) * 1024
            limit = size + int(memory)
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        run(request["spec"], fds[0])
        code = 0
    except BaseException:  # noqa: BLE001 - the exit status tells the grader
        code = 70
    finally:
        os._exit(code)


class Server:
    """The grader's handle on its worker server: `start` a worker for a spec, get its pid;
    `exit_status` once it ended."""

    def __init__(self, python, env, log, cwd=None):
        parent, child = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.sock = parent
        self.proc = subprocess.Popen([python, "-m", "robodyn.checking.worker", "--serve",
                                      str(child.fileno()), str(os.getpid())],
                                     pass_fds=(child.fileno(),),
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=log, env=env, start_new_session=True,
                                     close_fds=True, cwd=cwd)
        child.close()
        self.lock = threading.Lock()
        self.started, self.exits = {}, {}
        self.cond = threading.Condition()
        self.ready = None
        self.next_id = 0
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        while True:
            try:
                data = self.sock.recv(1 << 16)
            except OSError:
                data = b""
            with self.cond:
                if not data:
                    self.ready = self.ready or False
                    self.closed = True
                    self.cond.notify_all()
                    return
                try:
                    message = json.loads(data)
                except ValueError:
                    continue
                if "ready" in message:
                    self.ready = True
                elif "exit" in message:
                    self.exits[message["id"]] = message["exit"]
                elif "id" in message:
                    self.started[message["id"]] = message.get("pid") or message.get("error")
                self.cond.notify_all()

    def wait_ready(self, timeout):
        """Whether the server is ready, after waiting up to `timeout` seconds."""
        with self.cond:
            self.cond.wait_for(lambda: self.ready is not None, timeout)
            return bool(self.ready)

    def alive(self):
        return self.proc.poll() is None

    def start(self, spec, channel_fd, worker_memory=None, timeout=30):
        """Fork a worker for `spec`, writing to `channel_fd`; its pid (or raise OSError)."""
        with self.lock:
            self.next_id += 1
            ident = self.next_id
            request = json.dumps({"id": ident, "spec": spec, "worker_memory": worker_memory})
            socket.send_fds(self.sock, [request.encode()], [channel_fd])
        with self.cond:
            self.cond.wait_for(lambda: ident in self.started or getattr(self, "closed", False),
                               timeout)
            pid = self.started.pop(ident, None)
        if not isinstance(pid, int):
            raise OSError(f"the grader's worker server did not start a worker ({pid})")
        return ident, pid

    def exit_status(self, ident, timeout):
        with self.cond:
            self.cond.wait_for(lambda: ident in self.exits or getattr(self, "closed", False),
                               timeout)
            return self.exits.pop(ident, None)

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


if __name__ == "__main__":
    if len(sys.argv) in (3, 4) and sys.argv[1] == "--serve":
        serve(int(sys.argv[2]), int(sys.argv[3]) if len(sys.argv) == 4 else None)
