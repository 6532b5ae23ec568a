"""The pendulum on a moving support, rd.models.pendulum(support=(x_s, y_s)), and Kapitza's pendulum.

Independent references: sympy.physics.mechanics.LagrangesMethod of the same system built from
frames, points and bodies; the closed-form equation l θ̈ + ẍ_s cos θ + (g + ÿ_s) sin θ = 0
integrated directly; the same pendulum as a Cartesian point held by a moving rod (a rheonomic
constraint, another path through the library); the work–energy theorem with the pivot force
computed by Newton (F = m a - m g); and the textbook stability threshold of the inverted
pendulum on a vertically driven pivot, a²Ω² > 2 g l (Kapitza; Landau & Lifshitz §30).
"""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from scipy.integrate import cumulative_simpson, solve_ivp
from sympy.physics import mechanics as me

import robodyn as rd

t = rd.t
A, B, W, W2 = sp.symbols("A B W W2", positive=True)
a, Om = sp.symbols("a Omega", positive=True)


def lagranges_method(support, rigid_body=False, damping=False):
    """The pendulum on a moving support in sympy.physics.mechanics, θ from the downward
    vertical, pivot O at (x_s, y_s), gravity along -y."""
    th = me.dynamicsymbols("theta")
    m, g = sp.symbols("m g", positive=True)
    N = me.ReferenceFrame("N")
    origin = me.Point("origin")
    origin.set_vel(N, 0)
    pivot = origin.locatenew("O", support[0] * N.x + support[1] * N.y)
    body = N.orientnew("B", "Axis", [th, N.z])
    arm = sp.Symbol("r" if rigid_body else "l", positive=True)
    com = pivot.locatenew("P", arm * body.y * -1)  # along the rod, down at θ = 0
    com.set_vel(N, com.pos_from(origin).dt(N))
    if rigid_body:
        inertia = sp.Symbol("I", positive=True)
        part = me.RigidBody("rod", com, body, m, (me.outer(body.z, body.z) * inertia, com))
    else:
        part = me.Particle("bob", com, m)
    part.potential_energy = m * g * (com.pos_from(origin) & N.y)
    forces = []
    if damping:
        c = sp.Symbol("c", nonnegative=True)
        forces = [(body, -c * th.diff(t) * N.z)]
    lm = me.LagrangesMethod(me.Lagrangian(N, part), [th], forcelist=forces, frame=N)
    return lm.form_lagranges_equations()[0]


@pytest.mark.parametrize("support, options", [
    ((A * sp.cos(W * t), 0), {}),
    ((0, a * sp.cos(Om * t)), {}),
    ((A * sp.cos(W * t), B * sp.sin(W2 * t) + B * t ** 2), {"rigid_body": True}),
    ((A * sp.sin(W * t), a * sp.cos(Om * t)), {"damping": True}),
])
def test_equations_agree_with_sympy_lagranges_method(support, options):
    ours = rd.models.pendulum(support=support, **options)
    theirs = lagranges_method(support, **options)
    assert sp.expand(ours.equations_of_motion[0] - theirs) == 0
    # and the split M q̈ + C q̇ + G + h_t - Q is the same equation
    split = ours.mass_matrix * sp.Matrix(ours.accelerations) + ours.gravity_vector \
        + ours.coriolis_matrix * sp.Matrix(ours.velocities) + ours.rheonomic_terms - ours.forces
    assert sp.expand(split[0] - theirs) == 0


def test_a_fixed_support_is_the_plain_pendulum():
    for options in ({}, {"rigid_body": True}, {"damping": True}):
        plain = rd.models.pendulum(**options)
        held = rd.models.pendulum(support=(0, 0), **options)
        assert held.equations_of_motion == plain.equations_of_motion
        assert held.energy == plain.energy and held.parameters == plain.parameters
    assert rd.models.pendulum(support=None).name == "the pendulum"


