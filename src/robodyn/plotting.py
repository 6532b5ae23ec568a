"""Matplotlib figures of a motion: time series, energy, phase portrait, torques, the arm.

Each function draws on the Axes it is given (or on a new figure) and returns
the Axes, so figures can be combined. Every figure has the course's style
(``use_course_style``: 150 dpi, text of at least 9 pt, legends clear of the data),
applied when this module is imported. ``diagram(system)`` draws the labelled
diagram of a system of the course (module ``robodyn.diagrams``).

Example:
    >>> import robodyn as rd
    >>> tr = rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 2),
    ...                  params={'m': 1, 'l': 1, 'g': 9.81})
    >>> ax = rd.plotting.plot_time_series(tr)
"""

from __future__ import annotations

import matplotlib.axes
import matplotlib.pyplot as plt
import numpy as np
import sympy as sp

__all__ = ["plot_time_series", "plot_energy", "plot_phase", "plot_torque_breakdown",
           "plot_arm", "coordinate_label", "coordinate_unit", "chain_points", "arm_points",
           "plot_tracking_error", "use_course_style", "COURSE_STYLE", "COURSE_DPI"]
# rd.plotting.diagram and rd.plotting.DIAGRAMS come from robodyn.diagrams, loaded on first use

# -- the course's figure style ------------------------------------------------------------
COURSE_DPI = 150  # committed PNGs stay sharp on a page and a few tens of kB each
COURSE_STYLE = {
    "figure.dpi": COURSE_DPI, "savefig.dpi": COURSE_DPI,
    "font.size": 10.0, "axes.titlesize": 11.0, "axes.labelsize": 10.5,
    "xtick.labelsize": 10.0, "ytick.labelsize": 10.0,
    "legend.fontsize": 9.5, "legend.loc": "best", "legend.framealpha": 0.9,
    "lines.linewidth": 1.6, "savefig.facecolor": "white", "figure.facecolor": "white",
}
PAGE_WIDTH = 7.0  # inches: no figure of this module is wider, so its text stays readable


def use_course_style():
    """Apply the course's figure style to matplotlib: 150 dpi, readable text, legends placed clear.

    Importing ``rd.plotting`` applies it already; a notebook's setup cell may call it
    again (after a ``plt.style.use``, say). In a notebook kernel it also makes the inline
    backend draw PNG at the figure's dpi (not 'retina', which doubles every stored image).
    The settings are ``COURSE_STYLE``.

    Example:
        >>> import matplotlib, robodyn as rd
        >>> rd.plotting.use_course_style()
        >>> matplotlib.rcParams["figure.dpi"] >= 150, matplotlib.rcParams["xtick.labelsize"] >= 9
        (True, True)
    """
    matplotlib.rcParams.update(COURSE_STYLE)
    try:
        from IPython import get_ipython
        shell = get_ipython()
    except ImportError:  # pragma: no cover - IPython comes with the notebook stack
        shell = None
    if shell is not None and "inline" in matplotlib.get_backend():
        from matplotlib_inline.backend_inline import set_matplotlib_formats
        set_matplotlib_formats("png")


use_course_style()  # on import: every figure of the course has the one style


def __getattr__(name):
    # the diagrams live in their own module, which imports this one: load them on first use
    if name in ("diagram", "DIAGRAMS"):
        from . import diagrams
        return getattr(diagrams, name)
    raise AttributeError(f"module 'robodyn.plotting' has no attribute {name!r}")


def coordinate_label(name, order=0):
    """A TeX label for a coordinate name: 'theta', 1 -> '$\\dot{\\theta}$'.

    Example:
        >>> coordinate_label('theta', 1)
        '$\\\\dot{\\\\theta}$'
    """
    base = sp.latex(sp.Symbol(name))
    return "$" + ["{}", r"\dot{{{}}}", r"\ddot{{{}}}"][order].format(base) + "$"


