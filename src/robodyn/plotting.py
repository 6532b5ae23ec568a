"""Matplotlib figures of a simulated motion: time series, energy, phase portrait.

Each function draws on the Axes it is given (or on a new figure) and returns
the Axes, so figures can be combined.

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

__all__ = ["plot_time_series", "plot_energy", "plot_phase", "coordinate_label"]


def coordinate_label(name, order=0):
    """A TeX label for a coordinate name: 'theta', 1 -> '$\\dot{\\theta}$'.

    Example:
        >>> coordinate_label('theta', 1)
        '$\\\\dot{\\\\theta}$'
    """
    base = sp.latex(sp.Symbol(name))
    return "$" + ["{}", r"\dot{{{}}}", r"\ddot{{{}}}"][order].format(base) + "$"


def _axes(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 3.2), layout="constrained")
    elif not isinstance(ax, matplotlib.axes.Axes):
        raise TypeError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
    return ax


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
    ax.legend(loc="upper right")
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
        ax.set_ylabel("energy $E = T + V$")
        span = np.ptp(E)
        if span < 1e-6 * max(abs(E[0]), 1e-12):  # constant: don't magnify round-off
            ax.set_ylim(E[0] - 0.5 * abs(E[0]) - 1e-12, E[0] + 0.5 * abs(E[0]) + 1e-12)
    ax.set_xlabel("time t [s]")
    ax.grid(alpha=0.3)
    return ax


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
    ax.set_xlabel(coordinate_label(names[k]))
    ax.set_ylabel(coordinate_label(names[k], 1))
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    return ax
