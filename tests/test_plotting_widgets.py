"""Figures and explorers (headless: conftest sets MPLBACKEND=Agg)."""

import base64
import io

import ipywidgets
import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.axes import Axes
from numpy.testing import assert_allclose
from PIL import Image

import robodyn as rd
from robodyn.plotting import (
    coordinate_label,
    coordinate_unit,
    plot_energy,
    plot_phase,
    plot_time_series,
)

PEND = {"m": 1.0, "l": 1.0, "g": 9.81}


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def pend_traj():
    return rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 3), params=PEND)


@pytest.fixture(scope="module")
def arm_traj(arm, arm_params):
    return rd.simulate(arm.system, [0.2, 0.5], [0.0, 1.0], (0, 1), params=arm_params)


def data_lines(ax):
    return [line for line in ax.get_lines() if len(line.get_xdata()) > 1]


def period(traj):
    """Time between the first and third zero crossings of the first coordinate."""
    y, tt = traj.q[:, 0], traj.t
    k = np.nonzero(np.sign(y[:-1]) != np.sign(y[1:]))[0]
    crossings = tt[k] - y[k] * (tt[k + 1] - tt[k]) / (y[k + 1] - y[k])
    return crossings[2] - crossings[0]


def test_backend_is_headless():
    assert matplotlib.get_backend().lower() == "agg"


# -- plotting -------------------------------------------------------------------------
@pytest.mark.parametrize("which, order", [("q", 0), ("qd", 1), ("qdd", 2)])
def test_time_series_lines_are_the_trajectory(arm_traj, which, order):
    ax = plot_time_series(arm_traj, which=which)
    assert isinstance(ax, Axes)
    lines = data_lines(ax)
    assert len(lines) == 2
    values = getattr(arm_traj, which)
    for k, line in enumerate(lines):
        assert_allclose(line.get_xdata(), arm_traj.t)
        assert_allclose(line.get_ydata(), values[:, k])
        assert line.get_label() == coordinate_label(arm_traj.coordinates[k], order)
    assert ax.get_xlabel() == "time t [s]"
    assert ax.get_legend() is not None


def test_plots_draw_on_the_given_axes(pend_traj):
    fig, axes = plt.subplots(1, 3)
    assert plot_time_series(pend_traj, ax=axes[0]) is axes[0]
    assert plot_energy(pend_traj, ax=axes[1]) is axes[1]
    assert plot_phase(pend_traj, ax=axes[2]) is axes[2]
    assert len(fig.axes) == 3 and all(data_lines(a) for a in axes)


def test_energy_plot(pend_traj):
    ax = plot_energy(pend_traj)
    (line,) = data_lines(ax)
    assert_allclose(line.get_xdata(), pend_traj.t)
    assert_allclose(line.get_ydata(), pend_traj.energy)
    # a conserved energy is not magnified into round-off noise
    low, high = ax.get_ylim()
    E0 = pend_traj.energy[0]
    assert low < E0 < high and high - low > 0.5 * E0


def test_relative_energy_plot(pend_traj):
    ax = plot_energy(pend_traj, relative=True)
    (line,) = data_lines(ax)
    E = pend_traj.energy
    assert_allclose(line.get_ydata(), (E - E[0]) / abs(E[0]))
    assert np.max(np.abs(line.get_ydata())) < 1e-8


def test_energy_plot_of_a_system_at_rest():
    tr = rd.simulate(rd.models.pendulum(), [0.0], [0.0], (0, 1), params=PEND)
    ax = plot_energy(tr)
    assert np.all(data_lines(ax)[0].get_ydata() == 0)
    plot_energy(tr, relative=True)  # E0 = 0 does not divide by zero


