"""Labelled diagrams of the course's systems, and the one figure style (headless: Agg).

A diagram must show every symbol its system's equations use: the labels are read back
from the figure's Text objects, split into mathtext symbols, and compared with the
model's own parameters and coordinates, each written in the course's notation by the
table below (not by the library's own mapping). The labels must not overlap each other
or any drawn line, and must lie inside the figure.
"""

import io
import itertools
import re

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
import sympy as sp
from matplotlib.font_manager import FontProperties
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text
from PIL import Image

import robodyn as rd
from robodyn import plotting
from robodyn.plotting import diagram

# -- the course's notation, written out independently of the library ----------------------
GREEK = {"theta": r"\theta", "phi": r"\varphi", "ell": r"\ell", "lambda": r"\lambda",
         "tau": r"\tau", "Psi": r"\Psi", "eta": r"\eta", "omega": r"\omega"}


def course_symbol(name):
    """The mathtext symbol a sympy name is written as on the course pages (book/notation)."""
    if name.startswith("tau_C"):          # Coulomb friction of joint i: \tau_{C,i}
        return rf"\tau_C,{name[5:]}"
    if name in ("Fx", "Fy"):              # the components of the tip force
        return f"F_{name[1]}"
    if "_" in name:                       # m_p
        return name
    base, digits = re.fullmatch(r"([A-Za-z]+?)(\d*)", name).groups()
    return GREEK.get(base, base) + (f"_{digits}" if digits else "")


def math_symbols(text):
    """The symbols of the mathtext parts of a label: '$m_1,\\ I_1$' -> {'m_1', 'I_1'}."""
    found = set()
    for part in re.findall(r"\$(.+?)\$", text):
        part = re.sub(r"\\(mathrm|mathsf|text)\{[^{}]*\}", " ", part)
        for base, sub in re.findall(r"(\\[A-Za-z]+|[A-Za-z])(?:_(\{[^{}]*\}|[A-Za-z0-9]))?",
                                    part):
            found.add(base + ("_" + sub.strip("{}") if sub else ""))
    return found


def test_math_symbols_reads_subscripts_and_commands():
    assert math_symbols(r"$m_1,\ I_1$ and $\theta_{2}$") == {"m_1", "I_1", r"\theta_2"}
    assert math_symbols(r"Coulomb $\tau_{C,1}$") == {r"\tau_C,1"}
    assert math_symbols(r"$\Psi^{\mathsf{T}}\lambda = 2\lambda\,(x,\ y)$") == \
        {r"\Psi", r"\lambda", "x", "y"}
    assert math_symbols("no math here") == set()
    assert course_symbol("phi1") == r"\varphi_1" and course_symbol("tau_C2") == r"\tau_C,2"
    assert course_symbol("theta") == r"\theta" and course_symbol("l0") == "l_0"


# -- the systems of the course ------------------------------------------------------------
def _models():
    m = rd.models
    return {
        "spring_mass": m.spring_mass(),
        "spring_mass_damped": m.spring_mass(damping=True),
        "spring_mass_damped_forced": m.spring_mass(damping=True, forcing=True),
        "pendulum": m.pendulum(),
        "pendulum_damped": m.pendulum(damping=True),
        "pendulum_rigid": m.pendulum(rigid_body=True),
        "pendulum_rigid_damped": m.pendulum(rigid_body=True, damping=True),
        "planar_arm_1": m.planar_arm(1),
        "planar_arm_2": m.planar_arm(2),
        "planar_arm_3": m.planar_arm(3),
        "planar_arm_2_friction_tip": m.planar_arm(2, friction="both", tip_force=True),
        "planar_arm_2_viscous": m.planar_arm(2, friction="viscous"),
        "cartesian_pendulum": m.cartesian_pendulum(),
        "four_bar_linkage": m.four_bar_linkage(),
        "knife_edge": m.knife_edge(),
    }


MODELS = _models()

