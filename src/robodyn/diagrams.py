"""Labelled diagrams of the course's systems, drawn with matplotlib.

``diagram(system)`` draws one system of ``rd.models`` with every symbol its
equations use: the coordinates with their positive direction (arrows), the
lengths, the centres of mass, gravity, the applied forces and torques and the
constraint forces (multipliers), in the course's notation. The system is given
either as a model (``rd.models.planar_arm(2)``: each ``rd.models`` function tags
what it returns) or by name (``"planar_arm"``, with the model's options as
keywords, ``n=2``). ``rd.plotting.diagram`` is the same function.

Example:
    >>> import robodyn as rd
    >>> fig = diagram(rd.models.planar_arm(2))
    >>> fig.robodyn_alt[:40]
    'Diagram of the planar 2-link arm in a ve'
    >>> sorted(DIAGRAMS)[:3]
    ['cartesian_pendulum', 'four_bar_linkage', 'knife_edge']
"""

from __future__ import annotations

import matplotlib.axes
import matplotlib.axis
import matplotlib.text
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Polygon, Rectangle, Wedge
from matplotlib.path import Path

from .plotting import COURSE_DPI

__all__ = ["diagram", "DIAGRAMS", "Diagram"]

# -- look -------------------------------------------------------------------------------
INK = "#222222"          # outlines, bodies, gravity
LINK_FILL = "#dce6f2"
LINK_EDGE = "#2f4a6d"
COORD = "#1f5fa6"        # coordinates and their positive direction
FORCE = "#c0392b"        # applied forces and torques
DIM = "#4d4d4d"          # lengths (dimension lines)
CONSTRAINT = "#7b3294"   # constraints and their forces (multipliers)
SYMBOL_SIZE = 12.5       # points: the symbols
WORDS_FONT = "cmr10"     # words beside the symbols: Computer Modern, as the page's equations
NOTE_SIZE = 10.5         # points: short notes
MAX_SIZE = (6.4, 4.6)    # inches: what fits a page
SCALE = 1.25             # inches per unit length, unless the diagram must shrink to fit


def _unit(deg):
    a = np.radians(deg)
    return np.array([np.cos(a), np.sin(a)])


def _left(u):
    """u turned by +90 degrees."""
    return np.array([-u[1], u[0]])


def _math(s):
    return f"${s}$"


class Diagram(Figure):
    """The Figure of a diagram: a notebook shows its picture; its text form names the system
    (so a stored output has no size or memory address in it)."""

    robodyn_alt = ""
    robodyn_system = ""

    def __repr__(self):
        return f"<Diagram of {self.robodyn_system}>"


