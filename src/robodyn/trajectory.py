"""Joint-space reference motions: cubic and quintic polynomials with their derivatives.

A cubic moves from q0 to qf in time T with given start and end velocities; a
quintic also matches start and end accelerations (rest-to-rest by default), so
the torque it needs starts and ends without a jump.

Example:
    >>> import numpy as np
    >>> from robodyn.trajectory import quintic
    >>> motion = quintic([0.0, 0.0], [1.0, -0.5], 2.0)
    >>> q, qd, qdd = motion(np.array([0.0, 1.0, 2.0]))
    >>> q[-1].tolist(), qd[1].tolist()
    ([1.0, -0.5], [0.9375, -0.46875])
"""

from __future__ import annotations

import math

import numpy as np

from ._validate import check_real

__all__ = ["JointMotion", "cubic", "quintic"]


class JointMotion:
    """A polynomial motion q(t) = Σ_k a_k t^k per joint, held at its end values after T.

    Call it with times (a number or an array) to get (q, q̇, q̈), each of shape
    (samples, n) for an array of times, (n,) for one time.
    """

    def __init__(self, coefficients, duration, kind):
        self.coefficients = coefficients  # shape (degree + 1, n), lowest power first
        self.duration = duration
        self.kind = kind
        self.n = coefficients.shape[1]
        # per joint, highest power first, for Horner's rule on one time in plain floats:
        # a controller calls the motion at every integrator step, where numpy's per-call
        # overhead on a few numbers would dominate
        a, degree = coefficients, coefficients.shape[0]
        self._horner = [
            [[a[k, j] * factor(k) for k in range(order, degree)][::-1] for j in range(self.n)]
            for order, factor in ((0, lambda k: 1.0), (1, lambda k: k),
                                  (2, lambda k: k * (k - 1)))]

    def __repr__(self):
        return f"<{self.kind} joint motion of {self.n} joints over {self.duration:g} s>"

    def __call__(self, time):
        if isinstance(time, float) and math.isfinite(time):  # one time, as an integrator asks
            return self._at(time)
        t = np.asarray(time, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ValueError("time must be finite")
        if t.ndim == 0:
            return self._at(float(t))
        s = np.clip(np.atleast_1d(t), 0.0, self.duration)[:, None]
        moving = ((np.atleast_1d(t) >= 0) & (np.atleast_1d(t) <= self.duration))[:, None]
        a = self.coefficients
        powers = np.arange(a.shape[0])
        q = sum(a[k] * s ** k for k in powers)
        qd = sum(k * a[k] * s ** (k - 1) for k in powers[1:])
        qdd = sum(k * (k - 1) * a[k] * s ** (k - 2) for k in powers[2:])
        qd, qdd = np.where(moving, qd, 0.0), np.where(moving, qdd, 0.0)  # at rest outside
        return q, qd, qdd

    def _at(self, time):
        """(q, q̇, q̈) at one time, each of shape (n,)."""
        moving = 0.0 <= time <= self.duration
        s = min(max(time, 0.0), self.duration)
        out = []
        for order, rows in enumerate(self._horner):
            if order and not moving:  # held at rest outside [0, T]
                out.append(np.zeros(self.n))
                continue
            values = []
            for coefficients in rows:
                value = 0.0
                for c in coefficients:
                    value = value * s + c
                values.append(value)
            out.append(np.array(values))
        return tuple(out)


def _vectors(duration, **values):
    T = check_real(duration, "duration")
    if T <= 0:
        raise ValueError(f"duration must be positive, got {T}")
    arrays = {}
    for name, v in values.items():
        try:
            arr = np.atleast_1d(np.asarray(v, dtype=float))
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a number or an array of numbers, got {v!r}") \
                from None
        if arr.ndim != 1 or not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be a finite 1-D array, got {v!r}")
        arrays[name] = arr
    n = len(arrays["q0"])
    for name, arr in arrays.items():
        if len(arr) == 1 and n > 1:
            arrays[name] = np.full(n, arr[0])
        elif len(arr) != n:
            raise ValueError(f"{name} has {len(arr)} entries but q0 has {n}")
    return T, arrays


def cubic(q0, qf, duration, v0=0.0, vf=0.0):
    """A cubic from q0 (velocity v0) to qf (velocity vf) in `duration` seconds.

    Example:
        >>> from robodyn.trajectory import cubic
        >>> cubic(0.0, 1.0, 1.0)(0.5)[0].tolist()
        [0.5]
    """
    T, a = _vectors(duration, q0=q0, qf=qf, v0=v0, vf=vf)
    d = a["qf"] - a["q0"]
    c = np.array([a["q0"], a["v0"],
                  (3 * d - (2 * a["v0"] + a["vf"]) * T) / T ** 2,
                  (-2 * d + (a["v0"] + a["vf"]) * T) / T ** 3])
    return JointMotion(c, T, "cubic")


def quintic(q0, qf, duration, v0=0.0, vf=0.0, a0=0.0, af=0.0):
    """A quintic from (q0, v0, a0) to (qf, vf, af) in `duration` seconds.

    Example:
        >>> from robodyn.trajectory import quintic
        >>> quintic(0.0, 1.0, 2.0)(1.0)[2].tolist()   # zero acceleration at mid-way
        [0.0]
    """
    T, a = _vectors(duration, q0=q0, qf=qf, v0=v0, vf=vf, a0=a0, af=af)
    q0, qf, v0, vf, a0, af = (a[k] for k in ("q0", "qf", "v0", "vf", "a0", "af"))
    d = qf - q0
    c3 = (20 * d - (8 * vf + 12 * v0) * T - (3 * a0 - af) * T ** 2) / (2 * T ** 3)
    c4 = (-30 * d + (14 * vf + 16 * v0) * T + (3 * a0 - 2 * af) * T ** 2) / (2 * T ** 4)
    c5 = (12 * d - 6 * (vf + v0) * T + (af - a0) * T ** 2) / (2 * T ** 5)
    return JointMotion(np.array([q0, v0, a0 / 2, c3, c4, c5]), T, "quintic")