# symbols a diagram must show beyond the model's parameters and coordinates: the inputs
# (torques) and the multipliers, which the equations carry but the model's parameters do not
EXTRA = {
    "planar_arm_1": {r"\tau_1"},
    "planar_arm_2": {r"\tau_1", r"\tau_2"},
    "planar_arm_3": {r"\tau_1", r"\tau_2", r"\tau_3"},
    "planar_arm_2_friction_tip": {r"\tau_1", r"\tau_2"},
    "planar_arm_2_viscous": {r"\tau_1", r"\tau_2"},
    "cartesian_pendulum": {r"\lambda", r"\Psi", r"\eta"},
    "four_bar_linkage": {r"\lambda_1", r"\lambda_2", r"\eta"},
    "knife_edge": {r"\lambda", r"\Psi"},
}

# the two one-link arms of lectures 1 and 3, which are drawn by name, and a driven pendulum
# with friction: (system, options, the symbols to show)
ONE_LINK = {
    "one_link_arm": ("one_link_arm", {}, {r"\theta", "m", "r", "I", "g", r"\tau"}),
    "one_link_arm_payload": ("one_link_arm", {"payload": True},
                             {r"\theta", "m", r"\ell", "m_p", "g", r"\tau"}),
    "pendulum_rigid_damped_torque": (rd.models.pendulum(rigid_body=True, damping=True),
                                     {"torque": True},
                                     {r"\theta", "m", "r", "I", "g", "c", r"\tau"}),
}


def model_symbols(system):
    names = [s.name for s in system.parameters.values()]
    names += [q.func.__name__ for q in system.coordinates]
    return {course_symbol(n) for n in names}


