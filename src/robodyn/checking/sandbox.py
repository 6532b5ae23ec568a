"""The sandbox a submission's kernel runs in, and the process tree it is killed with.

This file runs on its own, with the standard library only (``python -I -S sandbox.py
CONFIG``): the grader's worker starts each kernel as

    unshare --pid --fork --kill-child --mount --mount-proc --net --ipc --uts [--user
        --map-root-user] python -I -S sandbox.py CONFIG

and this step, the first process of the new namespaces, builds the kernel's world before it
executes ``python -m ipykernel_launcher``:

* a new root on a tmpfs, holding read-only binds of the Python installation and of the
  robodyn library only (the system folders, the interpreter and the virtual environment, the
  library's ``src``): no path to the course (its lectures, its exercise files: the key), to
  the submissions, to the grade files or to the grader's own temporary folders;
* ``/home/student`` (HOME and the working directory, holding a copy of the submission),
  ``/tmp`` and ``/dev/shm`` on one size-limited tmpfs, and a minimal ``/dev``;
* its own PID namespace (its processes see no other; the first is the kernel, and when it
  ends, or the grader kills it, the kernel of the host kills every process in it, however
  detached), its own network namespace (no network; the kernel talks to the worker over
  unix sockets in one folder bound in at ``/ipc``), its own IPC and UTS namespaces;
* a separate unprivileged user (a uid of its own per job slot when the grader runs as root;
  inside a user namespace otherwise), with every capability dropped and no_new_privs set, so
  nothing it starts can signal, trace or write to the grader's processes or files;
* resource limits: address space, CPU time, processes, file size, open files, no core.

Where namespaces are not available, the sandbox is weaker, and the grader says so at start,
in every row and in its report: as root (a container without them, as Gradescope's), each
kernel still runs as an unprivileged user of its own with the limits (``mode: "user"``); it
sees the machine's processes and network, and the files that every user may read. Not root
(``mode: "none"``), only the limits, a fresh session and a private working folder apply.

Example:
    >>> from robodyn.checking.sandbox import human_bytes
    >>> human_bytes(3 * 2**30)
    '3 GiB'
"""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import signal
import sys
import time

__all__ = ["Sandbox", "detect", "kill_tree", "human_bytes", "descendants"]

# mount(2) flags
MS_RDONLY, MS_NOSUID, MS_NODEV, MS_NOEXEC = 1, 2, 4, 8
MS_REMOUNT, MS_BIND, MS_REC, MS_PRIVATE = 32, 4096, 16384, 1 << 18
MS_NOATIME, MS_NODIRATIME, MS_RELATIME = 1024, 2048, 1 << 21
MNT_DETACH = 2
# prctl(2) options
PR_SET_PDEATHSIG, PR_SET_DUMPABLE, PR_CAPBSET_DROP = 1, 4, 24
PR_SET_SECUREBITS, PR_SET_NO_NEW_PRIVS, PR_CAP_AMBIENT = 28, 38, 47
PR_SET_CHILD_SUBREAPER, PR_CAP_AMBIENT_CLEAR_ALL = 36, 4
SECURE_ALL_BITS_LOCKED = 0x3F  # noroot, no_setuid_fixup, keep_caps: set and locked
_PIVOT_ROOT = {"x86_64": 155, "aarch64": 41, "riscv64": 41, "armv7l": 218, "i686": 217,
               "ppc64le": 203, "s390x": 217}

MODES = ("root", "userns", "user", "none")


def human_bytes(n):
    """A byte count as the largest whole binary unit: ``human_bytes(2**20) == '1 MiB'``."""
    for unit, size in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size and n % size == 0:
            return f"{n // size} {unit}"
    return f"{n} bytes"


# -- what the machine allows: the grader's side -----------------------------------------------

