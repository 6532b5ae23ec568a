"""ipywidgets explorers: move a slider, the system is simulated again and redrawn.

In a live kernel `explore` shows sliders and a plot. Its display also carries a
PNG of the starting plot, which is what the static HTML course pages show in
the widget's place (the book is configured not to render widget views).

With the environment variable ROBODYN_STATIC_EXPLORERS=1 (the grader sets it) an
explorer makes no ipywidgets at all: its sliders are plain settings that still
re-simulate when set, and its display is the PNG. Widgets talk to the notebook
over comm messages, and a notebook run by nbclient can hang on them
(jupyter/nbclient#312), which a batch run must not.

Example:
    >>> import robodyn as rd
    >>> ex = rd.widgets.explore(rd.models.pendulum(), {'m': 1.0, 'l': 1.0, 'g': 9.81},
    ...                         q0=[1.0], t_end=5.0)
    >>> sorted(ex.sliders)
    ['g', 'l', 'm', 'q0[0]']
"""

from __future__ import annotations

import base64
import io
import os
import zlib
from functools import lru_cache

import ipywidgets as W
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from . import plotting
from ._validate import check_real, check_state
from .lagrange import LagrangianSystem
from .numeric import bind_parameters
from .simulate import simulate

__all__ = ["Explorer", "explore"]

_DPI = 80  # the explorer's pictures: 336 x 240 pixels per plot


def _new_figure(k):
    """A figure of k plots side by side, outside pyplot, with a canvas of its own."""
    fig = Figure(figsize=(4.2 * k, 3.0), dpi=_DPI)
    # a canvas that stays: savefig on a figure without one makes a new renderer each
    # time, which measures every text (and parses every $...$ label) anew
    FigureCanvasAgg(fig)
    axes = list(fig.subplots(1, k, squeeze=False)[0])
    # a fixed layout: re-running a layout engine on every slider move is slow
    fig.subplots_adjust(left=0.6 / (4.2 * k) * 1.6, right=0.98, bottom=0.17, top=0.95,
                        wspace=0.3)
    for ax in axes:
        ax.locator_params(nbins=4)  # tick labels are much of the cost of a picture
    return fig, axes


# Each plot is drawn once by its rd.plotting function; after that a slider move only
# gives the same lines new data and the Axes new limits. Making the lines, legends and
# ticks again (ax.clear() and replot) was most of the cost of an update. Each update
# below knows the lines its plotting function makes, in order.

def _autoscale(ax):
    ax.relim()
    ax.autoscale_view()


def _update_series(which):
    def update(traj, ax, lines):  # plot_time_series: one line per coordinate
        values = getattr(traj, which)
        for k, line in enumerate(lines):
            line.set_data(traj.t, values[:, k])
        _autoscale(ax)
    return update


def _update_energy(traj, ax, lines):  # plot_energy: one line
    lines[0].set_data(traj.t, traj.energy)
    ax.set_autoscale_on(True)  # a constant energy fixed the limits last time
    _autoscale(ax)
    limits = plotting._flat_energy_limits(traj.energy)
    if limits is not None:
        ax.set_ylim(*limits)


def _update_phase(traj, ax, lines):  # plot_phase: the curve, then its start
    curve, start = lines
    curve.set_data(traj.q[:, 0], traj.qd[:, 0])
    start.set_data(traj.q[:1, 0], traj.qd[:1, 0])
    _autoscale(ax)


def _update_arm(traj, ax, lines):  # plot_arm: the tip's path, the snapshots, the base
    points = plotting.arm_points(traj)
    path, *snapshots, _ = lines
    path.set_data(points[:, -1, 0], points[:, -1, 1])
    for line, i in zip(snapshots, plotting._snapshot_samples(len(points), len(snapshots)),
                       strict=True):
        line.set_data(points[i, :, 0], points[i, :, 1])
    reach = plotting._reach(points)
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)


_PLOTS = {"q": (lambda tr, ax: plotting.plot_time_series(tr, "q", ax), _update_series("q")),
          "qd": (lambda tr, ax: plotting.plot_time_series(tr, "qd", ax), _update_series("qd")),
          "energy": (lambda tr, ax: plotting.plot_energy(tr, ax), _update_energy),
          "phase": (lambda tr, ax: plotting.plot_phase(tr, 0, ax), _update_phase),
          "arm": (lambda tr, ax: plotting.plot_arm(tr, ax=ax), _update_arm)}


