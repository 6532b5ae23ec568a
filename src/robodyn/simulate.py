"""Forward dynamics in time: integrate M q̈ + C q̇ + G = τ + Q with scipy's solve_ivp.

Example:
    >>> import robodyn as rd
    >>> traj = rd.simulate(rd.models.pendulum(), [0.5], [0.0], (0, 2),
    ...                    params={'m': 1.0, 'l': 1.0, 'g': 9.81})
    >>> traj.q.shape[1], bool(abs(traj.energy[-1] - traj.energy[0]) < 1e-9)
    (1, True)
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass, field

import numpy as np

from ._validate import check_array, check_real, check_state, plural
from .constraints import ConstraintWarning
from .lagrange import LagrangianSystem
from .numeric import NumericModel, _check_baumgarte

__all__ = ["Trajectory", "simulate", "TorqueBreakdown", "torque_breakdown", "ConstraintWarning",
           "DEFAULT_BAUMGARTE"]


@dataclass
class Trajectory:
    """A simulated motion, sampled at the times `t`.

    Attributes:
        t: sample times, shape (samples,).
        q, qd, qdd: coordinates, velocities, accelerations, shape (samples, n).
        tau: the actuator forces applied, shape (samples, n).
        energy: T + V at each sample, shape (samples,).
        coordinates: the names of the coordinates (for labels).
        model: the NumericModel that was integrated.
        multipliers, constraint_forces: for constrained systems (else None).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    energy: np.ndarray
    coordinates: list
    model: NumericModel = field(repr=False)
    multipliers: np.ndarray | None = None
    constraint_forces: np.ndarray | None = None

    def __repr__(self):
        return (f"<Trajectory of {self.model.system.name}: {len(self.t)} samples, "
                f"t = {self.t[0]:g} .. {self.t[-1]:g}>")


def _tau_function(tau, n, name):
    """Turn `tau` (None, a constant vector or a function of (t, q, qd)) into a function."""
    if tau is None:
        return None
    if callable(tau):
        return tau
    const = check_state(tau, "tau", n, name)
    if const.ndim != 1:
        raise ValueError(f"tau must be {plural(n, 'number')} or a function of (t, q, qd), "
                         f"got shape {const.shape}")
    return lambda time, q, qd: const


def _checked_tau(tau_fn, n, t0, q0, qd0):
    """tau_fn wrapped so that whatever goes wrong in it, at any time, is an error that
    says what and when; called once at t0 here, so that a broken function fails at once."""
    def wrapped(time, q, qd):
        try:
            value = np.asarray(tau_fn(time, q, qd))
        except Exception as exc:  # the student's function: report, don't bury
            raise ValueError(f"tau(t, q, qd) raised {type(exc).__name__}: {exc} "
                             f"when called at t = {time:g}") from exc
        if value.dtype.kind != "f":  # rare: ints are converted, bool or text refused
            value = _tau_as_floats(value, time)
        if value.shape != (n,):
            if value.shape != () or n != 1:
                raise ValueError(f"tau(t, q, qd) must return {plural(n, 'number')}, "
                                 f"returned shape {value.shape} at t = {time:g}")
            value = value.reshape(1)
        # a list: the right-hand side reads its entries fastest so, and a NaN found here
        # would otherwise make the integrator shrink its step forever
        out = value.tolist()
        if not all(map(math.isfinite, out)):
            raise ValueError(f"tau(t, q, qd) returned a NaN or infinite value {out} "
                             f"at t = {time:g}")
        return out

    wrapped(t0, q0.copy(), qd0.copy())
    return wrapped


def _tau_as_floats(value, time):
    if value.dtype.kind in "iu":
        return value.astype(float)
    try:
        return check_array(value, "tau(t, q, qd)", "numbers")
    except (TypeError, ValueError):
        raise TypeError(f"tau(t, q, qd) must return numbers, returned {value.tolist()!r} "
                        f"at t = {time:g}") from None


