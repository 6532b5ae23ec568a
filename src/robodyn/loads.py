"""Loads: the generalized force of a force at a point and of a torque on a body.

By virtual work. A force F applied at the point p(q) does the work
δW = F · δp = Σ_j (F · ∂p/∂q_j) δq_j, so its generalized force is

    Q_j = F · ∂p/∂q_j      (Q = Jᵀ F, with J = ∂p/∂q the point's Jacobian).

A torque T on a body whose angular velocity ω is linear in the rates,
ω = Σ_j (∂ω/∂q̇_j) q̇_j, does the work δW = T · δφ with δφ = Σ_j (∂ω/∂q̇_j) δq_j:

    Q_j = T · ∂ω/∂q̇_j.

Both answers are sympy columns, one row per coordinate, to add up and pass as
``forces=`` to a LagrangianSystem. In the plane a body's angular velocity and a
torque are single numbers (about the normal to the plane).

Example:
    >>> import sympy as sp, robodyn as rd
    >>> th = rd.dynamicsymbols('theta'); l, F = sp.symbols('l F', positive=True)
    >>> rd.point_force([l*sp.sin(th), -l*sp.cos(th)], [F, 0], [th])  # a horizontal push
    Matrix([[F*l*cos(theta(t))]])
"""

from __future__ import annotations

import sympy as sp
from sympy.core.function import AppliedUndef

from ._validate import check_expression
from .lagrange import LagrangianSystem, t

__all__ = ["point_force", "body_torque"]


def _coordinates(coordinates):
    """The coordinates as a list of functions of t (a LagrangianSystem gives its own)."""
    if isinstance(coordinates, LagrangianSystem):
        return list(coordinates.coordinates)
    if isinstance(coordinates, AppliedUndef):
        coordinates = [coordinates]
    if isinstance(coordinates, sp.MatrixBase):
        coordinates = list(coordinates)
    if not isinstance(coordinates, (list, tuple)) or len(coordinates) == 0:
        raise TypeError("coordinates must be a non-empty list of functions of time such as "
                        f"dynamicsymbols('q1 q2'), or a LagrangianSystem, got {coordinates!r}")
    for i, q in enumerate(coordinates):
        if not (isinstance(q, AppliedUndef) and q.args == (t,)):
            raise TypeError(f"coordinates[{i}] must be a function of time t made with "
                            f"dynamicsymbols, got {q!r} ({type(q).__name__})")
    if len(set(coordinates)) != len(coordinates):
        raise ValueError(f"coordinates has a repeated entry: {list(coordinates)}")
    return list(coordinates)


def _vector(value, name, sizes, what):
    """`value` as a list of sympy expressions whose length is one of `sizes`."""
    if isinstance(value, sp.MatrixBase):
        if 1 not in value.shape:
            raise ValueError(f"{name} must be a vector (a column or a row), got a Matrix of "
                             f"shape {value.shape}")
        value = list(value)
    elif hasattr(value, "__array__") and not isinstance(value, sp.Basic):
        import numpy as np

        array = np.asarray(value, dtype=object)
        if array.ndim != 1:
            raise ValueError(f"{name} must be a vector, got an array of shape {array.shape}")
        value = list(array)
    elif isinstance(value, (list, tuple)):
        value = list(value)
    else:
        raise TypeError(f"{name} must be {what}, got {type(value).__name__} {value!r}")
    if len(value) not in sizes:
        sizes_text = " or ".join(map(str, sizes))
        raise ValueError(f"{name} must have {sizes_text} components, got {len(value)}")
    return [check_expression(v, f"{name}[{i}]") for i, v in enumerate(value)]


def _no_rates(expr, label, coordinates):
    """Refuse velocities and accelerations of the coordinates in a position."""
    rates = [d for d in expr.atoms(sp.Derivative) if d.expr in coordinates]
    if rates:
        raise ValueError(f"{label} = {expr} contains the rate {rates[0]}: a position depends on "
                         "the coordinates (and parameters) only")


def _no_accelerations(expr, label, coordinates):
    """Refuse accelerations, and functions of t that are not coordinates."""
    others = sorted((f for f in expr.atoms(AppliedUndef) if f not in coordinates), key=str)
    if others:
        names = ", ".join(str(c) for c in coordinates)
        raise ValueError(f"{label} = {expr} uses {others[0]}, which is not among the "
                         f"coordinates [{names}]: add it to the coordinates, or replace it by "
                         "a symbol (a parameter)")
    bad = [d for d in expr.atoms(sp.Derivative)
           if d.expr in coordinates and d.derivative_count > 1]
    if bad:
        raise ValueError(f"{label} = {expr} contains the acceleration {bad[0]}: a load may "
                         "depend on q, q̇ and t, not on q̈")


