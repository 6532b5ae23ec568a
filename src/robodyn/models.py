"""The ready-made systems of the course, each returned as a `LagrangianSystem`.

Defaults are the simplest system of each kind; keyword options add damping,
a rigid body's inertia or an applied force.

Example:
    >>> import robodyn as rd
    >>> rd.models.pendulum().equations_of_motion
    Matrix([[g*l*m*sin(theta(t)) + l**2*m*Derivative(theta(t), (t, 2))]])
"""

from __future__ import annotations

import sympy as sp

from .lagrange import LagrangianSystem, dynamicsymbols, t

__all__ = ["spring_mass", "pendulum", "planar_arm"]


def _flag(value, name):
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return value


def spring_mass(damping=False, forcing=False):
    """A mass m on a spring of stiffness k; coordinate x from the rest position.

    Args:
        damping: add a viscous damper, generalized force -c ẋ.
        forcing: add an applied harmonic force F0 cos(w t).

    Example:
        >>> import robodyn as rd
        >>> rd.models.spring_mass(damping=True).equations_of_motion[0]
        c*Derivative(x(t), t) + k*x(t) + m*Derivative(x(t), (t, 2))
    """
    _flag(damping, "damping")
    _flag(forcing, "forcing")
    x = dynamicsymbols("x")
    m, k = sp.symbols("m k", positive=True)
    params = [m, k]
    force = sp.S.Zero
    if damping:
        c = sp.Symbol("c", nonnegative=True)
        params.append(c)
        force -= c * x.diff(t)
    if forcing:
        F0, w = sp.Symbol("F0", real=True), sp.Symbol("w", positive=True)
        params += [F0, w]
        force += F0 * sp.cos(w * t)
    name = "the damped spring-mass system" if damping else "the spring-mass system"
    return LagrangianSystem([x], m * x.diff(t) ** 2 / 2, k * x ** 2 / 2,
                            forces=[force], parameters=params, name=name)


def pendulum(rigid_body=False, damping=False):
    """A pendulum swinging in a vertical plane; theta from the downward vertical.

    The potential energy is zero at the bottom, V = m g r (1 - cos θ).

    Args:
        rigid_body: False (default) for a point mass m at distance l from the
            pivot; True for a rigid body of mass m with its centre of mass at
            distance r from the pivot and inertia I about its centre of mass
            (the pivot then sees I + m r², the parallel-axis theorem).
        damping: add viscous friction at the pivot, generalized force -c θ̇.

    Example:
        >>> import robodyn as rd
        >>> rd.models.pendulum(rigid_body=True).mass_matrix
        Matrix([[I + m*r**2]])
    """
    _flag(rigid_body, "rigid_body")
    _flag(damping, "damping")
    th = dynamicsymbols("theta")
    m, g = sp.symbols("m g", positive=True)
    if rigid_body:
        r, inertia = sp.symbols("r I", positive=True)
        params = [m, r, inertia, g]
        J = inertia + m * r ** 2
        arm = r
        name = "the rigid-body pendulum"
    else:
        l = sp.Symbol("l", positive=True)
        params = [m, l, g]
        J = m * l ** 2
        arm = l
        name = "the pendulum"
    force = sp.S.Zero
    if damping:
        c = sp.Symbol("c", nonnegative=True)
        params.append(c)
        force = -c * th.diff(t)
        name = "the damped " + name.removeprefix("the ")
    return LagrangianSystem([th], J * th.diff(t) ** 2 / 2, m * g * arm * (1 - sp.cos(th)),
                            forces=[force], parameters=params, name=name)


def _compact(coefficient):
    """The smaller of the expanded and the factored form of a polynomial coefficient."""
    expanded = sp.expand(coefficient)
    factored = sp.factor_terms(sp.collect(expanded, sp.ordered(expanded.free_symbols)))
    return min((expanded, factored), key=sp.count_ops)


def planar_arm(n=2):
    """An n-link planar arm of revolute joints in a vertical plane.

    Link i has mass m_i, length l_i, its centre of mass at r_i from joint i
    along the link, and inertia I_i about its centre of mass; gravity g acts
    along -y. The joint angles θ_i are relative, θ₁ measured from the +x axis.

    M(q) and G(q) are built in closed form from the centre-of-mass Jacobians,
    with sums of angles kept together (cos(θ₂ + θ₃), never expanded), and C from
    their Christoffel symbols: compact without any general simplification, so
    even n = 6 takes well under a second.

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.planar_arm(2)
        >>> arm.mass_matrix[1, 1]
        I2 + m2*r2**2
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be a positive integer (the number of links), got {n!r}")
    th = dynamicsymbols(f"theta1:{n + 1}")
    m = sp.symbols(f"m1:{n + 1}", positive=True)
    l = sp.symbols(f"l1:{n + 1}", positive=True)
    r = sp.symbols(f"r1:{n + 1}", positive=True)
    inertia = sp.symbols(f"I1:{n + 1}", positive=True)
    g = sp.Symbol("g", positive=True)

    def arm(i, j):  # segment j of the path from the base to link i's centre of mass
        return l[j] if j < i else r[i]

    def cos_between(j, k):  # cos(φ_j - φ_k), φ_j = θ_1 + ... + θ_j (absolute angles)
        lo, hi = min(j, k), max(j, k)
        return sp.cos(sum(th[lo + 1:hi + 1])) if hi > lo else sp.S.One

    # M_ab = Σ_i m_i (∂p_ci/∂θ_a)·(∂p_ci/∂θ_b) + I_i [a, b ≤ i], grouped by the cosines
    M = sp.zeros(n, n)
    for a in range(n):
        for b in range(a, n):
            terms = {}
            for i in range(b, n):
                terms[sp.S.One] = terms.get(sp.S.One, 0) + inertia[i]
                for j in range(a, i + 1):
                    for k in range(b, i + 1):
                        key = cos_between(j, k)
                        terms[key] = terms.get(key, 0) + m[i] * arm(i, j) * arm(i, k)
            M[a, b] = M[b, a] = sum(_compact(c) * key for key, c in terms.items())
    # V = Σ_i m_i g y_ci, so G_a = ∂V/∂θ_a = Σ_j cos φ_j g Σ_{i ≥ j} m_i arm(i, j), j ≥ a
    phi = [sum(th[:j + 1]) for j in range(n)]
    G = sp.zeros(n, 1)
    for a in range(n):
        G[a] = sum(_compact(g * sum(m[i] * arm(i, j) for i in range(j, n))) * sp.cos(phi[j])
                   for j in range(a, n))
    V = sum(m[i] * g * (sum(l[j] * sp.sin(phi[j]) for j in range(i)) + r[i] * sp.sin(phi[i]))
            for i in range(n))
    qd = sp.Matrix([q.diff(t) for q in th])
    T = (qd.T * M * qd)[0] / 2
    params = [s for i in range(n) for s in (m[i], l[i], r[i], inertia[i])] + [g]
    name = "the planar 1-link arm" if n == 1 else f"the planar {n}-link arm"
    return LagrangianSystem(th, T, V, parameters=params, name=name,
                            mass_matrix=M, gravity_vector=G)