@pytest.mark.parametrize("coordinate, k", [(0, 0), (1, 1), ("q2", 1), (np.int64(0), 0)])
def test_phase_portrait(arm_traj, coordinate, k):
    ax = plot_phase(arm_traj, coordinate)
    curve = max(ax.get_lines(), key=lambda line: len(line.get_xdata()))
    assert_allclose(curve.get_xdata(), arm_traj.q[:, k])
    assert_allclose(curve.get_ydata(), arm_traj.qd[:, k])
    start = [line for line in ax.get_lines() if line.get_label() == "start"]
    assert len(start) == 1
    assert_allclose(np.ravel(start[0].get_xdata()), [arm_traj.q[0, k]])
    assert ax.get_xlabel() == coordinate_label(arm_traj.coordinates[k])
    assert ax.get_ylabel() == coordinate_label(arm_traj.coordinates[k], 1)


def test_coordinate_label():
    assert coordinate_label("theta") == r"$\theta$"
    assert coordinate_label("theta", 1) == r"$\dot{\theta}$"
    assert coordinate_label("q1", 2) == r"$\ddot{q_{1}}$"


@pytest.mark.parametrize("name, order, unit", [
    ("theta", 0, "rad"), ("theta2", 1, "rad/s"), ("phi", 2, "rad/s²"), ("x", 0, "m"),
    ("y", 1, "m/s"), ("s", 2, "m/s²"), ("q1", 0, ""), ("u", 1, ""), ("xi", 0, ""),
])
def test_coordinate_unit_from_the_name(name, order, unit):
    assert coordinate_unit(name, order) == unit


def test_axes_carry_the_units_the_coordinates_share(pend_traj):
    ax = plot_phase(pend_traj)
    assert (ax.get_xlabel(), ax.get_ylabel()) == (r"$\theta$ [rad]", r"$\dot{\theta}$ [rad/s]")
    assert plot_time_series(pend_traj, "qd").get_ylabel() == "velocities [rad/s]"
    assert plot_energy(pend_traj).get_ylabel() == "energy $E = T + V$ [J]"
    cartesian = rd.simulate(rd.models.cartesian_pendulum(), [0.6, -0.8], [0.0, 0.0], (0, 0.2),
                            params={"m": 1.0, "l": 1.0, "g": 9.81})
    assert plot_time_series(cartesian, "qdd").get_ylabel() == "accelerations [m/s²]"
    # a cart (x, in m) with a pendulum (theta, in rad) has no one unit: none is claimed
    x, theta = rd.dynamicsymbols("x theta")
    cart = rd.LagrangianSystem([x, theta], (x.diff(rd.t) ** 2 + theta.diff(rd.t) ** 2) / 2, 0)
    tr = rd.simulate(cart, [0.0, 0.0], [1.0, 1.0], (0, 0.1))
    assert plot_time_series(tr).get_ylabel() == "coordinates"


def test_plotting_rejects_bad_arguments(pend_traj, arm_traj):
    with pytest.raises(ValueError, match=r"^which must be one of 'q', 'qd', 'qdd', got 'x'"):
        plot_time_series(pend_traj, which="x")
    for plot in (plot_time_series, plot_energy, plot_phase):
        with pytest.raises(TypeError, match=r"^traj must be a Trajectory from rd.simulate, "
                                            r"got ndarray"):
            plot(np.zeros((3, 2)))
        with pytest.raises(TypeError, match=r"^ax must be a matplotlib Axes or None, got str"):
            plot(pend_traj, ax="left")
    with pytest.raises(ValueError, match=r"^coordinate 'phi' is not one of \['theta'\]"):
        plot_phase(pend_traj, "phi")
    for bad in (2, -1, 0.5, True, None):
        with pytest.raises(ValueError, match=r"^coordinate must be a name in \['q1', 'q2'\] "
                                             r"or an index below 2"):
            plot_phase(arm_traj, bad)


# -- widgets --------------------------------------------------------------------------
# every explorer test runs live (ipywidgets) and in the static mode the grader uses
@pytest.fixture(params=["live", "static"])
def explorer(request, capsys, monkeypatch):
    if request.param == "static":
        monkeypatch.setenv("ROBODYN_STATIC_EXPLORERS", "1")
    ex = rd.widgets.explore(rd.models.pendulum(), PEND, q0=[0.3], t_end=6.0)
    capsys.readouterr()  # outside a kernel the figure's repr goes to stdout
    return ex