class _Canvas:
    """One diagram's Axes and the drawing primitives, all in data units (y up)."""

    def __init__(self, ax, scale=SCALE):
        self.ax = ax
        self.scale = scale  # inches per unit length, to turn a clearance into points

    # -- text ---------------------------------------------------------------------
    def label(self, xy, text, direction=(0.0, 1.0), dist=5.0, color=INK, size=SYMBOL_SIZE,
              ha=None, va=None, clear=0.0):
        """Text placed `dist` points (plus `clear` unit lengths, the half-width of what it
        labels) from `xy` along `direction`, aligned to lie beyond it."""
        d = np.asarray(direction, dtype=float)
        d = d / (np.hypot(*d) or 1.0)
        dist = dist + clear * self.scale * 72
        if ha is None:
            ha = "left" if d[0] > 0.38 else "right" if d[0] < -0.38 else "center"
        if va is None:
            va = "bottom" if d[1] > 0.38 else "top" if d[1] < -0.38 else "center"
        return self.ax.annotate(text, tuple(xy), xytext=tuple(dist * d), textcoords="offset points",
                                ha=ha, va=va, fontsize=size, color=color, math_fontfamily="cm",
                                zorder=8)

    def note(self, xy, text, ha="left", va="top", color=INK):
        return self.ax.text(*xy, text, ha=ha, va=va, fontsize=NOTE_SIZE, color=color,
                            family=WORDS_FONT, math_fontfamily="cm", zorder=8,
                            linespacing=1.45)

    # -- lines and arrows ---------------------------------------------------------------
    def line(self, points, color=INK, lw=1.2, ls="-", zorder=1):
        p = np.asarray(points, dtype=float)
        self.ax.plot(p[:, 0], p[:, 1], color=color, lw=lw, ls=ls, zorder=zorder,
                     solid_capstyle="round", dash_capstyle="butt")

    def dashed(self, p0, p1, color=DIM):
        self.line([p0, p1], color=color, lw=0.9, ls=(0, (4, 3)))

    def arrow(self, p0, p1, color=INK, lw=1.3, head=11.0, style="-|>", zorder=6):
        self.ax.add_patch(FancyArrowPatch(tuple(p0), tuple(p1), arrowstyle=style,
                                          mutation_scale=head, lw=lw, color=color,
                                          shrinkA=0, shrinkB=0, zorder=zorder,
                                          joinstyle="miter", capstyle="butt"))

    def arc_arrow(self, centre, radius, a0, a1, color=COORD, lw=1.3, head=10.0):
        """An arc from angle a0 to a1 (degrees) about `centre`, the head at a1."""
        angles = np.linspace(a0, a1, 60)
        pts = np.asarray(centre) + radius * np.stack([np.cos(np.radians(angles)),
                                                      np.sin(np.radians(angles))], axis=1)
        self.ax.add_patch(FancyArrowPatch(path=Path(pts), arrowstyle="-|>", mutation_scale=head,
                                          lw=lw, color=color, zorder=6, joinstyle="miter",
                                          capstyle="butt"))

    def dimension(self, p0, p1, offset, text, color=DIM, extend=True):
        """A dimension line parallel to p0 -> p1, `offset` to its left (negative: right)."""
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        u = (p1 - p0) / np.hypot(*(p1 - p0))
        n = _left(u) * np.sign(offset)
        d0, d1 = p0 + abs(offset) * n, p1 + abs(offset) * n
        if extend:
            for p, d in ((p0, d0), (p1, d1)):
                self.line([p + 0.08 * n, d + 0.07 * n], color=color, lw=0.7)
        self.arrow(d0, d1, color=color, lw=0.9, head=8.0, style="<|-|>", zorder=3)
        return self.label((d0 + d1) / 2, text, direction=n, dist=3.0, color=color)

    def force(self, p, vector, text, direction=None, color=FORCE, dist=4.0):
        p = np.asarray(p, float)
        tip = p + np.asarray(vector, float)
        self.arrow(p, tip, color=color, lw=2.0, head=14.0)
        if text:
            where = direction if direction is not None else np.asarray(vector, float)
            return self.label(tip, text, direction=where, dist=dist, color=color)
        return None

    def gravity(self, top, length=0.55):
        top = np.asarray(top, float)
        self.arrow(top, top - (0, length), color=INK, lw=1.6, head=12.0)
        self.label(top - (0, length / 2), _math("g"), direction=(1, 0), dist=5.0)

    def axes(self, origin, x_len, y_len, x_from=0.0, y_from=0.0):
        o = np.asarray(origin, float)
        self.arrow(o + (x_from, 0), o + (x_len, 0), color=DIM, lw=0.9, head=9.0, zorder=1)
        self.arrow(o + (0, y_from), o + (0, y_len), color=DIM, lw=0.9, head=9.0, zorder=1)
        self.label(o + (x_len, 0), _math("x"), direction=(1, 0), dist=4.0, color=DIM)
        self.label(o + (0, y_len), _math("y"), direction=(0, 1), dist=3.0, color=DIM)

    # -- bodies ---------------------------------------------------------------------------
    def hatch(self, p0, p1, side, spacing=0.11, depth=0.11):
        """A fixed surface p0 -> p1 with short hatch strokes on the `side` (a unit vector)."""
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        side = np.asarray(side, float)
        length = np.hypot(*(p1 - p0))
        u = (p1 - p0) / length
        self.line([p0, p1], color=INK, lw=1.5, zorder=2)
        for s in np.arange(spacing / 2, length, spacing):
            q = p0 + s * u
            self.line([q, q + depth * side - 0.7 * depth * u], color=INK, lw=0.8, zorder=2)

    def link(self, p0, p1, width=0.16, extra=0.0, fill=LINK_FILL):
        """A rigid link: a rounded bar from p0 to p1 (lengthened by `extra` past p1)."""
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        u = (p1 - p0) / np.hypot(*(p1 - p0))
        p1 = p1 + extra * u
        a = np.degrees(np.arctan2(u[1], u[0]))
        half = width / 2
        end = [p1 + half * _unit(b) for b in np.linspace(a - 90, a + 90, 19)]
        start = [p0 + half * _unit(b) for b in np.linspace(a + 90, a + 270, 19)]
        self.ax.add_patch(Polygon(end + start, closed=True, fc=fill, ec=LINK_EDGE, lw=1.3,
                                  zorder=2))

    def rod(self, p0, p1):
        self.line([p0, p1], color=LINK_EDGE, lw=2.2, zorder=2)

    def joint(self, p, radius=0.055, fixed=False):
        self.ax.add_patch(Circle(tuple(p), radius, fc="white", ec=LINK_EDGE, lw=1.3, zorder=5))
        if fixed:
            self.ax.add_patch(Circle(tuple(p), radius * 0.35, fc=LINK_EDGE, lw=0, zorder=5))

    def com(self, p, radius=0.07):
        """The centre-of-mass symbol: a circle with two opposite quarters black."""
        for k, colour in enumerate(("black", "white", "black", "white")):
            self.ax.add_patch(Wedge(tuple(p), radius, 90 * k, 90 * (k + 1), fc=colour, lw=0,
                                    zorder=6))
        self.ax.add_patch(Circle(tuple(p), radius, fc="none", ec="black", lw=1.0, zorder=6))

    def mass_point(self, p, radius=0.1):
        self.ax.add_patch(Circle(tuple(p), radius, fc="#4a4a4a", ec=INK, lw=1.0, zorder=5))

    def ceiling_mount(self, pivot, height=0.32, half=0.45):
        """A pivot hanging from a ceiling: the hatched ceiling and a triangular bracket."""
        p = np.asarray(pivot, float)
        top = p[1] + height
        self.hatch((p[0] - half, top), (p[0] + half, top), side=(0, 1))
        self.ax.add_patch(Polygon([(p[0] - 0.13, top), (p[0] + 0.13, top), tuple(p)], closed=True,
                                  fc="#c9c9c9", ec=INK, lw=1.0, zorder=3))
        self.joint(p, fixed=True)

    def floor_mount(self, pivot, depth=0.3, half=0.28):
        """A base joint on the ground: a small pedestal and the hatched floor below it."""
        p = np.asarray(pivot, float)
        bottom = p[1] - depth
        self.ax.add_patch(Polygon([(p[0] - 0.15, bottom), (p[0] + 0.15, bottom), tuple(p)],
                                  closed=True, fc="#c9c9c9", ec=INK, lw=1.0, zorder=3))
        self.hatch((p[0] + half, bottom), (p[0] - half, bottom), side=(0, -1))
        self.joint(p, fixed=True)