def _applied(tau_fn, time, q, qd):
    """tau at every sample: (samples, n). Copies, as in the integration: tau may change
    q or qd in place, and these are the rows of the trajectory."""
    if tau_fn is None:
        return np.zeros_like(q)
    return np.array([tau_fn(ti, qi.copy(), vi.copy())
                     for ti, qi, vi in zip(time, q, qd, strict=True)], dtype=float)


def _check_mass_matrix(model, q0, t0=0.0):
    """M(q0) must be positive definite (T > 0 for every motion): else q̈ is not determined,
    and the generated right-hand side would divide by zero or integrate nonsense."""
    M = model.mass_matrix(q0, t=t0)
    try:
        np.linalg.cholesky(M)  # succeeds exactly for a positive definite M
        return
    except np.linalg.LinAlgError:
        pass
    eig = np.round(np.linalg.eigvalsh(M), 9).tolist()
    values = ", ".join(f"{k}={v:g}" for k, v in model.params.items()) or "none"
    raise ValueError(f"M(q0) of {model.system.name} is not positive definite (its "
                     f"eigenvalues are {eig}), so the accelerations are not determined: "
                     "check the kinetic energy, which must be positive for every motion, "
                     f"and the parameters (a mass or inertia of 0 or less?): {values}")


def _scipy_integrate():
    """scipy.integrate, imported on first use: it takes about a second to import, which
    `import robodyn` (a notebook's first cell) should not pay."""
    import scipy.integrate

    return scipy.integrate


METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA", "odeint")
"""The integrators simulate takes by name: solve_ivp's, and scipy's odeint."""

DEFAULT_BAUMGARTE = (10.0, 10.0)
"""Baumgarte's rates (α, β) in 1/s for constrained simulation: a constraint error decays
like e^(-10 t), fast against the swing of a pendulum yet not stiff for the integrator."""


def _check_constrained_mass_matrix(model, q0, t0):
    """With constraints, M need only be positive definite on the motions they allow
    (Ψ(q0) v = 0): then [M Ψᵀ; Ψ 0] is regular, even where M alone is singular (a
    redundant coordinate the kinetic energy does not see)."""
    M = model.mass_matrix(q0, t=t0)
    try:
        np.linalg.cholesky(M)
        return
    except np.linalg.LinAlgError:
        pass
    J = model.constraints.jacobian(q0, t=t0)
    _, sv, vt = np.linalg.svd(J)
    rank = int(np.sum(sv > 1e-9 * max(sv.max(initial=0.0), 1e-300)))
    Z = vt[rank:].T  # a basis of the admissible velocities
    reduced = np.linalg.eigvalsh(Z.T @ M @ Z)
    scale = max(np.max(np.abs(M)), 1e-300)
    if reduced.size and reduced.min() > 1e-12 * scale:
        return
    eig = np.round(np.linalg.eigvalsh(M), 9).tolist()
    raise ValueError(f"M(q0) of {model.system.name} is singular or not positive definite "
                     f"(its eigenvalues are {eig}), and the constraints do not make up for it: "
                     "some motion they allow has no kinetic energy, so [M Ψᵀ; Ψ 0] is "
                     "singular and the accelerations are not determined; check the kinetic "
                     "energy, the constraints and the parameters")


