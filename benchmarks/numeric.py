"""Speed of robodyn's numeric layer beside its peers, and of what a student feels.

Usage: python benchmarks/numeric.py [--quick] [--notebooks]

--notebooks times only what a student feels: the imports and the lectures, each lecture
three times over (the machine's speed drifts: the median and the slowest are printed).

Prints medians over repeated runs, in one process, and the ratios the speed goals
are stated in. Each peer is timed in turns with robodyn, so that a change in the
machine's load falls on both alike; the robodyn column is the median of its own
turns beside that peer. Times are the process's CPU time (time.process_time): on a
shared machine the wall clock also counts the time other jobs hold the cores, and
none of the timed calls runs threads of its own.

Everything robodyn is timed through its public API, as a user calls it:

- inverse dynamics over 100,000 samples (n = 2 and 6): NumericModel.inverse_dynamics
  in one batched call, beside pinocchio.rnea in a Python loop, the Robotics
  Toolbox's rne on the whole batch, and sympy.lambdify + cse of M, C, G on numpy;
  and its memory above the input and output arrays;
- one state (n = 2 and 6), plain lists of floats: num.forward_dynamics(q, qd, tau),
  inverse_dynamics, mass_matrix and energy, each beside Pinocchio's call that does
  the same (aba, rnea, crba, computeMechanicalEnergy) on numpy arrays;
- a 10 s free swing of the textbook 2R arm (two uniform 1 kg, 1 m rods released at
  rest, stretched out level): rd.simulate(arm, q0, qd0, (0, 10), params=...) with
  its set-up (binding the parameters, the checks, q̈ and the energy at the samples),
  beside the same integrator (DOP853, rtol 1e-10, atol 1e-12, the same samples)
  driven by pinocchio.aba and by sympy lambdify baselines; the one-time costs
  (building the model, generating its code) on a line of their own; the energy
  drift, with E measured from the arm hanging at rest, and over a grid of wilder
  starts;
- a widget update of the 2R arm explorer (a slider moved: simulate + redraw);
- `import robodyn` on top of sympy, numpy and scipy; each lecture notebook's run time in
  a fresh kernel and that of its first cell, the imports (these in wall-clock time: they
  run in processes of their own, with bytecode caches as a student's Python keeps them).

Pinocchio (``pip install pin``) and the Robotics Toolbox
(``pip install roboticstoolbox-python``) are optional: where one is missing its
rows say so. Install them beside robodyn in a venv of their own, not in the course's
.venv. The peers are built in benchmarks/peers.py and checked against robodyn
before they are timed. This machine is shared: compare the ratios of one run.
"""

import os
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import robodyn as rd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peers import SympyBaseline, pin, pinocchio_arm, rtb, toolbox_arm  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
QUICK = "--quick" in sys.argv
NOTEBOOKS_ONLY = "--notebooks" in sys.argv


def arm_params(n):
    """Unequal link parameters, the same for robodyn and Pinocchio."""
    rng = np.random.default_rng(n)
    p = {}
    for i in range(1, n + 1):
        length = float(rng.uniform(0.4, 1.0))
        p |= {f"m{i}": float(rng.uniform(0.5, 2.0)), f"l{i}": length,
              f"r{i}": float(rng.uniform(0.3, 0.6)) * length,
              f"I{i}": float(rng.uniform(0.01, 0.1))}
    return p | {"g": 9.81}


def seconds_per_call(fn, number=1, clock=time.process_time):
    """CPU seconds of one call of fn, averaged over `number` calls."""
    start = clock()
    for _ in range(number):
        fn()
    return (clock() - start) / number


def median_time(fn, repeat=7, number=1, clock=time.process_time):
    """Median CPU seconds of one call of fn (each timing averages `number` calls)."""
    return statistics.median(seconds_per_call(fn, number, clock) for _ in range(repeat))


def paired_times(ours, peer, repeat=7, number=1):
    """Medians of ours() and peer() timed in turns, so that a change in the machine's
    load during the run falls on both alike (peer None: ours alone)."""
    if peer is None:
        return median_time(ours, repeat, number), None
    pairs = [(seconds_per_call(ours, number), seconds_per_call(peer, number))
             for _ in range(repeat)]
    return tuple(statistics.median(column) for column in zip(*pairs))


