"""Animations: the chain drawn where forward kinematics puts it, a player that embeds its frames."""

import numpy as np
import pytest

import robodyn as rd
from robodyn.animation import animate_frames, animate_trajectory
from robodyn.plotting import chain_points

P2 = {"m1": 1.0, "m2": 0.7, "l1": 1.0, "l2": 0.6, "r1": 0.4, "r2": 0.25,
      "I1": 0.09, "I2": 0.03, "g": 9.81}


def test_chain_points_match_forward_kinematics():
    rng = np.random.default_rng(3)
    q = rng.uniform(-3, 3, (5, 3))
    lengths = [1.0, 0.6, 0.3]
    pts = chain_points(q, lengths)
    a1, a12, a123 = q[:, 0], q[:, 0] + q[:, 1], q.sum(axis=1)
    tip_x = np.cos(a1) + 0.6 * np.cos(a12) + 0.3 * np.cos(a123)
    tip_y = np.sin(a1) + 0.6 * np.sin(a12) + 0.3 * np.sin(a123)
    assert pts.shape == (5, 4, 2)
    np.testing.assert_allclose(pts[:, 0], 0.0)
    np.testing.assert_allclose(pts[:, 1], np.c_[np.cos(a1), np.sin(a1)])
    np.testing.assert_allclose(pts[:, 3], np.c_[tip_x, tip_y])
    # each link keeps its length
    np.testing.assert_allclose(np.linalg.norm(np.diff(pts, axis=1), axis=2),
                               np.broadcast_to(lengths, (5, 3)))


def test_pendulum_hangs_down_at_zero_angle():
    traj = rd.simulate(rd.models.pendulum(), [0.0], [0.0], (0, 0.2),
                       params={"m": 1.0, "l": 2.0, "g": 9.81})
    anim = animate_trajectory(traj, fps=10)
    line = anim.figure.axes[0].lines[1]  # [0] is the base marker
    anim.animation._func(0)
    np.testing.assert_allclose(np.c_[line.get_xdata(), line.get_ydata()], [[0, 0], [0, -2]],
                               atol=1e-12)


def test_arm_animation_plays_in_static_html():
    traj = rd.simulate(rd.models.planar_arm(2), [0.3, 0.0], [0.0, 0.0], (0, 1), params=P2)
    anim = animate_trajectory(traj, fps=10)
    assert anim.frames == 11
    html = anim._repr_html_()
    assert html.count("data:image/png;base64") == 11
    assert "<script" in html
    # offline: matplotlib's player would load its icons from a CDN; nothing external is left
    assert "http" not in html and 'class="fa ' not in html
    assert html.count("<button") == 9 and "&#9654;" in html


def test_frames_are_thinned_to_fps():
    t = np.linspace(0, 2, 201)
    pts = np.zeros((201, 2, 2))
    assert animate_frames(t, pts, fps=5).frames == 11


@pytest.mark.parametrize("kwargs, match", [
    ({"t": np.zeros((3, 2))}, "t must be a 1-D array"),
    ({"points": np.zeros((10, 3))}, "points must have shape"),
    ({"fps": 0}, "fps must be between 1 and 60"),
])
def test_bad_animation_input(kwargs, match):
    args = {"t": np.linspace(0, 1, 10), "points": np.zeros((10, 2, 2))} | kwargs
    with pytest.raises(ValueError, match=match):
        animate_frames(**args)


def test_chain_points_wrong_lengths():
    with pytest.raises(ValueError, match="lengths has 3 entries"):
        chain_points(np.zeros((4, 2)), [1, 1, 1])


def test_animate_trajectory_rejects_other_models():
    traj = rd.simulate(rd.models.spring_mass(), [1.0], [0.0], (0, 0.2),
                       params={"m": 1.0, "k": 1.0})
    with pytest.raises(ValueError, match="only a pendulum or a planar arm can be drawn"):
        animate_trajectory(traj)
    with pytest.raises(TypeError, match="traj must be a Trajectory"):
        animate_trajectory("traj")