def simulate(system, q0, qd0, t_span, params=None, tau=None, t_eval=None,
             rtol=1e-10, atol=1e-12, method="DOP853", max_step=np.inf, *, baumgarte=None):
    """Integrate the equations of motion from (q0, qd0) over t_span.

    Args:
        system: a LagrangianSystem (then `params` binds its parameters) or a
            NumericModel (then `params` must be None).
        q0, qd0: initial coordinates and velocities, n numbers each.
        t_span: (t0, t1) with t1 > t0.
        params: dict name -> value of every parameter of the system.
        tau: actuator forces, None, n constants, or a function tau(t, q, qd)
            returning n numbers (it gets copies of the state; a NaN it returns or
            an exception it raises, at any time, is a ValueError that says when).
        t_eval: sample times (increasing, inside t_span); by default 100 per
            unit of time, at least 201.
        rtol, atol, method, max_step: passed to scipy's solve_ivp; the
            defaults are accurate (DOP853, 1e-10, 1e-12). method="odeint" takes
            scipy's odeint instead (Fortran LSODA, stepping outside Python: a
            few times faster where the right-hand side is cheap, as in a widget);
            method may also be an OdeSolver subclass, as for solve_ivp.
        baumgarte: constrained systems only: the rates (α, β) in 1/s of
            Baumgarte's stabilization η̈ + 2α η̇ + β² η = 0 (Pfaffian rows:
            ċ + 2α c = 0, c = Ψ q̇); None means DEFAULT_BAUMGARTE = (10, 10),
            (0, 0) the bare acceleration constraint Ψ q̈ + Ψ̇ q̇ = 0, whose
            round-off drift is never corrected.

    M(q0) must be positive definite (the kinetic energy positive for every
    motion), else this is a ValueError; with constraints, on the motions they
    allow only (a redundant coordinate that T does not see is fine).

    The energies, the forces and the constraints may hold time t explicitly (a
    support that moves, a rod pulled in): they are evaluated at the time of each
    step, and `energy` at each sample's time. A moving constraint does work, so
    the energy then changes by the work of the constraint forces.

    A constrained system (made with ``constraints=[...]``) is integrated with
    all its coordinates, the multipliers solved from the acceleration-level
    constraint at every step; the Trajectory then carries `multipliers` λ
    (samples, m) and `constraint_forces` Ψᵀλ (samples, n). An initial state a
    little off the constraints (a correction up to 1e-3 of its size) is
    projected onto them with a ConstraintWarning; one further off is a
    ValueError.

    Returns:
        a Trajectory.

    Example:
        >>> import robodyn as rd
        >>> tr = rd.simulate(rd.models.spring_mass(), [1.0], [0.0], (0, 1),
        ...                  params={'m': 1.0, 'k': 1.0}, t_eval=[0, 1])
        >>> round(float(tr.q[-1, 0]), 6)   # cos(1)
        0.540302
    """
    model = _numeric_model(system, params)
    n, name = model.n, model.system.name
    q0 = check_state(q0, "q0", n, name)
    qd0 = check_state(qd0, "qd0", n, name)
    if q0.ndim != 1 or qd0.ndim != 1:
        raise ValueError("q0 and qd0 must be single states, one number per coordinate")
    try:
        t0, t1 = t_span
    except (TypeError, ValueError):
        raise ValueError(f"t_span must be a pair (t0, t1), got {t_span!r}") from None
    t0, t1 = check_real(t0, "t_span[0]"), check_real(t1, "t_span[1]")
    if not t1 > t0:
        raise ValueError(f"t_span must increase (t1 > t0), got ({t0:g}, {t1:g})")
    if t_eval is None:
        t_eval = np.linspace(t0, t1, max(201, int(round(100 * (t1 - t0))) + 1))
    else:
        t_eval = check_array(t_eval, "t_eval", "a 1-D array of increasing times")
        if t_eval.ndim != 1 or t_eval.size == 0:
            raise ValueError(f"t_eval must be a 1-D array of times, got shape {t_eval.shape}")
        if np.any(np.diff(t_eval) <= 0) or t_eval[0] < t0 or t_eval[-1] > t1:
            raise ValueError("t_eval must increase and lie inside t_span")
    for value, label in [(rtol, "rtol"), (atol, "atol")]:
        if check_real(value, label) <= 0:
            raise ValueError(f"{label} must be positive, got {value}")
    if isinstance(max_step, bool) or not (isinstance(max_step, numbers.Real) and max_step > 0):
        raise ValueError(f"max_step must be a positive number of seconds, got {max_step!r}")
    if isinstance(method, str):
        if method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, "
                             f"got {method!r}")
    elif not (isinstance(method, type) and issubclass(method, _scipy_integrate().OdeSolver)):
        raise TypeError(f"method must be one of {', '.join(map(repr, METHODS))} or an "
                        f"OdeSolver subclass, got {method!r}")
    if model.system.constraints is None:
        _check_mass_matrix(model, q0, t0)
    else:
        _check_constrained_mass_matrix(model, q0, t0)
    tau_fn = _tau_function(tau, n, name)
    if tau_fn is not None:
        tau_fn = _checked_tau(tau_fn, n, t0, q0, qd0)

    if model.system.constraints is not None:
        return _simulate_constrained(model, q0, qd0, (t0, t1), t_eval, tau_fn, baumgarte,
                                     dict(method=method, rtol=rtol, atol=atol,
                                          max_step=max_step))
    if baumgarte is not None:
        raise ValueError(f"baumgarte applies to constrained systems only; {name} has no "
                         "constraints")
    sol = _integrate(model.ode_rhs(tau_fn), (t0, t1), np.concatenate([q0, qd0]),
                     t_eval=t_eval, method=method, rtol=rtol, atol=atol, max_step=max_step,
                     name=name)
    q, qd = sol.y[:n].T.copy(), sol.y[n:].T.copy()
    time = sol.t
    applied = _applied(tau_fn, time, q, qd)
    qdd = model.forward_dynamics(q, qd, applied, t=time)
    return Trajectory(t=time, q=q, qd=qd, qdd=qdd, tau=applied,
                      energy=model.energy(q, qd, t=time),
                      coordinates=[str(c.func) for c in model.system.coordinates], model=model)