class Sandbox:
    """The sandbox this machine allows: `mode` ("root", "userns", "user" or "none") and, for
    a weaker one, `warning` (a sentence for the start of the batch and its report)."""

    def __init__(self, mode, unshare=None, warning=""):
        self.mode, self.unshare, self.warning = mode, unshare, warning

    def __repr__(self):
        return f"Sandbox({self.mode!r})"

    @property
    def contained(self):
        """Whether submissions are contained (namespaces, and a user of their own)."""
        return self.mode in ("root", "userns")

    @property
    def separate_user(self):
        """Whether a kernel runs as another user than the grader (root, user)."""
        return self.mode in ("root", "user")

    def describe(self):
        """One sentence on what contains a submission."""
        if self.mode == "root":
            return ("each kernel runs as an unprivileged user of its own, in its own PID, "
                    "mount, network and IPC namespaces, with resource limits")
        if self.mode == "userns":
            return ("each kernel runs in a user namespace of its own (no capabilities), in "
                    "its own PID, mount, network and IPC namespaces, with resource limits")
        if self.mode == "user":
            return ("each kernel runs as an unprivileged user of its own, with resource "
                    "limits, but in no namespace: it sees the machine's processes and network "
                    "and the files every user may read")
        return "each kernel runs as your user, with resource limits only"

    def command(self, python, config):
        """The argv that starts a kernel in this sandbox (`config`: see `main`)."""
        step = [python, "-I", "-S", os.path.abspath(__file__), json.dumps(config)]
        if self.mode in ("user", "none"):
            return step
        flags = ["--pid", "--fork", "--kill-child", "--mount", "--mount-proc", "--net",
                 "--ipc", "--uts"]
        if self.mode == "userns":
            flags += ["--user", "--map-root-user"]
        return [self.unshare, *flags, *step]


_DETECTED = {}


def detect(refresh=False):
    """The strongest sandbox this machine allows (cached).

    As root with util-linux ``unshare``: namespaces and a user of its own ("root"). Not root,
    where user namespaces work: "userns". As root without namespaces: a user of its own only
    ("user"). Otherwise "none". A weaker one comes with a warning that says what is missing.

    Example:
        >>> detect().mode in MODES
        True
    """
    if _DETECTED and not refresh:
        return _DETECTED["sandbox"]
    unshare = shutil.which("unshare") or next(
        (p for p in ("/usr/bin/unshare", "/bin/unshare") if os.access(p, os.X_OK)), None)
    base = ["--pid", "--fork", "--kill-child", "--mount", "--mount-proc", "--net"]
    found = None
    if sys.platform != "linux":
        found = Sandbox("none", warning=f"this is {sys.platform}, not Linux: no namespaces")
    elif unshare is None:
        found = Sandbox("user" if os.geteuid() == 0 else "none",
                        warning="util-linux `unshare` is not installed")
    else:
        import subprocess

        def works(flags):
            try:
                return subprocess.run([unshare, *flags, "true"], capture_output=True,
                                      timeout=20).returncode == 0
            except (OSError, subprocess.SubprocessError):
                return False

        if os.geteuid() == 0 and works(base):
            found = Sandbox("root", unshare)
        elif works(["--user", "--map-root-user", *base]):
            found = Sandbox("userns", unshare)
        elif os.geteuid() == 0:
            found = Sandbox("user", unshare, warning="namespaces are not available here "
                                                     "(`unshare` fails: a container?)")
        else:
            found = Sandbox("none", warning="not root, and user namespaces are not available "
                                            "(`unshare --user` fails)")
    found.warning = warning_for(found.mode, found.warning)
    _DETECTED["sandbox"] = found
    return found


def warning_for(mode, why=""):
    """The warning the grader gives at start (and in its report) for a weaker sandbox."""
    why = f"{why}. " if why else ""
    if mode == "user":
        return (f"PARTIAL SANDBOX: {why}Each kernel runs as an unprivileged user of its own "
                "with resource limits, but in no namespace: it sees the machine's processes "
                "and network, and can read any file that every user may read and write where "
                "every user may (/tmp). Keep the course (the answer key) readable by you "
                "only, or grade in a container that allows namespaces.")
    if mode == "none":
        return (f"WEAK SANDBOX: {why}Submissions run as your user with resource limits "
                "only: they can read your files (the answer key among them), signal the "
                "grader and change files it relies on. Grade untrusted submissions as root, "
                "where user namespaces work, or in a container (see --export-gradescope).")
    return ""


# -- process trees ------------------------------------------------------------------------------

def _processes():
    """{pid: parent pid} of every process this one can see ({} without /proc)."""
    table = {}
    try:
        names = os.listdir("/proc")
    except OSError:
        return table
    for name in names:
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", "rb") as f:
                data = f.read()
        except OSError:
            continue
        try:
            table[int(name)] = int(data[data.rindex(b")") + 2:].split()[1])
        except (ValueError, IndexError):
            continue
    return table


def descendants(roots, table=None):
    """The pids below `roots` (not the roots themselves), by the current parent links."""
    table = _processes() if table is None else table
    children = {}
    for pid, parent in table.items():
        children.setdefault(parent, []).append(pid)
    found, todo = [], list(roots)
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.append(child)
                todo.append(child)
    return found


