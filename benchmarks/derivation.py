"""Derivation time and size of the n-link planar arm's M, C, G: robodyn beside sympy.

Usage: python benchmarks/derivation.py [max_n [trigsimp_upto]]   (defaults 6 and 3)

The last column is the size sympy's trigsimp brings Kane's M down to (it takes
seconds at n = 3, a minute or more at n = 4, and does not finish at n = 5).

For each n, the same arm (masses, lengths, centre-of-mass offsets, inertias,
gravity along -y) is derived by models.planar_arm, by sympy's LagrangesMethod
and by KanesMethod, in the same run; times are wall-clock seconds, sizes are
sympy's count_ops of the mass matrix. Compare ratios, not absolute numbers:
this machine is shared.
"""

import sys
import time
from pathlib import Path

import sympy as sp
import sympy.physics.mechanics as me

import robodyn as rd

# the reference arm lives with the tests, which check robodyn against it
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tests.mechanics_reference import sympy_arm  # noqa: E402


def kane(n):
    q, u, bodies, loads, frame = sympy_arm(n)
    kd = [qi.diff() - ui for qi, ui in zip(q, u)]
    km = me.KanesMethod(frame, q_ind=q, u_ind=u, kd_eqs=kd)
    km.kanes_equations(bodies, loads)
    return km.mass_matrix


def lagrange(n):
    q, u, bodies, loads, frame = sympy_arm(n)
    # the bodies move with the speeds u; with u = q̇ the Lagrangian is in q and q̇
    L = me.Lagrangian(frame, *bodies).subs({ui: q[i].diff() for i, ui in enumerate(u)})
    lm = me.LagrangesMethod(L, q, forcelist=[(p, f) for p, f in loads], frame=frame)
    lm.form_lagranges_equations()
    return lm.mass_matrix


def timed(fn, *args):
    start = time.perf_counter()
    result = fn(*args)
    return time.perf_counter() - start, result


def robodyn_arm(n):
    arm = rd.models.planar_arm(n)
    _ = arm.coriolis_matrix, arm.gravity_vector  # C and G count too
    return arm.mass_matrix


def simplified_ops(M, seed=1):
    """count_ops of M after sympy's trigsimp (seeded: its run time varies from run to run)."""
    sp.core.random.seed(seed)
    return sp.count_ops(sp.trigsimp(M))


if __name__ == "__main__":
    top = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    simplify_upto = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    print(f"{'n':>2} {'robodyn s':>10} {'Kane s':>8} {'Lagrange s':>11} {'Kane/robodyn':>13}"
          f" {'ops robodyn':>12} {'ops Kane':>9} {'ops Lagrange':>13} {'ops trigsimp':>13}")
    for n in range(2, top + 1):
        t_rd, M_rd = timed(robodyn_arm, n)
        t_k, M_k = timed(kane, n)
        t_l, M_l = timed(lagrange, n)
        ops_s = simplified_ops(M_k) if n <= simplify_upto else "-"
        print(f"{n:>2} {t_rd:>10.3f} {t_k:>8.3f} {t_l:>11.3f} {t_k / t_rd:>13.2f}"
              f" {sp.count_ops(M_rd):>12} {sp.count_ops(M_k):>9} {sp.count_ops(M_l):>13}"
              f" {ops_s:>13}", flush=True)
