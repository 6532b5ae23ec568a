"""Derivation time and size of the n-link planar arm's M, C, G: robodyn beside sympy.

Usage: python benchmarks/derivation.py [max_n [trigsimp_upto [repeat]]]   (defaults 6, 3, 3)

For each n, the same arm (masses, lengths, centre-of-mass offsets, inertias,
gravity along -y) is derived by models.planar_arm (M, C and G), by sympy's
KanesMethod and by LagrangesMethod (their equations, then the mass matrix).
Each derivation runs in a fresh Python process, as a student's first one does:
the imports (robodyn; sympy.physics.mechanics and the reference arm of the tests)
happen before the clock starts, and the time is the process's CPU time for the
derivation alone, so that other jobs on a shared machine do not count. Times are
medians over `repeat` processes (the spread, max/min, is printed too); sizes are
sympy's count_ops of the mass matrix. The last column is the size sympy's trigsimp
brings Kane's M down to (seconds at n = 3, a minute or more at n = 4; seeded, see
DESIGN.md). Compare ratios, not absolute numbers: this machine is shared.
"""

import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# one derivation, cold: the imports first, then the clock
CHILD = r"""
import json, sys, time
sys.path.insert(0, {root!r})
import sympy as sp
method, n = sys.argv[1], int(sys.argv[2])
if method == "robodyn":
    import robodyn as rd

    def derive():
        arm = rd.models.planar_arm(n)
        _ = arm.coriolis_matrix, arm.gravity_vector  # C and G count too
        return arm.mass_matrix
else:
    import sympy.physics.mechanics as me
    from tests.mechanics_reference import sympy_arm

    def derive():
        q, u, bodies, loads, frame = sympy_arm(n)
        if method == "kane":
            kd = [qi.diff() - ui for qi, ui in zip(q, u)]
            km = me.KanesMethod(frame, q_ind=q, u_ind=u, kd_eqs=kd)
            km.kanes_equations(bodies, loads)
            return km.mass_matrix
        # the bodies move with the speeds u; with u = q̇ the Lagrangian is in q and q̇
        L = me.Lagrangian(frame, *bodies).subs({{ui: q[i].diff() for i, ui in enumerate(u)}})
        lm = me.LagrangesMethod(L, q, forcelist=[(p, f) for p, f in loads], frame=frame)
        lm.form_lagranges_equations()
        return lm.mass_matrix
start = time.process_time()
M = derive()
seconds = time.process_time() - start
out = {{"seconds": seconds, "ops": int(sp.count_ops(M))}}
if len(sys.argv) > 3:  # trigsimp's size of this M (seeded: its run time varies run to run)
    sp.core.random.seed(1)
    out["trigsimp_ops"] = int(sp.count_ops(sp.trigsimp(M)))
print(json.dumps(out))
"""


def cold(method, n, trigsimp=False):
    """{'seconds', 'ops'[, 'trigsimp_ops']} of one derivation in a fresh process."""
    args = [sys.executable, "-c", CHILD.format(root=str(ROOT)), method, str(n)]
    if trigsimp:
        args.append("trigsimp")
    result = subprocess.run(args, capture_output=True, text=True, check=True)
    return json.loads(result.stdout.strip().splitlines()[-1])


def timed(method, n, repeat):
    """(median seconds, max/min, ops) over `repeat` fresh processes."""
    runs = [cold(method, n) for _ in range(repeat)]
    seconds = [r["seconds"] for r in runs]
    return statistics.median(seconds), max(seconds) / min(seconds), runs[0]["ops"]


if __name__ == "__main__":
    top = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    simplify_upto = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    repeat = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    print(f"cold derivations, CPU seconds, median of {repeat} processes (max/min in brackets)")
    print(f"{'n':>2} {'robodyn s':>15} {'Kane s':>15} {'Lagrange s':>15} {'robodyn/Kane':>13}"
          f" {'ops robodyn':>12} {'ops Kane':>9} {'ops Lagrange':>13} {'ops trigsimp':>13}")
    for n in range(2, top + 1):
        rows = {}
        for method in ("robodyn", "kane", "lagrange"):
            rows[method] = timed(method, n, repeat if method != "lagrange" or n <= 4 else 1)
        ops_s = cold("kane", n, trigsimp=True)["trigsimp_ops"] if n <= simplify_upto else "-"
        (t_rd, s_rd, o_rd), (t_k, s_k, o_k), (t_l, s_l, o_l) = rows.values()
        print(f"{n:>2} {t_rd:>8.3f} ({s_rd:.2f}) {t_k:>8.3f} ({s_k:.2f}) {t_l:>8.3f} ({s_l:.2f})"
              f" {t_rd / t_k:>13.2f} {o_rd:>12} {o_k:>9} {o_l:>13} {ops_s:>13}", flush=True)