def fmt(seconds):
    for unit, scale in (("s", 1), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"


def row(what, ours, peer=None, goal=""):
    ratio = f"{peer / ours:6.2f}x" if peer else "     -"
    print(f"  {what:<46} {fmt(ours):>10} {fmt(peer) if peer else '-':>10} {ratio}  {goal}")


def missing(what, package):
    print(f"  {what:<46} {'-':>10} {'-':>10}      -  not installed (pip install {package})")


def inverse_dynamics(n, samples=100_000):
    p = arm_params(n)
    arm = rd.models.planar_arm(n)
    num = arm.numeric(p)
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-2, 2, (3, samples, n))
    reference = num.inverse_dynamics(q[:200], qd[:200], qdd[:200])

    def ours():
        return num.inverse_dynamics(q, qd, qdd)
    repeat = 5 if QUICK else 9
    print(f"  inverse dynamics, {samples:,} samples, n={n}")
    if pin is None:
        missing("  vs pinocchio.rnea in a Python loop", "pin")
    else:
        model, data = pinocchio_arm(n, p)
        rows = slice(0, 10_000)  # a loop over 10,000 samples, scaled to 100,000

        def loop():
            for a, b, c in zip(q[rows], qd[rows], qdd[rows]):
                pin.rnea(model, data, a, b, c)
        tau = np.array([pin.rnea(model, data, a, b, c).copy()
                        for a, b, c in zip(q[:200], qd[:200], qdd[:200])])
        assert np.allclose(tau, reference, rtol=1e-9, atol=1e-9), "Pinocchio's arm differs"
        mine, theirs = paired_times(ours, loop, repeat)
        row("  vs pinocchio.rnea in a Python loop", mine, theirs * samples / 10_000,
            "goal >= 10x" if n == 2 else "goal >= 5x")
    if rtb is None:
        missing("  vs Robotics Toolbox rne, batched", "roboticstoolbox-python")
    else:
        robot = toolbox_arm(n, p)
        assert np.allclose(robot.rne(q[:200], qd[:200], qdd[:200]), reference, rtol=1e-9,
                           atol=1e-9), "the Robotics Toolbox's arm differs"
        row("  vs Robotics Toolbox rne, batched",
            *paired_times(ours, lambda: robot.rne(q, qd, qdd), repeat))
    base = SympyBaseline(arm, p)
    assert np.allclose(base.inverse_dynamics(q[:200], qd[:200], qdd[:200]), reference,
                       rtol=1e-12, atol=1e-12)
    row("  vs sympy lambdify + cse, numpy, one call",
        *paired_times(ours, lambda: base.inverse_dynamics(q, qd, qdd), repeat))
    # memory above the arrays themselves (numpy reports its allocations to tracemalloc)
    tracemalloc.start()
    start = tracemalloc.get_traced_memory()[0]
    tau = ours()
    peak = tracemalloc.get_traced_memory()[1] - start - tau.nbytes
    tracemalloc.stop()
    print(f"  {'  memory above input and output arrays':<46} {peak / 1e6:>7.1f} MB"
          f"{'':>19}goal <= 50 MB")


def right_hand_sides(arm, p):
    """{name: f(t, y)} of the peers that are installed, each checked against robodyn's."""
    n = arm.n
    num = arm.numeric(p)
    base = SympyBaseline(arm, p)
    peers = {}
    if pin is not None:
        model, data = pinocchio_arm(n, p)
        zero = np.zeros(n)

        def aba(time, y):
            return np.concatenate([y[n:], pin.aba(model, data, y[:n], y[n:], zero)])
        peers["pinocchio.aba"] = aba
    if n <= 2:
        peers["lambdify + cse, math, solved symbolically"] = base.symbolic_rhs()
    peers["lambdify, numpy + numpy.linalg.solve"] = base.numpy_rhs()
    y = np.random.default_rng(2).uniform(-1, 1, 2 * n)
    reference = num.ode_rhs()(0.0, y)
    for name, rhs in peers.items():
        assert np.allclose(rhs(0.0, y), reference, rtol=1e-9), f"{name} differs"
    return peers