def test_explorer_sliders_and_first_trajectory(explorer):
    assert list(explorer.sliders) == ["m", "l", "g", "q0[0]"]
    assert explorer.sliders["l"].value == 1.0 and explorer.sliders["l"].max == 3.0
    tr = explorer.trajectory
    assert isinstance(tr, rd.Trajectory)
    assert tr.t[-1] == pytest.approx(6.0) and tr.q[0, 0] == pytest.approx(0.3)
    assert period(tr) == pytest.approx(period(rd.simulate(
        rd.models.pendulum(), [0.3], [0.0], (0, 6), params=PEND)), rel=1e-6)


def test_explorer_follows_the_length_slider(explorer):
    before = explorer.trajectory
    explorer.sliders["l"].value = 2.0
    after = explorer.trajectory
    assert after is not before
    # same amplitude, T = 4 sqrt(l/g) K(sin^2(theta0/2)): twice the length, sqrt(2) the period
    assert period(after) / period(before) == pytest.approx(np.sqrt(2), rel=1e-5)
    assert after.model.params["l"] == 2.0


def test_explorer_follows_the_initial_angle_slider(explorer):
    explorer.sliders["q0[0]"].value = -1.0
    assert explorer.trajectory.q[0, 0] == pytest.approx(-1.0)
    assert explorer.trajectory.q[:, 0].max() == pytest.approx(1.0, abs=1e-3)


def test_static_sliders_hold_their_range_and_tell_only_of_changes(monkeypatch, capsys):
    monkeypatch.setenv("ROBODYN_STATIC_EXPLORERS", "1")
    ex = rd.widgets.explore(rd.models.pendulum(), PEND, q0=[0.3], t_end=2.0)
    first = ex.trajectory
    ex.sliders["l"].value = 1.0  # unchanged: no new simulation, as a FloatSlider
    assert ex.trajectory is first
    ex.sliders["l"].value = 10.0  # beyond max = 3: clipped, as a FloatSlider
    assert ex.sliders["l"].value == 3.0 and ex.trajectory.model.params["l"] == 3.0
    monkeypatch.setenv("ROBODYN_STATIC_EXPLORERS", "0")  # "0" is off
    assert isinstance(rd.widgets.explore(rd.models.pendulum(), PEND).widget, ipywidgets.Widget)


def test_explorer_survives_a_positive_parameter_at_zero(explorer):
    explorer.sliders["m"].value = 0.0  # the slider's minimum: refused by simulate as is
    assert explorer.trajectory.model.params["m"] > 0


def test_explorer_mimebundle(explorer):
    bundle = explorer._repr_mimebundle_()
    assert {"image/png", "text/plain"} <= set(bundle)
    assert base64.b64decode(bundle["image/png"]).startswith(b"\x89PNG\r\n\x1a\n")
    if explorer.widget is None:  # the static mode: no widget view, no widget at all
        assert set(bundle) == {"image/png", "text/plain"}
        assert not any(isinstance(s, ipywidgets.Widget) for s in explorer.sliders.values())
    else:
        assert bundle["application/vnd.jupyter.widget-view+json"]["model_id"] == \
            explorer.widget.model_id
    assert bundle["text/plain"].startswith("<Explorer of the pendulum")
    assert plt.get_fignums() == []  # the figures do not pile up in pyplot


def test_explorer_figure_has_one_axes_per_plot(capsys):
    ex = rd.widgets.explore(rd.models.spring_mass(damping=True),
                            {"m": 1.0, "k": 4.0, "c": 0.2}, q0=[1.0], t_end=5.0,
                            vary={"k": (1.0, 10.0)}, plots=("q", "qd", "energy", "phase"))
    capsys.readouterr()
    assert list(ex.sliders) == ["k", "q0[0]"]
    assert (ex.sliders["k"].min, ex.sliders["k"].max) == (1.0, 10.0)
    fig = ex.figure()
    assert len(fig.axes) == 4
    for k in (4.0, 9.0):
        ex.sliders["k"].value = k
        # zero crossings of a damped oscillator are pi / omega_d apart
        omega_d = np.sqrt(k / 1.0 - (0.2 / 2.0) ** 2)
        assert period(ex.trajectory) == pytest.approx(2 * np.pi / omega_d, rel=1e-3)


