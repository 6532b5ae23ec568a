"""Actuators: gear ratio and rotor inertia, motor torque and speed, and sizing a motor.

Each joint i is driven by a motor through a reduction gear of ratio N_i (the
motor turns N_i times faster than the joint). With an ideal (lossless, rigid)
gear:

* motor speed  ω_m = N q̇,  motor torque  τ_m = τ / N  (the power τ q̇ passes
  unchanged),
* the rotor's kinetic energy ½ J_m (N q̇)² adds N² J_m to the diagonal of
  M(q): the *reflected inertia*. With N of 50-150 it is often as large as the
  links' own inertia, and it does not depend on the posture.

This is the usual simple model (Spong's): the rotor's own gyroscopic coupling
to the link that carries it, gear friction, elasticity and backlash are left
out; joint friction can be added with ``planar_arm(friction=...)``.

Example:
    >>> import robodyn as rd
    >>> from robodyn import actuators
    >>> arm = actuators.with_rotor_inertia(rd.models.pendulum(), [100], [2e-5])
    >>> arm.mass_matrix
    Matrix([[l**2*m + 0.2]])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from ._validate import check_real, check_state
from .lagrange import LagrangianSystem
from .simulate import Trajectory, torque_breakdown

__all__ = ["with_rotor_inertia", "reflected_inertia", "motor_torque", "motor_speed", "Motor",
           "SizingReport", "sizing_report"]


def _per_joint(values, name, n, what, positive):
    """n numbers (a single number is repeated), each positive or non-negative."""
    if isinstance(values, (int, float, np.integer, np.floating)) and not isinstance(values, bool):
        values = [values] * n
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__len__"):
        raise TypeError(f"{name} must be a list of {n} numbers (one per joint), got {values!r}")
    values = list(np.asarray(values, dtype=object).ravel()) if isinstance(values, np.ndarray) \
        else list(values)
    if len(values) != n:
        raise ValueError(f"{name} has {len(values)} entries but {what} has {n} joints")
    out = []
    for i, v in enumerate(values):
        x = check_real(v, f"{name}[{i}]")
        if positive and x <= 0:
            raise ValueError(f"{name}[{i}] must be positive, got {x:g}")
        if not positive and x < 0:
            raise ValueError(f"{name}[{i}] must not be negative, got {x:g}")
        out.append(x)
    return np.array(out)


def reflected_inertia(gear_ratios, rotor_inertias):
    """N_i² J_m,i per joint: the rotor inertia as the joint sees it through the gear.

    Example:
        >>> from robodyn.actuators import reflected_inertia
        >>> reflected_inertia([100, 50], [2e-5, 1e-5]).tolist()
        [0.2, 0.025]
    """
    N = _per_joint(gear_ratios, "gear_ratios", _length(gear_ratios, rotor_inertias),
                   "rotor_inertias", positive=True)
    Jm = _per_joint(rotor_inertias, "rotor_inertias", len(N), "gear_ratios", positive=False)
    return N ** 2 * Jm


def _length(*candidates):
    for c in candidates:
        if hasattr(c, "__len__") and not isinstance(c, (str, bytes, dict)):
            return len(c)
    return 1


def _exact(x):
    """A float as the shortest sympy number that prints like it (100.0 -> 100)."""
    return sp.Integer(int(x)) if float(x).is_integer() else sp.Float(x, 15)


def with_rotor_inertia(system, gear_ratios, rotor_inertias):
    """The system with a geared motor at every joint: M gets N_i² J_m,i on its diagonal.

    Returns a new LagrangianSystem: the kinetic energy gains ½ Σ J_m,i (N_i q̇_i)²,
    M(q) gains the constant diagonal diag(N_i² J_m,i); C(q, q̇) (built from
    derivatives of M, which a constant does not change), G(q), the generalized
    forces, the constraints and the parameters are those of `system`. Closed forms
    of M, C and G that the system carries (planar_arm's) are kept.

    Args:
        system: a LagrangianSystem, one motor per coordinate.
        gear_ratios: N_i > 0 per joint (motor turns per joint turn); one number
            means the same for every joint.
        rotor_inertias: J_m,i ≥ 0 per joint, the rotor's inertia in kg m² (about
            its own axis, on the motor side of the gear).

    Example:
        >>> import robodyn as rd
        >>> from robodyn.actuators import with_rotor_inertia
        >>> arm = with_rotor_inertia(rd.models.planar_arm(2), [100, 50], [1e-5, 2e-5])
        >>> (arm.mass_matrix - rd.models.planar_arm(2).mass_matrix).tolist()
        [[0.100000000000000, 0], [0, 0.0500000000000000]]
    """
    if not isinstance(system, LagrangianSystem):
        raise TypeError(f"system must be a LagrangianSystem, got {type(system).__name__}")
    n = system.n
    N = _per_joint(gear_ratios, "gear_ratios", n, system.name, positive=True)
    Jm = _per_joint(rotor_inertias, "rotor_inertias", n, system.name, positive=False)
    extra = [_exact(x) for x in N ** 2 * Jm]
    qd = system.velocities
    kinetic = system.kinetic + sum(e * v ** 2 for e, v in zip(extra, qd, strict=True)) / 2
    M = system.mass_matrix + sp.diag(*extra)
    # the motors change the inertia only: a closed loop stays closed
    constraints = None if system.constraints is None else list(system.constraints.expressions)
    return LagrangianSystem(system.coordinates, kinetic, system.potential,
                            forces=list(system.forces), constraints=constraints,
                            parameters=system.parameters,
                            name=f"{system.name} with geared motors", mass_matrix=M,
                            coriolis_matrix=system.coriolis_matrix,
                            gravity_vector=system.gravity_vector)


def _signals(values, name, n):
    try:
        return check_state(values, name, n, "the motor set")
    except ValueError as exc:
        shape = np.shape(values)
        raise ValueError(f"{name} must have {n} entries per sample, one per gear ratio, got "
                         f"shape {shape}") from exc.__cause__


def motor_torque(tau, gear_ratios):
    """τ_m = τ / N per joint: the torque the motor gives for the joint torque τ.

    `tau` is (n,) or (samples, n); the answer has its shape.

    Example:
        >>> from robodyn.actuators import motor_torque
        >>> motor_torque([12.0, 3.0], [100, 50]).tolist()
        [0.12, 0.06]
    """
    N = _per_joint(gear_ratios, "gear_ratios", _length(gear_ratios), "the gear ratios",
                   positive=True)
    return _signals(tau, "tau", len(N)) / N


def motor_speed(qd, gear_ratios):
    """ω_m = N q̇ per joint: the motor's speed in rad/s for the joint rates q̇.

    Example:
        >>> from robodyn.actuators import motor_speed
        >>> motor_speed([1.5, -2.0], [100, 50]).tolist()
        [150.0, -100.0]
    """
    N = _per_joint(gear_ratios, "gear_ratios", _length(gear_ratios), "the gear ratios",
                   positive=True)
    return _signals(qd, "qd", len(N)) * N


@dataclass(frozen=True)
class Motor:
    """A motor's data sheet, on the motor side of the gear (SI units).

    Attributes:
        name: a label for tables.
        rotor_inertia: J_m in kg m².
        rated_torque: the continuous torque in N m, set against the RMS torque
            (the heating of the windings grows with the mean of τ_m²).
        peak_torque: the short-time maximum torque in N m.
        max_speed: the highest speed in rad/s.
        rated_power: the rated mechanical power in W, set against the peak of
            |τ_m ω_m|.

    Example:
        >>> from robodyn.actuators import Motor
        >>> Motor("small", 2e-5, 0.3, 0.9, 600.0, 150.0).peak_torque
        0.9
    """

    name: str
    rotor_inertia: float
    rated_torque: float
    peak_torque: float
    max_speed: float
    rated_power: float

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {self.name!r}")
        for field_name in ("rotor_inertia", "rated_torque", "peak_torque", "max_speed",
                           "rated_power"):
            value = check_real(getattr(self, field_name), field_name)
            if value < 0 or (value == 0 and field_name != "rotor_inertia"):
                kind = "non-negative" if field_name == "rotor_inertia" else "positive"
                raise ValueError(f"{field_name} of motor {self.name!r} must be {kind}, "
                                 f"got {value:g}")
            object.__setattr__(self, field_name, value)
        if self.peak_torque < self.rated_torque:
            raise ValueError(f"peak_torque ({self.peak_torque:g}) of motor {self.name!r} is "
                             f"below its rated_torque ({self.rated_torque:g})")


@dataclass
class SizingReport:
    """Motor demands along a motion, set against the motors' ratings, per joint.

    Attributes:
        t: sample times (samples,).
        joint_torque: τ, the joint torques (samples, n), rotor inertia included.
        motor_torque: τ_m = τ / N (samples, n).
        motor_speed: ω_m = N q̇ (samples, n).
        power: τ_m ω_m = τ q̇ (samples, n).
        peak_torque, rms_torque, peak_speed, peak_power: per joint (n,), the
            maxima of |τ_m|, the RMS of τ_m, the maxima of |ω_m| and of |τ_m ω_m|.
        gear_ratios: N per joint; motors: the Motor per joint.
        checks: {"peak torque" | "RMS torque" | "speed" | "power": (n,) bools}.
        passed: (n,) bools, every check of the joint passed.

    Example:
        >>> import numpy as np, robodyn as rd
        >>> from robodyn.actuators import Motor, sizing_report
        >>> rep = sizing_report(rd.models.pendulum(), rd.trajectory.quintic([0.0], [1.0], 1.0),
        ...                     10, Motor("M", 1e-5, 0.2, 0.6, 400.0, 100.0),
        ...                     t=np.linspace(0, 1, 101), params={'m': 1, 'l': 0.5, 'g': 9.81})
        >>> rep.checks["RMS torque"].tolist(), rep.passed.tolist()   # too little gear
        ([False], [False])
        >>> print(rep.summary().splitlines()[0])
        theta: N = 10, motor 'M': FAIL
    """

    t: np.ndarray
    joint_torque: np.ndarray
    motor_torque: np.ndarray
    motor_speed: np.ndarray
    power: np.ndarray
    gear_ratios: np.ndarray
    motors: list
    coordinates: list

    def __post_init__(self):
        self.peak_torque = np.max(np.abs(self.motor_torque), axis=0)
        self.rms_torque = np.sqrt(np.mean(self.motor_torque ** 2, axis=0))
        self.peak_speed = np.max(np.abs(self.motor_speed), axis=0)
        self.peak_power = np.max(np.abs(self.power), axis=0)
        rating = {k: np.array([getattr(m, a) for m in self.motors]) for k, a in
                  (("peak torque", "peak_torque"), ("RMS torque", "rated_torque"),
                   ("speed", "max_speed"), ("power", "rated_power"))}
        demand = {"peak torque": self.peak_torque, "RMS torque": self.rms_torque,
                  "speed": self.peak_speed, "power": self.peak_power}
        self.ratings = rating
        self.checks = {k: demand[k] <= rating[k] for k in demand}
        self.passed = np.logical_and.reduce(list(self.checks.values()))

    def summary(self):
        """A plain-text table: demand / rating of each check, and PASS or FAIL, per joint."""
        rows = [("peak |τ_m| [N m]", self.peak_torque, "peak torque"),
                ("RMS τ_m [N m]", self.rms_torque, "RMS torque"),
                ("peak |ω_m| [rad/s]", self.peak_speed, "speed"),
                ("peak |P| [W]", self.peak_power, "power")]
        lines = []
        for j, c in enumerate(self.coordinates):
            verdict = "PASS" if self.passed[j] else "FAIL"
            lines.append(f"{c}: N = {self.gear_ratios[j]:g}, motor {self.motors[j].name!r}: "
                         f"{verdict}")
            for label, value, key in rows:
                ok = "ok" if self.checks[key][j] else "TOO HIGH"
                lines.append(f"  {label:<20}{value[j]:>10.3f} of {self.ratings[key][j]:>9.3f}"
                             f"  {ok}")
        return "\n".join(lines)

    def __repr__(self):
        verdicts = ", ".join(f"{c} {'pass' if p else 'fail'}"
                             for c, p in zip(self.coordinates, self.passed, strict=True))
        return f"<SizingReport: {verdicts}>"


def sizing_report(system, motion, gear_ratios, motors, t=None, params=None):
    """Motor torque, speed and power along a motion, checked against the motors' ratings.

    The joint torques are the inverse dynamics of `system` with each motor's
    rotor inertia reflected through its gear (`with_rotor_inertia`), so the
    motor accelerates its own rotor too; its generalized forces (friction) are
    overcome. Then τ_m = τ / N, ω_m = N q̇ and the power τ_m ω_m.

    Args:
        system: the LagrangianSystem of the arm, without motors.
        motion: a joint motion (rd.trajectory.quintic, ...) sampled at `t`, or a
            Trajectory from rd.simulate (its own times and q, q̇, q̈).
        gear_ratios: N_i > 0 per joint (one number: the same for all).
        motors: a Motor, used at every joint, or a list of one Motor per joint.
        t: the sample times, for a joint motion.
        params: the parameter values of `system`.

    Returns:
        a SizingReport (``.summary()`` prints it; ``.passed`` per joint).

    A constrained system (a closed linkage) is a ValueError: its joint torques
    along a motion are not unique.

    Example:
        >>> import numpy as np, robodyn as rd
        >>> from robodyn.actuators import Motor, sizing_report
        >>> pend = rd.models.pendulum()
        >>> swing = rd.trajectory.quintic([0.0], [1.0], 1.0)
        >>> rep = sizing_report(pend, swing, [50], Motor("M", 1e-5, 0.2, 0.6, 400.0, 100.0),
        ...                     t=np.linspace(0, 1, 101), params={'m': 1, 'l': 0.5, 'g': 9.81})
        >>> rep.passed.tolist(), round(float(rep.peak_speed[0]), 4)   # 50 * 15/8 rad/s
        ([True], 93.75)
    """
    if not isinstance(system, LagrangianSystem):
        raise TypeError(f"system must be a LagrangianSystem (the arm without motors), "
                        f"got {type(system).__name__}")
    n = system.n
    if system.constraints is not None:
        raise ValueError(
            f"sizing_report needs an unconstrained system, but {system.name} has constraints: "
            "along a motion its joint torques are not unique (any constraint force Ψᵀλ can be "
            "added), so the motor demands are not determined by the motion alone")
    if isinstance(motors, Motor):
        motors = [motors] * n
    if not isinstance(motors, (list, tuple)) or not all(isinstance(m, Motor) for m in motors):
        raise TypeError(f"motors must be a Motor or a list of {n} Motors, got {motors!r}")
    if len(motors) != n:
        raise ValueError(f"motors has {len(motors)} entries but {system.name} has {n} joints")
    N = _per_joint(gear_ratios, "gear_ratios", n, system.name, positive=True)
    reflected = N ** 2 * np.array([m.rotor_inertia for m in motors])
    # the geared model differs from `system` only by diag(N² J_m) in M (with_rotor_inertia):
    # its torques are those of `system` plus N² J_m q̈, with no new model to generate
    breakdown = torque_breakdown(system, motion, t=t, params=params)
    if isinstance(motion, Trajectory):
        qd, qdd = motion.qd, motion.qdd
    else:
        _, qd, qdd = (np.asarray(v, dtype=float).reshape(breakdown.total.shape)
                      for v in motion(breakdown.t))
    tau = breakdown.total + reflected * qdd
    return SizingReport(t=breakdown.t, joint_torque=tau, motor_torque=tau / N,
                        motor_speed=qd * N, power=tau * qd, gear_ratios=N, motors=list(motors),
                        coordinates=breakdown.coordinates)