def _static():
    """Whether explorers are to make no widgets (see the module docstring)."""
    return os.environ.get("ROBODYN_STATIC_EXPLORERS", "") not in ("", "0")


class _Setting:
    """A slider's stand-in in the static mode: a value in [min, max] that calls its
    observers when it is set, as an ipywidgets FloatSlider does."""

    def __init__(self, value, min, max, step, description, **_):
        self.min, self.max, self.step, self.description = min, max, step, description
        self._value, self._observers = value, []

    @property
    def value(self):
        return self._value

    @value.setter
    def value(self, value):
        old, self._value = self._value, min(max(float(value), self.min), self.max)
        if self._value != old:
            for observer in self._observers:
                observer({"name": "value", "old": old, "new": self._value})

    def observe(self, handler, names="value"):
        self._observers.append(handler)


class Explorer:
    """Sliders for parameters and initial state, and the plots they drive.

    Attributes: `sliders` (name -> slider), `widget` (the ipywidgets box; None in the
    static mode), `trajectory` (the latest simulation), `png` (its picture), `update()`
    (re-simulate and redraw).
    """

    def __init__(self, system, params, q0, qd0, t_end, vary, plots, tau):
        if not isinstance(system, LagrangianSystem):
            raise TypeError(f"system must be a LagrangianSystem, got {type(system).__name__}")
        self.system = system
        self.params = bind_parameters(system, params)
        n = system.n
        self.q0 = check_state(q0 if q0 is not None else np.zeros(n), "q0", n, system.name)
        self.qd0 = check_state(qd0 if qd0 is not None else np.zeros(n), "qd0", n, system.name)
        self.t_end = check_real(t_end, "t_end")
        if self.t_end <= 0:
            raise ValueError(f"t_end must be positive, got {self.t_end}")
        if isinstance(plots, str):
            plots = (plots,)
        for p in plots:
            if p not in _PLOTS:
                raise ValueError(f"plots has {p!r}; the plots are {sorted(_PLOTS)}")
        self.plots, self.tau = tuple(plots), tau
        static = _static()  # one decision for the sliders and the box around them
        self._slider = _Setting if static else W.FloatSlider
        self.sliders = self._make_sliders(vary)
        self._model = lru_cache(maxsize=32)(
            lambda values: system.numeric(dict(zip(self.params, values, strict=True))))
        for s in self.sliders.values():
            s.observe(lambda change: self.update(), names="value")
        self.output = self.widget = None
        if not static:
            self.output = W.Output()
            self.widget = W.VBox([W.HBox(list(self.sliders.values()),
                                         layout=W.Layout(flex_flow="row wrap")), self.output])
        self.trajectory = None
        self._figure = None  # made on the first update, then redrawn in place
        self.update()

    def _make_sliders(self, vary):
        sliders = {}
        names = list(self.params) if vary is None else list(vary)
        for name in names:
            if name not in self.params:
                raise ValueError(f"vary names {name!r}, which is not a parameter of "
                                 f"{self.system.name} ({', '.join(self.params)})")
            value = self.params[name]
            low, high = (0.0, 3.0 * value) if value > 0 else (-3.0, 3.0)
            if vary is not None and vary[name] is not None:
                try:
                    low, high = (check_real(v, f"vary[{name!r}]") for v in vary[name])
                except (TypeError, ValueError):
                    raise ValueError(f"vary[{name!r}] must be a pair (min, max) of numbers, "
                                     f"got {vary[name]!r}") from None
                if not low < high:
                    raise ValueError(f"vary[{name!r}] must be (min, max) with min < max, "
                                     f"got {vary[name]!r}")
                if not low <= value <= high:  # the slider would silently clip it
                    raise ValueError(f"params[{name!r}] = {value:g} lies outside "
                                     f"vary[{name!r}] = {vary[name]!r}")
            sliders[name] = self._slider(value=value, min=low, max=high,
                                          step=(high - low) / 100, description=name,
                                          continuous_update=False)
        for k, c in enumerate(self.system.coordinates):
            label = plotting.coordinate_label(str(c.func))
            reach = max(np.pi, 2 * abs(float(self.q0[k])))  # the slider must hold q0
            sliders[f"q0[{k}]"] = self._slider(
                value=float(self.q0[k]), min=-reach, max=reach, step=0.01,
                description=f"{label}(0)", continuous_update=False)
        return sliders

    def _current(self):
        values = []
        for name, default in self.params.items():
            value = self.sliders[name].value if name in self.sliders else default
            if self.system.parameters[name].is_positive:  # a slider at 0 would be refused
                value = max(value, 1e-3 * abs(default) or 1e-6)
            values.append(value)
        q0 = np.array([self.sliders[f"q0[{k}]"].value for k in range(self.system.n)])
        return tuple(values), q0

    def simulate(self):
        """Simulate with the slider values; returns the Trajectory."""
        values, q0 = self._current()
        # LSODA at 1e-10 is more accurate than DOP853 at 1e-8 (q and energy) on the
        # lecture systems; odeint's LSODA steps in Fortran, not in solve_ivp's Python
        return simulate(self._model(values), q0, self.qd0, (0.0, self.t_end), tau=self.tau,
                        method="odeint", rtol=1e-10, atol=1e-12)

    def figure(self):
        """The figure of the current simulation, redrawn in place (never shown by pyplot)."""
        self.trajectory = self.simulate()
        if self._figure is None:
            self._figure, self._axes = _new_figure(len(self.plots))
            self._lines = []
            for ax, p in zip(self._axes, self.plots, strict=True):
                _PLOTS[p][0](self.trajectory, ax)
                self._lines.append(list(ax.get_lines()))
        else:
            for ax, p, lines in zip(self._axes, self.plots, self._lines, strict=True):
                _PLOTS[p][1](self.trajectory, ax, lines)
        return self._figure

    def update(self):
        """Re-simulate, redraw and show the new picture in the widget's output area."""
        fig = self.figure()
        # one PNG at a fixed size, rendered here: displaying the figure itself would let
        # the inline backend draw it twice (once to find a tight bounding box). The
        # figure's own canvas at its own dpi keeps its renderer, and with it the cached
        # size of every text. zlib's run-length strategy encodes these flat-coloured
        # plots in two thirds of the default's time, to files of about the same size
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=_DPI,
                    pil_kwargs={"compress_level": 1, "compress_type": zlib.Z_RLE})
        self.png = buffer.getvalue()
        from IPython import get_ipython
        if get_ipython() is None or self.output is None:  # no notebook, or no widget
            return
        from IPython.display import Image, display
        with self.output:
            self.output.clear_output(wait=True)
            display(Image(data=self.png, format="png"))

    def _repr_mimebundle_(self, include=None, exclude=None):
        bundle = {} if self.widget is None else dict(
            self.widget._repr_mimebundle_(include=include, exclude=exclude) or {})
        # the picture of the latest update: the sliders' state, not simulated again
        bundle["image/png"] = base64.b64encode(self.png).decode("ascii")
        bundle["text/plain"] = f"<Explorer of {self.system.name}: sliders " \
                               f"{', '.join(self.sliders)}>"
        return bundle


