"""Model-based joint controllers, as torque functions tau(t, q, qd) that rd.simulate accepts.

Both controllers track a reference motion q_d(t) (rd.trajectory.quintic, ...)
with the tracking error e = q_d - q:

* computed torque (inverse dynamics):
  τ = M(q) (q̈_d + K_d ė + K_p e) + C(q, q̇) q̇ + G(q) - Q(q, q̇).
  If the controller's model is the arm itself, M q̈ + C q̇ + G - Q = τ gives
  M (ë + K_d ė + K_p e) = 0, and since M is invertible the error obeys the
  linear equation ë + K_d ė + K_p e = 0, whatever the posture and speed:
  each joint is a critically damped oscillator for K_d = 2 √K_p.
* PD with gravity compensation: τ = K_p e + K_d ė + G(q). It needs only G,
  no M and no C; it holds a set point exactly but lags a moving reference.

The controller evaluates its own NumericModel, which may differ from the
simulated arm (a payload it does not know about): then the error no longer
obeys the linear equation.

Example:
    >>> import numpy as np, robodyn as rd
    >>> from robodyn import control
    >>> pend = rd.models.pendulum(); p = {'m': 1.0, 'l': 1.0, 'g': 9.81}
    >>> ref = rd.trajectory.quintic([0.0], [1.0], 1.0)
    >>> tau = control.computed_torque(pend.numeric(p), ref, kp=100.0, kd=20.0)
    >>> tr = rd.simulate(pend, [0.0], [0.0], (0, 1.5), params=p, tau=tau)
    >>> bool(np.max(np.abs(control.tracking_error(tr, ref)[0])) < 1e-8)
    True
"""

from __future__ import annotations

import numpy as np

from .simulate import Trajectory, _numeric_model

__all__ = ["computed_torque", "pd_gravity", "error_dynamics", "tracking_error", "gain_matrix"]


def gain_matrix(gain, name, n, semidefinite=False):
    """A gain as an n x n matrix: a number (the same for every joint), n numbers (a
    diagonal) or an n x n symmetric positive definite matrix (semidefinite: ≥ 0 allowed).

    Example:
        >>> gain_matrix([100, 50], "kp", 2).tolist()
        [[100.0, 0.0], [0.0, 50.0]]
    """
    if isinstance(gain, (bool, str, dict)) or gain is None:
        raise TypeError(f"{name} must be a number, {n} numbers or an {n}x{n} matrix, "
                        f"got {gain!r}")
    try:
        K = np.asarray(gain, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, {n} numbers or an {n}x{n} matrix, "
                        f"got {gain!r}") from None
    if K.ndim == 0:
        K = np.full(n, float(K))
    if K.ndim == 1:
        if K.size != n:
            raise ValueError(f"{name} has {K.size} entries but the model has {n} coordinates "
                             f"(give one gain per joint, or one number for all)")
        K = np.diag(K)
    if K.shape != (n, n):
        raise ValueError(f"{name} must be a number, {n} numbers or an {n}x{n} matrix, "
                         f"got shape {K.shape}")
    if not np.all(np.isfinite(K)):
        raise ValueError(f"{name} must be finite, got {gain!r}")
    if not np.allclose(K, K.T):
        raise ValueError(f"{name} must be symmetric, got {K.tolist()}")
    low = np.linalg.eigvalsh(K).min()
    if low < 0 or (low == 0 and not semidefinite):
        kind = "non-negative" if semidefinite else "positive"
        raise ValueError(f"{name} must be {kind} (positive definite as a matrix) for a stable "
                         f"loop, got {gain!r}")
    return K