# units by the kind of coordinate its name says (theta2 is an angle, x a length); the
# course works in SI units, so an energy is in joules
_ANGLE_NAMES = {"theta", "phi", "varphi", "psi", "alpha", "beta", "gamma"}
_LENGTH_NAMES = {"x", "y", "z", "s"}
_UNITS = {"angle": ("rad", "rad/s", "rad/s²"), "length": ("m", "m/s", "m/s²")}


def coordinate_unit(name, order=0):
    """The SI unit of a coordinate (order 0), its rate (1) or acceleration (2), from its
    name: '' where the name does not say (a coordinate called 'u', say).

    Example:
        >>> coordinate_unit('theta2', 1), coordinate_unit('x', 2), coordinate_unit('u')
        ('rad/s', 'm/s²', '')
    """
    base = name.rstrip("0123456789_")
    kind = "angle" if base in _ANGLE_NAMES else "length" if base in _LENGTH_NAMES else None
    return _UNITS[kind][order] if kind else ""


def _with_unit(label, units):
    """'label [unit]' when every one of `units` is the same known unit, else the label."""
    units = set(units)
    return f"{label} [{units.pop()}]" if len(units) == 1 and "" not in units else label


def _axes(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 3.2), layout="constrained", dpi=COURSE_DPI)
    elif not isinstance(ax, matplotlib.axes.Axes):
        raise TypeError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
    return ax


def _joint_axes(axes, n, height):
    """One panel per joint, side by side: the given Axes (n of them) or a new figure's."""
    if axes is None:
        _, axes = plt.subplots(1, n, figsize=(min(4.6 * n, PAGE_WIDTH), height),
                               layout="constrained", squeeze=False, sharex=True, dpi=COURSE_DPI)
        return list(axes[0])
    if len(axes) != n:
        raise ValueError(f"axes must hold {n} Axes, one per joint, got {len(axes)}")
    return axes


def _panel_legend(axes, own_figure):
    """One legend for the joint panels: below them, clear of the data, when the figure is
    this module's own; in the first panel where it fits best on a figure the caller gave."""
    if own_figure:
        handles, labels = axes[0].get_legend_handles_labels()
        axes[0].figure.legend(handles, labels, loc="outside lower center",
                              ncol=min(len(labels), 3))
    else:
        axes[0].legend(loc="best")


def _label_joint_panel(ax, j, coordinate, ylabel):
    """Title, axis labels and grid of joint j's panel (j from 0)."""
    ax.set_title(f"joint {j + 1} ({coordinate_label(coordinate)})")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _check_trajectory(traj):
    if not all(hasattr(traj, a) for a in ("t", "q", "qd", "energy", "coordinates")):
        raise TypeError(f"traj must be a Trajectory from rd.simulate, got {type(traj).__name__}")


def plot_time_series(traj, which="q", ax=None):
    """Plot the coordinates ('q'), velocities ('qd') or accelerations ('qdd') against time.

    Example:
        >>> import robodyn as rd
        >>> tr = rd.simulate(rd.models.spring_mass(), [1.0], [0.0], (0, 1),
        ...                  params={'m': 1, 'k': 1})
        >>> rd.plotting.plot_time_series(tr, which='qd').get_xlabel()
        'time t [s]'
    """
    _check_trajectory(traj)
    orders = {"q": 0, "qd": 1, "qdd": 2}
    if which not in orders:
        raise ValueError(f"which must be one of 'q', 'qd', 'qdd', got {which!r}")
    ax = _axes(ax)
    values = getattr(traj, which)
    for k, name in enumerate(traj.coordinates):
        ax.plot(traj.t, values[:, k], label=coordinate_label(name, orders[which]))
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(_with_unit(["coordinates", "velocities", "accelerations"][orders[which]],
                             (coordinate_unit(n, orders[which]) for n in traj.coordinates)))
    ax.legend(loc="best")
    ax.grid(alpha=0.3)
    return ax