# -- the systems ----------------------------------------------------------------------------
def _spring(c, p0, p1, coils=7, amplitude=0.1, lead=0.18):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    length = np.hypot(*(p1 - p0))
    u, n = (p1 - p0) / length, _left((p1 - p0) / length)
    s = np.linspace(lead, length - lead, 2 * coils + 1)
    zig = [p0, p0 + lead * u]
    zig += [p0 + si * u + (amplitude * (1 if k % 2 else -1) * n if 0 < k < len(s) - 1 else 0)
            for k, si in enumerate(s)]
    zig += [p1 - lead * u, p1]
    c.line(zig, color=INK, lw=1.3, zorder=3)


def _damper(c, p0, p1, half=0.1):
    """A dashpot from p0 (the cylinder) to p1 (the piston rod), horizontal."""
    x0, x1, y = p0[0], p1[0], p0[1]
    mid = x0 + 0.45 * (x1 - x0)
    c.line([(x0, y), (mid - 0.25, y)], lw=1.3, zorder=3)
    c.line([(mid + 0.25, y + half), (mid - 0.25, y + half), (mid - 0.25, y - half),
            (mid + 0.25, y - half)], lw=1.3, zorder=3)
    c.line([(mid + 0.05, y + 0.75 * half), (mid + 0.05, y - 0.75 * half)], lw=2.0, zorder=3)
    c.line([(mid + 0.05, y), (x1, y)], lw=1.3, zorder=3)


def _draw_spring_mass(c, damping=False, forcing=False):
    shift = 0.55                       # the cart's displacement x shown
    rest = 2.2                         # x = 0: where the cart's left face is when relaxed
    left, width, bottom, height = rest + shift, 1.3, 0.12, 0.95
    c.hatch((0, 0), (left + width + (1.7 if forcing else 0.6), 0), side=(0, -1))
    c.hatch((0, 1.55), (0, 0), side=(-1, 0))
    c.ax.add_patch(Rectangle((left, bottom), width, height, fc=LINK_FILL, ec=LINK_EDGE, lw=1.4,
                             zorder=4))
    for wx in (left + 0.28, left + width - 0.28):
        c.ax.add_patch(Circle((wx, 0.06), 0.06, fc="white", ec=LINK_EDGE, lw=1.2, zorder=4))
    c.label((left + width / 2, bottom + height / 2), _math("m"), direction=(0, 0), dist=0)
    y_spring = bottom + (0.7 if damping else 0.5) * height
    _spring(c, (0, y_spring), (left, y_spring))
    c.label(((left) / 2, y_spring + 0.1), _math("k"), direction=(0, 1), dist=3)
    if damping:
        y_damp = bottom + 0.27 * height
        _damper(c, (0, y_damp), (left, y_damp))
        c.label((left * 0.45, y_damp - 0.1), _math("c"), direction=(0, -1), dist=2)
    # the coordinate: from the rest position to the cart, positive to the right
    y_dim = bottom + height + 0.3
    c.dashed((rest, -0.05), (rest, y_dim + 0.12))
    c.label((rest, -0.05), _math("x = 0"), direction=(0, -1), dist=11, color=DIM,
            size=NOTE_SIZE + 0.5)
    c.line([(left, bottom + height + 0.04), (left, y_dim + 0.12)], color=COORD, lw=0.7)
    c.arrow((rest, y_dim), (left, y_dim), color=COORD, lw=1.4, head=11)
    c.label(((rest + left) / 2, y_dim), _math("x"), direction=(0, 1), dist=3, color=COORD)
    parts = ["a cart of mass m on a spring of stiffness k, tied to a wall"]
    if damping:
        parts.append("a damper c beside the spring")
    if forcing:
        y_f = bottom + height / 2
        c.force((left + width, y_f), (1.0, 0), _math(r"F_0\,\cos(\omega t)"), direction=(0, 1),
                dist=6)
        parts.append("an applied force F0 cos(ω t) pushing the cart to the right")
    alt = ("Diagram of " + ", ".join(parts) + "; the coordinate x is the cart's displacement "
           "from the position where the spring is relaxed, positive to the right.")
    return alt


def _pendulum_geometry(angle=32.0, length=2.0):
    u = _unit(-90 + angle)
    return np.zeros(2), u, length


