"""Recursive Newton–Euler for planar serial chains of revolute joints.

An independent route to the joint torques: velocities and accelerations are
propagated outward from the base, then forces and moments inward from the tip,
link by link, with Newton's and Euler's laws. No energies, no Lagrangian: when
it agrees with `LagrangianSystem`, both are right.

Conventions are those of `models.planar_arm`: relative joint angles, θ₁ from
the +x axis, gravity along -y; link i has mass m_i, length l_i, centre of mass
at r_i from joint i on the link's axis, and inertia I_i about its centre of mass.

Example:
    >>> import numpy as np
    >>> from robodyn import newton_euler
    >>> p = {'m1': 1.0, 'l1': 1.0, 'r1': 0.5, 'I1': 0.1, 'g': 9.81}
    >>> float(newton_euler.inverse_dynamics([0.0], [0.0], [0.0], p)[0])  # hold it level
    4.905
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ._validate import check_real

__all__ = ["inverse_dynamics", "inverse_dynamics_symbolic", "link_parameters"]


def link_parameters(n):
    """The parameter names of an n-link planar arm, in order: m1, l1, r1, I1, ..., g.

    Example:
        >>> link_parameters(1)
        ['m1', 'l1', 'r1', 'I1', 'g']
    """
    return [f"{p}{i}" for i in range(1, n + 1) for p in ("m", "l", "r", "I")] + ["g"]


def _cross(a, b):
    """z-component of the cross product of two planar vectors."""
    return a[0] * b[1] - a[1] * b[0]


def _recursion(q, qd, qdd, m, l, r, inertia, g, cos, sin, external=None):
    """The two sweeps; works on numbers, numpy arrays (a sample axis) or sympy objects."""
    n = len(q)
    phi = w = alpha = 0
    a_joint = (0 * g, 0 * g)  # acceleration of joint i, starting at the fixed base
    frames = []
    for i in range(n):  # outward: angles, rates, accelerations of each link
        phi, w, alpha = phi + q[i], w + qd[i], alpha + qdd[i]
        e = (cos(phi), sin(phi))  # unit vector along link i
        e_perp = (-e[1], e[0])

        def point(dist, e=e, e_perp=e_perp, w=w, alpha=alpha, a0=a_joint):
            # a_P = a_0 + α × (d e) + ω × (ω × d e) in the plane
            return (a0[0] + dist * (alpha * e_perp[0] - w * w * e[0]),
                    a0[1] + dist * (alpha * e_perp[1] - w * w * e[1]))

        frames.append((e, alpha, point(r[i])))
        a_joint = point(l[i])
    # inward: force f and moment n that link i-1 exerts on link i at joint i
    # the tip pushes on the environment with f_{n+1} = external
    f_next = (0 * g, 0 * g) if external is None else (external[0], external[1])
    n_next = 0 * g
    tau = [None] * n
    for i in reversed(range(n)):
        e, alpha, a_c = frames[i]
        # Newton: f_i - f_{i+1} + m_i g_vec = m_i a_c, with g_vec = (0, -g)
        f = (f_next[0] + m[i] * a_c[0], f_next[1] + m[i] * (a_c[1] + g))
        # Euler about the centre of mass: n_i - n_{i+1} + (p_i - c)×f_i - (p_{i+1} - c)×f_{i+1}
        #   = I_i α_i, with p_i - c = -r_i e and p_{i+1} - c = (l_i - r_i) e
        rf = (r[i] * e[0], r[i] * e[1])
        lf = ((l[i] - r[i]) * e[0], (l[i] - r[i]) * e[1])
        moment = n_next + inertia[i] * alpha + _cross(rf, f) + _cross(lf, f_next)
        tau[i] = moment
        f_next, n_next = f, moment
    return tau


def _split(params, n):
    names = link_parameters(n)
    if not isinstance(params, dict):
        raise TypeError(f"params must be a dict with {', '.join(names)}, got "
                        f"{type(params).__name__}")
    missing = [k for k in names if k not in params]
    unknown = [k for k in params if k not in names]
    if missing or unknown:
        raise ValueError(f"params must have exactly {', '.join(names)}"
                         + (f"; missing {', '.join(missing)}" if missing else "")
                         + (f"; unknown {', '.join(map(str, unknown))}" if unknown else ""))
    return params


def inverse_dynamics(q, qd, qdd, params, tip_force=None):
    """Joint torques of a planar n-link arm by recursive Newton–Euler, numerically.

    Args:
        q, qd, qdd: joint angles, rates, accelerations; shape (n,) or (samples, n).
        params: dict with m_i, l_i, r_i, I_i for each link and g.
        tip_force: optional force (Fx, Fy) that the arm's tip exerts on the
            environment (the environment pushes back with minus it).

    Returns:
        τ with the shape of q.

    Example:
        >>> from robodyn import newton_euler
        >>> p = {'m1': 2.0, 'l1': 1.0, 'r1': 1.0, 'I1': 0.0, 'g': 0.0}
        >>> float(newton_euler.inverse_dynamics([0.0], [0.0], [3.0], p)[0])  # m r² θ̈
        6.0
    """
    arrays = []
    for name, value in (("q", q), ("qd", qd), ("qdd", qdd)):
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be an array of joint values, got {value!r}") from None
        if arr.ndim not in (1, 2) or arr.shape[-1] == 0:
            raise ValueError(f"{name} must have shape (n,) or (samples, n), got {arr.shape}")
        arrays.append(arr)
    q, qd, qdd = arrays
    if not q.shape == qd.shape == qdd.shape:
        raise ValueError(f"q, qd and qdd must have the same shape, got {q.shape}, {qd.shape}, "
                         f"{qdd.shape}")
    n = q.shape[-1]
    p = _split(params, n)
    values = {k: check_real(v, f"params[{k!r}]") for k, v in p.items()}
    m = [values[f"m{i}"] for i in range(1, n + 1)]
    l = [values[f"l{i}"] for i in range(1, n + 1)]
    r = [values[f"r{i}"] for i in range(1, n + 1)]
    inertia = [values[f"I{i}"] for i in range(1, n + 1)]
    ext = None if tip_force is None else np.asarray(tip_force, dtype=float)
    tau = _recursion(q.T, qd.T, qdd.T, m, l, r, inertia, values["g"], np.cos, np.sin, ext)
    return np.stack(np.broadcast_arrays(*tau), axis=-1)


def inverse_dynamics_symbolic(coordinates, parameters, expand=True):
    """The same recursion on sympy objects: τ as a Matrix in q, q̇, q̈ and the parameters.

    Args:
        coordinates: the joint angles, sympy functions of t (e.g. a planar
            arm's ``sys.coordinates``).
        parameters: dict name -> Symbol with m_i, l_i, r_i, I_i and g.
        expand: expand each τ_i into a sum of terms (True, for reading and
            comparing); False keeps the nested form of the recursion, whose
            shared parts make it cheap to evaluate (about 40 operations a link
            once common subexpressions are taken out, against the O(n³) terms
            of M q̈ + C q̇ + G).

    Example:
        >>> import robodyn as rd, sympy as sp
        >>> th = [rd.dynamicsymbols('theta1')]
        >>> p = {k: sp.Symbol(k) for k in ['m1', 'l1', 'r1', 'I1', 'g']}
        >>> tau = inverse_dynamics_symbolic(th, p)
        >>> sp.simplify(tau[0] - (p['I1'] + p['m1']*p['r1']**2)*th[0].diff(rd.t, 2)
        ...             - p['m1']*p['g']*p['r1']*sp.cos(th[0]))
        0
    """
    from .lagrange import t
    n = len(coordinates)
    p = _split(parameters, n)
    q = list(coordinates)
    qd = [c.diff(t) for c in q]
    qdd = [c.diff(t, 2) for c in q]
    pick = [[p[f"{s}{i}"] for i in range(1, n + 1)] for s in ("m", "l", "r", "I")]
    tau = _recursion(q, qd, qdd, *pick, p["g"], sp.cos, sp.sin)
    return sp.Matrix([sp.expand(x) if expand else x for x in tau])