def plot_energy(traj, ax=None, relative=False):
    """Plot the total energy T + V against time; `relative=True` plots (E - E0)/|E0|.

    Example:
        >>> import robodyn as rd
        >>> tr = rd.simulate(rd.models.spring_mass(), [1.0], [0.0], (0, 1),
        ...                  params={'m': 1, 'k': 1})
        >>> ax = rd.plotting.plot_energy(tr, relative=True)
    """
    _check_trajectory(traj)
    ax = _axes(ax)
    E = np.asarray(traj.energy)
    if relative:
        E0 = E[0] if E[0] != 0 else 1.0
        ax.plot(traj.t, (E - E[0]) / abs(E0), color="C3")
        ax.set_ylabel(r"$(E - E_0)/|E_0|$")
    else:
        ax.plot(traj.t, E, color="C3")
        ax.set_ylabel("energy $E = T + V$ [J]")
        limits = _flat_energy_limits(E)
        if limits is not None:
            ax.set_ylim(*limits)
    ax.set_xlabel("time t [s]")
    ax.grid(alpha=0.3)
    return ax


def _flat_energy_limits(E):
    """y limits for an energy that is constant to round-off (else None): not magnified."""
    if np.ptp(E) < 1e-6 * max(abs(E[0]), 1e-12):
        return E[0] - 0.5 * abs(E[0]) - 1e-12, E[0] + 0.5 * abs(E[0]) + 1e-12
    return None


def plot_phase(traj, coordinate=0, ax=None):
    """Plot the phase portrait (q, q̇) of one coordinate, by index or name.

    Example:
        >>> import robodyn as rd
        >>> tr = rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 3),
        ...                  params={'m': 1, 'l': 1, 'g': 9.81})
        >>> ax = rd.plotting.plot_phase(tr, 'theta')
    """
    _check_trajectory(traj)
    names = list(traj.coordinates)
    if isinstance(coordinate, str):
        if coordinate not in names:
            raise ValueError(f"coordinate {coordinate!r} is not one of {names}")
        k = names.index(coordinate)
    elif isinstance(coordinate, (int, np.integer)) and not isinstance(coordinate, bool) \
            and 0 <= coordinate < len(names):
        k = int(coordinate)
    else:
        raise ValueError(f"coordinate must be a name in {names} or an index below "
                         f"{len(names)}, got {coordinate!r}")
    ax = _axes(ax)
    ax.plot(traj.q[:, k], traj.qd[:, k], color="C0")
    ax.plot(traj.q[0, k], traj.qd[0, k], "o", color="C0", label="start")
    ax.set_xlabel(_with_unit(coordinate_label(names[k]), [coordinate_unit(names[k])]))
    ax.set_ylabel(_with_unit(coordinate_label(names[k], 1), [coordinate_unit(names[k], 1)]))
    ax.legend(loc="best")
    ax.grid(alpha=0.3)
    return ax


_PART_STYLE = {"inertial": ("C0", "inertial $M\\ddot q$"),
               "centrifugal": ("C1", "centrifugal ($\\dot q_i^2$)"),
               "coriolis": ("C2", "Coriolis ($\\dot q_i \\dot q_j$)"),
               "gravity": ("C4", "gravity $G$"), "external": ("C5", "external")}


def plot_torque_breakdown(breakdown, axes=None):
    """One panel per joint: the torque's parts and their sum against time.

    Parts that are zero throughout (e.g. no external force) are left out.

    Example:
        >>> import numpy as np, robodyn as rd
        >>> arm = rd.models.planar_arm(2)
        >>> p = {'m1': 1, 'm2': 1, 'l1': 1, 'l2': 1, 'r1': .5, 'r2': .5,
        ...      'I1': .1, 'I2': .1, 'g': 9.81}
        >>> br = rd.torque_breakdown(arm, rd.trajectory.quintic([0, 0], [1, 1], 1),
        ...                          np.linspace(0, 1, 50), params=p)
        >>> len(rd.plotting.plot_torque_breakdown(br))
        2
    """
    if not all(hasattr(breakdown, a) for a in ("t", "total", "inertial", "coordinates")):
        raise TypeError(f"breakdown must come from rd.torque_breakdown, "
                        f"got {type(breakdown).__name__}")
    own = axes is None
    axes = _joint_axes(axes, len(breakdown.coordinates), height=3.4)
    t = breakdown.t
    for j, ax in enumerate(axes):
        for part, (color, label) in _PART_STYLE.items():
            values = getattr(breakdown, part)[:, j]
            if np.any(values != 0):
                ax.plot(t, values, color=color, label=label)
        ax.plot(t, breakdown.total[:, j], "k--", lw=1.5, label="total $\\tau$")
        _label_joint_panel(ax, j, breakdown.coordinates[j], "torque [N m]")
    _panel_legend(axes, own)
    return axes