def single_calls(n):
    """One state through the public API, as plain lists of floats (and one row with 1-D
    arrays), each beside the Pinocchio call that computes the same on numpy arrays."""
    p = arm_params(n)
    num = rd.models.planar_arm(n).numeric(p)
    rng = np.random.default_rng(1)
    q, qd, x = (rng.uniform(-1, 1, n).tolist() for _ in range(3))
    Q, V, X = (np.array(a) for a in (q, qd, x))
    goal = "goal <= 3 µs" if n == 2 else "goal <= 10 µs"
    ours = {"forward_dynamics(q, qd, tau)": lambda: num.forward_dynamics(q, qd, x),
            "  the same, q, qd, tau 1-D arrays": lambda: num.forward_dynamics(Q, V, X),
            "inverse_dynamics(q, qd, qdd)": lambda: num.inverse_dynamics(q, qd, x),
            "mass_matrix(q)": lambda: num.mass_matrix(q),
            "energy(q, qd)": lambda: num.energy(q, qd)}
    theirs = dict.fromkeys(ours)
    if pin is not None:
        model, data = pinocchio_arm(n, p)
        theirs = {"forward_dynamics(q, qd, tau)": ("aba", lambda: pin.aba(model, data, Q, V, X)),
                  "  the same, q, qd, tau 1-D arrays": ("aba",
                                                        lambda: pin.aba(model, data, Q, V, X)),
                  "inverse_dynamics(q, qd, qdd)": ("rnea",
                                                   lambda: pin.rnea(model, data, Q, V, X)),
                  "mass_matrix(q)": ("crba", lambda: pin.crba(model, data, Q)),
                  "energy(q, qd)": ("computeMechanicalEnergy",
                                    lambda: pin.computeMechanicalEnergy(model, data, Q, V))}
        for key, (name, call) in theirs.items():  # the same numbers, or no comparison
            theirs_now, ours_now = np.asarray(call()), np.asarray(ours[key]())
            if name == "crba":  # some versions fill the upper triangle only
                theirs_now, ours_now = np.triu(theirs_now), np.triu(ours_now)
            assert np.allclose(theirs_now, ours_now, rtol=1e-9, atol=1e-9), \
                f"pinocchio.{name} differs"
    number = 5_000 if QUICK else 20_000
    print(f"  one state, n={n}, through NumericModel (plain lists of floats), "
          f"beside Pinocchio")
    for key, call in ours.items():
        peer = theirs[key]
        if peer is None:
            row(f"  {key}", median_time(call, 7, number), None, goal)
        else:
            row(f"  {key}", *paired_times(call, peer[1], repeat=7, number=number),
                f"{goal} (peer: pin.{peer[0]})")


# Two uniform rods of 1 kg and 1 m, the textbook 2R arm: its free swing from rest,
# stretched out level, takes about as many DOP853 steps as the peer run did
TEXTBOOK_ARM = {"m1": 1.0, "l1": 1.0, "r1": 0.5, "I1": 1 / 12,
                "m2": 1.0, "l2": 1.0, "r2": 0.5, "I2": 1 / 12, "g": 9.81}


def energy_drift(num, q, qd):
    """(max - min) / E0 of the energy along a motion, with E measured from the arm hanging
    at rest. Where V = 0 is a choice (robodyn's is at joint 1) and |E0| changes with it,
    even to zero; from rest E >= 0 for every motion, as is usual for a pendulum."""
    rest = num.energy(np.array([[-np.pi / 2] + [0.0] * (q.shape[1] - 1)]),
                      np.zeros((1, q.shape[1])))[0]
    energy = num.energy(q, qd) - rest
    return float(np.ptp(energy) / energy[0])