def _draw_pendulum(c, rigid_body=False, damping=False, torque=False, payload=False):
    angle = 32.0
    pivot, u, length = _pendulum_geometry(angle)
    c.ceiling_mount(pivot)
    c.dashed(pivot, pivot + (0, -length - 0.25))
    outside = _left(u)             # the side of the rod away from the vertical
    inside = -outside
    if payload:                    # lecture 3: a uniform link of length ℓ and a point payload
        tip = pivot + length * u
        centre = pivot + length / 2 * u
        c.link(pivot, tip, width=0.15)
        c.joint(pivot, fixed=True)
        c.com(centre)
        c.mass_point(tip, radius=0.11)
        c.dimension(pivot, centre, 0.3, _math(r"\ell/2"))
        c.dimension(pivot, tip, 0.62, _math(r"\ell"))
        c.label(centre, _math("m"), direction=inside, dist=5, clear=0.075)
        c.label(tip, _math("m_p"), direction=(1, -0.2), dist=5, clear=0.11)
        body = ("a uniform link of mass m and length ℓ, its centre of mass at ℓ/2, with a "
                "payload of mass m_p at its tip")
    elif rigid_body:
        r = 1.3
        centre = pivot + r * u
        c.link(pivot, pivot + length * 0.92 * u, width=0.2)
        c.joint(pivot, fixed=True)
        c.com(centre)
        c.dimension(pivot, centre, 0.32, _math("r"))
        c.label(centre, _math(r"m,\ I"), direction=inside, dist=5, clear=0.1)
        body = ("a rigid body of mass m whose centre of mass lies at distance r from the pivot, "
                "with moment of inertia I about its centre of mass")
    else:
        bob = pivot + length * u
        c.rod(pivot, bob)
        c.joint(pivot, fixed=True)
        c.mass_point(bob, radius=0.12)
        c.label(pivot + length / 2 * u, _math("l"), direction=outside, dist=6)
        c.label(bob, _math("m"), direction=(1, -0.1), dist=5, clear=0.12)
        body = "a point mass m on a massless rod of length l"
    # the angle, from the downward vertical, positive counter-clockwise
    c.arc_arrow(pivot, 0.78, -90, -90 + angle)
    middle = _unit(-90 + angle / 2)
    c.label(pivot + 0.78 * middle, _math(r"\theta"), direction=middle, dist=4, color=COORD)
    extras = []
    if torque:
        c.arc_arrow(pivot, 0.36, 140, 250, color=FORCE, lw=1.8, head=12)
        c.label(pivot + 0.36 * _unit(195), _math(r"\tau"), direction=_unit(195), dist=4,
                color=FORCE)
        extras.append("a motor torque τ at the pivot, positive counter-clockwise")
    if damping:
        if rigid_body or payload:  # the lengths take the right of the pivot: to its left,
            radius = 0.62 if torque else 0.36  # round the motor's torque if there is one
            c.arc_arrow(pivot, radius, 235, 160, color=FORCE, lw=1.5, head=10)
            c.note(pivot + radius * _unit(197) + (-0.05, 0), r"friction $c\,\dot\theta$",
                   ha="right", va="center", color=FORCE)
        else:
            c.arc_arrow(pivot, 0.36, 18, -38, color=FORCE, lw=1.5, head=10)
            c.note(pivot + (0.46, 0.0), r"friction $c\,\dot\theta$", va="center", color=FORCE)
        extras.append("viscous friction c θ̇ at the pivot, against the motion")
    c.gravity(pivot + (-0.85, -1.0))
    alt = (f"Diagram of a pendulum hanging from a fixed pivot: {body}. The angle θ is measured "
           "from the downward vertical, positive counter-clockwise; gravity g acts downwards"
           + "".join("; " + e for e in extras) + ".")
    return alt


_ARM_POSES = {  # relative joint angles (degrees) and link lengths that draw clearly
    1: ([35.0], [2.2]),
    2: ([30.0, 48.0], [2.0, 1.8]),
    3: ([28.0, 50.0, 62.0], [1.9, 1.5, 1.2]),
}


