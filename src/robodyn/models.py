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

__all__ = ["spring_mass", "pendulum"]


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