def test_explorer_options(capsys):
    sm = rd.models.spring_mass()
    ex = rd.widgets.explore(sm, {"m": 1.0, "k": 4.0}, q0=[5.0], vary="k", plots="phase")
    assert list(ex.sliders) == ["k", "q0[0]"] and ex.plots == ("phase",)
    assert ex.trajectory.q[0, 0] == 5.0  # outside +-pi, and not clipped by its slider
    ex2 = rd.widgets.explore(sm, {"m": 1.0, "k": 4.0}, q0=[1.0], vary=["m"],
                             tau=lambda time, q, qd: [4.0])
    # x'' + 4 x = 4 from x = 1 at rest: the mass stays at the new equilibrium
    assert_allclose(ex2.trajectory.q[:, 0], 1.0, atol=1e-6)
    capsys.readouterr()


@pytest.mark.parametrize("kwargs, error, text", [
    ({"vary": ["k"]}, ValueError, r"^vary names 'k', which is not a parameter of the pendulum"),
    ({"vary": {"l": (2.0, 0.5)}}, ValueError, r"^vary\['l'\] must be \(min, max\) with min < max"),
    ({"vary": {"l": 5}}, ValueError, r"^vary\['l'\] must be a pair \(min, max\)"),
    ({"vary": {"l": ("a", "b")}}, ValueError, r"^vary\['l'\] must be a pair"),
    ({"vary": {"l": (2.0, 3.0)}}, ValueError, r"^params\['l'\] = 1 lies outside vary\['l'\]"),
    ({"vary": 3}, TypeError, r"^vary must be a list of parameter names"),
    ({"plots": ("q", "torque")}, ValueError, r"^plots has 'torque'; the plots are"),
    ({"t_end": 0}, ValueError, r"^t_end must be positive"),
    ({"t_end": "long"}, TypeError, r"^t_end must be a real number"),
    ({"q0": [1.0, 2.0]}, ValueError, r"^q0 has 2 entries but the pendulum has 1 coordinate$"),
    ({"qd0": [np.nan]}, ValueError, r"^qd0 contains a NaN"),
])
def test_explorer_rejects_bad_arguments(kwargs, error, text):
    with pytest.raises(error, match=text):
        rd.widgets.explore(rd.models.pendulum(), PEND, **kwargs)


def test_explorer_rejects_a_wrong_system_or_params():
    with pytest.raises(TypeError, match=r"^system must be a LagrangianSystem, got str"):
        rd.widgets.explore("pendulum", PEND)
    with pytest.raises(ValueError, match=r"^params is missing 'g'"):
        rd.widgets.explore(rd.models.pendulum(), {"m": 1.0, "l": 1.0})


# -- the explorer redraws in place: what it shows must be what a fresh draw shows -------
def pixels(png):
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


ARM2 = {"m1": 1.0, "m2": 1.0, "l1": 1.0, "l2": 0.8, "r1": 0.5, "r2": 0.4, "I1": 0.1,
        "I2": 0.05, "g": 9.81}
SETUPS = {  # system, params, q0, t_end, plots, slider moves
    "pendulum": (rd.models.pendulum, PEND, [0.3], 6.0, ("q", "qd", "energy", "phase", "arm"),
                 [("q0[0]", 2.0), ("l", 0.4)]),
    "damped spring": (lambda: rd.models.spring_mass(damping=True),
                      {"m": 0.5, "k": 8.0, "c": 0.0}, [0.1], 8.0, ("q", "energy"),
                      [("c", 0.8), ("k", 20.0), ("q0[0]", -0.02)]),
    "2R arm": (lambda: rd.models.planar_arm(2), ARM2, [0.2, 0.5], 2.0, ("arm", "q"),
               [("m2", 2.5), ("q0[1]", -1.0), ("l2", 0.3)]),
}


