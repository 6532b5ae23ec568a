"""Small motions about an equilibrium: the linearized equations and the normal modes.

At an equilibrium q* held at rest by a constant input τ*, the net generalized
force vanishes: τ* + Q(q*, 0) - G(q*) = 0. For small deviations δq and a small
change δτ of the input, M q̈ + C q̇ + G = τ + Q becomes

    M δq̈ = K δq + D δq̇ + δτ,   K = ∂(Q - G)/∂q,   D = ∂Q/∂q̇   (at q*, q̇ = 0):

C q̇ is quadratic in the rates and drops out, and so does the change of M, which
multiplies a force that is zero at the equilibrium. With the state x = (q, q̇),
δẋ = A δx + B δτ, where

    A = [[0, I], [M⁻¹ K, M⁻¹ D]],   B = [[0], [M⁻¹]].

With constraints Ψ(q) q̇ = 0 the equilibrium needs only Nᵀ (τ* + Q - G) = 0, the
constraint force Ψᵀλ* making up the rest (N: a basis of the tangent space, the
null space of Ψ); K gains the curvature of the constraints, Σ_j λ*_j ∂Ψ_jᵀ/∂q,
and M⁻¹ becomes P = N (Nᵀ M N)⁻¹ Nᵀ, the inverse inertia on the constraint
manifold: the accelerations never leave it (Ψ P = 0).

The normal modes are those of the undamped motion: K_r v = ω² M_r v with
M_r = Nᵀ M N and K_r = -Nᵀ K N (the Hessian of the potential on the manifold),
solved as a symmetric generalized eigenproblem.

Example:
    >>> import robodyn as rd
    >>> omega, shapes = rd.normal_modes(rd.models.pendulum(), [0.0],
    ...                                 {'m': 1.0, 'l': 2.0, 'g': 9.8})
    >>> omega.round(6).tolist()   # √(g/l)
    [2.213594]
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ._validate import check_real, check_state, plural
from .lagrange import LagrangianSystem, _uses_of_time, t
from .numeric import NumericModel

__all__ = ["linearize", "normal_modes"]


class _Derivatives:
    """The symbolic derivatives a linearization needs, generated once per system:
    Q(q, 0) - G(q), K = ∂(Q - G)/∂q and D = ∂Q/∂q̇ at q̇ = 0, and for constraints the
    curvature ∂Ψ_jᵀ/∂q of each row. Arguments (q, time, parameters)."""

    def __init__(self, system):
        n = system.n
        q = sp.symbols(f"q0:{n}", real=True)
        v = sp.symbols(f"v0:{n}", real=True)
        time = sp.Symbol("time", real=True)
        p = sp.symbols(f"p0:{len(system.parameters)}", real=True)
        rates = dict(zip(system.velocities, v, strict=True))
        coords = dict(zip(system.coordinates, q, strict=True))
        params = dict(zip(system.parameters.values(), p, strict=True))

        def plain(expr):
            expr = sp.sympify(expr).xreplace(rates).xreplace(coords)
            return expr.xreplace(params).xreplace({t: time})

        rest = dict.fromkeys(v, 0)
        Q = sp.Matrix([plain(f) for f in system.forces])
        G = sp.Matrix([plain(e) for e in system.gravity_vector])
        f0 = Q.xreplace(rest) - G
        K = f0.jacobian(q)
        D = Q.jacobian(v).xreplace(rest)
        # sign(q̇) has no derivative at rest: a Coulomb friction without smoothing
        self.rough = [i for i in range(n) if any(
            e.has(sp.Derivative, sp.Subs, sp.DiracDelta) for e in D.row(i))]
        if self.rough:
            D = sp.zeros(n, n)
        exprs = [*f0, *K, *D]
        self.m = 0
        if system.constraints is not None:
            Psi = sp.Matrix([[plain(e) for e in row] for row in
                             system.constraints.jacobian.tolist()])
            self.m = Psi.rows
            for j in range(self.m):
                exprs += list(Psi.row(j).T.jacobian(q))
        self.n = n
        self.timed = any(e.has(time) for e in exprs)
        self.function = sp.lambdify([*q, time, *p], exprs, modules="numpy", cse=True)

    def __call__(self, q, time, p):
        """f0 (n,), K (n, n), D (n, n) and the curvatures (m, n, n) at q."""
        n = self.n
        try:
            with np.errstate(all="ignore"):
                values = self.function(*q, time, *p)
            values = np.array([complex(x) for x in values])
        except (ZeroDivisionError, ValueError, TypeError, OverflowError):
            values = np.full(n + 2 * n * n + self.m * n * n, np.nan)
        if np.max(np.abs(values.imag), initial=0.0) > 0:
            values = np.full(values.shape, np.nan)
        values = values.real
        f0, K, D = values[:n], values[n:n + n * n].reshape(n, n), \
            values[n + n * n:n + 2 * n * n].reshape(n, n)
        H = values[n + 2 * n * n:].reshape(self.m, n, n)
        return f0, K, D, H


def _model(system, params):
    if isinstance(system, NumericModel):
        if params is not None:
            raise ValueError("params must be None when system is a NumericModel (its "
                             "parameters are already bound)")
        return system
    if isinstance(system, LagrangianSystem):
        return system.numeric(params)
    raise TypeError(f"system must be a LagrangianSystem or a NumericModel, "
                    f"got {type(system).__name__}")


def _fmt(values):
    return "[" + ", ".join(f"{x:.6g}" for x in np.asarray(values, dtype=float)) + "]"


def _equilibrium(system, q_eq, params, tau, tol, what):
    """Everything about the equilibrium (q_eq, q̇ = 0): M, the tangent basis N, K, D, the
    multipliers; a ValueError if it is not one, or if the motion is not determined there."""
    model = _model(system, params)
    system, n, name = model.system, model.n, model.system.name
    q = check_state(q_eq, "q_eq", n, name)
    if q.ndim != 1:
        raise ValueError(f"q_eq must be a single configuration, {plural(n, 'number')}, got "
                         f"shape {q.shape}")
    if tau is None:
        tau = np.zeros(n)
    elif callable(tau):
        raise TypeError(f"tau must be {plural(n, 'constant number')} (the input that holds "
                        "the equilibrium), not a function")
    else:
        tau = check_state(tau, "tau", n, name)
        if tau.ndim != 1:
            raise ValueError(f"tau must be {plural(n, 'constant number')}, got shape "
                             f"{tau.shape}")
    tol = check_real(tol, "tol")
    if tol <= 0:
        raise ValueError(f"tol must be positive, got {tol}")
    moving = sorted({"kinetic", "potential"} & set(getattr(system, "_timed", ())))
    cs = system.constraints
    if cs is not None and any(_uses_of_time(e, set(system.coordinates))[1]
                              for e in cs.expressions):
        moving.append("constraints")
    if moving:
        verb = "depends" if moving in (["kinetic"], ["potential"]) else "depend"
        raise ValueError(f"the {' and '.join(moving)} of {name} {verb} on time t explicitly: "
                         f"a system that changes with time has no equilibrium to {what} about")
    derivatives = system._cached("linearization", lambda: _Derivatives(system))
    p = list(model.params.values())
    f0, K, D, H = derivatives(q, 0.0, p)
    if derivatives.timed:
        later = [derivatives(q, time, p) for time in (0.731, 2.377)]
        if any(not np.allclose(a, b, rtol=1e-12, atol=1e-12, equal_nan=True)
               for other in later for a, b in zip(other, (f0, K, D, H), strict=True)):
            raise ValueError(f"the generalized forces of {name} depend on time t explicitly "
                             f"at q_eq = {_fmt(q)}: a time-varying system has no equilibrium "
                             f"to {what} about")
    if not (np.all(np.isfinite(f0)) and np.all(np.isfinite(K)) and np.all(np.isfinite(D))
            and np.all(np.isfinite(H))):
        raise ValueError(f"the derivatives of the forces of {name} are not finite at q_eq = "
                         f"{_fmt(q)} (a singular point of the model?)")
    M = model.mass_matrix(q)
    f = tau + f0
    if system.constraints is None:
        N, lam = np.eye(n), np.zeros(0)
    else:
        nc = model.constraints
        eta = nc.residual(q)
        scale = 1.0 + np.max(np.abs(q))
        if np.max(np.abs(eta)) > 1e-9 * scale ** 2:
            raise ValueError(f"q_eq = {_fmt(q)} is not on the constraints of {name}: η(q_eq) = "
                             f"{_fmt(eta)}, should be 0 (nc.project(q) gives the nearest "
                             "configuration that is)")
        Psi = nc.jacobian(q)
        svd = np.linalg.svd(Psi)
        rank = int(np.sum(svd.S > 1e-9 * max(svd.S.max(), 1e-300)))
        if rank < nc.m:
            raise ValueError(f"at q_eq = {_fmt(q)} the constraints of {name} are not "
                             f"independent (the constraint Jacobian has rank {rank} < {nc.m}): "
                             "a singular configuration, where the motion is not determined")
        N = svd.Vh[nc.m:].T  # an orthonormal basis of the null space of Ψ
        lam = np.linalg.lstsq(Psi.T, -f, rcond=None)[0]
        f = f + Psi.T @ lam
        K = K + np.einsum("j,jik->ik", lam, H)
    # the forces' own scale: a q_eq off by δ radians leaves a residual of about |K| δ
    size = max(np.max(np.abs(tau)), np.max(np.abs(f0)), np.max(np.abs(K)))
    if np.max(np.abs(f)) > tol * size:
        holds = " with tau = " + _fmt(tau) if np.any(tau) else ""
        extra = "" if system.constraints is None else ", the constraint forces taken out"
        raise ValueError(f"q_eq = {_fmt(q)} is not an equilibrium of {name}{holds}: at rest "
                         f"the net generalized force τ + Q - G is {_fmt(f)}{extra}, not 0 "
                         f"(residual {np.max(np.abs(f)):.3g})")
    Mr = N.T @ M @ N
    try:
        np.linalg.cholesky(Mr)
    except np.linalg.LinAlgError:
        where = "" if system.constraints is None else " on the constraint manifold"
        raise ValueError(f"M(q_eq) of {name} is not positive definite{where} (its eigenvalues "
                         f"are {_fmt(np.linalg.eigvalsh(Mr))}): the motion is not determined; "
                         "check the masses and inertias") from None
    return dict(model=model, q=q, M=M, N=N, Mr=Mr, K=K, D=D, lam=lam, derivatives=derivatives)


def linearize(system, q_eq, params=None, tau=None, *, tol=1e-8):
    """The linearized equations δẋ = A δx + B δτ about an equilibrium, x = (q, q̇).

    Args:
        system: a LagrangianSystem (with `params`) or a NumericModel.
        q_eq: the equilibrium configuration, n numbers (at rest, q̇ = 0).
        params: the parameter values, for a LagrangianSystem.
        tau: the constant input that holds the equilibrium, n numbers (None: zero).
        tol: how small the net force at q_eq must be, relative to the largest of
            the input, the forces and the stiffnesses there.

    Returns:
        (A, B): numpy arrays of shapes (2n, 2n) and (2n, n). For a constrained
        system they are those of the constrained motion (the multipliers
        eliminated) in all n coordinates; the motion on the constraint manifold
        is their restriction to δq, δq̇ tangent to it (Ψ δq = Ψ δq̇ = 0), which
        they keep there.

    A q_eq that is not an equilibrium (with `tau`) is a ValueError that gives the
    residual force; a non-smooth force at rest (Coulomb friction with
    epsilon=0) is a ValueError too.

    Example:
        >>> import robodyn as rd
        >>> A, B = rd.models.pendulum().linearize([0.0], {'m': 2.0, 'l': 0.5, 'g': 10.0})
        >>> A.tolist(), B.tolist()   # θ̈ = -(g/l) θ + τ/(m l²)
        ([[0.0, 1.0], [-20.0, 0.0]], [[0.0], [2.0]])
    """
    eq = _equilibrium(system, q_eq, params, tau, tol, "linearize")
    name = eq["model"].system.name
    rough = eq["derivatives"].rough
    if rough:
        raise ValueError(f"forces[{rough[0]}] of {name} has no derivative in the velocities at "
                         "rest (sign(q̇), Coulomb friction without smoothing): the motion "
                         "has no linearization there; smooth it (planar_arm's epsilon > 0)")
    N, Mr = eq["N"], eq["Mr"]
    n = N.shape[0]
    P = N @ np.linalg.solve(Mr, N.T)  # M⁻¹ unconstrained; the inverse inertia on the manifold
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = P @ eq["K"]
    A[n:, n:] = P @ eq["D"]
    B = np.zeros((2 * n, n))
    B[n:] = P
    return A, B


def normal_modes(system, q_eq, params=None, tau=None, *, tol=1e-8):
    """The natural frequencies and mode shapes of the undamped small oscillations about q_eq.

    Solves K_r v = ω² M_r v (K_r the Hessian of the potential, with any position-
    dependent forces, M_r the mass matrix, both on the constraint manifold if the
    system has holonomic constraints); damping is left out.

    Args:
        system, q_eq, params, tau, tol: as for `linearize`.

    Returns:
        (omega, shapes): the frequencies in rad/s, ascending, shape (r,), and the
        mode shapes as columns, shape (n, r), in all n coordinates, normalized so
        that shapesᵀ M shapes = I (each column's largest entry positive). r = n
        without constraints, n - m with m holonomic constraints. A neutral
        direction (a free arm without gravity) has ω = 0.

    An equilibrium that is not a minimum of the potential (on the manifold) is a
    ValueError that names the direction in which it is unstable.

    Example:
        >>> import numpy as np, robodyn as rd
        >>> p = {'m1': 1, 'l1': 1, 'r1': 1, 'I1': 0, 'm2': 1, 'l2': 1, 'r2': 1, 'I2': 0, 'g': 1}
        >>> omega, shapes = rd.normal_modes(rd.models.planar_arm(2), [-np.pi / 2, 0], p)
        >>> (omega ** 2).round(6).tolist()   # 2 ∓ √2
        [0.585786, 3.414214]
    """
    eq = _equilibrium(system, q_eq, params, tau, tol, "find normal modes")
    system = eq["model"].system
    name, coords = system.name, [str(c.func) for c in system.coordinates]
    if system.constraints is not None and "pfaffian" in system.constraints.kinds:
        raise ValueError(f"normal_modes needs holonomic constraints, but {name} has a "
                         "Pfaffian (nonholonomic) one; use linearize for its small motions")
    N, Mr = eq["N"], eq["Mr"]
    Kr = -N.T @ eq["K"] @ N
    asym = np.max(np.abs(Kr - Kr.T), initial=0.0)
    if asym > 1e-8 * (1.0 + np.max(np.abs(Kr))):
        raise ValueError(f"the stiffness of {name} at q_eq is not symmetric (by {asym:.3g}): "
                         "its position-dependent forces are not conservative (a follower "
                         "force?), and such a system has no normal modes; use linearize")
    from scipy.linalg import eigh

    w2, V = eigh((Kr + Kr.T) / 2, Mr)
    shapes = N @ V
    big = np.argmax(np.abs(shapes), axis=0)
    shapes = shapes * np.sign(shapes[big, np.arange(shapes.shape[1])])
    floor = 1e-9 * max(np.max(np.abs(w2)), 1e-300)
    if w2[0] < -floor:
        shape = shapes[:, 0] / np.max(np.abs(shapes[:, 0]))
        along = ", ".join(f"{c}: {x:.3g}" for c, x in zip(coords, shape, strict=True))
        main = "" if len(coords) == 1 else f", mostly {coords[int(np.argmax(np.abs(shape)))]}"
        raise ValueError(f"q_eq = {_fmt(eq['q'])} is not a minimum of the potential of {name}: "
                         f"it is unstable in the direction δq = ({along}){main}, "
                         f"where the stiffness is negative (ω² = {w2[0]:.6g} 1/s²); small "
                         "motions grow there instead of oscillating")
    return np.sqrt(np.clip(w2, 0.0, None)), shapes