def _integrate(fun, t_span, y0, t_eval, method, rtol, atol, max_step, name):
    """solve_ivp's answer (t, y), or the same from odeint; a failure is an error that says
    where it happened (the furthest time the equations were evaluated at)."""
    reached = [t_span[0]]

    def recorded(time, y):  # neither integrator says where it gave up
        if time > reached[0]:
            reached[0] = time
        return fun(time, y)
    try:
        sol = _solve(recorded, t_span, y0, t_eval, method, rtol, atol, max_step)
    except (ZeroDivisionError, ValueError) as exc:
        # the generated equations divide by det M or, for n > 2, by the square roots
        # of a Cholesky factorization of M: both fail where M stops being positive definite
        if isinstance(exc, ValueError) and str(exc) != "math domain error":
            raise  # tau's own report, say
        raise ValueError(f"the equations of motion of {name} could not be evaluated near "
                         f"t = {reached[0]:g} ({type(exc).__name__}: {exc}): M(q) became "
                         "singular or not positive definite there, or an expression of the "
                         "model left its domain") from exc
    except np.linalg.LinAlgError:  # the constrained right-hand side's saddle-point solve
        raise RuntimeError(f"the constraints of {name} became dependent near t = "
                           f"{reached[0]:g} (a singular configuration: the multipliers are "
                           "not determined there), or M(q) stopped being positive definite "
                           "on the motions they allow ([M Ψᵀ; Ψ 0] singular)") from None
    if not sol.success:
        stop = reached[0] if sol.t_stop is None else sol.t_stop
        raise RuntimeError(f"the integration of {name} stopped at t = {stop:g}: "
                           f"{sol.message}")
    return sol


@dataclass
class _Solution:
    t: np.ndarray
    y: np.ndarray
    success: bool
    message: str
    t_stop: float | None = None  # where it failed, if known better than the last call