def _draw_planar_arm(c, n=2, friction=None, tip_force=False, torque=True):
    rel, lengths = _ARM_POSES[n]
    absolute = np.cumsum(rel)
    coms = [0.55 * lengths[0]] + [0.5 * length for length in lengths[1:]]
    joints = [np.zeros(2)]
    for a, length in zip(absolute, lengths):
        joints.append(joints[-1] + length * _unit(a))
    reach_x = max(p[0] for p in joints)
    reach_y = max(p[1] for p in joints)
    half = 0.08                                  # half the width of a link
    c.axes((0, 0), reach_x + 0.9, reach_y + 0.35)
    c.floor_mount(joints[0])
    for i in range(n):
        c.link(joints[i], joints[i + 1], width=2 * half)
    for i in range(n):
        c.joint(joints[i], fixed=(i == 0))
    c.ax.add_patch(Circle(tuple(joints[-1]), 0.035, fc=LINK_EDGE, lw=0, zorder=5))
    for i in range(n):
        k = i + 1
        p0, p1 = joints[i], joints[i + 1]
        u = _unit(absolute[i])
        left = _left(u)
        centre = p0 + coms[i] * u
        c.com(centre)
        # link 1: lengths on its upper side (its angle theta_1 is below it); links 2..n:
        # on the clockwise side, beyond the arc of their angle, which is on that side too
        side = 1.0 if i == 0 else -1.0
        near, far = (0.3, 0.6) if i == 0 else (0.45, 0.78)
        c.dimension(p0, centre, side * near, _math(f"r_{k}"))
        c.dimension(p0, p1, side * far, _math(f"l_{k}"))
        c.label(centre, _math(f"m_{k},\\ I_{k}"), direction=-side * left, dist=5, clear=half)
        # the joint angle: theta_1 from +x, theta_k from the line of link k-1
        base = 0.0 if i == 0 else absolute[i - 1]
        radius = 0.62 if i == 0 else 0.42
        if i > 0:
            c.dashed(p0, p0 + 0.5 * _unit(base))
        mid = _unit(base + rel[i] / 2)
        c.arc_arrow(p0, radius, base, absolute[i])
        c.label(p0 + radius * mid, _math(f"\\theta_{k}"), direction=mid, dist=3, color=COORD)
        if torque:
            if i == 0:
                a0, a1 = 145.0, 228.0
            else:  # below the joint, between link k-1 and the extension of its line
                a0, a1 = absolute[i - 1] + 202, absolute[i - 1] + 280
            c.arc_arrow(p0, 0.28, a0, a1, color=FORCE, lw=1.8, head=11)
            at = _unit((a0 + a1) / 2)
            c.label(p0 + 0.28 * at, _math(f"\\tau_{k}"), direction=at, dist=3, color=FORCE)
    c.gravity((reach_x + 1.15, reach_y))
    notes = []
    if friction in ("viscous", "both"):
        notes.append("viscous " + ", ".join(_math(f"c_{k}") for k in range(1, n + 1)))
    if friction in ("coulomb", "both"):
        notes.append("Coulomb " + ", ".join(_math(f"\\tau_{{C,{k}}}") for k in range(1, n + 1)))
    if notes:
        c.note((0.5, -0.14), "joint friction: " + ";  ".join(notes), va="top")
    extras = []
    if tip_force:
        tip = joints[-1]
        c.force(tip + 0.08 * _unit(60), 0.7 * _unit(60), _math(r"F = (F_x,\ F_y)"),
                direction=(0, 1), dist=3)
        extras.append("a force F = (Fx, Fy) applied at the tip")
    if friction:
        extras.append("friction at each joint ("
                      + {"viscous": "viscous c_i", "coulomb": "Coulomb τ_C,i",
                         "both": "viscous c_i and Coulomb τ_C,i"}[friction] + ")")
    if torque:
        extras.append("a motor torque τ_i at each joint, positive counter-clockwise")
    link_word = "link" if n == 1 else "links"
    joint_word = "a revolute joint" if n == 1 else "revolute joints"
    further = " and ".join(f"θ{k}" for k in range(2, n + 1))
    angles = ("θ1 is measured from the +x axis" if n == 1 else
              f"θ1 is measured from the +x axis and {further} from the line of the previous "
              "link (relative angles)")
    return (f"Diagram of the planar {n}-link arm in a vertical plane: {n} {link_word} on "
            f"{joint_word}, the first at the origin. Link i has length l_i, mass m_i, its "
            f"centre of mass at distance r_i from joint i and moment of inertia I_i about it; "
            f"{angles}, all positive counter-clockwise; gravity g acts along -y"
            + "".join("; " + e for e in extras) + ".")


def _draw_cartesian_pendulum(c):
    angle, length = 38.0, 2.0
    pivot = np.zeros(2)
    u = _unit(-90 + angle)
    bob = pivot + length * u
    c.axes(pivot, 1.95, 0.85, x_from=-1.25, y_from=-2.35)
    # the constraint: the bob stays on the circle of radius l
    arc = [length * _unit(a) for a in np.linspace(-142, -22, 80)]
    c.line(arc, color=CONSTRAINT, lw=1.1, ls=(0, (2, 2)))
    c.label(length * _unit(-136), _math(r"\eta = x^2 + y^2 - l^2 = 0"), direction=_unit(-136),
            dist=4, color=CONSTRAINT)
    c.rod(pivot, bob)
    c.ceiling_mount(pivot, height=0.3, half=0.4)
    c.dashed(bob, (bob[0], 0))
    c.dashed(bob, (0, bob[1]))
    c.label((bob[0], 0), _math("x"), direction=(0, 1), dist=3, color=COORD)
    c.label((0, bob[1]), _math("y"), direction=(-1, 0), dist=4, color=COORD)
    c.label(pivot + length * 0.3 * u, _math("l"), direction=_left(u), dist=5)
    c.mass_point(bob, radius=0.12)
    c.label(bob, _math("m"), direction=(1, -0.1), dist=5, clear=0.12)
    # the rod force on the bob, Psi^T lambda = 2 lambda (x, y): towards the pivot (lambda < 0)
    c.force(bob - 0.16 * u, -0.75 * u, "", color=CONSTRAINT)
    c.label(bob - 0.6 * u, _math(r"\Psi^{\mathsf{T}}\lambda"), direction=-_left(u), dist=6,
            color=CONSTRAINT)
    c.note((0.55, 0.85), "the rod's force on the mass:\n"
           r"$\Psi^{\mathsf{T}}\lambda = 2\lambda\,(x,\ y)$, with $\lambda < 0$",
           color=CONSTRAINT)
    c.gravity(bob + (0.55, -0.2))
    return ("Diagram of the pendulum in Cartesian coordinates: a point mass m at (x, y) on a rod "
            "of length l from a pivot at the origin, x to the right and y up, gravity g along -y. "
            "The constraint η = x² + y² - l² = 0 keeps the mass on the dotted circle of radius l; "
            "the rod's force on the mass, Ψᵀλ = 2λ(x, y), points along the rod towards the pivot "
            "(λ is negative).")


