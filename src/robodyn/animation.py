"""Animations that play in a live notebook and in the static HTML course pages.

An animation is a polyline (pivot -> joints -> tip) moving in the plane. It is
shown with matplotlib's ``to_jshtml``: the frames are embedded as PNG images with
a small JavaScript player, so the built HTML needs no server and no CDN.

Example:
    >>> import robodyn as rd
    >>> tr = rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 1),
    ...                  params={'m': 1, 'l': 1, 'g': 9.81})
    >>> anim = rd.animation.animate_trajectory(tr, fps=10)
    >>> anim.frames
    11
"""

from __future__ import annotations

import re
from html import escape

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation

from ._validate import check_real
from .plotting import COURSE_DPI, arm_points

__all__ = ["Animation", "animate_frames", "animate_trajectory"]

_OFFLINE_STYLESHEET = re.compile(r'<link rel="stylesheet"\s+href="https?://[^"]*font-awesome[^"]*">')
# characters found in any font (◀ ▶ are basic geometric shapes)
_ICONS = {"fa-minus": "&minus;", "fa-plus": "+", "fa-pause": "||",
          "fa-fast-backward": "|&#9664;&#9664;", "fa-step-backward": "&#9664;|",
          "fa-play fa-flip-horizontal": "&#9664;", "fa-play": "&#9654;",
          "fa-step-forward": "|&#9654;", "fa-fast-forward": "&#9654;&#9654;|"}


class Animation:
    """A finished animation: shows itself as a JavaScript player in the notebook.

    Attributes: `figure`, `frames` (how many), `animation` (the matplotlib FuncAnimation).
    ``to_html()`` gives the player as an HTML string.
    """

    def __init__(self, figure, animation, frames, fps, alt=None):
        self.figure, self.animation, self.frames, self.fps = figure, animation, frames, fps
        # what the player shows, for a reader who cannot see it (the pages' alt text)
        self.alt = alt or f"Animation of the simulated motion, {frames} frames"
        self._html = None

    def to_html(self):
        """The HTML of the player (frames as embedded PNGs), made once and kept.

        matplotlib's player loads its button icons from a CDN (Font Awesome); the
        course pages must work offline, so the icons are replaced by plain characters.
        """
        if self._html is None:
            # frames at the figure's own dpi (the course's 150), whatever savefig.dpi says
            with matplotlib.rc_context({"savefig.dpi": "figure"}):
                html = self.animation.to_jshtml(fps=self.fps, default_mode="loop")
            html = _OFFLINE_STYLESHEET.sub("", html)
            for icon, text in _ICONS.items():
                html = html.replace(f'<i class="fa {icon}"></i>', text)
            html = html.replace('<img id="', f'<img alt="{escape(self.alt)}" id="', 1)
            self._html = html
            plt.close(self.figure)  # the player holds the frames; no stray static figure
        return self._html

    def _repr_html_(self):
        return self.to_html()

    def __repr__(self):  # the plain-text form: no memory address in a stored output
        return f"<Animation: {self.frames} frames at {self.fps:g} frames per second>"


def animate_frames(t, points, *, fps=20, title=None, xlim=None, ylim=None, trace=True):
    """Animate a polyline: `points` has shape (samples, n_points, 2), joined in order.

    The samples are thinned to `fps` frames per second of `t`. With `trace`, the
    path of the last point is drawn as it goes.

    Example:
        >>> import numpy as np
        >>> t = np.linspace(0, 1, 101)
        >>> pts = np.stack([np.zeros((101, 2)), np.c_[np.cos(t), np.sin(t)]], axis=1)
        >>> animate_frames(t, pts, fps=5).frames
        6
    """
    t = np.asarray(t, dtype=float)
    points = np.asarray(points, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 times, got shape {t.shape}")
    if points.ndim != 3 or points.shape[0] != t.size or points.shape[2] != 2:
        raise ValueError(f"points must have shape (samples={t.size}, n_points, 2), "
                         f"got {points.shape}")
    fps = check_real(fps, "fps")
    if not 1 <= fps <= 60:
        raise ValueError(f"fps must be between 1 and 60, got {fps}")
    # one frame every 1/fps seconds of motion, taken from the nearest sample
    frame_times = np.arange(t[0], t[-1] + 1e-9, 1.0 / fps)
    index = np.clip(np.searchsorted(t, frame_times), 0, t.size - 1)

    # 390 x 390 pixels a frame: sharp on a page, about 25 kB a frame
    fig, ax = plt.subplots(figsize=(2.6, 2.6), dpi=COURSE_DPI)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.08, top=0.92)  # fixed: no layout per frame
    span = np.abs(points).max() * 1.1 or 1.0
    ax.set_xlim(xlim or (-span, span))
    ax.set_ylim(ylim or (-span, span))
    ax.set_aspect("equal")
    # no tick labels: text layout is most of the cost of drawing a frame
    ax.set_xticks([])
    ax.set_yticks([])
    ax.plot([0], [0], "ks", ms=7)  # the fixed base
    if title:
        ax.set_title(title, fontsize=10)
    (links,) = ax.plot([], [], "o-", lw=3, color="tab:blue", mfc="white", ms=6)
    (path,) = ax.plot([], [], "-", lw=1, color="tab:orange", alpha=0.7)
    clock = ax.text(0.03, 0.95, "", transform=ax.transAxes, va="top", fontsize=9)

    def draw(k):
        i = index[k]
        links.set_data(points[i, :, 0], points[i, :, 1])
        if trace:
            path.set_data(points[index[:k + 1], -1, 0], points[index[:k + 1], -1, 1])
        clock.set_text(f"t = {t[i]:.2f} s")
        return links, path, clock

    anim = FuncAnimation(fig, draw, frames=len(index), interval=1000 / fps, blit=True)
    return Animation(fig, anim, len(index), fps,
                     alt=f"Animation: {title}" if title else None)


def animate_trajectory(traj, *, fps=20, title=None, trace=True):
    """Animate a simulated pendulum or planar arm (from `rd.simulate`).

    The drawing is found from the model's parameters: a pendulum (coordinate
    theta, length l, or r for the rigid body) hangs from the origin; a planar arm
    (theta1..thetan, l1..ln) starts at the origin with its first angle from +x.

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.planar_arm(2)
        >>> p = {'m1': 1, 'm2': 1, 'l1': 1, 'l2': 1, 'r1': .5, 'r2': .5,
        ...      'I1': .1, 'I2': .1, 'g': 9.81}
        >>> tr = rd.simulate(arm, [0.0, 0.0], [0.0, 0.0], (0, 0.5), params=p)
        >>> rd.animation.animate_trajectory(tr, fps=10).frames
        6
    """
    points = arm_points(traj)
    return animate_frames(traj.t, points, fps=fps, title=title, trace=trace)