def texts(fig):
    return [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


def labels_of(fig):
    return set().union(*(math_symbols(t.get_text()) for t in texts(fig)))


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def figures():
    figs = {name: diagram(system) for name, system in MODELS.items()}
    figs.update({name: diagram(system, **opts) for name, (system, opts, _) in ONE_LINK.items()})
    return figs


ALL = list(MODELS) + list(ONE_LINK)


def test_the_parameter_table_covers_every_model():
    # a new model option that adds symbols must come with a diagram that shows them
    for name, system in MODELS.items():
        assert model_symbols(system), name


@pytest.mark.parametrize("name", list(MODELS))
def test_every_symbol_of_the_model_is_labelled(figures, name):
    want = model_symbols(MODELS[name]) | EXTRA.get(name, set())
    missing = want - labels_of(figures[name])
    assert not missing, f"{name}: no label for {sorted(missing)}"


@pytest.mark.parametrize("name", list(ONE_LINK))
def test_one_link_arms_are_labelled(figures, name):
    missing = ONE_LINK[name][2] - labels_of(figures[name])
    assert not missing, f"{name}: no label for {sorted(missing)}"


def test_the_label_check_can_fail():
    # a diagram of the undamped spring lacks the damper's c: the check must see that
    assert "c" in model_symbols(MODELS["spring_mass_damped"])
    assert "c" not in labels_of(diagram(MODELS["spring_mass"]))
    assert r"\varphi_1" not in labels_of(diagram(MODELS["cartesian_pendulum"]))


def _boxes(fig):
    renderer = fig.canvas.get_renderer()
    return renderer, [(t.get_text(), t.get_window_extent(renderer)) for t in texts(fig)]


def _overlaps(boxes):
    """The pairs of labels whose boxes share more than half a pixel each way."""
    found = []
    for (ta, a), (tb, b) in itertools.combinations(boxes, 2):
        w = min(a.x1, b.x1) - max(a.x0, b.x0)
        h = min(a.y1, b.y1) - max(a.y0, b.y0)
        if w > 0.5 and h > 0.5:
            found.append((ta, tb))
    return found


@pytest.mark.parametrize("name", ALL)
def test_labels_do_not_overlap_each_other(figures, name):
    _, boxes = _boxes(figures[name])
    assert not _overlaps(boxes), name


def test_the_overlap_check_can_fail():
    fig = diagram(MODELS["pendulum"])
    fig.axes[0].annotate("$q$", (0, 0), xytext=(0.8, -1.1), textcoords="data")  # on theta's
    fig.axes[0].annotate("$p$", (0, 0), xytext=(0.8, -1.1), textcoords="data")
    _, boxes = _boxes(fig)
    assert ("$q$", "$p$") in _overlaps(boxes)


def _drawn_points(fig, renderer, step=1.0):
    """Points (display pixels) along every line and every patch outline of the diagram."""
    ax = fig.axes[0]
    paths = []
    for artist in ax.get_children():
        if not artist.get_visible():
            continue
        if isinstance(artist, Line2D):
            paths.append(artist.get_transform().transform(artist.get_xydata()))
        elif isinstance(artist, Patch) and artist is not ax.patch:
            path = artist.get_transform().transform_path(artist.get_path())
            paths.extend(path.to_polygons(closed_only=False))
    points = []
    for p in paths:
        for a, b in zip(p[:-1], p[1:]):
            n = max(2, int(np.hypot(*(b - a)) / step) + 1)
            points.append(a + np.linspace(0, 1, n)[:, None] * (b - a))
    return np.vstack(points)


@pytest.mark.parametrize("name", ALL)
def test_labels_sit_clear_of_the_drawing(figures, name):
    fig = figures[name]
    renderer, boxes = _boxes(fig)
    points = _drawn_points(fig, renderer)
    for text, box in boxes:
        inside = ((points[:, 0] > box.x0 + 1.5) & (points[:, 0] < box.x1 - 1.5)
                  & (points[:, 1] > box.y0 + 1.5) & (points[:, 1] < box.y1 - 1.5))
        assert not inside.any(), f"{name}: a line crosses the label {text!r}"


def test_the_clearance_check_can_fail():
    fig = diagram(MODELS["pendulum"])
    ax = fig.axes[0]
    ax.plot([-5, 5], [-1.2, -1.2], color="k")   # a line right through the gravity label
    ax.text(0.0, -1.2, "$q$")
    renderer, boxes = _boxes(fig)
    points = _drawn_points(fig, renderer)
    box = dict(boxes)["$q$"]
    assert ((points[:, 0] > box.x0) & (points[:, 0] < box.x1)
            & (points[:, 1] > box.y0) & (points[:, 1] < box.y1)).any()


@pytest.mark.parametrize("name", ALL)
def test_labels_lie_inside_a_page_sized_figure(figures, name):
    fig = figures[name]
    width, height = fig.get_size_inches()
    assert width <= 6.5 and height <= 4.7, f"{name}: {width:.1f} x {height:.1f} in"
    assert 0.5 <= width / height <= 3.0
    _, boxes = _boxes(fig)
    frame = fig.bbox
    for text, box in boxes:
        assert frame.x0 - 0.5 <= box.x0 and box.x1 <= frame.x1 + 0.5, text
        assert frame.y0 - 0.5 <= box.y0 and box.y1 <= frame.y1 + 0.5, text


@pytest.mark.parametrize("name", ALL)
def test_diagram_is_a_sharp_png_with_alt_text(figures, name):
    fig = figures[name]
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    image = Image.open(io.BytesIO(buffer.getvalue()))
    assert np.allclose(image.size, fig.get_size_inches() * 150, atol=1.01)
    assert fig.dpi >= 150
    assert buffer.tell() < 150_000  # a committed PNG of a few tens of kB
    alt = fig.robodyn_alt
    assert alt.startswith("Diagram of") and len(alt) > 80
    assert repr(fig).startswith("<Diagram of the ") and "0x" not in repr(fig)


@pytest.mark.parametrize("name", list(MODELS))
def test_alt_text_names_every_coordinate(figures, name):
    plain = {"theta": "θ", "phi": "φ"}
    alt = figures[name].robodyn_alt
    for q in MODELS[name].coordinates:
        base, digits = re.fullmatch(r"([a-z]+?)(\d*)", q.func.__name__).groups()
        assert plain.get(base, base) + digits in alt, (name, q)


# -- selecting a diagram ----------------------------------------------------------------------
def test_every_model_function_tags_what_it_returns():
    m = rd.models
    assert m.pendulum(rigid_body=True).model_kind == "pendulum"
    assert m.pendulum(rigid_body=True).model_options == {"rigid_body": True, "damping": False}
    assert m.planar_arm(3, friction="viscous").model_options == \
        {"n": 3, "friction": "viscous", "tip_force": False}
    assert m.spring_mass(forcing=True).model_options == {"damping": False, "forcing": True}
    for f in (m.cartesian_pendulum, m.four_bar_linkage, m.knife_edge):
        assert f().model_kind == f.__name__


def test_a_model_and_its_name_give_the_same_diagram():
    by_model = diagram(rd.models.planar_arm(2, friction="viscous"))
    by_name = diagram("planar_arm", n=2, friction="viscous")
    assert sorted(t.get_text() for t in texts(by_model)) == \
        sorted(t.get_text() for t in texts(by_name))
    assert by_model.robodyn_alt == by_name.robodyn_alt


def test_the_one_link_arm_is_the_rigid_pendulum_with_a_torque():
    arm = diagram("one_link_arm")
    driven = diagram(rd.models.pendulum(rigid_body=True), torque=True)
    assert sorted(t.get_text() for t in texts(arm)) == sorted(t.get_text() for t in texts(driven))
    assert r"\tau" not in labels_of(diagram(rd.models.pendulum(rigid_body=True)))


def test_without_torques_the_arm_shows_none():
    labels = labels_of(diagram(rd.models.planar_arm(2), torque=False))
    assert not {s for s in labels if s.startswith(r"\tau")}
    assert {r"\theta_1", r"\theta_2", "l_1", "r_2"} <= labels


def test_diagram_draws_on_a_given_axes():
    fig, axes = plt.subplots(1, 2)
    assert diagram("knife_edge", ax=axes[1]) is fig
    assert r"\varphi" in set().union(*(math_symbols(t.get_text()) for t in axes[1].texts))
    assert not axes[0].texts


def test_a_diagram_is_not_a_pyplot_figure():
    # returned from a notebook cell it shows once, as the cell's value, not twice
    before = plt.get_fignums()
    diagram("pendulum")
    assert plt.get_fignums() == before


@pytest.mark.parametrize("system, options, match", [
    ("bogus", {}, "one of 'spring_mass'"),
    ("serial_arm", {}, "got the name 'serial_arm'"),
    ("pendulum", {"n": 2}, "has no option 'n'"),
    ("planar_arm", {"n": 7}, "n must be 1, 2 or 3"),
    ("planar_arm", {"n": 0}, "n must be 1, 2 or 3"),
    ("planar_arm", {"friction": "sticky"}, "friction must be one of"),
])
def test_unknown_names_and_options_are_value_errors(system, options, match):
    with pytest.raises(ValueError, match=match):
        diagram(system, **options)


def test_a_system_without_a_diagram_is_a_value_error():
    x = rd.dynamicsymbols("x")
    m = sp.Symbol("m", positive=True)
    mine = rd.LagrangianSystem([x], m * x.diff(rd.t) ** 2 / 2, 0, name="my cart")
    with pytest.raises(ValueError, match="no diagram of my cart: it carries no rd.models tag"):
        diagram(mine)
    mine.model_kind, mine.model_options = "serial_arm", {}
    with pytest.raises(ValueError, match="was made by rd.models.serial_arm"):
        diagram(mine)


def test_options_that_contradict_the_model_are_value_errors():
    with pytest.raises(ValueError, match="n=3 contradicts the model, the planar 2-link arm"):
        diagram(rd.models.planar_arm(2), n=3)
    assert diagram(rd.models.planar_arm(2), n=2).robodyn_alt  # agreeing is fine


@pytest.mark.parametrize("system, options", [
    (42, {}), (None, {}), ("pendulum", {"torque": "yes"}), ("pendulum", {"ax": "left"}),
])
def test_wrong_types_are_type_errors(system, options):
    with pytest.raises(TypeError):
        diagram(system, **options)


# -- the one figure style ---------------------------------------------------------------------
def _points(size):
    return FontProperties(size=size).get_size_in_points()


def test_course_style_sets_sharp_figures_and_readable_text():
    matplotlib.rcdefaults()
    assert matplotlib.rcParams["figure.dpi"] < 150       # the check below can fail
    plotting.use_course_style()
    rc = matplotlib.rcParams
    assert rc["figure.dpi"] >= 150 and rc["savefig.dpi"] in ("figure", *range(150, 400))
    for key in ("xtick.labelsize", "ytick.labelsize", "legend.fontsize", "axes.labelsize"):
        assert _points(rc[key]) >= 9, key
    assert rc["legend.loc"] == "best"


@pytest.fixture(scope="module")
def pend_traj():
    return rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 3),
                       params={"m": 1.0, "l": 1.0, "g": 9.81})