def _reference(reference, n):
    if not callable(reference):
        raise TypeError(f"reference must be a joint motion (rd.trajectory.quintic, ...) called "
                        f"as reference(t) -> (q, qd, qdd), got {type(reference).__name__}")
    try:
        values = [np.asarray(v, dtype=float) for v in reference(0.0)]
    except Exception as exc:
        raise TypeError(f"reference(t) must return (q, qd, qdd); calling it at t = 0 raised "
                        f"{type(exc).__name__}: {exc}") from exc
    if len(values) != 3 or any(v.shape != (n,) for v in values):
        shapes = [v.shape for v in values]
        raise ValueError(f"reference(t) must return (q, qd, qdd) of {n} numbers each, the "
                         f"model's coordinates; at t = 0 it returned shapes {shapes}")
    return reference


class _Controller:
    """A torque function tau(t, q, qd) with its gains, reference and model on show."""

    kind = ""

    def __init__(self, model, reference, kp, kd, params):
        self.model = _numeric_model(model, params, "model")
        n = self.n = self.model.n
        self.reference = _reference(reference, n)
        self.kp = gain_matrix(kp, "kp", n)
        self.kd = gain_matrix(kd, "kd", n, semidefinite=True)
        # the model's generated functions for one state of floats, called directly: a
        # controller runs at every step of the integrator, where NumericModel's input
        # checks (and numpy's per-call overhead on single numbers) would cost most
        self._scalar = self.model._eval_scalar

    def __repr__(self):
        return (f"<{self.kind} controller of {self.n} joints, using the model "
                f"{self.model!r}>")

    def _eval(self, name, *state):
        """The model's function `name` at one state of floats."""
        try:
            return self._scalar(name, *state)
        except (OverflowError, ZeroDivisionError):
            # plain floats raise where numpy gives inf: let the integrator see the inf
            # and stop with its own message
            with np.errstate(all="ignore"):
                return self.model._eval(name, *map(np.float64, state))

    def _errors(self, time, q, qd):
        q_d, qd_d, qdd_d = self.reference(time)
        return q_d - q, qd_d - qd, qdd_d


def _floats(x):
    """A state as a list of plain floats (what the single-state code is fastest on)."""
    return x.tolist() if isinstance(x, np.ndarray) else [float(v) for v in x]


class _ComputedTorque(_Controller):
    kind = "computed-torque"

    def __call__(self, time, q, qd):
        e, ed, qdd_d = self._errors(time, q, qd)
        v = qdd_d + self.kd @ ed + self.kp @ e
        return np.array(self._eval("tau", *_floats(q), *_floats(qd), *_floats(v), time),
                        dtype=float)


class _PDGravity(_Controller):
    kind = "PD + gravity"

    def __call__(self, time, q, qd):
        e, ed, _ = self._errors(time, q, qd)
        return self.kp @ e + self.kd @ ed + np.array(self._eval("G", *_floats(q), time),
                                                     dtype=float)


def computed_torque(model, reference, kp, kd, params=None):
    """The computed-torque controller τ = M(q)(q̈_d + K_d ė + K_p e) + C q̇ + G - Q, e = q_d - q.

    Args:
        model: the controller's model of the arm, a NumericModel (or a
            LagrangianSystem with `params`). It may differ from the arm that is
            simulated: that is a model error.
        reference: the motion to track, reference(t) -> (q_d, q̇_d, q̈_d).
        kp, kd: the gains: a number, one per joint, or an n x n matrix
            (symmetric, kp positive definite, kd positive semidefinite).
            With an exact model, joint i's error obeys ë + k_d ė + k_p e = 0:
            natural frequency √k_p, critically damped for k_d = 2 √k_p.
        params: the parameter values, when `model` is a LagrangianSystem.

    Returns:
        a function tau(t, q, qd) for ``rd.simulate(..., tau=...)``.

    Example:
        >>> import robodyn as rd
        >>> from robodyn.control import computed_torque
        >>> num = rd.models.pendulum().numeric({'m': 1.0, 'l': 1.0, 'g': 10.0})
        >>> ref = rd.trajectory.quintic([0.0], [1.0], 1.0)
        >>> tau = computed_torque(num, ref, kp=[25.0], kd=[10.0])
        >>> tau(0.0, [0.1], [0.0]).round(6).tolist()   # 1 kg m² * (-25 * 0.1) + 10 sin 0.1
        [-1.501666]
    """
    return _ComputedTorque(model, reference, kp, kd, params)