def chain_points(q, lengths):
    """Joint positions of a planar chain with relative angles, the first from +x.

    Returns an array of shape (samples, n + 1, 2): the base at the origin, then
    the end of each link.

    Example:
        >>> chain_points([[0.0, np.pi / 2]], [1.0, 0.5]).round(3).tolist()
        [[[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]]]
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    lengths = np.asarray(lengths, dtype=float)
    if lengths.ndim != 1 or q.shape[1] != lengths.size:
        raise ValueError(f"q has {q.shape[1]} angles per sample but lengths has "
                         f"{lengths.size} entries; give one length per link")
    absolute = np.cumsum(q, axis=1)
    steps = lengths * np.stack([np.cos(absolute), np.sin(absolute)], axis=-1).transpose(2, 0, 1)
    joints = np.cumsum(steps.transpose(1, 2, 0), axis=1)
    base = np.zeros((q.shape[0], 1, 2))
    return np.concatenate([base, joints], axis=1)


def arm_points(traj):
    """The drawing of a simulated pendulum or planar arm: (samples, n + 1, 2) positions.

    A pendulum (coordinate theta, length l, or r for the rigid body) hangs from
    the origin; a planar arm (theta1..thetan, lengths l1..ln) starts there with
    its first angle from +x.

    Example:
        >>> import robodyn as rd
        >>> tr = rd.simulate(rd.models.pendulum(), [0.0], [0.0], (0, 1),
        ...                  params={'m': 1, 'l': 2, 'g': 9.81})
        >>> arm_points(tr)[0].round(6).tolist()
        [[0.0, 0.0], [0.0, -2.0]]
    """
    if not all(hasattr(traj, a) for a in ("t", "q", "coordinates", "model")):
        raise TypeError(f"traj must be a Trajectory from rd.simulate, got {type(traj).__name__}")
    names, params = list(traj.coordinates), traj.model.params
    n = len(names)
    if names == ["theta"]:
        length = params.get("l", params.get("r"))
        # the pendulum's angle is from the downward vertical: a chain turned by -pi/2
        return chain_points(traj.q - np.pi / 2, [length])
    if names == [f"theta{i}" for i in range(1, n + 1)] and \
            all(f"l{i}" in params for i in range(1, n + 1)):
        return chain_points(traj.q, [params[f"l{i}"] for i in range(1, n + 1)])
    raise ValueError(f"only a pendulum or a planar arm can be drawn; {traj.model.system.name} "
                     f"has coordinates {names}. Use animate_frames(t, points) with your own "
                     "points.")


def plot_arm(traj, snapshots=6, ax=None):
    """Snapshots of a simulated pendulum or arm, faint to dark in time, and the tip's path.

    Example:
        >>> import robodyn as rd
        >>> tr = rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 1),
        ...                  params={'m': 1, 'l': 1, 'g': 9.81})
        >>> ax = rd.plotting.plot_arm(tr, snapshots=4)
    """
    points = arm_points(traj)
    if isinstance(snapshots, bool) or not isinstance(snapshots, (int, np.integer)) \
            or snapshots < 1:
        raise ValueError(f"snapshots must be a positive whole number, got {snapshots!r}")
    ax = _axes(ax)
    ax.plot(points[:, -1, 0], points[:, -1, 1], color="C1", lw=1, label="tip path")
    for k, i in enumerate(_snapshot_samples(len(points), snapshots)):
        shade = 0.25 + 0.75 * (k + 1) / snapshots
        ax.plot(points[i, :, 0], points[i, :, 1], "o-", color="C0", alpha=shade, lw=2.5,
                mfc="white", label="arm" if k == snapshots - 1 else None)
    ax.plot([0], [0], "ks", ms=7)
    reach = _reach(points)
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best")
    ax.grid(alpha=0.3)
    return ax


def _snapshot_samples(samples, snapshots):
    """Which of `samples` samples plot_arm draws as its `snapshots` snapshots."""
    return np.linspace(0, samples - 1, snapshots).round().astype(int)


def _reach(points):
    """Half the width of plot_arm's square view: all the points and a margin."""
    return np.abs(points).max() * 1.1 or 1.0