def point_force(position, force, coordinates):
    """The generalized force Q_j = F · ∂p/∂q_j of the force F applied at the point p(q).

    Args:
        position: the point p, a 2- or 3-vector (list or sympy Matrix) of
            expressions in the coordinates and parameters (a point that does not
            move with the coordinates is allowed: its Q is zero).
        force: F, a vector with as many components as `position`, in the same
            (fixed) frame; its entries may depend on q, q̇ and t.
        coordinates: the generalized coordinates (dynamicsymbols), or a
            LagrangianSystem whose coordinates to use.

    Returns:
        a sympy column Matrix, one row per coordinate: Jᵀ F with J = ∂p/∂q.

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> th = rd.dynamicsymbols('theta1:3')
        >>> F = sp.symbols('Fx Fy', real=True)
        >>> Q = rd.point_force(rd.models.arm_tip(2), F, th)
        >>> (Q - rd.models.arm_jacobian(2).T * sp.Matrix(F)).expand().T
        Matrix([[0, 0]])
    """
    q = _coordinates(coordinates)
    p = _vector(position, "position", (2, 3), "a 2- or 3-vector of expressions (the point)")
    F = _vector(force, "force", (2, 3), "a 2- or 3-vector of expressions (the force)")
    if len(F) != len(p):
        raise ValueError(f"force has {len(F)} components but position has {len(p)}: give both "
                         "in the same frame, 2 components in the plane or 3 in space")
    for i, e in enumerate(p):
        _no_accelerations(e, f"position[{i}]", q)
        _no_rates(e, f"position[{i}]", q)
    for i, e in enumerate(F):
        _no_accelerations(e, f"force[{i}]", q)
    return sp.Matrix([sum((f * e.diff(qj) for f, e in zip(F, p, strict=True)), sp.S.Zero)
                      for qj in q])


def body_torque(angular_velocity, torque, coordinates):
    """The generalized force Q_j = T · ∂ω/∂q̇_j of the torque T on a body of angular velocity ω.

    Args:
        angular_velocity: the body's angular velocity ω, linear in the rates
            q̇: in the plane one expression (about the normal to the plane, e.g.
            θ̇1 + θ̇2 for link 2 of a planar arm), in space a 3-vector.
        torque: T, of the same kind as ω (a number in the plane, a 3-vector in
            space, in the frame ω is written in); it may depend on q, q̇ and t.
        coordinates: the generalized coordinates (dynamicsymbols), or a
            LagrangianSystem whose coordinates to use.

    Returns:
        a sympy column Matrix, one row per coordinate.

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> th1, th2 = rd.dynamicsymbols('theta1 theta2'); T = sp.Symbol('T', real=True)
        >>> # a motor at joint 2 turns link 2 by T and pushes link 1 back by -T
        >>> (rd.body_torque(th1.diff() + th2.diff(), T, [th1, th2])
        ...  + rd.body_torque(th1.diff(), -T, [th1, th2])).T
        Matrix([[0, T]])
    """
    q = _coordinates(coordinates)
    rates = [c.diff(t) for c in q]
    planar = not isinstance(angular_velocity, (list, tuple, sp.MatrixBase)) and \
        not hasattr(angular_velocity, "__array__")
    if planar:
        w = [check_expression(angular_velocity, "angular_velocity")]
        if isinstance(torque, (list, tuple, sp.MatrixBase)) or hasattr(torque, "__array__"):
            raise ValueError("torque must be a single expression when angular_velocity is "
                             "one (a planar body), got a vector")
        T = [check_expression(torque, "torque")]
    else:
        w = _vector(angular_velocity, "angular_velocity", (1, 3),
                    "an expression (planar) or a 3-vector of expressions")
        T = _vector(torque, "torque", (1, 3), "an expression (planar) or a 3-vector")
        if len(T) != len(w):
            raise ValueError(f"torque has {len(T)} components but angular_velocity has "
                             f"{len(w)}: give both in the same frame")
    for i, e in enumerate(T):
        _no_accelerations(e, f"torque[{i}]" if len(T) > 1 else "torque", q)
    rows = []
    for i, e in enumerate(w):
        label = f"angular_velocity[{i}]" if len(w) > 1 else "angular_velocity"
        _no_accelerations(e, label, q)
        coeffs = [e.diff(v) for v in rates]
        rest = sp.expand(e - sum(a * v for a, v in zip(coeffs, rates, strict=True)))
        if any(a.has(v) for a in coeffs for v in rates) or rest != 0:
            raise ValueError(f"{label} = {e} is not linear and homogeneous in the rates "
                             f"{', '.join(map(str, rates))}: an angular velocity is "
                             "Σ (∂ω/∂q̇_j) q̇_j")
        rows.append(coeffs)
    return sp.Matrix([sum((T[i] * rows[i][j] for i in range(len(w))), sp.S.Zero)
                      for j in range(len(q))])