def test_parameters_and_name_of_the_moving_support():
    kap = rd.models.pendulum(support=(0, a * sp.cos(Om * t)))
    assert list(kap.parameters) == ["m", "l", "g", "Omega", "a"]
    assert kap.name == "the pendulum on a moving support"
    # a symbol the pendulum has already (the rod length) is not listed twice
    l = sp.Symbol("l", positive=True)
    shaken = rd.models.pendulum(rigid_body=True, damping=True, support=(l * sp.sin(W * t), 0))
    assert list(shaken.parameters) == ["m", "r", "I", "g", "c", "W", "l"]
    assert shaken.name == "the damped rigid-body pendulum on a moving support"


@pytest.mark.parametrize("support, error, text", [
    ("a*cos(t)", TypeError, r"^support must be None or a pair \(x_s, y_s\)"),
    ((0, 1, 2), TypeError, r"^support must be None or a pair"),
    (("a", 0), TypeError, r"^support\[0\] must be a sympy expression, got the string 'a'"),
    ((0, rd.dynamicsymbols("theta")), ValueError,
     r"^support\[1\] = theta\(t\) uses theta\(t\): the support's motion must be given"),
    ((sp.Function("f")(t), 0), ValueError, r"^support\[0\] = f\(t\) uses f\(t\)"),
])
def test_bad_support_is_a_clear_error(support, error, text):
    with pytest.raises(error, match=text):
        rd.models.pendulum(support=support)


P = {"m": 0.5, "l": 0.4, "g": 9.81, "A": 0.05, "W": 6.0}


@pytest.fixture(scope="module")
def shaken():
    """The pivot shaken horizontally, x_s = A cos(W t), near the pendulum's own frequency."""
    pend = rd.models.pendulum(support=(A * sp.cos(W * t), 0))
    return rd.simulate(pend, [0.2], [0.0], (0, 4), params=P, t_eval=np.linspace(0, 4, 4001))


def test_horizontally_shaken_pivot_follows_the_closed_form(shaken):
    def closed(time, y):  # l θ̈ + ẍ_s cos θ + g sin θ = 0, ẍ_s = -A W² cos(W t)
        xdd = -P["A"] * P["W"] ** 2 * np.cos(P["W"] * time)
        return [y[1], -(xdd * np.cos(y[0]) + P["g"] * np.sin(y[0])) / P["l"]]
    ref = solve_ivp(closed, (0, 4), [0.2, 0.0], t_eval=shaken.t, rtol=1e-11, atol=1e-12,
                    method="DOP853")
    assert_allclose(shaken.q[:, 0], ref.y[0], atol=1e-7)
    assert_allclose(shaken.qd[:, 0], ref.y[1], atol=1e-6)


def test_the_work_of_the_moving_pivot_is_the_energy_change(shaken):
    th, om, al, time = shaken.q[:, 0], shaken.qd[:, 0], shaken.qdd[:, 0], shaken.t
    m, l, g = P["m"], P["l"], P["g"]
    vs = -P["A"] * P["W"] * np.sin(P["W"] * time)
    accs = -P["A"] * P["W"] ** 2 * np.cos(P["W"] * time)
    # the bob at (x_s + l sin θ, -l cos θ): Newton gives the pivot's force F = m a - m g
    ax = accs + l * (np.cos(th) * al - np.sin(th) * om ** 2)
    power = m * ax * vs  # F · v_pivot; the pivot moves horizontally only
    work = cumulative_simpson(power, x=time, initial=0.0)
    # the bob's energy in the fixed frame, as the library reports it
    E = m * ((vs + l * np.cos(th) * om) ** 2 + (l * np.sin(th) * om) ** 2) / 2 \
        + m * g * l * (1 - np.cos(th))
    assert_allclose(shaken.energy, E, rtol=1e-12, atol=1e-12)
    assert_allclose(shaken.energy - shaken.energy[0], work, atol=1e-7)
    assert np.max(np.abs(work)) > 0.05  # a pivot driven near resonance pumps energy in