def kill_tree(roots=(), adopted_by=None, keep=(), rounds=50):
    """SIGKILL `roots` and all their descendants, and, for a subreaper `adopted_by` (a pid),
    every child of it except `keep`, with their descendants; repeat until none is left.

    Returns the number of processes signalled. Children of this process among them are reaped.
    """
    me, count = os.getpid(), 0
    for _ in range(rounds):
        table = _processes()
        targets = [p for p in roots if p in table]
        if adopted_by is not None:
            targets += [p for p, parent in table.items()
                        if parent == adopted_by and p not in keep and p not in targets]
        targets += [p for p in descendants(targets, table) if p not in targets]
        targets = [p for p in targets if p != me and p not in keep]
        if not targets:
            return count
        for pid in targets:  # stop them all first, so none forks while the others die
            try:
                os.kill(pid, signal.SIGSTOP)
            except OSError:
                pass
        for pid in targets:
            try:
                os.kill(pid, signal.SIGKILL)
                count += 1
            except OSError:
                pass
        for pid in targets:
            if table.get(pid) == me:
                try:
                    os.waitpid(pid, 0)
                except ChildProcessError:
                    pass
        time.sleep(0.005)
    return count


def _libc():
    return ctypes.CDLL(None, use_errno=True)


def prctl(option, value=0, *args):
    """prctl(2); OSError on failure."""
    libc = _libc()
    if not hasattr(libc, "prctl"):
        raise OSError(f"prctl is not available on {sys.platform}")
    rest = [ctypes.c_ulong(a) for a in args] + [ctypes.c_ulong(0)] * (3 - len(args))
    if libc.prctl(ctypes.c_int(option), ctypes.c_ulong(value), *rest) != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"prctl({option}): {os.strerror(err)}")


def set_subreaper(on=True):
    """Make this process adopt its orphaned descendants (so it can kill them); False if the
    system does not allow it."""
    try:
        prctl(PR_SET_CHILD_SUBREAPER, 1 if on else 0)
        return True
    except (OSError, AttributeError):
        return False


def set_undumpable():
    """Make this process undumpable: its /proc files (open file descriptors among them)
    belong to root, and processes of the same user cannot trace it."""
    try:
        prctl(PR_SET_DUMPABLE, 0)
    except OSError:
        pass


# -- inside the namespaces: the kernel's world ----------------------------------------------

def _mount(source, target, fstype, flags, data=None):
    libc = _libc()

    def enc(s):
        return None if s is None else str(s).encode()

    if libc.mount(enc(source), enc(target), enc(fstype), ctypes.c_ulong(flags),
                  enc(data)) != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"mount {source} on {target}: {os.strerror(err)}")


def _locked_flags(path):
    """The flags a remount of a bind of `path` must keep (a user namespace may not drop them)."""
    st = os.statvfs(path)
    flags = MS_NOSUID | MS_NODEV
    for bit, flag in ((os.ST_NOEXEC, MS_NOEXEC), (os.ST_NOATIME, MS_NOATIME),
                      (os.ST_NODIRATIME, MS_NODIRATIME), (getattr(os, "ST_RELATIME", 4096),
                                                          MS_RELATIME)):
        if st.f_flag & bit:
            flags |= flag
    return flags


def _bind(source, target, writable=False):
    if os.path.isdir(source):
        os.makedirs(target, exist_ok=True)
    else:
        os.makedirs(os.path.dirname(target), exist_ok=True)
        if not os.path.exists(target):
            open(target, "w").close()
    _mount(source, target, None, MS_BIND | MS_REC)
    if not writable:
        _mount(None, target, None, MS_BIND | MS_REMOUNT | MS_RDONLY | _locked_flags(source))


def _inside(root, path):
    return os.path.join(root, os.path.abspath(path).lstrip("/"))