def explore(system, params, q0=None, qd0=None, t_end=10.0, vary=None,
            plots=("q", "energy"), tau=None):
    """An interactive explorer of `system`: sliders for parameters and q(0), live plots.

    Args:
        system: a LagrangianSystem.
        params: the starting value of every parameter, by name.
        q0, qd0: starting state (zeros by default); the sliders set q(0).
        t_end: simulated time span [s].
        vary: which parameters get sliders, as a list of names or a dict
            name -> (min, max); default: all, from 0 to three times the value.
        plots: any of 'q', 'qd', 'energy', 'phase', and 'arm' (snapshots of a pendulum
            or planar arm).
        tau: actuator forces, as for `rd.simulate`.

    Example:
        >>> import robodyn as rd
        >>> ex = rd.widgets.explore(rd.models.spring_mass(), {'m': 1.0, 'k': 4.0}, q0=[1.0])
        >>> ex.sliders['k'].value = 9.0   # the plot follows
    """
    if isinstance(vary, str):
        vary = [vary]
    if isinstance(vary, (list, tuple)):
        vary = {name: None for name in vary}
    elif vary is not None and not isinstance(vary, dict):
        raise TypeError(f"vary must be a list of parameter names or a dict name -> (min, max), "
                        f"got {type(vary).__name__}")
    return Explorer(system, params, q0, qd0, t_end, vary, plots, tau)