def test_the_same_pendulum_held_by_a_moving_rod_constraint(shaken):
    # Cartesian x, y and the rod as a rheonomic constraint (x - x_s)² + y² = l²
    x, y = rd.dynamicsymbols("x y")
    m, g, l = sp.symbols("m g l", positive=True)
    xs = A * sp.cos(W * t)
    held = rd.LagrangianSystem([x, y], m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2,
                               m * g * (y + l), constraints=[(x - xs) ** 2 + y ** 2 - l ** 2])
    th0, l0 = 0.2, P["l"]
    q0 = [P["A"] + l0 * np.sin(th0), -l0 * np.cos(th0)]
    tr = rd.simulate(held, q0, [0.0, 0.0], (0, 4), params=P, t_eval=shaken.t)
    pivot = P["A"] * np.cos(P["W"] * tr.t)
    theta = np.arctan2(tr.q[:, 0] - pivot, -tr.q[:, 1])
    assert_allclose(theta, shaken.q[:, 0], atol=1e-7)
    assert_allclose(tr.energy, shaken.energy, atol=1e-7)


# -- Kapitza's pendulum: the inverted pendulum held up by a vertically driven pivot -----------
KAPITZA = {"m": 1.0, "l": 0.2, "g": 9.81, "a": 0.02}


def inverted_swing(Omega, duration=2.0, tilt=0.1, params=KAPITZA):
    """The largest tilt |θ - π| reached in `duration` seconds from `tilt` off the upright,
    with the pivot driven as y_s = a cos(Ω t), and the ratio a²Ω² / (2 g l)."""
    kap = rd.models.pendulum(support=(0, a * sp.cos(Om * t)))
    p = dict(params, Omega=Omega)
    tr = rd.simulate(kap, [np.pi - tilt], [0.0], (0, duration), params=p,
                     t_eval=np.linspace(0, duration, 2001))
    ratio = (p["a"] * Omega) ** 2 / (2 * p["g"] * p["l"])
    return float(np.max(np.abs(tr.q[:, 0] - np.pi))), ratio


def test_kapitza_pendulum_stands_above_the_threshold():
    tilt, ratio = inverted_swing(200.0)  # a²Ω² four times 2 g l
    assert ratio > 4
    # it rocks slowly about the upright, by no more than it started off (the fast jitter
    # of the drive, of relative size a/l, adds a little)
    assert tilt < 0.12


def test_kapitza_pendulum_falls_below_the_threshold():
    tilt, ratio = inverted_swing(50.0)  # a²Ω² a quarter of 2 g l
    assert ratio < 0.3
    assert tilt > 2.0  # it falls over, and swings through the bottom


def test_without_a_drive_the_inverted_pendulum_falls():
    # the check the threshold test rests on: at rest the upright is unstable
    tilt, ratio = inverted_swing(50.0, params=dict(KAPITZA, a=0.0))
    assert ratio == 0 and tilt > 2.0


def test_kapitza_pendulum_rocks_at_the_frequency_of_the_averaged_potential():
    # averaged over the drive, the upright is a minimum of an effective potential, and the
    # slow rocking about it has ω² = a²Ω²/(2 l²) - g/l; the corrections are of order (a/l)²
    p = dict(KAPITZA, Omega=200.0)
    kap = rd.models.pendulum(support=(0, a * sp.cos(Om * t)))
    tr = rd.simulate(kap, [np.pi - 0.05], [0.0], (0, 3), params=p,
                     t_eval=np.linspace(0, 3, 30001))
    d = tr.q[:, 0] - np.pi
    k = np.where(np.sign(d[1:]) != np.sign(d[:-1]))[0]
    crossings = tr.t[k] - d[k] * (tr.t[k + 1] - tr.t[k]) / (d[k + 1] - d[k])
    period = 2 * np.mean(np.diff(crossings))
    slow = np.sqrt((p["a"] * p["Omega"]) ** 2 / (2 * p["l"] ** 2) - p["g"] / p["l"])
    assert len(crossings) > 8
    assert period == pytest.approx(2 * np.pi / slow, rel=0.02)
    # and not the period of a hanging pendulum of that length, nor the drive's
    assert abs(period - 2 * np.pi * np.sqrt(p["l"] / p["g"])) > 0.3