def _solve(fun, t_span, y0, t_eval, method, rtol, atol, max_step):
    if method != "odeint":
        sol = _scipy_integrate().solve_ivp(fun, t_span, y0, method=method, t_eval=t_eval,
                                           rtol=rtol, atol=atol, max_step=max_step)
        return _Solution(sol.t, sol.y, sol.success, sol.message)
    # odeint reports at the times it is given, starting from the initial one
    times = t_eval if t_eval[0] == t_span[0] else np.concatenate([[t_span[0]], t_eval])
    with warnings.catch_warnings():
        # odeint's own warning repeats what the message below says in words
        warnings.filterwarnings("ignore", category=_scipy_integrate().ODEintWarning)
        # tcrit: never step (and call tau) beyond the end; mxstep: samples may lie far
        # apart (t_eval=[0, 20]), and solve_ivp has no limit of steps between them either
        y, info = _scipy_integrate().odeint(fun, y0, times, tfirst=True, rtol=rtol, atol=atol,
                         full_output=True, hmax=0.0 if np.isinf(max_step) else max_step,
                         tcrit=[t_span[1]], mxstep=1_000_000)
    keep = slice(len(times) - len(t_eval), None)
    if info["message"] != "Integration successful.":  # as solve_ivp: where it stopped, and why
        return _Solution(times[:0], y0[:, None], False, info["message"])
    finite = np.all(np.isfinite(y), axis=1)
    if not np.all(finite):  # LSODA carries a NaN on without complaint
        return _Solution(times[:0], y0[:, None], False, "the state became NaN or infinite",
                         t_stop=times[int(np.argmin(finite))])
    return _Solution(times[keep], y[keep].T, True, info["message"])


def _admissible_start(nc, q0, qd0, name, t0=0.0):
    """(q0, qd0) projected onto the constraints at t0: silently if round-off close, with a
    ConstraintWarning if a little off, a ValueError if far off or at a singular point."""
    try:
        q, qd = nc.project(q0, qd0, t=t0)
    except ValueError as exc:
        raise ValueError(f"q0 = {q0.tolist()} cannot be brought onto the constraints of "
                         f"{name}: {exc}") from None
    for label, given, fixed, what in [
            ("q0", q0, q, f"η(q0) = {np.round(nc.residual(q0, t=t0), 6).tolist()}"),
            ("qd0", qd0, qd, "Ψ(q0) qd0 + ψ₀ = "
                             f"{np.round(nc.velocity_residual(q, qd0, t=t0), 6).tolist()}")]:
        moved = np.max(np.abs(fixed - given))
        size = 1.0 + np.max(np.abs(given))
        if moved > 1e-3 * size:
            raise ValueError(
                f"{label} = {given.tolist()} violates the constraints of {name} ({what}, "
                f"should be 0); the nearest admissible {label} is "
                f"{np.round(fixed, 6).tolist()}")
        if moved > 1e-10 * size:
            warnings.warn(
                f"{label} = {given.tolist()} is slightly off the constraints of {name} "
                f"({what}); it was projected onto them: {label} = "
                f"{np.round(fixed, 9).tolist()}", ConstraintWarning, stacklevel=4)
    J = nc.jacobian(q, t=t0)
    rank = np.linalg.matrix_rank(J, tol=1e-9 * max(np.max(np.abs(J)), 1e-300))
    if rank < nc.m:
        raise ValueError(
            f"at q0 = {np.round(q, 6).tolist()} the constraints of {name} are not independent "
            f"(the constraint Jacobian has rank {rank} < {nc.m}): a singular configuration, "
            "where the multipliers are not determined; start elsewhere")
    return q, qd


def _simulate_constrained(model, q0, qd0, t_span, t_eval, tau_fn, baumgarte, options):
    """The constrained path of simulate: index reduction plus Baumgarte's stabilization."""
    name, n = model.system.name, model.n
    nc = model.constraints
    if baumgarte is None:
        baumgarte = DEFAULT_BAUMGARTE
    _check_baumgarte(baumgarte)
    q0, qd0 = _admissible_start(nc, q0, qd0, name, t_span[0])
    sol = _integrate(nc.ode_rhs(tau_fn, baumgarte), t_span, np.concatenate([q0, qd0]),
                     t_eval=t_eval, name=name, **options)
    q, qd, time = sol.y[:n].T.copy(), sol.y[n:].T.copy(), sol.t
    applied = _applied(tau_fn, time, q, qd)
    # the multipliers the integration used (with the stabilization terms), so that
    # M q̈ + C q̇ + G = τ + Q + Ψᵀλ holds exactly at every sample
    qdd, lam = nc.accelerations(q, qd, applied, t=time, baumgarte=baumgarte)
    forces = np.einsum("sij,si->sj", nc.jacobian(q, t=time), lam)
    return Trajectory(t=time, q=q, qd=qd, qdd=qdd, tau=applied,
                      energy=model.energy(q, qd, t=time),
                      coordinates=[str(c.func) for c in model.system.coordinates],
                      model=model, multipliers=lam, constraint_forces=forces)