def _build_root(config):
    """Mount the kernel's world on a tmpfs at config["root"], then pivot into it."""
    root = config["root"]
    uid, gid = config["uid"], config["gid"]
    limits = config["limits"]
    _mount(None, "/", None, MS_REC | MS_PRIVATE)
    _mount("tmpfs", root, "tmpfs", MS_NOSUID | MS_NODEV, "mode=0755,size=16m")
    # one size-limited tmpfs holds everything the kernel may write
    scratch = _inside(root, "/home")
    os.makedirs(scratch)
    _mount("tmpfs", scratch, "tmpfs", MS_NOSUID | MS_NODEV,
           f"mode=0755,size={int(limits['disk'])},nr_inodes=65536")
    home = os.path.join(scratch, "student")
    for folder, mode in ((home, 0o700), (os.path.join(scratch, ".tmp"), 0o1777),
                         (os.path.join(scratch, ".shm"), 0o1777)):
        os.makedirs(folder)
        os.chmod(folder, mode)
        os.chown(folder, uid, gid)
    for name in ("tmp", "dev", "proc", "ipc"):
        os.makedirs(_inside(root, "/" + name), exist_ok=True)
    _mount(os.path.join(scratch, ".tmp"), _inside(root, "/tmp"), None, MS_BIND)
    # the Python installation and the library, read-only; bound after /home and /tmp, so
    # that a course kept under either (a CI clone in /tmp) is seen, not hidden by them
    for path in config["ro"]:
        if os.path.islink(path) and os.path.dirname(path) == "/":
            os.symlink(os.readlink(path), _inside(root, path))  # /bin -> usr/bin
        elif os.path.exists(path):
            _bind(path, _inside(root, path))
    for path in config.get("mask", []):  # inside a folder shown: the course, the grades
        target = _inside(root, path)
        if os.path.isdir(target):
            _mount("tmpfs", target, "tmpfs", MS_NOSUID | MS_NODEV | MS_RDONLY, "size=4k")
        elif os.path.exists(target):
            _mount("/dev/null", target, None, MS_BIND)
    dev = _inside(root, "/dev")
    _mount("tmpfs", dev, "tmpfs", MS_NOSUID, "mode=0755,size=64k")
    for node in ("null", "zero", "full", "random", "urandom"):
        _bind(f"/dev/{node}", os.path.join(dev, node), writable=True)
    os.makedirs(os.path.join(dev, "shm"))
    _mount(os.path.join(scratch, ".shm"), os.path.join(dev, "shm"), None, MS_BIND)
    for name, target in (("fd", "/proc/self/fd"), ("stdin", "/proc/self/fd/0"),
                         ("stdout", "/proc/self/fd/1"), ("stderr", "/proc/self/fd/2")):
        os.symlink(target, os.path.join(dev, name))
    try:
        _mount("proc", _inside(root, "/proc"), "proc", MS_NOSUID | MS_NODEV | MS_NOEXEC)
    except OSError:  # a user namespace under an obstructed /proc: the namespace's own one
        _mount("/proc", _inside(root, "/proc"), None, MS_BIND | MS_REC)
    _bind(config["ipc"], _inside(root, "/ipc"), writable=True)
    # the kernel's connection file, pointing at the sockets as the kernel sees them
    with open(config["connection_file"], encoding="utf-8") as f:
        connection = json.load(f)
    connection["ip"] = "/ipc/" + os.path.basename(connection["ip"])
    conn = os.path.join(home, ".kernel.json")
    with open(os.open(conn, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), "w") as f:
        json.dump(connection, f)
    os.chown(conn, uid, gid)
    for source, target in config.get("copy", []):  # the submission, the font cache
        target = os.path.join(home, target)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        if os.path.isdir(source):
            shutil.copytree(source, target, dirs_exist_ok=True)
        elif os.path.isfile(source):
            shutil.copyfile(source, target)
        for folder, _, files in os.walk(os.path.dirname(target)):
            os.chown(folder, uid, gid)
            for name in files:
                os.chown(os.path.join(folder, name), uid, gid)
    _mount(None, root, None, MS_REMOUNT | MS_BIND | MS_RDONLY | MS_NOSUID | MS_NODEV)
    # pivot into the new root and let go of the old one
    os.chdir(root)
    old = os.path.join(root, "home", ".old")
    os.makedirs(old)
    libc = _libc()
    number = _PIVOT_ROOT.get(os.uname().machine)
    if number is None or libc.syscall(ctypes.c_long(number), root.encode(),
                                      old.encode()) != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"pivot_root: {os.strerror(err)}")
    os.chdir("/")
    if libc.umount2(b"/home/.old", MNT_DETACH) != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"umount the old root: {os.strerror(err)}")
    os.rmdir("/home/.old")
    return "/home/student/.kernel.json"