def _four_bar_geometry(l0=2.4, l1=1.1, l2=2.1, l3=2.0, theta=55.0):
    """The pivots O, B, the moving joints A, D and the angles θ, φ1, φ2 (degrees) of a
    crank-rocker in its upper assembly."""
    O, B = np.zeros(2), np.array([l0, 0.0])
    A = l1 * _unit(theta)
    d = np.hypot(*(B - A))
    a = (l2 ** 2 - l3 ** 2 + d ** 2) / (2 * d)
    h = np.sqrt(l2 ** 2 - a ** 2)
    e = (B - A) / d
    D = A + a * e + h * _left(e)
    phi1 = np.degrees(np.arctan2(*(D - A)[::-1]))
    phi2 = np.degrees(np.arctan2(*(D - B)[::-1]))
    return O, A, B, D, theta, phi1, phi2


def _draw_four_bar_linkage(c):
    O, A, B, D, theta, phi1, phi2 = _four_bar_geometry()
    half = 0.065
    for p in (O, B):
        c.floor_mount(p, depth=0.28, half=0.26)
    c.dimension(O, B, -0.55, _math("l_0"), extend=True)
    for p, q in ((O, A), (A, D), (B, D)):
        c.link(p, q, width=2 * half)
    for p, fixed in ((O, True), (A, False), (B, True), (D, False)):
        c.joint(p, fixed=fixed)
    # each link on its left side: its length, and its mass at its centre (a uniform rod's,
    # in the middle)
    for p, q, k, a in ((O, A, "1", theta), (A, D, "2", phi1), (B, D, "3", phi2)):
        side = _left(_unit(a))
        mid = (p + q) / 2
        c.com(mid)
        c.label(p + 0.72 * (q - p), _math(f"l_{k}"), direction=side, dist=4, clear=half,
                color=DIM)
        c.label(mid, _math(f"m_{k}"), direction=side, dist=4, clear=half)
    # the coordinates: absolute angles from +x
    for p, a, name, r, reach in ((O, theta, r"\theta", 0.36, 0.6),
                                 (A, phi1, r"\varphi_1", 0.62, 0.85),
                                 (B, phi2, r"\varphi_2", 0.42, 0.65)):
        c.dashed(p, p + (reach, 0))
        c.arc_arrow(p, r, 0, a)
        mid = _unit(a / 2)
        c.label(p + r * mid, _math(name), direction=mid, dist=3, color=COORD)
    for p, name, d in ((O, "O", (-1, 0.35)), (A, "A", (-0.5, 1)), (B, "B", (-1, 0.35)),
                       (D, "D", (-1, 0.5))):
        c.label(p, _math(name), direction=d, dist=5, clear=0.05, size=NOTE_SIZE + 1)
    # the loop-closure constraint and its multipliers: the pin force at D, cut open
    c.force(D + (0.08, 0), (0.55, 0), _math(r"\lambda_1"), color=CONSTRAINT)
    c.force(D + (0, 0.08), (0, 0.55), _math(r"\lambda_2"), color=CONSTRAINT)
    c.note(D + (0.3, -0.28), "loop closure at $D$:  $\\eta(q) = 0$\n"
           "pin force $(\\lambda_1,\\ \\lambda_2)$ on the coupler,\n"
           "$-(\\lambda_1,\\ \\lambda_2)$ on the rocker", color=CONSTRAINT)
    c.gravity((0.05, D[1] + 0.1))
    return ("Diagram of the four-bar linkage: the ground link of length l0 joins the fixed pivots "
            "O and B; the crank (length l1, mass m1) turns about O at the angle θ, the coupler "
            "(l2, m2) joins the crank's end A to D at the angle φ1, the rocker (l3, m3) turns "
            "about B at the angle φ2, all measured from the +x axis and positive "
            "counter-clockwise; each link's centre of mass is at its middle; gravity g acts "
            "downwards. The loop is cut at D: the two closure constraints η(q) = 0 carry the "
            "multipliers λ1, λ2, the components of the pin force there.")