def free_swing():
    """rd.simulate as a user calls it, on the LagrangianSystem with the parameters as a dict:
    each call binds them (sys.numeric(params)), checks the start, integrates and computes
    q̈ and the energy at the samples. The system's code is generated on its first call and
    kept on it (as Pinocchio's model is built once): that one-time cost, and Pinocchio's,
    are printed on a line of their own."""
    clock = time.process_time
    start = clock()
    arm = rd.models.planar_arm(2)
    traj = rd.simulate(arm, [0.0, 0.0], [0.0, 0.0], (0, 10), params=TEXTBOOK_ARM)
    first = clock() - start
    num = traj.model
    y0 = np.zeros(4)

    def ours():
        return rd.simulate(arm, [0.0, 0.0], [0.0, 0.0], (0, 10), params=TEXTBOOK_ARM)
    calls = solve_ivp(num.ode_rhs(), (0, 10), y0, method="DOP853", t_eval=traj.t,
                      rtol=1e-10, atol=1e-12).nfev
    print(f"  10 s free swing of the 2R arm, DOP853, {calls} right-hand-side calls, "
          f"{len(traj.t)} samples")
    print("  rd.simulate(arm, q0, qd0, (0, 10), params=...), set-up included, beside solve_ivp")
    if pin is None:
        missing("  vs pinocchio.aba", "pin")
    drifts = {}
    for name, rhs in right_hand_sides(arm, TEXTBOOK_ARM).items():
        def theirs(rhs=rhs):
            return solve_ivp(rhs, (0, 10), y0, method="DOP853", t_eval=traj.t,
                             rtol=1e-10, atol=1e-12)
        sol = theirs()
        drifts[name] = energy_drift(num, sol.y[:2].T, sol.y[2:].T)
        row(f"  vs {name}", *paired_times(ours, theirs, repeat=5),
            "goal >= 1x" if name == "pinocchio.aba" else "")
    if pin is not None:
        start = clock()
        model, _ = pinocchio_arm(2, TEXTBOOK_ARM)
        built = clock() - start
        print(f"  {'  once: model + its code, and a first simulate':<46} {fmt(first):>10} "
              f"{fmt(built):>10}       -  (peer: building the Pinocchio model alone)")
    else:
        print(f"  {'  once: model + its code, and a first simulate':<46} {fmt(first):>10}")
    peer = drifts.get("pinocchio.aba")
    print(f"  {'  relative energy drift, E from rest':<46} "
          f"{energy_drift(num, traj.q, traj.qd):>10.2e}"
          f" {'-' if peer is None else f'{peer:.2e}':>10}{'':>8}goal <= 1e-9"
          f"{'' if peer is None else '  (peer: pinocchio.aba)'}")
    harder_swings(num)


def harder_swings(num):
    """The drift is the integrator's, at its tolerance: it grows with how wild the swing
    is, whoever computes the right-hand side. Printed over a grid of starts at rest."""
    step = 60 if QUICK else 30
    angles = np.radians(np.arange(-180, 180, step))
    drifts = {}
    for first in angles:
        for second in angles:
            traj = rd.simulate(num, [first, second], [0.0, 0.0], (0, 10))
            if not np.allclose([first, second], [-np.pi / 2, 0.0]):  # at rest: E0 = 0
                drifts[first, second] = energy_drift(num, traj.q, traj.qd)
    worst = max(drifts, key=drifts.get)
    print(f"  {f'  over {len(drifts)} starts on a {step}° grid: median, worst':<46} "
          f"{statistics.median(drifts.values()):>10.2e} {drifts[worst]:>10.2e}"
          f"  (worst from {np.degrees(worst[0]):.0f}°, {np.degrees(worst[1]):.0f}°)")
    tight = rd.simulate(num, list(worst), [0.0, 0.0], (0, 10), rtol=1e-11)
    print(f"  {'  that worst start with rtol 1e-11':<46} "
          f"{energy_drift(num, tight.q, tight.qd):>10.2e}")


def widget_update():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import robodyn.widgets  # noqa: F401
    except ImportError as exc:
        print(f"  widget update: skipped ({exc})")
        return
    p = arm_params(2)
    explorer = rd.widgets.explore(rd.models.planar_arm(2), p, q0=[0.5, 0.0], t_end=4.0,
                                  plots=("arm", "q"))
    slider = explorer.sliders["m2"]
    values = iter(np.linspace(p["m2"] * 0.5, p["m2"] * 1.5, 1000))

    def move():  # the slider moves: simulated, drawn and rendered to the PNG it shows
        slider.value = float(next(values))
    update = median_time(move, repeat=7)
    row("widget update of the 2R explorer (sim + PNG)", update, None, "goal <= 100 ms")
    # where it goes, at the last slider value: figure() simulates and redraws in place
    sim = median_time(explorer.simulate, repeat=7)
    figure = median_time(explorer.figure, repeat=7)
    redraw = figure - sim  # a difference of two medians: below a millisecond, noise
    print(f"  {'  simulate / redraw / PNG (separate medians)':<46} {fmt(sim):>10} "
          f"{'< 1 ms' if redraw < 1e-3 else fmt(redraw):>10} {fmt(max(update - figure, 0)):>10}")