def _drop_privileges(config):
    """Become the unprivileged user (root mode) or give up every capability (user namespace)."""
    last = 40
    try:
        with open("/proc/sys/kernel/cap_last_cap") as f:
            last = int(f.read())
    except (OSError, ValueError):
        pass
    try:
        prctl(PR_SET_SECUREBITS, SECURE_ALL_BITS_LOCKED)
    except OSError:
        pass
    for cap in range(last + 1):
        try:
            prctl(PR_CAPBSET_DROP, cap)
        except OSError:
            pass
    try:
        prctl(PR_CAP_AMBIENT, PR_CAP_AMBIENT_CLEAR_ALL)
    except OSError:
        pass
    if config["mode"] in ("root", "user"):
        os.setgroups([])
        os.setresgid(config["gid"], config["gid"], config["gid"])
        os.setresuid(config["uid"], config["uid"], config["uid"])
    else:  # a user namespace: uid 0 inside; clear every capability set

        class Header(ctypes.Structure):
            _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]

        class Data(ctypes.Structure):
            _fields_ = [("effective", ctypes.c_uint32), ("permitted", ctypes.c_uint32),
                        ("inheritable", ctypes.c_uint32)]

        header, data = Header(0x20080522, 0), (Data * 2)()
        if _libc().capset(ctypes.byref(header), data) != 0:
            err = ctypes.get_errno()
            raise OSError(err, f"capset: {os.strerror(err)}")
    prctl(PR_SET_NO_NEW_PRIVS, 1)
    # a change of user clears the parent-death signal: the kernel dies with `unshare` again
    prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


def _set_limits(limits, strict=True):
    """Set the kernel's limits; where `strict` is False (the weakest sandbox, perhaps not
    Linux), a limit the system refuses is left as it is."""
    import resource

    def lower(name, soft, hard):  # never above what this process may have
        which = getattr(resource, name)
        _, current = resource.getrlimit(which)
        if current != resource.RLIM_INFINITY:
            soft, hard = min(soft, current), min(hard, current)
        try:
            resource.setrlimit(which, (soft, hard))
        except (ValueError, OSError):
            if strict:
                raise

    for name, value in (("RLIMIT_AS", limits.get("memory")), ("RLIMIT_NPROC", limits.get("nproc")),
                        ("RLIMIT_FSIZE", limits.get("fsize")), ("RLIMIT_NOFILE", 1024),
                        ("RLIMIT_CORE", 0)):
        if value is not None:
            lower(name, int(value), int(value))
    if limits.get("cpu"):
        cpu = int(limits["cpu"])
        lower("RLIMIT_CPU", cpu, cpu + 5)


def main(argv=None):
    """Set up the sandbox described by the JSON config ``argv[1]``, then exec the kernel.

    The config: ``mode`` (one of `MODES`), ``root`` (an empty folder to build the new
    root on), ``ro`` (paths bound read-only), ``ipc`` (the sockets' folder, bound at /ipc),
    ``connection_file``, ``copy`` ([source, path under HOME]), ``uid``/``gid``, ``limits``
    (memory, cpu, nproc, fsize, disk), ``env`` and ``argv`` (the kernel's command, in which
    ``{connection_file}`` is replaced).
    """
    argv = sys.argv if argv is None else argv
    try:
        config = json.loads(argv[1])
        env = dict(config["env"])
        if config["mode"] in ("root", "userns"):
            connection = _build_root(config)
            home = "/home/student"
        else:  # no namespaces: a private folder of the grader's, its own session, limits
            connection, home = config["connection_file"], config["home"]
            copies = list(config.get("copy", []))
            if config["mode"] == "user":  # the kernel's user cannot read the grader's folder
                copies.append([connection, ".kernel.json"])
                connection = os.path.join(home, ".kernel.json")
            for source, target in copies:
                target = os.path.join(home, target)
                os.makedirs(os.path.dirname(target), exist_ok=True)
                if os.path.isdir(source):
                    shutil.copytree(source, target, dirs_exist_ok=True)
                elif os.path.isfile(source):
                    shutil.copyfile(source, target)
            if config["mode"] == "user":
                for folder, dirs, files in os.walk(home):
                    for name in [folder] + [os.path.join(folder, n) for n in dirs + files]:
                        os.chown(name, config["uid"], config["gid"])
        env.update(HOME=home, PWD=home)
        os.chdir(home)
        os.setsid()
        if config["mode"] != "none":
            _drop_privileges(config)
        else:
            for option, value in ((PR_SET_NO_NEW_PRIVS, 1), (PR_SET_PDEATHSIG, signal.SIGKILL)):
                try:  # no setuid programs; and it dies with the worker
                    prctl(option, value)
                except OSError:
                    pass
        _set_limits(config["limits"], strict=config["mode"] != "none")
        os.umask(0o077)
        command = [a.replace("{connection_file}", connection) for a in config["argv"]]
        os.execve(command[0], command, env)
    except BaseException as exc:  # noqa: BLE001 - the worker reads this line as the reason
        detail = f"{type(exc).__name__}: {exc}"
        os.write(2, f"robodyn sandbox: could not start the kernel ({detail})\n".encode())
        os._exit(111)


if __name__ == "__main__":
    main()