def _draw_knife_edge(c):
    phi = 32.0
    P = np.array([2.0, 1.15])
    u, n = _unit(phi), _left(_unit(phi))
    c.axes((0, 0), 3.7, 2.55)
    # the blade, seen from above, and its heading
    half = 0.75
    c.link(P - half * u, P + half * u, width=0.12, fill="#c8d2de")
    c.arrow(P + half * u, P + (half + 0.55) * u, color=INK, lw=1.2, head=10)
    c.dashed(P, P + (1.05, 0))
    c.arc_arrow(P, 0.55, 0, phi)
    mid = _unit(phi / 2)
    c.label(P + 0.55 * mid, _math(r"\varphi"), direction=mid, dist=3, color=COORD)
    c.dashed(P, (P[0], 0))
    c.dashed(P, (0, P[1]))
    c.label((P[0], 0), _math("x"), direction=(0, -1), dist=4, color=COORD)
    c.label((0, P[1]), _math("y"), direction=(-1, 0), dist=4, color=COORD)
    c.ax.add_patch(Circle(tuple(P), 0.05, fc=INK, lw=0, zorder=7))
    c.label(P, _math(r"m,\ I"), direction=-n + 0.6 * u, dist=11)
    # no sideways slip: the constraint force lambda along the blade's normal
    c.force(P + 0.1 * n, 0.8 * n, _math(r"\lambda"), color=CONSTRAINT, direction=(-0.3, 1))
    c.note((0.45, 3.3), "top view of a horizontal plane (no gravity in it)")
    c.note((0.45, 3.0), "no sideways slip: "
           r"$-\sin\varphi\,\dot x + \cos\varphi\,\dot y = 0$" "\n"
           "the ground's sideways force: "
           r"$\Psi^{\mathsf{T}}\lambda = \lambda\,(-\sin\varphi,\ \cos\varphi,\ 0)$",
           color=CONSTRAINT)
    return ("Diagram of the knife edge seen from above: a blade of mass m and moment of inertia "
            "I about the vertical axis through its contact point, which is at (x, y); the blade "
            "points along the angle φ from the +x axis, positive counter-clockwise. It may roll "
            "along its heading but not slide sideways, the constraint "
            "-sin φ ẋ + cos φ ẏ = 0; its multiplier λ is the sideways force of the ground, drawn "
            "along the blade's left normal.")


# -- selection ------------------------------------------------------------------------------
# the diagrams by name, each with its options and their defaults (those of the rd.models
# function first, then the drawing's own: torque)
DIAGRAMS = {
    "spring_mass": {"damping": False, "forcing": False},
    "pendulum": {"rigid_body": False, "damping": False, "torque": False},
    "one_link_arm": {"payload": False},
    "planar_arm": {"n": 2, "friction": None, "tip_force": False, "torque": True},
    "cartesian_pendulum": {},
    "four_bar_linkage": {},
    "knife_edge": {},
}
_DRAW = {"spring_mass": _draw_spring_mass, "pendulum": _draw_pendulum,
         "one_link_arm": _draw_pendulum, "planar_arm": _draw_planar_arm,
         "cartesian_pendulum": _draw_cartesian_pendulum,
         "four_bar_linkage": _draw_four_bar_linkage, "knife_edge": _draw_knife_edge}
_TITLES = {
    "spring_mass": lambda o: "the " + ("damped " if o["damping"] else "") + "spring-mass system"
                             + (" with a harmonic force" if o["forcing"] else ""),
    "pendulum": lambda o: ("the one-link arm with a payload" if o.get("payload") else
                           "the one-link arm" if o["torque"] and o["rigid_body"] else
                           "the " + ("damped " if o["damping"] else "")
                           + ("rigid-body " if o["rigid_body"] else "") + "pendulum"
                           + (" with a torque" if o["torque"] else "")),
    "planar_arm": lambda o: f"the planar {o['n']}-link arm"
                            + (" with joint friction" if o["friction"] else "")
                            + (" and a tip force" if o["friction"] and o["tip_force"] else
                               " with a tip force" if o["tip_force"] else ""),
    "cartesian_pendulum": lambda o: "the Cartesian pendulum",
    "four_bar_linkage": lambda o: "the four-bar linkage",
    "knife_edge": lambda o: "the knife edge",
}
_TITLES["one_link_arm"] = _TITLES["pendulum"]

def _resolve(system, options):
    """(name, options) of the diagram that `system` (a name or a tagged model) asks for."""
    from .lagrange import LagrangianSystem

    names = ", ".join(repr(k) for k in DIAGRAMS)
    if isinstance(system, str):
        if system not in DIAGRAMS:
            raise ValueError(f"system must be a model from rd.models or one of {names}; "
                             f"got the name {system!r}")
        name, given = system, {}
    elif isinstance(system, LagrangianSystem):
        kind = getattr(system, "model_kind", None)
        if kind not in DIAGRAMS:
            what = f"was made by rd.models.{kind}" if kind else "carries no rd.models tag"
            raise ValueError(f"there is no diagram of {system.name}: it {what}. diagram draws "
                             f"the systems of rd.models; pass one of them, or a name: {names}")
        name, given = kind, dict(system.model_options)
        for key, value in options.items():
            if key in given and given[key] != value:
                raise ValueError(f"{key}={value!r} contradicts the model, {system.name} "
                                 f"({key}={given[key]!r}); leave {key} out")
    else:
        raise TypeError(f"system must be a LagrangianSystem from rd.models or a name ({names}), "
                        f"got {type(system).__name__}")
    defaults = DIAGRAMS[name]
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        known = ", ".join(defaults) or "none"
        raise ValueError(f"the {name} diagram has no option {unknown[0]!r}; its options: {known}")
    merged = {**defaults, **given, **options}
    _check_options(name, merged)
    return name, merged