@pytest.mark.parametrize("name", SETUPS)
def test_explorer_picture_after_moves_is_a_fresh_explorers(name, capsys):
    make, params, q0, t_end, plots, moves = SETUPS[name]
    ex = rd.widgets.explore(make(), params, q0=q0, t_end=t_end, plots=plots)
    first = ex.png
    state, q0 = dict(params), list(q0)
    for slider, value in moves:
        ex.sliders[slider].value = value
        if slider.startswith("q0["):
            q0[int(slider[3])] = value
        else:
            state[slider] = value
        fresh = rd.widgets.explore(make(), state, q0=q0, t_end=t_end, plots=plots)
        # limits, ticks, colours, legends: all as if drawn from scratch
        assert_allclose(pixels(ex.png), pixels(fresh.png), atol=0)
        assert ex.png != first
    capsys.readouterr()


def test_explorer_motion_is_accurate(capsys):
    # the conservative 2R arm: q as from a much tighter integration, and its energy kept
    # well inside what plot_energy draws as constant (1e-6)
    ex = rd.widgets.explore(rd.models.planar_arm(2), ARM2, q0=[0.2, 0.5], t_end=4.0)
    tr = ex.trajectory
    ref = rd.simulate(tr.model, [0.2, 0.5], [0.0, 0.0], (0, 4.0), t_eval=tr.t,
                      rtol=1e-13, atol=1e-14)
    assert np.max(np.abs(tr.q - ref.q)) < 1e-7 * np.ptp(ref.q)
    assert np.ptp(tr.energy) < 1e-7 * np.max(np.abs(tr.energy))
    capsys.readouterr()


def test_explorer_lines_are_the_new_trajectory(capsys):
    ex = rd.widgets.explore(rd.models.planar_arm(2), ARM2, q0=[0.2, 0.5], t_end=2.0,
                            plots=("arm", "q", "phase"))
    arm_ax, q_ax, phase_ax = ex._figure.axes
    counts = [len(ax.get_lines()) for ax in ex._figure.axes]
    colours = [line.get_color() for line in q_ax.get_lines()]
    old = ex.trajectory
    ex.sliders["m2"].value = 2.5
    tr = ex.trajectory
    assert tr is not old and not np.allclose(tr.q[-1], old.q[-1])
    for k, line in enumerate(data_lines(q_ax)):
        assert_allclose(line.get_xdata(), tr.t)
        assert_allclose(line.get_ydata(), tr.q[:, k])
    assert [line.get_color() for line in q_ax.get_lines()] == colours
    tip = rd.plotting.arm_points(tr)[:, -1]
    assert_allclose(data_lines(arm_ax)[0].get_xydata(), tip)
    curve = max(phase_ax.get_lines(), key=lambda line: len(line.get_xdata()))
    assert_allclose(curve.get_xdata(), tr.q[:, 0])
    # nothing piles up: as many lines and one legend per plot, as after the first draw
    assert [len(ax.get_lines()) for ax in ex._figure.axes] == counts
    assert all(len([c for c in ax.get_children() if isinstance(c, matplotlib.legend.Legend)])
               == 1 for ax in ex._figure.axes)
    capsys.readouterr()


def test_explorer_limits_follow_the_data_both_ways(explorer):
    ax = explorer._figure.axes[0]  # q against time
    explorer.sliders["q0[0]"].value = 2.5
    explorer._figure.canvas.draw()
    low, high = ax.get_ylim()
    assert low < -2.4 and high > 2.4
    explorer.sliders["q0[0]"].value = 0.1  # smaller again: the limits shrink with it
    low, high = ax.get_ylim()
    assert -0.2 < low < -0.09 and 0.09 < high < 0.2
    energy = explorer._figure.axes[1]
    E = explorer.trajectory.energy
    low, high = energy.get_ylim()
    assert low < E.min() and E.max() < high and high - low < 2 * E[0]


def test_explorer_picture_changes_with_a_slider_and_comes_back(explorer):
    first = explorer.png
    explorer.sliders["g"].value = 3.0
    assert pixels(explorer.png).shape == pixels(first).shape
    assert np.any(pixels(explorer.png) != pixels(first))
    explorer.sliders["g"].value = PEND["g"]
    assert explorer.png == first