@pytest.fixture(scope="module")
def breakdown(arm, arm_params):
    return rd.torque_breakdown(arm.system, rd.trajectory.quintic([0, 0], [1, 1], 1),
                               np.linspace(0, 1, 60), params=arm_params)


def _plots(pend_traj, breakdown):
    return {"time series": plotting.plot_time_series(pend_traj).figure,
            "energy": plotting.plot_energy(pend_traj).figure,
            "phase": plotting.plot_phase(pend_traj).figure,
            "arm": plotting.plot_arm(pend_traj).figure,
            "torque breakdown": plotting.plot_torque_breakdown(breakdown)[0].figure}


def test_every_plot_has_the_course_style(pend_traj, breakdown):
    matplotlib.rcdefaults()   # the plots carry their dpi themselves
    try:
        for name, fig in _plots(pend_traj, breakdown).items():
            fig.canvas.draw()
            assert fig.dpi >= 150, name
            assert fig.get_size_inches()[0] <= 7.0, name
            for ax in fig.axes:
                ticks = ax.get_xticklabels() + ax.get_yticklabels()
                assert ticks and all(t.get_fontsize() >= 9 for t in ticks), name
                assert ax.get_xlabel(), name
    finally:
        plotting.use_course_style()


def test_legends_sit_clear_of_the_data(pend_traj, breakdown):
    for name, fig in _plots(pend_traj, breakdown).items():
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        legends = [a.get_legend() for a in fig.axes if a.get_legend()] + fig.legends
        assert legends or name == "energy", name  # one curve needs no legend
        for legend in legends:
            box = legend.get_window_extent(renderer)
            assert legend.prop.get_size_in_points() >= 9, name
            for ax in fig.axes:
                for line in ax.get_lines():
                    xy = line.get_transform().transform(line.get_xydata())
                    inside = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1)
                              & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1))
                    assert not inside.any(), f"{name}: the legend covers {line.get_label()}"


def test_the_breakdown_legend_is_outside_the_panels(breakdown):
    axes = plotting.plot_torque_breakdown(breakdown)
    fig = axes[0].figure
    fig.canvas.draw()
    box = fig.legends[0].get_window_extent(fig.canvas.get_renderer())
    assert all(not box.overlaps(ax.get_window_extent()) for ax in axes)


def test_axis_labels_carry_units(pend_traj):
    assert plotting.plot_time_series(pend_traj).get_ylabel() == "coordinates [rad]"
    assert plotting.plot_phase(pend_traj).get_xlabel().endswith("[rad]")
    assert plotting.plot_energy(pend_traj).get_ylabel().endswith("[J]")
