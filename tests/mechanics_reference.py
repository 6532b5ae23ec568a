"""The n-link planar arm built with sympy.physics.mechanics: an independent reference.

Used by the tests (and by benchmarks/derivation.py) to check models.planar_arm
against sympy's own KanesMethod and LagrangesMethod on the same arm.
"""

import sympy as sp
import sympy.physics.mechanics as me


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