@dataclass
class TorqueBreakdown:
    """The joint torques of a motion, split into their sources (each of shape (samples, n)).

    total = inertial + centrifugal + coriolis + gravity + external, where

    - inertial = M(q) q̈,
    - centrifugal = the terms of C(q, q̇) q̇ in a single rate squared, q̇_i²,
    - coriolis = the terms in products of two different rates, q̇_i q̇_j (i ≠ j),
    - gravity = G(q),
    - external = -(Q + F): what the actuators add to balance the model's own
      generalized forces Q (damping, friction) and any `external` forces F.

    `peak` and `rms` give, per part, one number per joint; `summary()` a table.
    """

    t: np.ndarray
    inertial: np.ndarray
    centrifugal: np.ndarray
    coriolis: np.ndarray
    gravity: np.ndarray
    external: np.ndarray
    coordinates: list

    PARTS = ("inertial", "centrifugal", "coriolis", "gravity", "external")

    @property
    def total(self):
        """The joint torques τ, the sum of the parts."""
        return sum(getattr(self, p) for p in self.PARTS)

    def _parts(self):
        return {p: getattr(self, p) for p in self.PARTS} | {"total": self.total}

    @property
    def peak(self):
        """{part: peak |torque| per joint}, including 'total'."""
        return {k: np.max(np.abs(v), axis=0) for k, v in self._parts().items()}

    @property
    def rms(self):
        """{part: root-mean-square torque per joint over the samples}, including 'total'."""
        return {k: np.sqrt(np.mean(v ** 2, axis=0)) for k, v in self._parts().items()}

    def summary(self, unit="N m"):
        """A plain-text table: peak and RMS of every part, one row per joint."""
        names = [*self.PARTS, "total"]
        head = f"{'joint':<8}" + "".join(f"{n:>13}" for n in names)
        lines = [f"peak |τ| and RMS τ [{unit}]", head]
        for label, stat in (("peak", self.peak), ("RMS", self.rms)):
            for j, c in enumerate(self.coordinates):
                lines.append(f"{c + ' ' + label:<8}" +
                             "".join(f"{stat[n][j]:>13.4f}" for n in names))
        return "\n".join(lines)

    def __repr__(self):
        return f"<TorqueBreakdown: {len(self.t)} samples of {len(self.coordinates)} joints>"


