"""Derivation time and size of spatial arms' M: robodyn's serial_arm beside sympy's KanesMethod.

Usage: python benchmarks/spatial.py [kane_upto]   (default 6: Kane for both arms)

Two arms, every inertial parameter a symbol (m_i, c_i, the six entries of I_i, and g):

* 3 joints: the elbow arm (0, π/2, d1, θ1), (a2, 0, 0, θ2), (a3, 0, 0, θ3), lengths symbols;
* 6 joints: the Puma 560's DH table (numbers), models.PUMA560_DH.

robodyn's time is what a user pays: models.serial_arm(...) and the first access of
mass_matrix, coriolis_matrix and gravity_vector. Kane's is sympy.physics.mechanics from
frames and points (tests/test_spatial.kane_model) to KanesMethod.kanes_equations, which
gives M and the forcing terms (no C). Sizes are sympy's count_ops of M (robodyn's also of
C and G). The numeric layer's code generation (tau and M + h, generated on first use) is
timed as well, with the cost of one state of the simulation's right-hand side and one
update of spatial.explore_arm (a slider moved: pose, G and M recomputed and the picture
redrawn; its goal is 100 ms). Wall-clock seconds on a shared machine: compare ratios, not
absolutes.
"""

import math
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp

import robodyn as rd

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tests.test_spatial import arm_symbols, kane_model  # noqa: E402


def arms():
    d1, a2, a3 = sp.symbols("d1 a2 a3", real=True)
    elbow = [(0, sp.pi / 2, d1, 0), (a2, 0, 0, 0), (a3, 0, 0, 0)]
    return [("3R elbow", elbow, "RRR"), ("Puma 560 (6R)", rd.models.PUMA560_DH, "RRRRRR")]


def timed(fn, *args):
    start = time.perf_counter()
    out = fn(*args)
    return time.perf_counter() - start, out


def robodyn_forms(rows, joints):
    arm = rd.models.serial_arm(rows, joints)
    return arm, arm.mass_matrix, arm.coriolis_matrix, arm.gravity_vector


def kane_forms(arm, rows):
    masses, coms, inertias = arm_symbols(arm)
    M, forcing, _ = kane_model(rows, arm.joints, arm.convention, (0, 0, -1), masses, coms,
                               inertias, arm.parameters["g"])
    return M, forcing


def numeric_setup(arm):
    rng = np.random.default_rng(0)
    num = arm.numeric({k: float(rng.uniform(0.2, 1.0)) for k in arm.parameters})
    q = np.zeros(arm.n)
    num.inverse_dynamics(q, q, q)
    num.forward_dynamics(q, q, q)
    return num


def per_sample(num, samples=20000):
    rng = np.random.default_rng(1)
    q, qd, qdd = rng.uniform(-1, 1, (3, samples, num.n))
    start = time.perf_counter()
    num.inverse_dynamics(q, qd, qdd)
    return (time.perf_counter() - start) / samples


def rhs_time(num, calls=2000):
    f = num.ode_rhs()
    y = np.full(2 * num.n, 0.3)
    start = time.perf_counter()
    for _ in range(calls):
        f(0.0, y)
    return (time.perf_counter() - start) / calls


def explorer_update(arm, moves=20):
    import os

    import matplotlib
    matplotlib.use("Agg")
    from robodyn import spatial

    os.environ["ROBODYN_STATIC_EXPLORERS"] = "1"
    explorer = spatial.explore_arm(arm)
    explorer.sliders["q2"].value = 0.05  # the first update draws the background once
    start = time.perf_counter()
    for k in range(moves):
        explorer.sliders["q2"].value = 0.1 + 0.02 * k
    return (time.perf_counter() - start) / moves


if __name__ == "__main__":
    kane_upto = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    print(f"{'arm':<15} {'robodyn s':>10} {'Kane s':>9} {'Kane/robodyn':>13} {'ops M robodyn':>14}"
          f" {'ops M Kane':>11} {'ops C':>9} {'ops G':>7} {'codegen s':>10} {'ID µs/sample':>13}")
    for name, rows, joints in arms():
        t_rd, (arm, M, C, G) = timed(robodyn_forms, rows, joints)
        if len(joints) <= kane_upto:
            t_k, (M_k, _) = timed(kane_forms, arm, rows)
            ops_k = sp.count_ops(M_k)
            ratio = f"{t_k / t_rd:13.1f}"
        else:
            t_k, ops_k, ratio = math.nan, "-", f"{'-':>13}"
        t_gen, num = timed(numeric_setup, arm)
        print(f"{name:<15} {t_rd:>10.2f} {t_k:>9.2f} {ratio} {sp.count_ops(M):>14}"
              f" {ops_k:>11} {sp.count_ops(C):>9} {sp.count_ops(G):>7} {t_gen:>10.2f}"
              f" {per_sample(num) * 1e6:>13.2f}", flush=True)
    print()
    print(f"{'ready arm':<15} {'rhs µs':>8} {'explorer update ms':>19}")
    for name in ("puma560", "panda"):
        arm = getattr(rd.models, name)()
        num = arm.numeric()
        print(f"{name:<15} {rhs_time(num) * 1e6:>8.1f} {explorer_update(arm) * 1e3:>19.1f}",
              flush=True)