def pd_gravity(model, reference, kp, kd, params=None):
    """PD control with gravity compensation: τ = K_p e + K_d ė + G(q), e = q_d - q.

    Arguments as for `computed_torque`; only the model's G(q) is used.

    Example:
        >>> import robodyn as rd
        >>> from robodyn.control import pd_gravity
        >>> num = rd.models.pendulum().numeric({'m': 1.0, 'l': 1.0, 'g': 10.0})
        >>> hold = rd.trajectory.quintic([0.5], [0.5], 1.0)
        >>> pd_gravity(num, hold, kp=25.0, kd=10.0)(0.0, [0.4], [0.0]).round(6).tolist()
        [6.394183]
    """
    return _PDGravity(model, reference, kp, kd, params)


def tracking_error(traj, reference):
    """The tracking error of a simulated motion: (e, ė) = (q_d - q, q̇_d - q̇), each (samples, n).

    Example:
        >>> import numpy as np, robodyn as rd
        >>> from robodyn.control import tracking_error
        >>> tr = rd.simulate(rd.models.spring_mass(), [0.0], [0.0], (0, 1), params={'m': 1, 'k': 1})
        >>> e, ed = tracking_error(tr, rd.trajectory.quintic([0.0], [0.0], 1.0))
        >>> float(np.abs(e).max()), e.shape
        (0.0, (201, 1))
    """
    if not isinstance(traj, Trajectory):
        raise TypeError(f"traj must be a Trajectory from rd.simulate, got {type(traj).__name__}")
    n = traj.q.shape[1]
    _reference(reference, n)
    q_d, qd_d, _ = (np.asarray(v, dtype=float).reshape(len(traj.t), n)
                    for v in reference(traj.t))
    return q_d - traj.q, qd_d - traj.qd


def error_dynamics(t, kp, kd, e0, ed0):
    """The solution of ë + K_d ė + K_p e = 0 from e(0) = e0, ė(0) = ed0: (e, ė), each (samples, n).

    The error that computed-torque control leaves with an exact model, found by
    the matrix exponential of the first-order system (e, ė)' = A (e, ė),
    A = [[0, I], [-K_p, -K_d]]; the gains as for `computed_torque`.

    Example:
        >>> import numpy as np
        >>> from robodyn.control import error_dynamics
        >>> e, ed = error_dynamics([0.0, 0.5], kp=4.0, kd=4.0, e0=[1.0], ed0=[0.0])
        >>> bool(abs(e[1, 0] - (1 + 2 * 0.5) * np.exp(-1.0)) < 1e-12)   # (1 + ω t) e^(-ω t)
        True
    """
    from scipy.linalg import expm

    time = np.atleast_1d(np.asarray(t, dtype=float))
    if time.ndim != 1 or not np.all(np.isfinite(time)):
        raise ValueError(f"t must be a finite 1-D array of times, got {t!r}")
    e0 = np.atleast_1d(np.asarray(e0, dtype=float))
    n = e0.size
    ed0 = np.atleast_1d(np.asarray(ed0, dtype=float))
    if e0.ndim != 1 or ed0.shape != (n,):
        raise ValueError(f"e0 and ed0 must have one entry per joint, got shapes {e0.shape} "
                         f"and {ed0.shape}")
    Kp, Kd = gain_matrix(kp, "kp", n), gain_matrix(kd, "kd", n, semidefinite=True)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Kp, -Kd]])
    x0 = np.concatenate([e0, ed0])
    x = np.array([expm(A * ti) @ x0 for ti in time])
    return x[:, :n], x[:, n:]