def torque_breakdown(system, motion, t=None, params=None, external=None):
    """Inverse dynamics along a motion, with the torque split into its sources.

    Args:
        system: a LagrangianSystem (with `params`) or a NumericModel.
        motion: a joint motion from rd.trajectory (called as motion(t) -> q, q̇, q̈),
            or a Trajectory from rd.simulate (then `t` is its own).
        t: the sample times, for a joint motion.
        params: the parameter values, when `system` is a LagrangianSystem.
        external: extra generalized forces acting on the system (e.g. Jᵀ F from
            a load at the tool): an array (samples, n) or a function (t, q, q̇).

    A constrained system is a ValueError: its torques along a motion are not
    unique, and its constraint forces are not one of the parts.

    Example:
        >>> import numpy as np, robodyn as rd
        >>> pend = rd.models.pendulum()
        >>> hold = rd.trajectory.cubic([np.pi / 2], [np.pi / 2], 1.0)   # held horizontal
        >>> br = rd.torque_breakdown(pend, hold, np.linspace(0, 1, 5),
        ...                          params={'m': 1.0, 'l': 0.5, 'g': 10.0})
        >>> br.peak['gravity'].round(6).tolist(), br.peak['inertial'].tolist()
        ([5.0], [0.0])
    """
    model = _numeric_model(system, params)
    n, name = model.n, model.system.name
    if model.system.constraints is not None:
        raise ValueError(
            f"torque_breakdown splits the torques of an unconstrained system, but {name} has "
            "constraints: along a motion its joint torques are not unique (any constraint "
            "force Ψᵀλ can be added to them); a simulated Trajectory carries the constraint "
            "forces it used, traj.constraint_forces, and the multipliers, traj.multipliers")
    if isinstance(motion, Trajectory):
        if t is not None:
            raise ValueError("t must be None when motion is a Trajectory (it has its own times)")
        time, q, qd, qdd = motion.t, motion.q, motion.qd, motion.qdd
        if q.shape[1] != n:
            raise ValueError(f"motion has {q.shape[1]} coordinates but {name} has {n}")
    elif callable(motion):
        if t is None:
            raise ValueError("t (the sample times) is needed for a joint motion")
        time = np.atleast_1d(np.asarray(t, dtype=float))
        if time.ndim != 1:
            raise ValueError(f"t must be a 1-D array of times, got shape {time.shape}")
        q, qd, qdd = (np.asarray(a, dtype=float).reshape(time.size, -1) for a in motion(time))
        if q.shape[1] != n:
            raise ValueError(f"motion moves {q.shape[1]} joints but {name} has {n} coordinates")
    else:
        raise TypeError(f"motion must be a joint motion (rd.trajectory.quintic, ...) or a "
                        f"Trajectory, got {type(motion).__name__}")
    # C(q, q̇) q̇ is quadratic in q̇: its centrifugal part is the sum of the single-rate
    # terms, i.e. of the same form evaluated with one rate at a time
    centrifugal = np.zeros_like(q)
    for i in range(n):
        one = np.zeros_like(qd)
        one[:, i] = qd[:, i]
        centrifugal += np.einsum("sij,sj->si", model.coriolis_matrix(q, one), one)
    velocity = np.einsum("sij,sj->si", model.coriolis_matrix(q, qd), qd)
    forces = model.generalized_forces(q, qd, t=time)
    if external is not None:
        forces = forces + _external_forces(external, time, q, qd)
    return TorqueBreakdown(t=time, inertial=np.einsum("sij,sj->si", model.mass_matrix(q), qdd),
                           centrifugal=centrifugal, coriolis=velocity - centrifugal,
                           gravity=model.gravity_vector(q), external=-forces,
                           coordinates=[str(c.func) for c in model.system.coordinates])


def _numeric_model(system, params, name="system"):
    """A NumericModel from `system` (a LagrangianSystem with `params`, or a NumericModel)."""
    if isinstance(system, NumericModel):
        if params is not None:
            raise ValueError(f"params must be None when {name} is a NumericModel "
                             "(its parameters are already bound)")
        return system
    if isinstance(system, LagrangianSystem):
        return system.numeric(params)
    raise TypeError(f"{name} must be a LagrangianSystem or a NumericModel, "
                    f"got {type(system).__name__}")


def _external_forces(external, time, q, qd):
    if callable(external):
        try:
            values = np.array([external(ti, qi, vi) for ti, qi, vi in zip(time, q, qd)],
                              dtype=float)
        except Exception as exc:  # the user's function: report it plainly
            raise ValueError(f"external(t, q, qd) raised {type(exc).__name__}: {exc}") from exc
    else:
        values = np.asarray(external, dtype=float)
    if values.shape != q.shape:
        raise ValueError(f"external must give {q.shape[1]} forces per sample, shape "
                         f"{q.shape}, got shape {values.shape}")
    return values