def plot_tracking_error(runs, reference, expected=None, axes=None):
    """One panel per joint: the tracking error e = q_d - q of one or more simulated runs.

    Args:
        runs: {label: Trajectory}, e.g. one run per controller.
        reference: the motion the runs track, reference(t) -> (q_d, q̇_d, q̈_d).
        expected: optional (t, e) with e of shape (samples, n), e.g. the solution
            of ë + K_d ė + K_p e = 0 (rd.control.error_dynamics), drawn dotted.
        axes: n Axes to draw on, or None for a new figure.

    Example:
        >>> import robodyn as rd
        >>> from robodyn import control
        >>> p = {'m': 1.0, 'l': 1.0, 'g': 9.81}
        >>> ref = rd.trajectory.quintic([0.0], [1.0], 1.0)
        >>> tau = control.pd_gravity(rd.models.pendulum().numeric(p), ref, 100.0, 20.0)
        >>> tr = rd.simulate(rd.models.pendulum(), [0.0], [0.0], (0, 1.5), params=p, tau=tau)
        >>> len(rd.plotting.plot_tracking_error({'PD + gravity': tr}, ref))
        1
    """
    from .control import tracking_error

    if not isinstance(runs, dict) or not runs:
        raise TypeError(f"runs must be a non-empty dict label -> Trajectory, got {runs!r}")
    first = next(iter(runs.values()))
    _check_trajectory(first)
    n = first.q.shape[1]
    own = axes is None
    axes = _joint_axes(axes, n, height=3.2)
    for k, (label, traj) in enumerate(runs.items()):
        _check_trajectory(traj)
        e, _ = tracking_error(traj, reference)
        for j, ax in enumerate(axes):
            ax.plot(traj.t, e[:, j], color=f"C{k}", label=label)
    if expected is not None:
        t_exp, e_exp = expected
        e_exp = np.asarray(e_exp, dtype=float).reshape(len(t_exp), n)
        for j, ax in enumerate(axes):
            ax.plot(t_exp, e_exp[:, j], "k:", lw=2, label="$\\ddot e + K_d \\dot e + K_p e = 0$")
    for j, ax in enumerate(axes):
        ax.axhline(0.0, color="0.6", lw=0.8)
        _label_joint_panel(ax, j, first.coordinates[j], "error $q_d - q$ [rad]")
    _panel_legend(axes, own)
    return axes


# -- arms in space (lecture 7) --------------------------------------------------------------

__all__ += ["plot_arm_3d"]


def plot_arm_3d(arm, q, params=None, ax=None, frames=True, labels=True):
    """A 3-D picture of a serial arm (models.serial_arm, models.puma560, ...) at the joint
    values q: its links, joints, link frames x_i y_i z_i, centres of mass and gravity.

    `arm` is a SerialArm (bound to `params`, or a ready arm with its published values) or
    its numeric model; `ax` a 3-D Axes or None. The drawing itself is spatial.draw_arm.

    Example:
        >>> import robodyn as rd
        >>> ax = rd.plotting.plot_arm_3d(rd.models.puma560(), [0, 0.4, -0.8, 0, 0.5, 0])
    """
    from .spatial import draw_arm

    return draw_arm(arm, q, params=params, ax=ax, frames=frames, labels=labels)