def as_a_student_has_it():
    """Python as a student's machine has it: bytecode caches written and read.

    Where PYTHONDONTWRITEBYTECODE is set (this workplace's sessions set it), every process
    compiles robodyn from source, a tenth to a third of a second that a student's second
    run no longer pays. The variable is dropped for the processes started below, and one
    import writes the caches first."""
    os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    subprocess.run([sys.executable, "-c", "import robodyn.spatial, robodyn.plotting, "
                    "robodyn.widgets, robodyn.animation, robodyn.diagrams"], check=True,
                   capture_output=True)


def import_time():
    code = ("import time; t0 = time.perf_counter(); import sympy, numpy, scipy.integrate; "
            "t1 = time.perf_counter(); import robodyn; t2 = time.perf_counter(); "
            "print(t1 - t0, t2 - t1)")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(3 if QUICK else 5)]
    base = statistics.median(float(r[0]) for r in runs)
    extra = statistics.median(float(r[1]) for r in runs)
    print(f"  {'import sympy, numpy, scipy':<46} {fmt(base):>10}")
    row("import robodyn on top of them", extra, None, "goal <= 0.5 s")


def notebooks():
    try:
        import nbformat
        from nbclient import NotebookClient
    except ImportError as exc:
        print(f"  notebooks: skipped ({exc})")
        return
    from datetime import datetime

    def seconds(cell):  # the kernel's own timing of one cell, as nbclient records it
        when = cell.metadata["execution"]
        start, end = (datetime.fromisoformat(when[k].replace("Z", "+00:00"))
                      for k in ("iopub.execute_input", "shell.execute_reply"))
        return (end - start).total_seconds()

    def run(path):
        nb = nbformat.read(path, as_version=4)
        start = time.perf_counter()
        NotebookClient(nb, timeout=120, kernel_name="python3", record_timing=True,
                       resources={"metadata": {"path": str(path.parent)}}).execute()
        setup = next(c for c in nb.cells if c.cell_type == "code")
        return time.perf_counter() - start, seconds(setup)

    rounds = 3 if NOTEBOOKS_ONLY else 1
    paths = sorted((ROOT / "lectures").glob("[0-9]*.ipynb"))
    times = {path: [] for path in paths}
    for _ in range(rounds):  # round by round, so that a slow spell falls on every lecture
        for path in paths:
            times[path].append(run(path))
    def slowest(values):
        return f" (slowest of {rounds}: {fmt(max(values))})" if rounds > 1 else ""

    for path in paths:
        total = [run_time for run_time, _ in times[path]]
        first = [cell for _, cell in times[path]]
        row(f"notebook {path.name}", statistics.median(total), None,
            "goal <= 10 s" + slowest(total))
        row("  its first (import) cell", statistics.median(first), None,
            "goal <= 1 s" + slowest(first))


if __name__ == "__main__":
    versions = [f"{name} {module.__version__}" for name, module
                in (("Pinocchio", pin), ("Robotics Toolbox", rtb)) if module is not None]
    print(", ".join(versions) or "No optional peer is installed: their rows say so.", "\n")
    print(f"  {'what':<46} {'robodyn':>10} {'peer':>10}  peer/robodyn")
    if NOTEBOOKS_ONLY:
        as_a_student_has_it()
        import_time()
        notebooks()
        sys.exit()
    for n in (2, 6):
        inverse_dynamics(n)
    for n in (2, 6):
        single_calls(n)
    free_swing()
    widget_update()
    as_a_student_has_it()
    import_time()
    if not QUICK:
        notebooks()
