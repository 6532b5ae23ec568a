"""Derivation time and size of the n-link planar arm's M, C, G: robodyn beside sympy.

Usage: python benchmarks/derivation.py [max_n]   (default 6)

For each n, the same arm (masses, lengths, centre-of-mass offsets, inertias,
gravity along -y) is derived by models.planar_arm, by sympy's LagrangesMethod
and by KanesMethod, in the same run; times are wall-clock seconds, sizes are
sympy's count_ops of the mass matrix. Compare ratios, not absolute numbers:
this machine is shared.
"""

import sys
import time

import sympy as sp
import sympy.physics.mechanics as me

import robodyn as rd


def sympy_arm(n):
    """The planar arm as sympy.physics.mechanics bodies: returns (q, u, bodies, loads)."""
    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = me.dynamicsymbols(f"u1:{n + 1}")
    m = sp.symbols(f"m1:{n + 1}")
    l = sp.symbols(f"l1:{n + 1}")
    r = sp.symbols(f"r1:{n + 1}")
    inertia = sp.symbols(f"I1:{n + 1}")
    g = sp.Symbol("g")
    frame = me.ReferenceFrame("N")
    joint = me.Point("O")
    joint.set_vel(frame, 0)
    bodies, loads, previous = [], [], frame
    for i in range(n):
        link = previous.orientnew(f"A{i}", "Axis", (q[i], previous.z))
        link.set_ang_vel(frame, sum(u[: i + 1]) * frame.z)
        com = joint.locatenew(f"C{i}", r[i] * link.x)
        com.v2pt_theory(joint, frame, link)
        body = me.RigidBody(f"B{i}", com, link, m[i],
                            (me.inertia(link, 0, 0, inertia[i]), com))
        bodies.append(body)
        loads.append((com, -m[i] * g * frame.y))
        joint = joint.locatenew(f"P{i}", l[i] * link.x)
        joint.v2pt_theory(com, frame, link)
        previous = link
    return q, u, bodies, loads, frame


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


if __name__ == "__main__":
    top = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    print(f"{'n':>2} {'robodyn s':>10} {'Kane s':>8} {'Lagrange s':>11} {'Kane/robodyn':>13}"
          f" {'ops robodyn':>12} {'ops Kane':>9} {'ops Lagrange':>13}")
    for n in range(2, top + 1):
        t_rd, M_rd = timed(robodyn_arm, n)
        t_k, M_k = timed(kane, n)
        t_l, M_l = timed(lagrange, n)
        print(f"{n:>2} {t_rd:>10.3f} {t_k:>8.3f} {t_l:>11.3f} {t_k / t_rd:>13.2f}"
              f" {sp.count_ops(M_rd):>12} {sp.count_ops(M_k):>9} {sp.count_ops(M_l):>13}")