def _check_options(name, opts):
    for key in ("damping", "forcing", "rigid_body", "torque", "payload", "tip_force"):
        if key in opts and not isinstance(opts[key], bool):
            raise TypeError(f"{key} must be True or False, got {opts[key]!r}")
    if name == "planar_arm":
        n = opts["n"]
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 3:
            raise ValueError(f"n must be 1, 2 or 3 for a diagram of the planar arm (more links "
                             f"do not fit a readable drawing), got {n!r}")
        opts["n"] = int(n)
        if opts["friction"] not in (None, "viscous", "coulomb", "both"):
            raise ValueError(f"friction must be one of None, 'viscous', 'coulomb', 'both', "
                             f"got {opts['friction']!r}")


def _fit(fig, ax, scale):
    """Limits that hold every artist and label, and the figure size that shows them at `scale`."""
    def extents():
        boxes = [a.get_window_extent(renderer) for a in ax.get_children()
                 if a.get_visible() and a is not ax.patch and hasattr(a, "get_window_extent")
                 and not isinstance(a, matplotlib.axis.Axis) and a not in ax.spines.values()
                 and not (isinstance(a, matplotlib.text.Text) and not a.get_text())]
        boxes = [b for b in boxes if np.all(np.isfinite(b.get_points())) and b.width < 1e5]
        corners = np.vstack([b.get_points() for b in boxes])
        return ax.transData.inverted().transform(corners)

    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    measured_at = None  # the scale the last round measured the labels at
    for rounds in range(3):
        # the first round measures the labels (sized in points) at a guessed scale; once a
        # round keeps the scale it measured at, the next would measure the same: done
        if rounds == 2 and scale == measured_at:
            break
        measured_at = scale
        renderer = fig.canvas.get_renderer()
        pts = extents()
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        margin = 0.08 / scale  # 0.08 inch all round
        lo, hi = lo - margin, hi + margin
        size = (hi - lo) * scale
        shrink = min(1.0, MAX_SIZE[0] / size[0], MAX_SIZE[1] / size[1])
        if shrink < 1.0:
            scale *= shrink
            size = (hi - lo) * scale
        size = np.ceil(size * fig.dpi) / fig.dpi  # whole pixels, the limits to match
        hi = lo + size / scale
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        fig.set_size_inches(*size)
    return fig


def diagram(system, ax=None, **options):
    """The labelled diagram of a system of the course, as a matplotlib Figure.

    Args:
        system: a model from ``rd.models`` (it carries a tag that names it), or
            one of the names in ``DIAGRAMS``: ``"spring_mass"`` (options
            damping, forcing), ``"pendulum"`` (rigid_body, damping, torque: a
            motor torque τ at the pivot), ``"one_link_arm"`` (the pendulum as a
            rigid body with a motor torque τ; payload=True: lecture 3's uniform
            link of length ℓ with a payload m_p at its tip), ``"planar_arm"``
            (n = 1, 2 or 3, friction, tip_force, torque: the joint torques τ_i,
            shown unless torque=False), ``"cartesian_pendulum"``,
            ``"four_bar_linkage"``, ``"knife_edge"``.
        ax: an Axes to draw on; by default a new figure, sized to fit a page.
        **options: the options above. With a model, its own options are taken
            from it; only the drawing options (torque) may be added.

    Returns the Figure (a ``Diagram`` when it is new); ``fig.robodyn_alt`` holds
    sentences that describe the diagram (alt text for the course pages) and
    ``fig.robodyn_system`` names the system drawn.

    Example:
        >>> import robodyn as rd
        >>> fig = rd.plotting.diagram(rd.models.pendulum(rigid_body=True), torque=True)
        >>> fig.dpi >= 150
        True
        >>> fig = rd.plotting.diagram("spring_mass", damping=True)
        >>> "damper" in fig.robodyn_alt
        True
    """
    name, opts = _resolve(system, options)
    draw = _DRAW[name]
    if name == "one_link_arm":
        opts = {"rigid_body": not opts["payload"], "damping": False, "torque": True,
                "payload": opts["payload"]}
    if ax is None:
        fig = Diagram(figsize=MAX_SIZE, dpi=COURSE_DPI)
        FigureCanvasAgg(fig)  # a canvas that can measure text; not registered with pyplot
        target = fig.add_axes((0, 0, 1, 1))
    elif isinstance(ax, matplotlib.axes.Axes):
        fig, target = ax.figure, ax
    else:
        raise TypeError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
    target.set_axis_off()
    target.set_aspect("equal", adjustable="box" if ax is None else "datalim")
    alt = draw(_Canvas(target), **opts)
    if ax is None:
        _fit(fig, target, SCALE)
    else:
        target.margins(0.08)
        target.autoscale_view()
    fig.robodyn_alt = alt
    fig.robodyn_system = _TITLES[name](opts)
    return fig
