"""Arms in space: rotations, Denavit–Hartenberg frames, velocity propagation, inertia tensors.

The pieces `models.serial_arm` is built from, each usable on its own:

* rotations `rot_x`, `rot_y`, `rot_z`, the cross-product matrix `skew`;
* the frame of one link, `dh_transform`, in the standard convention (Spong, Corke:
  Rz(θ) Tz(d) Tx(a) Rx(α)) or the modified one (Craig: Rx(α) Tx(a) Rz(θ) Tz(d)), and the
  chain of them, `forward_kinematics`;
* `propagate_velocities`: the angular velocity ω_i and the velocity v_i of the origin of
  each link frame, written in that frame, link by link from the base; a revolute joint adds
  q̇ about its axis to ω, a prismatic one adds q̇ along its axis to v;
* `kinetic_energy`: ½ m v_c·v_c + ½ ωᵀ R I Rᵀ ω of a rigid body whose inertia matrix I
  about its centre of mass is constant in its own frame (R turns that frame to the base);
* `SerialArm`, the LagrangianSystem of a chain, with M, C, G in closed form, collected by
  parameter; `mass_matrix_from_jacobians`, M = Σ (m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω), the
  second route to the same M;
* recursive Newton–Euler in space, symbolic (`rnea_symbolic`) and numeric (`ArmModel`,
  what ``arm.numeric(params)`` returns: the recursions recorded once as straight-line code,
  O(n) per sample and vectorized over samples), the independent cross-check of
  Lagrange–Euler;
* pictures: `draw_arm` (the arm in 3-D with its link frames), `animate_arm` (a simulated
  motion) and `explore_arm` (joint sliders; the pose, G and M follow). matplotlib and
  ipywidgets are loaded only for them.

Layers: the symbolic part uses lagrange only; the numeric and picture parts load
robodyn.numeric, robodyn.animation and robodyn.widgets on first use (as
LagrangianSystem.numeric does), so importing this module loads no layer above it.

Example:
    >>> import sympy as sp
    >>> from robodyn import spatial
    >>> spatial.dh_transform(0, sp.pi / 2, 0, 0)
    Matrix([
    [1, 0,  0, 0],
    [0, 0, -1, 0],
    [0, 1,  0, 0],
    [0, 0,  0, 1]])
"""

from __future__ import annotations

import functools
import math
import numbers

import numpy as np
import sympy as sp
from sympy.core.add import _unevaluated_Add
from sympy.core.mul import _unevaluated_Mul

from .lagrange import LagrangianSystem, dynamicsymbols, t

# the one-state machinery of numeric.py, the same for an arm: its generated-code names,
# state readers, Cholesky lines, the tests of t, and _NOT_FAST, what generated code raises
# where it is not given one state of plain floats (or the numbers leave a domain)
from .numeric import (
    _BIG,
    _MATH_NAMES,
    _NOT_FAST,
    _TIMES,
    _array,
    _check_plain,
    _read_state,
    _solve_lines,
)

__all__ = ["rot_x", "rot_y", "rot_z", "skew", "dh_transform", "forward_kinematics",
           "propagate_velocities", "kinetic_energy", "inertia_matrix", "SerialArm",
           "serial_arm", "mass_matrix_from_jacobians", "rnea_symbolic", "link_parameter_names",
           "arm_geometry", "draw_arm", "animate_arm", "explore_arm", "ArmExplorer",
           "CONVENTIONS", "INERTIAL_NAMES"]

CONVENTIONS = ("standard", "modified")
INERTIAL_NAMES = ("m", "cx", "cy", "cz", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
"""The ten parameters of link i, each followed by i: mass, centre of mass in frame i, and
the entries of the inertia matrix about the centre of mass, in frame i."""

_HALF_PI = math.pi / 2


# -- rotations and frames ---------------------------------------------------------------------

def _exact(value):
    """A number as sympy sees it; a float within 1e-12 of a multiple of π/2 becomes that
    multiple (so cos(π/2) is 0, not 6e-17, and the equations stay exact and short)."""
    if isinstance(value, sp.Basic):
        if isinstance(value, sp.Float):
            value = float(value)
        else:
            return value
    if isinstance(value, (float, np.floating)):
        k = round(float(value) / _HALF_PI)
        if abs(float(value) - k * _HALF_PI) <= 1e-12:
            return sp.pi * sp.Rational(k, 2)
        return sp.Float(float(value))
    return sp.sympify(value)


def rot_x(angle):
    """The rotation by `angle` about the x axis, a 3x3 sympy Matrix.

    Example:
        >>> rot_x(sp.pi / 2)
        Matrix([
        [1, 0,  0],
        [0, 0, -1],
        [0, 1,  0]])
    """
    c, s = sp.cos(_exact(angle)), sp.sin(_exact(angle))
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(angle):
    """The rotation by `angle` about the y axis, a 3x3 sympy Matrix.

    Example:
        >>> rot_y(sp.Symbol('b'))[0, :]
        Matrix([[cos(b), 0, sin(b)]])
    """
    c, s = sp.cos(_exact(angle)), sp.sin(_exact(angle))
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(angle):
    """The rotation by `angle` about the z axis, a 3x3 sympy Matrix.

    Example:
        >>> rot_z(sp.Symbol('q'))[:2, :2]
        Matrix([
        [cos(q), -sin(q)],
        [sin(q),  cos(q)]])
    """
    c, s = sp.cos(_exact(angle)), sp.sin(_exact(angle))
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def skew(v):
    """The matrix [v×] with [v×] u = v × u.

    Example:
        >>> skew([1, 2, 3]) * sp.Matrix([0, 0, 1])
        Matrix([
        [ 2],
        [-1],
        [ 0]])
    """
    x, y, z = (sp.sympify(e) for e in v)
    return sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def _homogeneous(R, p):
    T = sp.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def _check_convention(convention):
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be 'standard' (Spong, Corke: Rz Tz Tx Rx) or "
                         f"'modified' (Craig: Rx Tx Rz Tz), got {convention!r}")
    return convention


def _link_geometry(a, alpha, d, theta, convention):
    """(R, p) of one link: the rotation and origin of frame i in frame i-1."""
    a, alpha, d, theta = (_exact(x) for x in (a, alpha, d, theta))
    ca, sa = sp.cos(alpha), sp.sin(alpha)
    ct, st = sp.cos(theta), sp.sin(theta)
    if convention == "standard":  # Rz(θ) Tz(d) Tx(a) Rx(α)
        R = sp.Matrix([[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0, sa, ca]])
        p = sp.Matrix([a * ct, a * st, d])
    else:  # Rx(α) Tx(a) Rz(θ) Tz(d)
        R = sp.Matrix([[ct, -st, 0], [st * ca, ct * ca, -sa], [st * sa, ct * sa, ca]])
        p = sp.Matrix([a, -sa * d, ca * d])
    return R, p


def dh_transform(a, alpha, d, theta, convention="standard"):
    """The homogeneous transform of frame i in frame i-1 from one row of DH parameters.

    "standard" is Rz(θ) Tz(d) Tx(a) Rx(α) (Spong, Corke), "modified" Rx(α) Tx(a) Rz(θ) Tz(d)
    (Craig). Floats within 1e-12 of a multiple of π/2 in α and θ count as that multiple.

    Example:
        >>> q, a = sp.symbols('q a')
        >>> dh_transform(a, 0, 0, q)[:3, 3].T
        Matrix([[a*cos(q), a*sin(q), 0]])
        >>> dh_transform(a, 0, 0, q, convention="modified")[:3, 3].T
        Matrix([[a, 0, 0]])
    """
    R, p = _link_geometry(a, alpha, d, theta, _check_convention(convention))
    return _homogeneous(R, p)


def forward_kinematics(transforms):
    """The frames of a chain in the base frame: [T_00 = I, T_01, T_01 T_12, ...].

    Example:
        >>> q1, q2 = sp.symbols('q1 q2')
        >>> T = forward_kinematics([dh_transform(1, 0, 0, q1), dh_transform(1, 0, 0, q2)])
        >>> sp.simplify(T[2][0, 3])
        cos(q1) + cos(q1 + q2)
    """
    frames = [sp.eye(4)]
    for A in transforms:
        frames.append(_expand_matrix(frames[-1] * A))
    return frames


def _expand_matrix(A):
    return A.applyfunc(sp.expand)


# -- the trigonometric normal form of an expression ------------------------------------------

def _reduce_squares(expr, use="cos"):
    """expr expanded, with every sin(x)**k, k >= 2, written through cos(x) (use="cos"), or
    every cos(x)**k through sin(x) (use="sin"), by sin² + cos² = 1.

    With use="cos" the result is a polynomial in which no sine appears squared: a normal
    form, so two expressions equal by that identity reduce to the same one (what is zero
    reduces to 0). Cheap: term by term, no simplify.
    """
    expr = sp.expand(expr)
    kind, other = (sp.sin, sp.cos) if use == "cos" else (sp.cos, sp.sin)
    while True:
        changed, out = False, []
        for term in sp.Add.make_args(expr):
            factors = []
            touched = False
            for factor in sp.Mul.make_args(term):
                base, exp = factor.as_base_exp()
                if isinstance(base, kind) and exp.is_Integer and exp >= 2:
                    k = int(exp)
                    factors.append(base ** (k % 2) * (1 - other(base.args[0]) ** 2) ** (k // 2))
                    touched = True
                else:
                    factors.append(factor)
            if touched:
                changed = True
                out.append(sp.expand(sp.Mul(*factors)))
            else:
                out.append(term)
        expr = sp.Add(*out)
        if not changed:
            return expr


# -- velocity propagation ----------------------------------------------------------------------

def _cross(a, b):
    return sp.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                      a[0] * b[1] - a[1] * b[0]])


def _rotate_back(R, v):
    """Rᵀ v, expanded and reduced by sin² = 1 - cos²."""
    return (R.T * v).applyfunc(_reduce_squares)


def propagate_velocities(geometry, joints, rates, convention="standard"):
    """ω_i and v_i (the velocity of the origin of frame i), both written in frame i.

    Args:
        geometry: [(R_i, p_i)]: the rotation and origin of frame i in frame i-1, per link
            (the upper part of each `dh_transform`).
        joints: "R"/"P" per link; rates: q̇_i per link (symbols, or anything sympy
            multiplies).
        convention: where joint i sits: "standard", about or along z_{i-1} at the origin of
            frame i-1; "modified", about or along z_i at the origin of frame i.

    Returns [(ω_i, v_i)], each a 3x1 Matrix, linear in the rates:
    standard  ω_i = R_iᵀ (ω_{i-1} + q̇_i z)  [R],   v_i = R_iᵀ (v_{i-1} + ω'_i × p_i + q̇_i z [P]);
    modified  ω_i = R_iᵀ ω_{i-1} + q̇_i z   [R],   v_i = R_iᵀ (v_{i-1} + ω_{i-1} × p_i) + q̇_i z [P],
    with ω'_i = ω_{i-1} + q̇_i z the angular velocity of link i in frame i-1.

    Example:
        >>> q, l, qd = sp.symbols('q l qd')
        >>> (w, v), = propagate_velocities([(rot_z(q), sp.Matrix([l*sp.cos(q), l*sp.sin(q), 0]))],
        ...                                "R", [qd])
        >>> w.T, v.T
        (Matrix([[0, 0, qd]]), Matrix([[0, l*qd, 0]]))
    """
    _check_convention(convention)
    z = sp.Matrix([0, 0, 1])
    w, v = sp.zeros(3, 1), sp.zeros(3, 1)
    out = []
    for (R, p), kind, rate in zip(geometry, joints, rates, strict=True):
        if convention == "standard":
            w_here = w + rate * z if kind == "R" else w
            v_here = v + _cross(w_here, p) + (rate * z if kind == "P" else sp.zeros(3, 1))
            w, v = _rotate_back(R, w_here), _rotate_back(R, v_here)
        else:
            v = _rotate_back(R, v + _cross(w, p)) + (rate * z if kind == "P" else sp.zeros(3, 1))
            w = _rotate_back(R, w) + (rate * z if kind == "R" else sp.zeros(3, 1))
        out.append((w, v))
    return out


def kinetic_energy(m, v_c, omega, inertia, R=None):
    """½ m v_c·v_c + ½ ωᵀ R I Rᵀ ω: the kinetic energy of a rigid body.

    v_c is the velocity of its centre of mass and ω its angular velocity, both in the base
    frame; I its inertia matrix about the centre of mass in its own frame, which R turns to
    the base (R I Rᵀ is the inertia matrix in the base frame: it turns with the body). With
    R = None, ω and I are taken in the same frame (the body's).

    Example:
        >>> m, w, I = sp.symbols('m w I')
        >>> kinetic_energy(m, [0, 0, 0], [0, 0, w], sp.diag(0, 0, I), rot_z(sp.Symbol('q')))
        I*w**2/2
    """
    v_c, omega = sp.Matrix(v_c), sp.Matrix(omega)
    inertia = sp.Matrix(inertia)
    world = inertia if R is None else R * inertia * R.T
    return sp.expand(m * v_c.dot(v_c) / 2 + (omega.T * world * omega)[0] / 2)


def inertia_matrix(Ixx, Iyy, Izz, Ixy, Ixz, Iyz):
    """The symmetric 3x3 inertia matrix from its entries (Ixy is the (x, y) entry).

    Example:
        >>> inertia_matrix(1, 2, 3, 0, 0, 0)
        Matrix([
        [1, 0, 0],
        [0, 2, 0],
        [0, 0, 3]])
    """
    return sp.Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])


def link_parameter_names(n):
    """The 10 n + 1 inertial parameter names of an n-link serial arm, in order.

    Example:
        >>> link_parameter_names(1)
        ['m1', 'cx1', 'cy1', 'cz1', 'Ixx1', 'Iyy1', 'Izz1', 'Ixy1', 'Ixz1', 'Iyz1', 'g']
    """
    return [f"{k}{i}" for i in range(1, n + 1) for k in INERTIAL_NAMES] + ["g"]


# -- the serial arm ---------------------------------------------------------------------------

def _check_joints(joints):
    if not isinstance(joints, str):
        raise ValueError(f"joints must be a string of R (revolute) and P (prismatic), one "
                         f"letter per DH row, e.g. 'RRP', got {joints!r}")
    if not joints:
        raise ValueError("joints is empty: an arm needs at least one joint")
    for k, letter in enumerate(joints):
        if letter not in "RP":
            raise ValueError(f"joints has the letter {letter!r} at position {k + 1} "
                             f"({joints!r}); each joint is R (revolute) or P (prismatic)")
    return joints


def _check_entry(value, where):
    if isinstance(value, bool) or isinstance(value, str):
        raise ValueError(f"{where} must be a number or a sympy expression, got {value!r}")
    if isinstance(value, (numbers.Real, np.floating, np.integer)):
        if not math.isfinite(float(value)):
            raise ValueError(f"{where} must be finite, got {value!r}")
        return _exact(value)
    if not isinstance(value, sp.Expr):
        raise ValueError(f"{where} must be a number or a sympy expression, got "
                         f"{type(value).__name__} {value!r}")
    if value.has(t) or value.atoms(sp.Derivative) or \
            value.atoms(sp.core.function.AppliedUndef):
        raise ValueError(f"{where} = {value} depends on time: a DH entry is a constant; the "
                         "joint coordinate is added to theta (R) or d (P) by serial_arm")
    if value.has(sp.nan, sp.zoo, sp.oo, -sp.oo) or value.has(sp.I):
        raise ValueError(f"{where} must be a finite real value, got {value}")
    return _exact(value)


def _check_dh(dh, joints):
    if isinstance(dh, sp.MatrixBase):
        dh = dh.tolist()
    if isinstance(dh, np.ndarray):
        dh = dh.tolist()
    if not isinstance(dh, (list, tuple)):
        raise ValueError(f"dh must be a list of rows (a, alpha, d, theta), one per link, got "
                         f"{type(dh).__name__}")
    if len(dh) != len(joints):
        raise ValueError(f"dh has {len(dh)} row{'s' if len(dh) != 1 else ''} but joints "
                         f"{joints!r} has {len(joints)} letter{'s' if len(joints) != 1 else ''}: "
                         "give one DH row per joint")
    rows = []
    for i, row in enumerate(dh, start=1):
        if isinstance(row, sp.MatrixBase):
            row = list(row)
        if not isinstance(row, (list, tuple, np.ndarray)) or len(row) != 4:
            size = f"{len(row)} entries" if hasattr(row, "__len__") else repr(row)
            raise ValueError(f"dh row {i} must have four entries (a, alpha, d, theta), "
                             f"got {size}")
        rows.append(tuple(_check_entry(x, f"dh row {i} {name}")
                          for x, name in zip(row, ("a", "alpha", "d", "theta"), strict=True)))
    return rows


def _check_gravity(gravity):
    try:
        vec = [sp.sympify(x, strict=True) for x in gravity]
    except (TypeError, sp.SympifyError):
        raise ValueError(f"gravity must be a 3-vector (the direction of gravity in the base "
                         f"frame), got {gravity!r}") from None
    if len(vec) != 3 or not all(isinstance(x, sp.Expr) and x.is_number and x.is_real
                                for x in vec):
        raise ValueError(f"gravity must be a 3-vector of real numbers (the direction of "
                         f"gravity in the base frame), got {gravity!r}")
    vec = [_exact(float(x)) if isinstance(x, sp.Float) else sp.nsimplify(x) for x in vec]
    vec = sp.Matrix(vec)
    size = sp.sqrt(vec.dot(vec))
    if size == 0:
        raise ValueError(f"gravity must not be zero: it gives the direction of gravity, e.g. "
                         f"(0, 0, -1); got {tuple(gravity)}")
    return (vec / size).applyfunc(sp.nsimplify if all(x.is_Rational for x in vec) else
                                  sp.sympify)


# -- exact polynomial algebra in the sines and cosines of the joint angles -------------------
#
# Every quantity of a serial arm (frames, velocity columns, M, G, the Christoffel symbols) is
# a polynomial in the sines and cosines of its angles, the prismatic coordinates and the
# symbolic DH lengths, with rational coefficients. sympy's sparse polynomial rings multiply
# and differentiate such polynomials an order of magnitude faster than expression trees are
# expanded, and reduction by sin² = 1 - cos² (a Groebner basis: each pair has its own
# variables) gives a normal form: what is identically zero becomes 0 exactly.

_LUMPED = ("m", "mcx", "mcy", "mcz", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
_SUM = (-1, "m")  # the key of a polynomial that has the numeric parameters in already
"""The ten parameters in which M is linear: mass, first moments m c, and the inertia
matrix about the origin of the link frame, I_o = I_c + m (|c|² 1 - c cᵀ)."""


def _rational(x):
    """A number as an exact rational (a float by its shortest decimal), or None if it is
    irrational (an exact sqrt(2)/2, say)."""
    x = sp.sympify(x)
    if x.is_Rational:
        return x
    if isinstance(x, sp.Float):
        return sp.Rational(repr(float(x)))
    value = sp.nsimplify(x)
    return value if value.is_Rational else None


class _Algebra:
    """The polynomial ring of one arm and the conversions to and from sympy expressions."""

    def __init__(self, rows, joints, q, qd, convention="standard"):
        from sympy.polys.domains import QQ
        from sympy.polys.rings import ring

        self.floats = any(isinstance(x, sp.Float) or (isinstance(x, sp.Expr) and x.atoms(sp.Float))
                          for row in rows for x in row)
        self.q, self.qd = q, qd
        pairs = {}  # argument -> index of its (sin, cos) pair
        lengths = []
        self._angles = []  # per link: (θ spec, α spec)
        for (a, alpha, d, theta), kind, qi in zip(rows, joints, q, strict=True):
            specs = []
            for angle, joint in ((theta, qi if kind == "R" else None), (alpha, None)):
                specs.append(self._angle_spec(angle, joint, pairs))
            self._angles.append(tuple(specs))
            lengths += [a, d]
        length_symbols = sorted(set().union(*(sp.sympify(x).free_symbols for x in lengths)),
                                key=lambda s: s.name)
        # runs of parallel revolute joints: their sums of angles get pairs of their own, for
        # the display (a2 cos q2 + a3 cos(q2 + q3) is shorter than its expansion)
        self._groups = self._parallel_runs(rows, joints, q, convention, pairs)
        for run in self._groups:
            for k in range(2, len(run) + 1):
                pairs.setdefault(sp.Add(*(q[i] for i in run[:k])), len(pairs))
        self.pair_args = list(pairs)
        self._prismatic = [i for i, kind in enumerate(joints) if kind == "P"]
        gens = [sp.Dummy(f"{f}{k}") for k in range(len(pairs)) for f in ("s", "c")]
        gens += [sp.Dummy(f"Q{i}") for i in self._prismatic]
        gens += [sp.Dummy(f"V{i}") for i in range(len(q))] + length_symbols
        self.ring, *self.gens = ring(gens, QQ)
        G = self.gens
        npairs = len(pairs)
        self.sin = [G[2 * k] for k in range(npairs)]
        self.cos = [G[2 * k + 1] for k in range(npairs)]
        self.Q = {i: G[2 * npairs + k] for k, i in enumerate(self._prismatic)}
        self.V = G[2 * npairs + len(self._prismatic):2 * npairs + len(self._prismatic) + len(q)]
        self.symbols = dict(zip(length_symbols, G[len(G) - len(length_symbols):], strict=True))
        # what each generator stands for, to turn polynomials back into expressions
        image = []
        for arg in self.pair_args:
            image += [sp.sin(arg), sp.cos(arg)]
        image += [q[i] for i in self._prismatic] + list(qd) + length_symbols
        self._image = image
        self._powers, self._numbers = {}, {}
        self._pair_of_joint = {}
        for i, (spec, _) in enumerate(self._angles):
            if joints[i] == "R":
                self._pair_of_joint[i] = spec[1]
        # q_b = φ_b - φ_a for consecutive members a, b of a run (φ the sums of angles)
        self._to_sums = []
        for run in self._groups:
            phi = [pairs[q[run[0]]]] + [pairs[sp.Add(*(q[i] for i in run[:k]))]
                                        for k in range(2, len(run) + 1)]
            for a, b, joint in zip(phi, phi[1:], run[1:]):
                cb, sb, ca, sa = self.cos[b], self.sin[b], self.cos[a], self.sin[a]
                k = pairs[q[joint]]
                self._to_sums += [(self.cos[k], cb * ca + sb * sa),
                                  (self.sin[k], sb * ca - cb * sa)]

    @staticmethod
    def _parallel_runs(rows, joints, q, convention, pairs):
        """Maximal runs (two or more) of consecutive revolute joints with parallel axes
        (twist exactly 0 between them) whose angles are plain q_i (+ quarter turns)."""
        runs, run = [], []
        for i, kind in enumerate(joints):
            plain = kind == "R" and (_exact(rows[i][3]) / (sp.pi / 2)).is_Integer
            if not plain:
                if len(run) > 1:
                    runs.append(run)
                run = []
                continue
            if run:
                twist = rows[run[-1]][1] if convention == "standard" else rows[i][1]
                if _exact(twist) != 0:
                    if len(run) > 1:
                        runs.append(run)
                    run = []
            run.append(i)
        if len(run) > 1:
            runs.append(run)
        return runs

    @staticmethod
    def _angle_spec(angle, joint, pairs):
        """How cos and sin of one angle (plus the joint coordinate, for a revolute joint) are
        written: ("number", cos, sin), ("pair", k, quarter turns) for the pair k of
        generators, or ("offset", k, (cos θ0, sin θ0)) for q + θ0 with a float θ0."""
        angle = _exact(angle)
        if joint is None:
            c, s = _rational(sp.cos(angle)), _rational(sp.sin(angle))
            if c is not None and s is not None and not angle.free_symbols:
                return ("number", c, s)
            return ("pair", pairs.setdefault(angle, len(pairs)), 0)
        turns = angle / (sp.pi / 2)
        if turns.is_Integer:  # q + kπ/2: k quarter turns of (cos q, sin q)
            return ("pair", pairs.setdefault(joint, len(pairs)), int(turns) % 4)
        if isinstance(angle, sp.Float):
            offset = (_rational(sp.cos(angle)), _rational(sp.sin(angle)))
            return ("offset", pairs.setdefault(joint, len(pairs)), offset)
        return ("pair", pairs.setdefault(joint + angle, len(pairs)), 0)

    def trig(self, spec):
        """(cos, sin) of an angle as ring elements."""
        kind, k, extra = spec
        R = self.ring
        if kind == "number":
            return R(k), R(extra)
        c, s = self.cos[k], self.sin[k]
        if kind == "offset":  # cos(q + θ0) = cos q cos θ0 - sin q sin θ0
            c0, s0 = extra
            return c * c0 - s * s0, s * c0 + c * s0
        return [(c, s), (-s, c), (-c, -s), (s, -c)][extra]

    def poly(self, expr):
        """An expression in the DH length symbols (and numbers) as a ring element."""
        expr = sp.sympify(expr)
        if expr.is_Number:
            return self.ring(_rational(expr))
        value = expr.xreplace({f: _rational(f) for f in expr.atoms(sp.Float)})
        try:
            return self.ring.from_expr(value)
        except (ValueError, sp.PolynomialError, sp.CoercionFailed) as error:
            raise ValueError(f"a DH length {expr} is not a polynomial in its symbols: "
                             "write a and d as polynomials (e.g. l1/2) or as single "
                             "symbols") from error

    # -- normal form, derivatives, conversion ---------------------------------------------
    def reduce(self, p, use="cos", pairs=None):
        """p with sin² (use='cos') or cos² (use='sin') replaced by 1 - the other, repeatedly,
        for the listed pairs (default: all): with use='cos' for all pairs, the normal form
        modulo sin² + cos² = 1."""
        npairs = len(self.pair_args)
        if npairs == 0 or not p:
            return p
        drop, keep = (0, 1) if use == "cos" else (1, 0)
        which = range(npairs) if pairs is None else pairs
        out, stack = {}, list(p.items())
        while stack:
            mon, coeff = stack.pop()
            for k in which:
                i, j = 2 * k + drop, 2 * k + keep
                if mon[i] >= 2:
                    m1 = list(mon)
                    m1[i] -= 2
                    m2 = list(m1)
                    m2[j] += 2
                    stack.append((tuple(m1), coeff))
                    stack.append((tuple(m2), -coeff))
                    break
            else:
                out[mon] = out.get(mon, 0) + coeff
        return self.ring.from_dict({m: c for m, c in out.items() if c})

    def shortest(self, p):
        """p with each pair, one after the other, in whichever of its cos and sin forms
        gives fewer terms (s5² c6² rather than c6² - c5² c6²): the same value."""
        for k in range(len(self.pair_args)):
            alt = self.reduce(p, use="sin", pairs=[k])
            if len(alt) < len(p):
                p = alt
        return p

    @functools.cached_property
    def image_sizes(self):
        """What writing each generator costs in an expression: its operations, plus the
        multiplication that takes it into a product (Horner's rule weighs factors by it)."""
        return [sp.count_ops(x) + 1 for x in self._image]

    def display_form(self, p):
        """p in whichever of its cos and sin forms has fewest terms (`shortest`), and in sums
        of angles of parallel joints if that has fewer still: the same value."""
        p = self.shortest(p)
        if self._to_sums:
            alt = self.shortest(self.reduce(p.compose(self._to_sums)))
            if len(alt) < len(p):
                p = alt
        return p

    def diff(self, p, i):
        """∂p/∂q_i: the chain rule through cos and sin of joint i's angle, or the prismatic
        coordinate itself."""
        if i in self.Q:
            return p.diff(self.Q[i])
        k = self._pair_of_joint.get(i)
        if k is None:
            return self.ring.zero
        s, c = self.sin[k], self.cos[k]
        return self.reduce(p.diff(s) * c - p.diff(c) * s)

    def _number(self, c):
        if c not in self._numbers:
            value = sp.Rational(int(c.numerator), int(c.denominator))
            if self.floats and not value.is_Integer:
                value = sp.Float(value)
            self._numbers[c] = value
        return self._numbers[c]

    def expr(self, p, shortest=True):
        """A ring element as an expression, its common monomial (and, for exact arms, its
        rational content) taken out; with `shortest`, in whichever of its cos and sin normal
        forms has fewer terms."""
        if not p:
            return sp.S.Zero
        if shortest:
            p = self.display_form(p)
        monomials = list(p.keys())
        common = tuple(min(e) for e in zip(*monomials))
        coeffs = list(p.values())
        if self.floats or len(coeffs) == 1:
            content = sp.S.One
        else:
            num = math.gcd(*(int(c.numerator) for c in coeffs))
            den = math.lcm(*(int(c.denominator) for c in coeffs))
            content = sp.Rational(num, den)
            if coeffs[0] < 0:
                content = -content
        terms = []
        for mon, c in p.items():
            factors = [self._power(k, e - e0) for k, (e, e0) in enumerate(zip(mon, common))
                       if e > e0]
            number = self._number(c) / content
            terms.append(_unevaluated_Mul(number, *factors) if number != 1 or not factors
                         else (factors[0] if len(factors) == 1 else _unevaluated_Mul(*factors)))
        outside = [self._power(k, e) for k, e in enumerate(common) if e]
        inner = terms[0] if len(terms) == 1 else _unevaluated_Add(*terms)
        return sp.Mul(content, *outside, inner)

    def _power(self, k, e):
        """image[k]**e, made once."""
        key = (k, e)
        if key not in self._powers:
            self._powers[key] = self._image[k] ** e
        return self._powers[key]


def _product(*factors):
    """The factors multiplied, ones left out; a number times a sum is kept as it is (sympy
    would multiply the number out, 2*(a + b) -> 2*a + 2*b, and undo the factoring)."""
    factors = [f for f in factors if f != 1]
    if not factors:
        return sp.S.One
    if len(factors) == 1:
        return factors[0]
    if len(factors) == 2 and factors[0].is_Number and factors[1].is_Add:
        return _unevaluated_Mul(*factors)
    return sp.Mul(*factors)


def _replace_squares(terms, i, j):
    """{monomial: coefficient} with x_i² replaced by 1 - x_j², repeatedly."""
    out, stack = {}, list(terms.items())
    while stack:
        mon, c = stack.pop()
        if mon[i] >= 2:
            rest = mon[:i] + (mon[i] - 2,) + mon[i + 1:]
            stack += [(rest, c), (rest[:j] + (rest[j] + 2,) + rest[j + 1:], -c)]
        else:
            out[mon] = out.get(mon, 0) + c
    return {m: c for m, c in out.items() if c}


class _Horner:
    """Σ β_k p_k (β_k sums of parameters, p_k polynomials of the ring) as one expression,
    nested by Horner's rule: the factor that recurs most in the terms (a sine or cosine, a
    DH length, a β, a number), weighed by its size, is taken out of the terms that have it,
    and so on in each part. An entry of M then reads (Iyy3 + a3² m3 + ...) cos(q2 + q3) +
    ... rather than each β times its own polynomial, in which the same sines and cosines
    recur. Exact: the terms are only regrouped. A factor is taken out only where that
    saves at least `least` operations, so that a small entry stays collected by parameter,
    as it is written by hand."""

    def __init__(self, alg, betas, least=3):
        self.alg, self.least = alg, least
        self.width = len(alg._image)
        self.images = list(alg._image) + list(betas)
        self.sizes = alg.image_sizes + [sp.count_ops(x) + 1 for x in betas]
        self._powers, self._memo = {}, {}

    def expr(self, polys):
        """Σ β_k polys[k], nested."""
        count = len(polys)
        terms = {(*mon, *(int(j == k) for j in range(count))): c
                 for k, p in enumerate(polys) for mon, c in p.items()}
        return self._nest(terms) if terms else sp.S.Zero

    def _power(self, k, e):
        if k < self.width:
            return self.alg._power(k, e)
        if (k, e) not in self._powers:
            self._powers[k, e] = self.images[k] ** e
        return self._powers[k, e]

    def _term(self, mon, c):
        factors = [self._power(k, e) for k, e in enumerate(mon) if e]
        if c == 1 or c == -1:
            value = _product(*factors)
            return value if c == 1 else -value
        return _product(self.alg._number(c), *factors)

    def _nest(self, terms):
        """The terms in their shorter trigonometric form, their common monomial and their
        rational content (for an arm with decimal lengths, a whole number only) taken out,
        the rest nested."""
        key = frozenset(terms.items())
        if key in self._memo:
            return self._memo[key]
        if len(terms) == 1:
            (mon, c), = terms.items()
            value = self._term(mon, c)
        else:
            terms = self._shortest(terms)
            common = tuple(min(e) for e in zip(*terms))
            terms = {tuple(a - b for a, b in zip(m, common)): c for m, c in terms.items()}
            content = self.alg.ring.domain.one
            coeffs = list(terms.values())
            if not self.alg.floats or all(c.denominator == 1 for c in coeffs):
                content = self.alg.ring.domain(math.gcd(*(int(c.numerator) for c in coeffs)),
                                               math.lcm(*(int(c.denominator) for c in coeffs)))
                if all(c < 0 for c in coeffs):
                    content = -content
                terms = {m: c / content for m, c in terms.items()}
            outside = [self._power(k, e) for k, e in enumerate(common) if e]
            value = _product(self.alg._number(content), *outside, self._inner(terms))
        self._memo[key] = value
        return value

    def _shortest(self, terms):
        """The terms with sin² = 1 - cos² or cos² = 1 - sin² of a pair used where that
        gives fewer terms (a part of an entry may be shorter in the other form)."""
        for k in range(len(self.alg.pair_args)):
            for drop in (2 * k, 2 * k + 1):
                alt = _replace_squares(terms, drop, drop ^ 1)
                if len(alt) < len(terms):
                    terms = alt
        return terms

    def _inner(self, terms):
        if len(terms) == 1:
            (mon, c), = terms.items()
            return self._term(mon, c)
        best = self._best(terms)
        if best is None:
            return sp.Add(*(self._term(m, c) for m, c in terms.items()))
        kind, x = best
        inside, rest = {}, {}
        if kind == "factor":
            for m, c in terms.items():
                if m[x]:
                    inside[m[:x] + (m[x] - 1,) + m[x + 1:]] = c
                else:
                    rest[m] = c
            part = _product(self._power(x, 1), self._nest(inside))
        else:  # a number, with the sign most of its terms have
            negative = 2 * sum(1 for c in terms.values() if c == -x) > sum(
                1 for c in terms.values() if abs(c) == x)
            x = -x if negative else x
            for m, c in terms.items():
                if abs(c) == abs(x):
                    inside[m] = c / x
                else:
                    rest[m] = c
            part = _product(self.alg._number(x), self._nest(inside))
        return sp.Add(part, self._nest(rest)) if rest else part

    def _best(self, terms):
        """("factor", k) or ("number", c), whichever saves most, or None if nothing saves
        `least` operations: taking a factor of size s out of n terms saves (n - 1) s."""
        best, most = None, self.least - 1
        for k in range(len(self.images)):
            saving = (sum(1 for m in terms if m[k]) - 1) * self.sizes[k]
            if saving > most:
                best, most = ("factor", k), saving
        counts = {}
        for c in terms.values():
            if abs(c) != 1:
                counts[abs(c)] = counts.get(abs(c), 0) + 1
        for c, n in counts.items():
            if n - 1 > most:
                best, most = ("number", c), n - 1
        return best


def _vec(alg, entries):
    return [alg.reduce(e) for e in entries]


def _v_add(a, b):
    return [x + y for x, y in zip(a, b, strict=True)]


def _v_cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _m_vec(R, v):
    return [sum((R[r][k] * v[k] for k in range(3)), 0 * v[0]) for r in range(3)]


def _m_t_vec(R, v):
    return [sum((R[k][r] * v[k] for k in range(3)), 0 * v[0]) for r in range(3)]


def _m_mul(A, B):
    return [[sum((A[r][k] * B[k][c] for k in range(3)), 0 * A[0][0]) for c in range(3)]
            for r in range(3)]


def _geometry(ct, st, ca, sa, a, d, convention):
    """(R, p) of one link from cos/sin of θ and α and the lengths, for any scalar type."""
    if convention == "standard":
        R = [[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0 * ct, sa + 0 * ct, ca + 0 * ct]]
        p = [a * ct, a * st, d + 0 * ct]
    else:
        R = [[ct, -st, 0 * ct], [st * ca, ct * ca, -sa + 0 * ct], [st * sa, ct * sa, ca + 0 * ct]]
        p = [a + 0 * ct, -sa * d, ca * d]
    return R, p


class _Chain:
    """The polynomials of one arm: link geometry, frames, Jacobian columns in the link
    frames (velocity propagation), and M, G, Γ in regressor form (linear in _LUMPED)."""

    def __init__(self, rows, joints, convention, q, qd):
        alg = self.alg = _Algebra(rows, joints, q, qd, convention)
        self.n, self.joints, self.convention = len(joints), joints, convention
        R0 = alg.ring
        self.geometry = []
        for i, ((a, _, d, _), kind) in enumerate(zip(rows, joints, strict=True)):
            theta_spec, alpha_spec = alg._angles[i]
            ct, st = alg.trig(theta_spec)
            ca, sa = alg.trig(alpha_spec)
            a, d = alg.poly(a), alg.poly(d)
            if kind == "P":
                d = d + alg.Q[i]
            R, p = _geometry(ct, st, ca, sa, a, d, convention)
            self.geometry.append(([_vec(alg, row) for row in R], _vec(alg, p)))
        # frames in the base: R_0i, o_i
        one, zero = R0.one, R0.zero
        R, o = [[one, zero, zero], [zero, one, zero], [zero, zero, one]], [zero] * 3
        self.frames = [(R, o)]
        for Ri, pi in self.geometry:
            o = _vec(alg, _v_add(o, _m_vec(R, pi)))
            R = [_vec(alg, row) for row in _m_mul(R, Ri)]
            self.frames.append((R, o))
        # Jacobian columns in the link frames: columns[i][j] = (ω_ij, v_ij), link i, joint j
        n, z = self.n, [zero, zero, one]
        w = [[zero] * 3 for _ in range(n)]
        v = [[zero] * 3 for _ in range(n)]
        self.columns = []
        for i, ((Ri, pi), kind) in enumerate(zip(self.geometry, joints, strict=True)):
            new_w, new_v = [], []
            for j in range(n):
                wj, vj = w[j], v[j]
                if convention == "standard":
                    w_here = _v_add(wj, z) if (j == i and kind == "R") else wj
                    v_here = _v_add(vj, _v_cross(w_here, pi))
                    if j == i and kind == "P":
                        v_here = _v_add(v_here, z)
                    new_w.append(_vec(alg, _m_t_vec(Ri, w_here)))
                    new_v.append(_vec(alg, _m_t_vec(Ri, v_here)))
                else:
                    vj = _m_t_vec(Ri, _v_add(vj, _v_cross(wj, pi)))
                    wj = _m_t_vec(Ri, wj)
                    if j == i:
                        if kind == "P":
                            vj = _v_add(vj, z)
                        else:
                            wj = _v_add(wj, z)
                    new_w.append(_vec(alg, wj))
                    new_v.append(_vec(alg, vj))
            w, v = new_w, new_v
            self.columns.append(list(zip(w, v, strict=True)))

    # -- M, G and Γ, linear in the lumped parameters -----------------------------------------
    def mass_regressor(self):
        """{(j, k): {(i, lumped name): polynomial}} for j <= k."""
        alg, n = self.alg, self.n
        out = {}
        for j in range(n):
            for k in range(j, n):
                entry = {}
                for i in range(k, n):
                    wj, vj = self.columns[i][j]
                    wk, vk = self.columns[i][k]
                    parts = {"m": sum((vj[a] * vk[a] for a in range(3)), alg.ring.zero)}
                    first = _v_add(_v_cross(vj, wk), _v_cross(vk, wj))
                    parts.update(mcx=first[0], mcy=first[1], mcz=first[2])
                    parts.update(Ixx=wj[0] * wk[0], Iyy=wj[1] * wk[1], Izz=wj[2] * wk[2],
                                 Ixy=wj[0] * wk[1] + wj[1] * wk[0],
                                 Ixz=wj[0] * wk[2] + wj[2] * wk[0],
                                 Iyz=wj[1] * wk[2] + wj[2] * wk[1])
                    for name, poly in parts.items():
                        poly = alg.reduce(poly)
                        if poly:
                            entry[i, name] = poly
                out[j, k] = entry
        return out

    def position_regressor(self):
        """{(i, lumped name): [x, y, z] polynomials} of Σ m_i p_ci = Σ (m_i o_i + R_0i m_i c_i)."""
        out = {}
        for i, (R, o) in enumerate(self.frames[1:]):
            out[i, "m"] = o
            for a, name in enumerate(("mcx", "mcy", "mcz")):
                out[i, name] = [R[r][a] for r in range(3)]
        return out


def _lumped_expressions(m, c, I):
    """The lumped parameters of one link in terms of its m, c and I about the centre of mass."""
    cx, cy, cz = c
    return {"m": m, "mcx": m * cx, "mcy": m * cy, "mcz": m * cz,
            "Ixx": I[0, 0] + m * (cy ** 2 + cz ** 2), "Iyy": I[1, 1] + m * (cx ** 2 + cz ** 2),
            "Izz": I[2, 2] + m * (cx ** 2 + cy ** 2), "Ixy": I[0, 1] - m * cx * cy,
            "Ixz": I[0, 2] - m * cx * cz, "Iyz": I[1, 2] - m * cy * cz}


_MATH = {sp.sin: math.sin, sp.cos: math.cos}


def _value(expr, point, memo):
    """expr at point (expression -> float) by one walk over its tree, each shared part once:
    the closed forms are sums of products of numbers, symbols, sines and cosines."""
    if expr in point:
        return point[expr]
    if expr in memo:
        return memo[expr]
    if expr.is_Number:
        value = float(expr)
    elif expr.is_NumberSymbol:
        value = float(expr)
    elif expr.is_Add:
        value = math.fsum(_value(a, point, memo) for a in expr.args)
    elif expr.is_Mul:
        value = math.prod(_value(a, point, memo) for a in expr.args)
    elif expr.is_Pow:
        value = _value(expr.base, point, memo) ** _value(expr.exp, point, memo)
    elif type(expr) in _MATH:
        value = _MATH[type(expr)](_value(expr.args[0], point, memo))
    else:
        raise ValueError(f"cannot evaluate {expr} (not a coordinate, rate or parameter)")
    memo[expr] = value
    return value


def _times(g, expr):
    """g expr, a leading minus sign outside: -g*(m3 + m4) rather than g*(-m3 - m4)."""
    if expr.could_extract_minus_sign():
        return -(g * (-expr))
    return g * expr


class SerialArm(LagrangianSystem):
    """The LagrangianSystem of a serial chain of revolute and prismatic joints in space.

    Made by `serial_arm` (and the ready arms of `models`). M, C and G are closed forms
    from velocity propagation, collected by parameter (the entries of M with symbolic
    inertias also nested by Horner's rule, the recurring sines and cosines written once);
    besides every LagrangianSystem field the arm has:

    * ``dh`` (the rows, exact), ``joints``, ``convention``, ``gravity_direction``;
    * ``frames``: the 4x4 transforms T_0i of the link frames in the base, i = 0..n;
    * ``tool_point``: the origin of the last frame; ``jacobian``: its 6 x n geometric
      Jacobian, [v; ω] = J q̇ in the base frame;
    * ``link_velocities``: [(ω_i, v_i)]: angular velocity of link i and velocity of the
      origin of frame i, both written in frame i;
    * ``inertial``: per link (m_i, c_i, I_i) as symbols (I_i about the centre of mass);
    * ``christoffel``: Γ[k, i, j] of the first kind, with C_kj = Σ_i Γ_kij q̇_i;
    * ``draw(q, params)``: a 3-D picture of the arm with its frames.

    Example:
        >>> import sympy as sp
        >>> from robodyn import spatial
        >>> arm = spatial.serial_arm([(0, sp.pi/2, 0, 0), (0, 0, 0, 0)], "RP")
        >>> point = {arm.parameters[k]: 0 for k in ('cx1', 'cz1', 'cx2', 'cy2', 'cz2', 'Iyy2')}
        >>> arm.mass_matrix.xreplace(point)   # a point-mass slider
        Matrix([
        [Iyy1 + m2*q2(t)**2, 0],
        [                 0, m2]])
    """

    def __init__(self, dh, joints, convention="standard", gravity=(0, 0, -1), name=None,
                 defaults=None, inertia=None):
        joints = _check_joints(joints)
        convention = _check_convention(convention)
        rows = _check_dh(dh, joints)
        direction = _check_gravity(gravity)
        n = len(joints)
        self.joints, self.convention, self.dh = joints, convention, rows
        self.gravity_direction = direction
        q = dynamicsymbols(f"q1:{n + 1}")
        qd = [x.diff(t) for x in q]
        dh_symbols = self._dh_symbols(rows, n)
        links = []
        for i in range(1, n + 1):
            m = sp.Symbol(f"m{i}", nonnegative=True)
            c = sp.Matrix(sp.symbols(f"cx{i} cy{i} cz{i}", real=True))
            Ixx, Iyy, Izz = sp.symbols(f"Ixx{i} Iyy{i} Izz{i}", nonnegative=True)
            Ixy, Ixz, Iyz = sp.symbols(f"Ixy{i} Ixz{i} Iyz{i}", real=True)
            links.append((m, c, inertia_matrix(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)))
        g = sp.Symbol("g", positive=True)
        params = list(dh_symbols)
        for m, c, I in links:
            params += [m, *c, I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
        self._numbers = inertia is not None
        if self._numbers:  # a ready arm: its published masses and inertias, as numbers
            names = link_parameter_names(n)[:-1]
            missing = [k for k in names if k not in inertia]
            if missing:
                raise ValueError(f"inertia lacks {', '.join(missing)}")
            values = {s: sp.Float(float(inertia[s.name])) for s in params if s.name in names}
            links = [(values[m], c.xreplace(values), I.xreplace(values)) for m, c, I in links]
            params = list(dh_symbols)
        params.append(g)
        self.inertial = links
        self._lumped = [_lumped_expressions(*link) for link in links]
        chain = self._chain = _Chain(rows, joints, convention, q, qd)
        alg = chain.alg
        # the geometry and the frames as expressions
        self.geometry = [(sp.Matrix([[alg.expr(x, False) for x in row] for row in R]),
                          sp.Matrix([alg.expr(x, False) for x in p]))
                         for R, p in chain.geometry]
        self.link_velocities = []
        for i in range(n):
            w = [sum((chain.columns[i][j][0][a] * alg.V[j] for j in range(n)), alg.ring.zero)
                 for a in range(3)]
            v = [sum((chain.columns[i][j][1][a] * alg.V[j] for j in range(n)), alg.ring.zero)
                 for a in range(3)]
            self.link_velocities.append((sp.Matrix([alg.expr(x) for x in w]),
                                         sp.Matrix([alg.expr(x) for x in v])))
        self._g, self._up = g, -direction  # V = -Σ m_i g ĝ·p_ci = g Σ m_i (-ĝ)·p_ci
        positions = self._P = chain.position_regressor()
        V = _times(g, self._collected({key: self._along(self._up, vec)
                                       for key, vec in positions.items()}))
        T = sp.S.Zero
        for (w, v), (m, c, I) in zip(self.link_velocities, links, strict=True):
            v_c = v + _cross(w, c)
            T += m * v_c.dot(v_c) / 2 + (w.T * I * w)[0] / 2
        label = name or f"the {joints} arm ({convention} DH)"
        # M, C and G are closed forms made on first use (mass_matrix, ...): the numeric
        # layer does not need them, and for seven joints they take seconds
        super().__init__(q, T, V, parameters=params, name=label)
        self._structured = True
        self.defaults = None
        if defaults is not None:
            unknown = sorted(set(defaults) - set(self.parameters))
            if unknown:
                raise ValueError(f"defaults names {unknown[0]!r}, which is not a parameter of "
                                 f"{self.name}")
            self.defaults = {k: defaults[k] for k in self.parameters if k in defaults}

    # -- the closed forms, each made on first use --------------------------------------------
    def _build_mass_matrix(self):
        """M from the regressor of velocity propagation, collected by parameter and nested
        by Horner's rule (_nested)."""
        n = self.n
        self._Y = self._chain.mass_regressor()
        M = sp.zeros(n, n)
        for (j, k), entry in self._Y.items():
            M[j, k] = M[k, j] = self._summed(entry) if self._numbers else self._nested(entry)
        return M

    @property
    def gravity_vector(self):
        """G(q) = ∂V/∂q, collected by parameter."""
        def build():
            alg = self._chain.alg
            return sp.Matrix([_times(self._g, self._collected({key: self._along(
                self._up, [alg.diff(x, j) for x in vec]) for key, vec in self._P.items()}))
                for j in range(self.n)])
        return self._cached("G", build)

    @property
    def frames(self):
        """The 4x4 transforms T_0i of the link frames in the base frame, i = 0..n."""
        def build():
            alg = self._chain.alg
            return [_homogeneous(sp.Matrix([[alg.expr(x) for x in row] for row in R]),
                                 sp.Matrix([alg.expr(x) for x in o]))
                    for R, o in self._chain.frames]
        return self._cached("frames", build)

    @property
    def equations_of_motion(self):
        """M q̈ + C q̇ + G, one row per joint; each row equals τ_i (the sums formed term by
        term: sympy's matrix product tests every big entry for infinities, which takes
        seconds for seven joints)."""
        def build():
            n, M, C, G = self.n, self.mass_matrix, self.coriolis_matrix, self.gravity_vector
            qdd, qd = self.accelerations, self.velocities
            return sp.Matrix([sp.Add(*(M[k, j] * qdd[j] for j in range(n)),
                                     *(C[k, j] * qd[j] for j in range(n)), G[k])
                              for k in range(n)])
        return self._cached("eom", build)

    @property
    def coriolis_matrix(self):
        """C(q, q̇) with C_kj = Σ_i Γ_kij q̇_i, the Christoffel symbols of M (built on first
        use: for six joints it is the largest of the closed forms)."""
        return self._cached("C", lambda: self._coriolis(self.n))

    @property
    def christoffel_symbols(self):
        """Γ[k][i][j] = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j - ∂M_ij/∂q_k), as LagrangianSystem has it."""
        def build():
            gamma = self.christoffel
            n = self.n
            return [[[gamma[k, i, j] for j in range(n)] for i in range(n)] for k in range(n)]
        return self._cached("christoffel", build)

    @staticmethod
    def _dh_symbols(rows, n):
        found = []
        for row in rows:
            for x in row:
                for s in sorted(x.free_symbols, key=lambda s: s.name):
                    if s not in found:
                        found.append(s)
        names = [s.name for s in found]
        twins = sorted({name for name in names if names.count(name) > 1})
        if twins:
            raise ValueError(f"the dh table uses two different symbols named {twins[0]!r} "
                             "(made with different assumptions): make each symbol once")
        clash = sorted(set(names) & (set(link_parameter_names(n)) | {"t"}))
        if clash:
            raise ValueError(f"the dh table uses the symbol {clash[0]!r}, which is the name of "
                             "a parameter the arm makes itself (m_i, c_i, I_i, g) or time: "
                             "rename it")
        return found

    # -- closed forms from the regressors ---------------------------------------------------
    def _along(self, direction, vec):
        """ĝ·vec as a polynomial, when ĝ is rational; else a list kept for _collected."""
        alg = self._chain.alg
        if all(x.is_Rational for x in direction):
            total = alg.ring.zero
            for gi, x in zip(direction, vec, strict=True):
                if gi != 0:
                    total += x * alg.ring(gi)
            return total
        return ("mixed", direction, vec)

    def _collected(self, entry):
        """Σ β · (its polynomial), the β with the same polynomial summed: the closed form
        collected by parameter."""
        alg = self._chain.alg
        if self._numbers:  # the published numbers: one polynomial (per direction)
            return self._summed(entry)
        groups, order = {}, []
        for (i, name), poly in entry.items():
            if isinstance(poly, tuple):  # an irrational direction of gravity
                _, direction, vec = poly
                expr = sp.Add(*(gi * alg.expr(x) for gi, x in zip(direction, vec, strict=True)))
                key = sp.expand(expr)
            else:
                if not poly:
                    continue
                key = poly
            if key not in groups:
                groups[key] = []
                order.append(key)
            groups[key].append(self._lumped[i][name])
        terms = []
        for key in order:
            if isinstance(key, sp.Expr):
                if key == 0:
                    continue
                terms.append(sp.Add(*groups[key]) * key)
            else:
                terms.append(sp.Add(*groups[key]) * alg.expr(key))
        return sp.Add(*terms)

    def _nested(self, entry):
        """Σ β · (its polynomial), the β with the same polynomial summed (as in _collected),
        then nested by Horner's rule over the sines and cosines, lengths and β (_Horner):
        the same value, with the recurring factors written once."""
        alg = self._chain.alg
        groups = {}
        for (i, name), poly in entry.items():
            if poly:
                groups.setdefault(poly, []).append(self._lumped[i][name])
        betas = [sp.Add(*group) for group in groups.values()]
        return _Horner(alg, betas).expr([alg.display_form(p) for p in groups])

    def _summed_poly(self, entry):
        """Σ β · (its polynomial) for numeric β, as one polynomial."""
        alg = self._chain.alg
        total = alg.ring.zero
        for (i, name), poly in entry.items():
            beta = _rational(self._lumped[i][name])
            if beta != 0 and poly:
                total += alg.ring(beta) * poly
        return total

    def _summed(self, entry):
        """Σ β · (its polynomial) for numeric β, summed in the ring."""
        alg = self._chain.alg
        total, mixed = alg.ring.zero, None
        for (i, name), poly in entry.items():
            beta = sp.S.One if (i, name) == _SUM else _rational(self._lumped[i][name])
            if beta == 0:
                continue
            if isinstance(poly, tuple):  # an irrational direction of gravity
                _, direction, vec = poly
                mixed = mixed or (direction, [alg.ring.zero] * 3)
                mixed = (direction, [x + alg.ring(beta) * y for x, y in
                                     zip(mixed[1], vec, strict=True)])
            elif poly:
                total += alg.ring(beta) * poly
        if mixed is not None:
            direction, vec = mixed
            return sp.Add(*(gi * alg.expr(x) for gi, x in zip(direction, vec, strict=True)))
        return alg.expr(total)

    def _coriolis(self, n):
        """C_kj = Σ_i Γ_kij q̇_i with Γ_kij = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j - ∂M_ij/∂q_k),
        each differentiated in the regressor form (term by term, in the normal form)."""
        alg = self._chain.alg
        if getattr(self, "_Y", None) is None:  # M may come cached from an arm of the same
            self._Y = self._chain.mass_regressor()  # table, without its regressor
        Y = self._Y
        if self._numbers:  # numbers for the parameters: one polynomial per entry of M
            Y = {ab: ({_SUM: self._summed_poly(entry)} if entry else {})
                 for ab, entry in Y.items()}
        half = alg.ring(sp.Rational(1, 2))
        derivative = {}

        def dY(a, b, key, l):  # ∂Y_ab/∂q_l for one lumped parameter
            a, b = min(a, b), max(a, b)
            token = (a, b, key, l)
            if token not in derivative:
                poly = Y[a, b].get(key)
                derivative[token] = alg.diff(poly, l) if poly else alg.ring.zero
            return derivative[token]

        keys = sorted({key for entry in Y.values() for key in entry},
                      key=lambda kv: (kv[0], _LUMPED.index(kv[1])))
        gamma, C = {}, sp.zeros(n, n)
        for k in range(n):
            for i in range(n):
                for j in range(i, n):
                    entry = {}
                    for key in keys:
                        value = dY(k, j, key, i) + dY(k, i, key, j) - dY(i, j, key, k)
                        if value:
                            entry[key] = alg.reduce(value * half)
                    gamma[k, i, j] = entry
                    gamma[k, j, i] = entry
        self._gamma = gamma
        for k in range(n):
            for j in range(n):
                entry = {}
                for key in keys:
                    total = alg.ring.zero
                    for i in range(n):
                        poly = gamma[k, i, j].get(key)
                        if poly:
                            total += poly * alg.V[i]
                    if total:
                        entry[key] = total
                C[k, j] = self._collected(entry)
        return C

    @property
    def christoffel(self):
        """{(k, i, j): Γ_kij}, the Christoffel symbols of the first kind of M (expressions)."""
        def build():
            if "C" not in self._cache:
                self._cache["C"] = self._coriolis(self.n)
            return {key: self._collected(entry) for key, entry in self._gamma.items()}
        return self._cached("christoffel dict", build)

    def numeric(self, params=None):
        """The numeric model (an ArmModel: recursive Newton–Euler on the bound numbers).

        An arm with published parameters (``defaults``, the ready arms of `models`) takes
        them for every name that `params` leaves out, so ``puma560().numeric()`` is the
        Puma 560 and ``numeric({'m6': 1.5})`` the same with a heavier wrist.

        Example:
            >>> import sympy as sp
            >>> arm = serial_arm([(1, 0, 0, 0)], "R", gravity=(0, -1, 0))
            >>> p = dict.fromkeys(arm.parameters, 0.0) | {'m1': 2.0, 'g': 9.81}
            >>> float(arm.numeric(p).gravity_vector([0.0])[0])   # m g l
            19.62
        """
        if self.defaults is not None:
            if params is not None and not isinstance(params, dict):
                raise TypeError(f"params must be a dict name -> number, got "
                                f"{type(params).__name__}")
            given = {getattr(k, "name", k): v for k, v in (params or {}).items()}
            params = {**self.defaults, **given}
        return _arm_model_class()(self, params)

    def lagrange_torques(self, q, qd, qdd, params=None):
        """M q̈ + C q̇ + G of the closed forms (Lagrange–Euler) at one state, in numbers.

        The symbolic M, C and G are evaluated as they are, by one walk over their trees (no
        code generated): the Lagrange–Euler side of a check against ``numeric(params)``,
        whose torques come from recursive Newton–Euler.

        Example:
            >>> import numpy as np, robodyn as rd
            >>> arm = rd.models.puma560()
            >>> q, qd, qdd = np.full(6, 0.3), np.full(6, -0.2), np.full(6, 0.5)
            >>> np.allclose(arm.lagrange_torques(q, qd, qdd),
            ...             arm.numeric().inverse_dynamics(q, qd, qdd), atol=1e-12)
            True
        """
        from ._validate import check_state

        n = self.n
        q, qd, qdd = (check_state(x, label, n, self.name)
                      for x, label in ((q, "q"), (qd, "qd"), (qdd, "qdd")))
        if any(x.ndim != 1 for x in (q, qd, qdd)):
            raise ValueError("lagrange_torques takes one state: q, qd, qdd of n numbers each")
        values = self.defaults if params is None else {**(self.defaults or {}), **params}
        from .numeric import bind_parameters

        bound = bind_parameters(self, values)
        point = {self.parameters[k]: float(v) for k, v in bound.items()}
        point.update({s: float(x) for s, x in zip(self.accelerations, qdd, strict=True)})
        point.update({s: float(x) for s, x in zip(self.velocities, qd, strict=True)})
        point.update({s: float(x) for s, x in zip(self.coordinates, q, strict=True)})
        memo = {}
        return np.array([_value(e, point, memo) for e in self.equations_of_motion])

    def draw(self, q, params=None, ax=None, **options):
        """A 3-D picture of the arm at the joint values q (see `draw_arm`)."""
        return draw_arm(self, q, params=params, ax=ax, **options)

    @property
    def tool_point(self):
        """The origin of the last link frame in the base frame, a 3x1 Matrix."""
        return self.frames[-1][:3, 3]

    @property
    def jacobian(self):
        """The geometric Jacobian of the tool point, 6 x n: rows 1-3 the velocity of the
        tool point, rows 4-6 the angular velocity of the last link, both in the base frame."""
        return self._cached("jacobian", self._build_jacobian)

    def _build_jacobian(self):
        chain = self._chain
        alg = chain.alg
        tip = chain.frames[-1][1]
        J = sp.zeros(6, self.n)
        for j, kind in enumerate(self.joints):
            R, o = chain.frames[j] if self.convention == "standard" else chain.frames[j + 1]
            z = [R[r][2] for r in range(3)]
            if kind == "R":
                lin = _v_cross(z, [a - b for a, b in zip(tip, o, strict=True)])
                J[:3, j] = sp.Matrix([alg.expr(alg.reduce(x)) for x in lin])
                J[3:, j] = sp.Matrix([alg.expr(x) for x in z])
            else:
                J[:3, j] = sp.Matrix([alg.expr(x) for x in z])
        return J


def serial_arm(dh, joints, convention="standard", gravity=(0, 0, -1)):
    """A serial arm in space from its Denavit–Hartenberg table: a `SerialArm`.

    See `robodyn.models.serial_arm` (the same function).

    Example:
        >>> import sympy as sp
        >>> arm = serial_arm([(sp.Symbol('l'), 0, 0, 0)], "R", gravity=(0, -1, 0))
        >>> arm.gravity_vector
        Matrix([[g*(cx1*m1*cos(q1(t)) - cy1*m1*sin(q1(t)) + l*m1*cos(q1(t)))]])
    """
    return SerialArm(dh, joints, convention=convention, gravity=gravity)


# -- recursive Newton–Euler in space (symbolic and numeric alike) ----------------------------
#
# The recursion works on 3-vectors held as tuples of scalars, where a scalar is a sympy
# expression, a float or a numpy array (one value per sample). An exact int 0 is skipped, so
# the zeros of the DH rotations (cos of a twist of ±π/2 is exactly 0) cost nothing.

def _is0(x):
    return (type(x) is int and x == 0) or x is sp.S.Zero


def _mul(a, b):
    if _is0(a) or _is0(b):
        return 0
    if type(a) is int and a == 1:
        return b
    if type(b) is int and b == 1:
        return a
    if type(a) is int and a == -1:
        return -b
    if type(b) is int and b == -1:
        return -a
    return a * b


def _add(*xs):
    out = 0
    for x in xs:
        if not _is0(x):
            out = x if _is0(out) else out + x
    return out


def _neg(x):
    return 0 if _is0(x) else -x


def _cross3(a, b):
    return (_add(_mul(a[1], b[2]), _neg(_mul(a[2], b[1]))),
            _add(_mul(a[2], b[0]), _neg(_mul(a[0], b[2]))),
            _add(_mul(a[0], b[1]), _neg(_mul(a[1], b[0]))))


def _plus3(a, b):
    return (_add(a[0], b[0]), _add(a[1], b[1]), _add(a[2], b[2]))


def _scale3(s, a):
    return (_mul(s, a[0]), _mul(s, a[1]), _mul(s, a[2]))


def _rot(R, v):
    """R v."""
    return tuple(_add(_mul(R[r][0], v[0]), _mul(R[r][1], v[1]), _mul(R[r][2], v[2]))
                 for r in range(3))


def _rot_t(R, v):
    """Rᵀ v."""
    return tuple(_add(_mul(R[0][r], v[0]), _mul(R[1][r], v[1]), _mul(R[2][r], v[2]))
                 for r in range(3))


def _inertia_times(I, w):
    return _rot(I, w)


def _outward(geometry, joints, convention, qd, qdd, gravity):
    """ω_i, ω̇_i and the acceleration of the origin of frame i, in frame i, link by link; the
    base accelerates upward at -g (gravity as an inertial force)."""
    w, wd = (0, 0, 0), (0, 0, 0)
    a = tuple(_neg(x) for x in gravity)
    out = []
    for (R, p), kind, rate, acc in zip(geometry, joints, qd, qdd, strict=True):
        spin = (0, 0, rate)  # q̇ z
        if convention == "standard":
            if kind == "R":
                w_new = _plus3(w, spin)
                wd_new = _plus3(wd, _plus3((0, 0, acc), _cross3(w, spin)))
                a_new = _plus3(a, _plus3(_cross3(wd_new, p), _cross3(w_new, _cross3(w_new, p))))
            else:
                w_new, wd_new = w, wd
                a_new = _plus3(a, _plus3(_cross3(wd, p), _cross3(w, _cross3(w, p))))
                a_new = _plus3(a_new, _plus3(_scale3(2, _cross3(w, spin)), (0, 0, acc)))
            w, wd, a = _rot_t(R, w_new), _rot_t(R, wd_new), _rot_t(R, a_new)
        else:
            a = _rot_t(R, _plus3(a, _plus3(_cross3(wd, p), _cross3(w, _cross3(w, p)))))
            w, wd = _rot_t(R, w), _rot_t(R, wd)
            if kind == "R":
                wd = _plus3(wd, _plus3(_cross3(w, spin), (0, 0, acc)))
                w = _plus3(w, spin)
            else:
                a = _plus3(a, _plus3(_scale3(2, _cross3(w, spin)), (0, 0, acc)))
        out.append((w, wd, a))
    return out


def _rnea(geometry, joints, convention, links, qd, qdd, gravity):
    """The joint torques (forces, for prismatic joints) τ = M q̈ + C q̇ + G, one per joint.

    geometry: per link (R, p) (frame i in frame i-1), as nested tuples of scalars; links:
    per link (m, c, I): mass, centre of mass in frame i, inertia matrix about it in frame i;
    gravity: the acceleration of gravity in the base frame (a 3-tuple).
    """
    motion = _outward(geometry, joints, convention, qd, qdd, gravity)
    wrench = []
    for (w, wd, a), (m, c, I) in zip(motion, links, strict=True):
        a_c = _plus3(a, _plus3(_cross3(wd, c), _cross3(w, _cross3(w, c))))
        F = _scale3(m, a_c)
        N = _plus3(_inertia_times(I, wd), _cross3(w, _inertia_times(I, w)))
        wrench.append((F, N, c))
    n = len(joints)
    f, nm = (0, 0, 0), (0, 0, 0)
    tau = [0] * n
    for i in reversed(range(n)):
        F, N, c = wrench[i]
        if i + 1 < n:
            R1, p1 = geometry[i + 1]
            f_out, n_out = _rot(R1, f), _rot(R1, nm)
            f = _plus3(F, f_out)
            nm = _plus3(_plus3(N, _cross3(c, F)), _plus3(n_out, _cross3(p1, f_out)))
        else:
            f, nm = F, _plus3(N, _cross3(c, F))
        if convention == "standard":  # joint i about z_{i-1} at the origin of frame i-1
            R, p = geometry[i]
            f_back = _rot(R, f)
            tau[i] = f_back[2] if joints[i] == "P" else \
                _add(_rot(R, nm)[2], _cross3(p, f_back)[2])
        else:  # joint i about z_i at the origin of frame i
            tau[i] = f[2] if joints[i] == "P" else nm[2]
    return tau


def _symbolic_links(arm):
    return [(m, tuple(c), tuple(tuple(I[r, k] for k in range(3)) for r in range(3)))
            for m, c, I in arm.inertial]


def _symbolic_geometry(arm):
    return [(tuple(tuple(R[r, k] for k in range(3)) for r in range(3)), tuple(p))
            for R, p in arm.geometry]


def rnea_symbolic(arm, expand=False):
    """The joint torques of a SerialArm by recursive Newton–Euler, as a sympy column.

    Velocities and accelerations go out from the base, forces and moments come back from
    the tip (Newton's and Euler's laws per link, N = I ω̇ + ω × I ω about the centre of
    mass): no energies, no Lagrangian. Equal to M q̈ + C q̇ + G, which makes it the
    independent cross-check of Lagrange–Euler. `expand` multiplies it out (slow beyond a
    few joints); by default the nested form of the recursion is kept.

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> arm = serial_arm([(sp.Symbol('l'), 0, 0, 0)], "R", gravity=(0, -1, 0))
        >>> tau = rnea_symbolic(arm)
        >>> sp.simplify(tau[0] - (arm.mass_matrix * sp.Matrix(arm.accelerations)
        ...             + arm.gravity_vector)[0])
        0
    """
    if not isinstance(arm, SerialArm):
        raise TypeError(f"arm must be a SerialArm (from serial_arm), got {type(arm).__name__}")
    g = arm.parameters["g"]
    gravity = tuple(g * x for x in arm.gravity_direction)
    tau = _rnea(_symbolic_geometry(arm), arm.joints, arm.convention, _symbolic_links(arm),
                arm.velocities, arm.accelerations, gravity)
    return sp.Matrix([sp.expand(x) if expand else sp.sympify(x) for x in tau])


def mass_matrix_from_jacobians(arm):
    """M = Σ_i (m_i J_viᵀ J_vi + J_ωiᵀ R_i I_i R_iᵀ J_ωi), from the base-frame Jacobians.

    J_vi is the Jacobian of link i's centre of mass (z_j × (p_ci - o_j) for a revolute joint
    j, z_j for a prismatic one), J_ωi that of its angular velocity (z_j, or 0), and R_i the
    rotation of frame i: the inertia matrix turns with the link. A second route to the
    M of `SerialArm` (which propagates velocities in the link frames): the two agree.
    The entries are expanded and reduced by sin² = 1 - cos², not collected: use it for
    checking, on arms of a few joints.

    Example:
        >>> import sympy as sp
        >>> arm = serial_arm([(0, sp.pi/2, 0, 0), (0, 0, 0, 0)], "RP")
        >>> M = mass_matrix_from_jacobians(arm)
        >>> sp.expand(M - arm.mass_matrix) == sp.zeros(2, 2)
        True
    """
    if not isinstance(arm, SerialArm):
        raise TypeError(f"arm must be a SerialArm (from serial_arm), got {type(arm).__name__}")
    n, frames = arm.n, arm.frames
    M = sp.zeros(n, n)
    for i, (m, c, I) in enumerate(arm.inertial):
        R, o = frames[i + 1][:3, :3], frames[i + 1][:3, 3]
        p_c = o + R * c
        Jv, Jw = sp.zeros(3, n), sp.zeros(3, n)
        for j in range(i + 1):
            F = frames[j] if arm.convention == "standard" else frames[j + 1]
            z, o_j = F[:3, 2], F[:3, 3]
            if arm.joints[j] == "R":
                Jv[:, j] = _cross(z, p_c - o_j)
                Jw[:, j] = z
            else:
                Jv[:, j] = z
        M += m * Jv.T * Jv + Jw.T * (R * I * R.T) * Jw
    return M.applyfunc(lambda e: _reduce_squares(sp.expand(sp.expand_trig(e))))


# -- the numeric layer: the same recursions on numbers ----------------------------------------

def _unit_trig(angle, convert=float, tape=None):
    """cos and sin of a constant angle: exact ints at multiples of π/2, else converted (to
    floats, expressions, or nodes of a tape for code generation)."""
    angle = _exact(angle) if not isinstance(angle, (float, int)) else angle
    if isinstance(angle, sp.Basic):
        turns = angle / (sp.pi / 2)
        if turns.is_Integer:
            return [(1, 0), (0, 1), (-1, 0), (0, -1)][int(turns) % 4]
        if tape is not None and not angle.free_symbols:
            return math.cos(float(angle)), math.sin(float(angle))
        return convert(sp.cos(angle)), convert(sp.sin(angle))
    return math.cos(angle), math.sin(angle)


class _NumericChain:
    """An arm's geometry and inertia as numbers, for one set of parameter values; with a
    tape, as nodes of the names p0, p1, ... of its parameters (for code generation)."""

    def __init__(self, arm, values=None, tape=None):
        if tape is not None:  # code generation: the parameters are the names p0, p1, ...
            names = {s: tape.var(f"p{k}") for k, s in enumerate(arm.parameters.values())}
            subs = {}

            def convert(x):
                return tape.from_expr(sp.sympify(x), names)
        else:
            subs = {arm.parameters[k]: v for k, v in values.items()}
            convert = _num
        self.n, self.joints, self.convention = arm.n, arm.joints, arm.convention
        self.rows = []
        for (a, alpha, d, theta), kind in zip(arm.dh, arm.joints, strict=True):
            a, alpha, d, theta = (_exact(sp.sympify(x).xreplace(subs)) for x in
                                  (a, alpha, d, theta))
            ca, sa = _unit_trig(alpha, convert, tape)
            turns = theta / (sp.pi / 2)
            quarter = int(turns) % 4 if turns.is_Integer else None
            theta_c = convert(theta) if quarter is None else 0
            self.rows.append((convert(a), ca, sa, convert(d), theta_c, quarter, kind))
        self.links = []
        for m, c, I in arm.inertial:
            def value(x):
                return convert(x.xreplace(subs))
            self.links.append((value(m), tuple(value(x) for x in c),
                               tuple(tuple(value(I[r, k]) for k in range(3)) for r in range(3))))
        g = convert(arm.parameters["g"].xreplace(subs))
        self.gravity = tuple(_mul(g, convert(x)) for x in arm.gravity_direction)

    def geometry(self, q, cos, sin):
        """[(R, p)] per link at the joint values q (a sequence of scalars or arrays)."""
        out = []
        for (a, ca, sa, d, theta, quarter, kind), qi in zip(self.rows, q, strict=True):
            if kind == "R":
                if quarter is None:
                    ct, st = cos(qi + theta), sin(qi + theta)
                else:
                    c, s = cos(qi), sin(qi)
                    ct, st = [(c, s), (-s, c), (-c, -s), (s, -c)][quarter]
                length = d
            else:
                if quarter is None:
                    ct, st = (cos(theta), sin(theta)) if not isinstance(theta, (int, float)) \
                        else (math.cos(theta), math.sin(theta))
                else:
                    ct, st = [(1, 0), (0, 1), (-1, 0), (0, -1)][quarter]
                length = _add(qi, d)
            out.append(_numeric_geometry(ct, st, ca, sa, a, length, self.convention))
        return out

    def torques(self, q, qd, qdd, cos, sin, gravity=True):
        geometry = self.geometry(q, cos, sin)
        g = self.gravity if gravity else (0, 0, 0)
        return _rnea(geometry, self.joints, self.convention, self.links, qd, qdd, g)

    def mass_matrix(self, q, cos, sin):
        """M as rows, by composite rigid bodies: column j is the torque that a unit q̈_j at
        rest, without gravity, needs (what Newton–Euler with q̈ = e_j gives), found from
        the composite of links j..n (its mass, first moment and inertia about joint j's
        origin, summed from the tip) and carried down to the joints below. A third of
        the operations of n Newton–Euler sweeps for six joints."""
        geometry = self.geometry(q, cos, sin)
        n, standard = self.n, self.convention == "standard"
        # where frame i's origin is from the one before, in frame i (standard: p*_i = Rᵀ p,
        # constant for a revolute joint) or in frame i - 1 (modified: p itself, constant)
        offsets = []
        for (_, p), (a, ca, sa, d, *_, kind), qi in zip(geometry, self.rows, q, strict=True):
            length = d if kind == "R" else _add(qi, d)
            offsets.append((a, _mul(length, sa), _mul(length, ca)) if standard else p)
        composite, below = [None] * n, None
        for i in reversed(range(n)):
            m, c, I = self.links[i]  # link i about the origin of its frame
            cc = _add(*(_mul(x, x) for x in c))
            body = (m, _scale3(m, c), tuple(
                tuple(_add(I[r][k], _mul(m, _add(cc if r == k else 0, _neg(_mul(c[r], c[k])))))
                      for k in range(3)) for r in range(3)))
            R, _ = geometry[i]
            if standard:  # joint i turns frame i + 1 about the z of frame i, at its origin
                m, h, J = body if below is None else _composite_sum(body, below)
                h, J = _shift_inertia(m, h, J, offsets[i])
                composite[i] = below = (m, _rot(R, h), _rotate_inertia(R, J))
            else:  # joint i turns frame i + 1 about its own z
                m, h, J = composite[i] = body if below is None else _composite_sum(body, below)
                h, J = _shift_inertia(m, _rot(R, h), _rotate_inertia(R, J), offsets[i])
                below = (m, h, J)
        M = [[0] * n for _ in range(n)]
        for j, kind in enumerate(self.joints):
            m, h, J = composite[j]
            if kind == "R":  # the force and moment of a unit angular acceleration about z
                f, moment = (_neg(h[1]), h[0], 0), (J[0][2], J[1][2], J[2][2])
            else:  # of a unit acceleration along z
                f, moment = (0, 0, m), (h[1], _neg(h[0]), 0)
            M[j][j] = moment[2] if kind == "R" else f[2]
            for i in reversed(range(j)):  # carried from joint i + 1 to joint i
                R, _ = geometry[i] if standard else geometry[i + 1]
                if standard:
                    moment = _plus3(moment, _cross3(offsets[i], f))
                    f, moment = _rot(R, f), _rot(R, moment)
                else:
                    f, moment = _rot(R, f), _rot(R, moment)
                    moment = _plus3(moment, _cross3(offsets[i + 1], f))
                M[i][j] = M[j][i] = moment[2] if self.joints[i] == "R" else f[2]
        return M

    def energy(self, q, qd, cos, sin):
        geometry = self.geometry(q, cos, sin)
        T, V = 0, 0
        R0 = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
        o = (0, 0, 0)
        w, v = (0, 0, 0), (0, 0, 0)
        for (R, p), kind, rate, (m, c, I) in zip(geometry, self.joints, qd, self.links,
                                                 strict=True):
            spin = (0, 0, rate)
            if self.convention == "standard":
                w_here = _plus3(w, spin) if kind == "R" else w
                v_here = _plus3(v, _cross3(w_here, p))
                if kind == "P":
                    v_here = _plus3(v_here, spin)
                w, v = _rot_t(R, w_here), _rot_t(R, v_here)
            else:
                v = _rot_t(R, _plus3(v, _cross3(w, p)))
                w = _rot_t(R, w)
                if kind == "R":
                    w = _plus3(w, spin)
                else:
                    v = _plus3(v, spin)
            o = _plus3(o, _rot(R0, p))
            R0 = tuple(tuple(_add(*(_mul(R0[r][k], R[k][col]) for k in range(3)))
                             for col in range(3)) for r in range(3))
            v_c = _plus3(v, _cross3(w, c))
            Iw = _rot(I, w)
            T = _add(T, _mul(0.5 * m, _add(*(_mul(x, x) for x in v_c))),
                     _mul(0.5, _add(*(_mul(a, b) for a, b in zip(w, Iw)))))
            p_c = _plus3(o, _rot(R0, c))
            V = _add(V, _neg(_mul(m, _add(*(_mul(gi, x) for gi, x in zip(self.gravity, p_c))))))
        return _add(T, V)

    def frames(self, q):
        """The 4x4 frames T_0i, i = 0..n, at one configuration (floats)."""
        geometry = self.geometry(q, math.cos, math.sin)
        T = np.eye(4)
        out = [T.copy()]
        for R, p in geometry:
            A = np.eye(4)
            A[:3, :3] = np.array(R, dtype=float)
            A[:3, 3] = np.array(p, dtype=float)
            T = T @ A
            out.append(T.copy())
        return np.array(out)


def _composite_sum(a, b):
    """Two bodies' (mass, first moment, inertia), about the same point in the same frame, as
    one body's."""
    (m1, h1, J1), (m2, h2, J2) = a, b
    return (_add(m1, m2), _plus3(h1, h2),
            tuple(tuple(_add(x, y) for x, y in zip(r1, r2, strict=True))
                  for r1, r2 in zip(J1, J2, strict=True)))


def _shift_inertia(m, h, J, r):
    """First moment and inertia about the point at -r instead of the origin (each position
    x' becomes x = r + x'): h + m r, and J + m (r·r E - r rᵀ) + 2 (r·h) E - r hᵀ - h rᵀ."""
    rh = _add(*(_mul(x, y) for x, y in zip(r, h, strict=True)))
    rr = _add(*(_mul(x, x) for x in r))
    out = [[0] * 3 for _ in range(3)]
    for i in range(3):
        for k in range(i, 3):
            diagonal = _add(_mul(m, rr), _mul(2, rh)) if i == k else 0
            off = _add(_mul(m, _mul(r[i], r[k])), _mul(r[i], h[k]), _mul(h[i], r[k]))
            out[i][k] = out[k][i] = _add(J[i][k], diagonal, _neg(off))
    return _plus3(h, _scale3(m, r)), tuple(map(tuple, out))


def _rotate_inertia(R, J):
    """R J Rᵀ of a symmetric J, each entry of the upper triangle computed once."""
    RJ = tuple(tuple(_add(*(_mul(R[r][k], J[k][c]) for k in range(3))) for c in range(3))
               for r in range(3))
    out = [[0] * 3 for _ in range(3)]
    for r in range(3):
        for c in range(r, 3):
            out[r][c] = out[c][r] = _add(*(_mul(RJ[r][k], R[c][k]) for k in range(3)))
    return tuple(map(tuple, out))


def _num(x):
    """A constant as a float, or the int 0 (which the recursion skips) if it is zero."""
    x = float(x)
    return 0 if x == 0.0 else x


def _numeric_geometry(ct, st, ca, sa, a, d, convention):
    """(R, p) of one link as nested tuples, zeros skipped (see _geometry)."""
    if convention == "standard":
        R = ((ct, _neg(_mul(st, ca)), _mul(st, sa)),
             (st, _mul(ct, ca), _neg(_mul(ct, sa))),
             (0, sa, ca))
        p = (_mul(a, ct), _mul(a, st), d)
    else:
        R = ((ct, _neg(st), 0),
             (_mul(st, ca), _mul(ct, ca), _neg(sa)),
             (_mul(st, sa), _mul(ct, sa), ca))
        p = (a, _neg(_mul(sa, d)), _mul(ca, d))
    return R, p


@functools.cache
def _arm_model_class():
    """ArmModel, made on first use: it extends numeric.NumericModel, and the symbolic
    modules do not import the numeric layer when they load (lagrange.numeric does the same)."""
    from ._validate import check_array, check_state
    from .numeric import NumericModel, bind_parameters

    class ArmModel(NumericModel):
        """The numeric model of a SerialArm: its recursions, as generated code, on numbers.

        Made by ``arm.numeric(params)``. It has NumericModel's methods, each evaluated by
        recursive Newton–Euler traced into plain code (generated once per arm, on first use,
        and shared by every ArmModel of it; new parameter values cost nothing), not from
        the closed forms, so that six or seven joints are as quick as two:

        * ``inverse_dynamics``, ``bias`` (C q̇ + G) and ``gravity_vector``: O(n) per
          sample, vectorized over a leading sample axis (numpy code run in blocks of
          samples, each operation into a buffer of its own);
        * ``mass_matrix``: column j is the torque of a unit q̈_j at rest without gravity,
          found by composite rigid bodies;
        * ``coriolis_matrix``: the Christoffel C, from ∂M/∂q by complex steps;
        * ``forward_dynamics`` (M solved by an unrolled Cholesky factorization for one
          state), ``energy``, ``ode_rhs``, and ``frames(q)``, the link frames as 4x4 arrays.

        One state given plainly (lists, tuples or 1-D arrays of floats) runs generated
        plain-Python code that checks the state as it reads it, in microseconds; anything
        else takes the general path, whose checks say what is wrong.

        Example:
            >>> import robodyn as rd
            >>> arm = rd.models.serial_arm([(1, 0, 0, 0)], "R", gravity=(0, -1, 0))
            >>> p = dict.fromkeys(arm.parameters, 0.0) | {'m1': 2.0, 'g': 9.81}
            >>> num = arm.numeric(p)
            >>> num.inverse_dynamics([0.0], [0.0], [1.0]).round(6).tolist()   # m l² q̈ + m g l
            [21.62]
        """

        def __init__(self, system, params=None):
            self.system = system
            self.n = system.n
            self.params = bind_parameters(system, params)
            self._p = tuple(self.params.values())
            self._k = {}
            self._code = system._cached("arm code", lambda: _ArmCode(system))
            self._functions = {}  # (program, kind) -> its generated function, these parameters

        def _function(self, name, kind):
            """The generated function of program `name` printed as `kind` ("raw", "one",
            "arrays": then with its number of buffers; "rhs": rhs and accelerations), its
            parameters bound to this model's, made on first use."""
            key = (name, kind)
            if key not in self._functions:
                scope = self._code.bind("rhs" if kind == "rhs" else name, kind, self._p)
                if kind == "rhs":
                    self._functions["rhs", kind] = scope["rhs"]
                    self._functions["accelerations", kind] = scope["accelerations"]
                else:
                    self._functions[key] = (scope[name], scope["BUFFERS"]) \
                        if kind == "arrays" else scope[name]
            return self._functions[key]

        def _single(self, name, t, *states, kind="one"):
            """The generated one-state function `name` at the states as the user gave them:
            its answer, or None where they are not one state of plain numbers (or the
            numbers leave its domain): then the general path checks them and answers."""
            function = self._functions.get((name, kind)) or self._function(name, kind)
            try:
                return function(t, *states)
            except _NOT_FAST:
                return self._retry(function, t, states)  # ints as floats, say

        # -- states ----------------------------------------------------------------------
        def _states(self, **arrays):
            what = self.system.name
            checked = {k: check_state(v, k, self.n, what) for k, v in arrays.items()}
            batch = any(a.ndim == 2 for a in checked.values())
            sizes = {a.shape[0] for a in checked.values() if a.ndim == 2}
            if len(sizes) > 1:
                shapes = ", ".join(f"{k} {a.shape}" for k, a in checked.items())
                raise ValueError(f"the sample axes differ: {shapes}")
            N = sizes.pop() if sizes else 1
            out = [np.broadcast_to(np.atleast_2d(a), (N, self.n)) for a in checked.values()]
            return out, batch, N

        def _run(self, name, *arrays, dtype=float):
            """The generated program `name` on (samples, n) arrays: (samples, outputs).

            A batch is worked through in blocks of _BLOCK samples: each input coordinate
            copied into a contiguous row, each operation a ufunc into a buffer row, so
            that the temporaries stay in cache and no operation allocates."""
            N, n = arrays[0].shape[0], self.n
            if N == 1 and dtype is float:
                values = self._function(name, "raw")(*(x for a in arrays for x in a[0].tolist()))
                return np.array([values], dtype=float)
            function, count = self._function(name, "arrays")
            width = len(self._code.program(name).outputs)
            block = min(N, _BLOCK)
            rows = np.empty((len(arrays) * n, block), dtype)
            work = np.empty((count + width + 1, block), dtype)
            out = np.empty((N, width), dtype)
            size = 0
            for start in range(0, N, block):
                if min(block, N - start) != size:  # the first block, and a shorter last one
                    size = min(block, N - start)
                    inputs, views = list(rows[:, :size]), list(work[:, :size])
                    buffers, outputs = views[:count], views[count:count + width]
                for k, a in enumerate(arrays):
                    rows[k * n:(k + 1) * n, :size] = a[start:start + size].T
                function(buffers, outputs, views[-1], *inputs)
                out[start:start + size] = work[count:count + width, :size].T
            return out

        @staticmethod
        def _check_time(t):
            check_array(t, "t", "a number (the time: a serial arm does not depend on it)")

        # -- dynamics --------------------------------------------------------------------
        # One state given plainly (lists, tuples or 1-D arrays of floats, t a number) runs
        # the generated plain-Python code, which checks the state as it reads it (ints are
        # converted on a second try); anything else (a batch, a bad value) takes the
        # general path, whose checks say what is wrong.
        def mass_matrix(self, q, t=0.0):
            """M(q): (n, n), or (samples, n, n); column j by Newton–Euler with q̈ = e_j."""
            if t.__class__ in _TIMES and -_BIG < t < _BIG:
                out = self._single("M", t, q)
                if out is not None:  # n² floats: fromiter makes the array fastest
                    return _fromiter(out, float, len(out)).reshape(self.n, self.n)
            self._check_time(t)
            (q,), batch, N = self._states(q=q)
            M = self._run("M", q).reshape(N, self.n, self.n)
            return M if batch else M[0]

        def _torques(self, name, *arrays):
            arrays, batch, N = self._states(**dict(zip(("q", "qd", "qdd"), arrays)))
            tau = self._run(name, *arrays)
            return tau if batch else tau[0]

        def inverse_dynamics(self, q, qd, qdd, t=0.0):
            """τ = M q̈ + C q̇ + G by recursive Newton–Euler: O(n) per sample."""
            if t.__class__ in _TIMES and -_BIG < t < _BIG:
                out = self._single("tau", t, q, qd, qdd)
                if out is not None:
                    return _array(out)
            self._check_time(t)
            return self._torques("tau", q, qd, qdd)

        def bias(self, q, qd, t=0.0):
            """h = C(q, q̇) q̇ + G(q): the torques at zero acceleration."""
            if t.__class__ in _TIMES and -_BIG < t < _BIG:
                out = self._single("h", t, q, qd)
                if out is not None:
                    return _array(out)
            self._check_time(t)
            return self._torques("h", q, qd)

        def gravity_vector(self, q, t=0.0):
            """G(q): the torques that hold the arm still."""
            if t.__class__ in _TIMES and -_BIG < t < _BIG:
                out = self._single("G", t, q)
                if out is not None:
                    return _array(out)
            self._check_time(t)
            return self._torques("G", q)

        def generalized_forces(self, q, qd, t=0.0):
            """Q = 0: a serial arm has no forces besides the actuators' (gravity is in G)."""
            (q, qd), batch, N = self._states(q=q, qd=qd)
            out = np.zeros((N, self.n))
            return out if batch else out[0]

        def coriolis_matrix(self, q, qd, t=0.0):
            """C(q, q̇) = Σ_i Γ_kij q̇_i with the Christoffel symbols of M, ∂M/∂q_i by
            complex steps (exact to rounding): (n, n), or (samples, n, n)."""
            self._check_time(t)
            (q, qd), batch, N = self._states(q=q, qd=qd)
            n, h = self.n, 1e-30
            if N * n <= _BLOCK:  # the n steps of a few states as one batch
                shifted = np.repeat(q[None].astype(complex), n, axis=0)  # (n, N, n)
                shifted[np.arange(n), :, np.arange(n)] += 1j * h
                values = self._run("M", shifted.reshape(n * N, n), dtype=complex)
                D = values.imag.reshape(n, N, n, n) / h
            else:
                dM = []
                for i in range(n):
                    shifted = q.astype(complex)
                    shifted[:, i] += 1j * h
                    dM.append(self._run("M", shifted, dtype=complex).imag.reshape(N, n, n) / h)
                D = np.array(dM)
            D = D.transpose(1, 0, 2, 3)  # D[s, i, k, j] = ∂M_kj/∂q_i
            gamma = 0.5 * (D.transpose(0, 2, 1, 3) + D.transpose(0, 2, 3, 1) - D)
            C = np.einsum("skij,si->skj", gamma, qd)  # C_kj = Σ_i Γ_kij q̇_i
            return C if batch else C[0]

        def forward_dynamics(self, q, qd, tau=None, t=0.0):
            """q̈ = M⁻¹ (τ - C q̇ - G)."""
            if t.__class__ in _TIMES and -_BIG < t < _BIG:
                # the integrator's code: M from Newton–Euler, solved by Cholesky; a singular
                # M fails there, and the general path says so
                out = self._single("accelerations", t, q, qd, tau, kind="rhs")
                if out is not None:
                    return _array(out)
            self._check_time(t)
            if tau is None:
                tau = np.zeros(self.n)
            (q, qd, tau), batch, N = self._states(q=q, qd=qd, tau=tau)
            values = self._run("Mh", q, qd)
            n = self.n
            M, h = values[:, :n * n].reshape(N, n, n), values[:, n * n:]
            try:
                qdd = np.linalg.solve(M, (tau - h)[..., None])[..., 0]
            except np.linalg.LinAlgError:
                raise ValueError(f"the mass matrix M(q) of {self.system.name} is singular at "
                                 "one of the states: q̈ is not determined there (a mass or "
                                 "inertia of zero?)") from None
            return qdd if batch else qdd[0]

        def energy(self, q, qd, t=0.0):
            """T + V: a float, or (samples,) for a batch."""
            if t.__class__ in _TIMES and -_BIG < t < _BIG:
                out = self._single("E", t, q, qd)
                if out is not None:
                    return out
            (q, qd), batch, N = self._states(q=q, qd=qd)
            E = self._run("E", q, qd)[:, 0]
            return E if batch else float(E[0])

        def frames(self, q):
            """The link frames T_0i, i = 0..n, as an (n + 1, 4, 4) array, at one q."""
            (q,), batch, _ = self._states(q=q)
            if batch:
                raise ValueError("frames takes one configuration q, one number per joint")
            if getattr(self, "_chain", None) is None:
                self._chain = _NumericChain(self.system, self.params)
            return self._chain.frames(q[0].tolist())

        # -- one state of floats: the simulation's right-hand side and the controllers ------
        def ode_rhs(self, tau_fn=None):
            """f(t, y) = (q̇, q̈), y = (q, q̇), for scipy's solve_ivp (one state of floats):
            generated plain Python, M solved by an unrolled Cholesky factorization."""
            n = self.n
            fast = self._function("rhs", "rhs")
            Mh = self._function("Mh", "raw")
            solve = np.linalg.solve
            nn = n * n

            def general(time, y, tau=None):  # numpy's solve: its errors, tau broadcast
                values = y.tolist()
                out = Mh(*values)
                M = np.array(out[:nn], dtype=float).reshape(n, n)
                b = np.array(out[nn:], dtype=float)
                b = -b if tau is None else np.asarray(tau, dtype=float) - b
                return values[n:] + solve(M, b).tolist()

            def rhs(time, y, tau=None):
                try:
                    return fast(time, y, tau)
                except _NOT_FAST:  # M not positive definite, tau not n numbers, ...
                    return general(time, y, tau)

            if tau_fn is None:
                return rhs

            def forced(time, y):
                state = y.copy()  # a tau_fn that changes q or qd must not change y
                return rhs(time, y, tau_fn(time, state[:n], state[n:]))
            return forced

        def _eval_scalar(self, name, *state):
            n = self.n
            state = [float(x) for x in state]
            if name == "tau":
                return self._function("tau", "raw")(*state[:3 * n])
            if name == "G":
                return self._function("G", "raw")(*state[:n])
            if name == "M":
                return self._function("M", "raw")(*state[:n])
            if name == "h":
                return self._function("h", "raw")(*state[:n], *(state[n:2 * n] or [0.0] * n))
            raise KeyError(name)

        def _eval(self, name, *state):
            n = self.n
            arrays = [np.atleast_1d(np.asarray(x, dtype=float)) for x in state]
            q = np.stack(arrays[:n], -1)
            if name == "tau":
                out = self.inverse_dynamics(q, np.stack(arrays[n:2 * n], -1),
                                            np.stack(arrays[2 * n:3 * n], -1))
            elif name == "h":
                out = self.bias(q, np.stack(arrays[n:2 * n], -1))
            elif name == "G":
                out = self.gravity_vector(q)
            elif name == "M":
                out = self.mass_matrix(q).reshape(-1, n * n)
            else:
                raise KeyError(name)
            return list(np.atleast_2d(out).T)

    ArmModel.__module__ = __name__
    return ArmModel


def __getattr__(name):
    if name == "ArmModel":
        return _arm_model_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class _Node:
    """A value on a _Tape: Python's arithmetic on it records the operation."""

    __slots__ = ("tape", "i")

    def __init__(self, tape, i):
        self.tape, self.i = tape, i

    def __add__(self, other):
        return self.tape.add(self, other)

    __radd__ = __add__

    def __sub__(self, other):
        return self.tape.add(self, self.tape.neg(other))

    def __rsub__(self, other):
        return self.tape.add(other, self.tape.neg(self))

    def __mul__(self, other):
        return self.tape.mul(self, other)

    __rmul__ = __mul__

    def __neg__(self):
        return self.tape.neg(self)


class _Tape:
    """A straight-line program recorded from the recursions: each operation once (equal
    operations on equal operands are one node), constants folded, exact zeros and ones
    skipped; a _Program prints it, as plain Python on floats or as numpy on blocks of
    samples. Recording costs microseconds per operation, where tracing with sympy and
    taking out common subexpressions took seconds for six joints."""

    def __init__(self):
        self.ops, self.index = [], {}

    def _key(self, x):
        return ("n", x.i) if isinstance(x, _Node) else ("c", float(x))

    def node(self, op, *args):
        key = (op, *map(self._key, args))
        found = self.index.get(key)
        if found is None:
            found = _Node(self, len(self.ops))
            self.ops.append((op, args))
            self.index[key] = found
        return found

    def var(self, name):
        key = ("var", name)
        found = self.index.get(key)
        if found is None:
            found = _Node(self, len(self.ops))
            self.ops.append(("var", (name,)))
            self.index[key] = found
        return found

    @staticmethod
    def _number(x):
        return not isinstance(x, _Node)

    def add(self, a, b):
        if self._number(a) and self._number(b):
            return a + b
        if self._number(a) and a == 0:
            return b
        if self._number(b) and b == 0:
            return a
        a, b = sorted((a, b), key=self._key)
        return self.node("add", a, b)

    def mul(self, a, b):
        if self._number(a) and self._number(b):
            return a * b
        if self._number(b):
            a, b = b, a
        if self._number(a):
            if a == 0:
                return 0
            if a == 1:
                return b
            if a == -1:
                return self.neg(b)
        else:
            a, b = sorted((a, b), key=self._key)
        return self.node("mul", a, b)

    def neg(self, a):
        if self._number(a):
            return -a
        op, args = self.ops[a.i]
        if op == "neg":
            return args[0]
        return self.node("neg", a)

    def cos(self, a):
        return math.cos(a) if self._number(a) else self.node("cos", a)

    def sin(self, a):
        return math.sin(a) if self._number(a) else self.node("sin", a)

    def from_expr(self, expr, names):
        """A sympy expression in the parameters (a DH entry, say) as a node or a number."""
        if expr in names:
            return names[expr]
        if not expr.free_symbols:
            value = float(expr)
            return 0 if value == 0 else value
        if expr.is_Add:
            out = 0
            for arg in expr.args:
                out = self.add(out, self.from_expr(arg, names))
            return out
        if expr.is_Mul:
            out = 1
            for arg in expr.args:
                out = self.mul(out, self.from_expr(arg, names))
            return out
        if expr.is_Pow and expr.exp.is_Integer and expr.exp > 0:
            base, out = self.from_expr(expr.base, names), 1
            for _ in range(int(expr.exp)):
                out = self.mul(out, base)
            return out
        if isinstance(expr, (sp.cos, sp.sin)):
            arg = self.from_expr(expr.args[0], names)
            return self.cos(arg) if isinstance(expr, sp.cos) else self.sin(arg)
        raise ValueError(f"the numeric layer cannot evaluate {expr}: a DH entry must be a "
                         "polynomial in the parameters, or a sine or cosine of one")


class _Program:
    """The operations a tape's outputs need, rewritten for printing: each negation folded
    into a subtraction or carried as a sign to where the value is used (x + (-y) is x - y,
    (-x) y is -(x y), c (-x) is (-c) x), constants folded (c (d x) is (c d) x, c + (d + x)
    is (c + d) + x), equal operations once, and the operations on the parameters alone set
    apart (`fixed`: computed once per parameter set, not per sample).

    Operands are ("c", float), ("v", name) and ("n", index into ops); each output is
    (sign, operand). `live` holds the operations the outputs need.
    """

    def __init__(self, tape, outputs):
        self.ops, self.fixed, self._index = [], set(), {}
        needed = [False] * len(tape.ops)
        stack = [x.i for x in outputs if isinstance(x, _Node)]
        while stack:
            i = stack.pop()
            if not needed[i]:
                needed[i] = True
                stack.extend(a.i for a in tape.ops[i][1] if isinstance(a, _Node))
        signed = {}

        def operand(x):
            return signed[x.i] if isinstance(x, _Node) else (1, ("c", float(x)))

        for i, (op, args) in enumerate(tape.ops):
            if needed[i]:
                signed[i] = self._rewrite(op, [operand(x) for x in args] if op != "var"
                                          else args)
        self.outputs = [operand(x) for x in outputs]
        self.live = set()
        stack = [r[1] for _, r in self.outputs if r[0] == "n"]
        while stack:
            i = stack.pop()
            if i not in self.live:
                self.live.add(i)
                stack.extend(a[1] for a in self.ops[i][1] if a[0] == "n")

    def _rewrite(self, op, args):
        """(sign, operand) of one operation of the tape, its operands (sign, operand)."""
        if op == "var":
            return 1, ("v", args[0])
        if op == "neg":
            (s, a), = args
            return (1, ("c", -a[1])) if a[0] == "c" else (-s, a)
        if op in ("cos", "sin"):  # cos is even, sin odd
            (s, a), = args
            return (1 if op == "cos" else s), self._node(op, a)
        (sa, a), (sb, b) = args
        if b[0] == "c":
            (sa, a), (sb, b) = (sb, b), (sa, a)
        if b[0] == "c":  # two numbers (the tape folds them: for completeness)
            return 1, ("c", sa * a[1] * sb * b[1] if op == "mul" else sa * a[1] + sb * b[1])
        if op == "mul":
            if a[0] != "c":
                return sa * sb, self._node("mul", a, b)
            c = sa * a[1] * sb
            inner = self.ops[b[1]] if b[0] == "n" else None
            if inner is not None and inner[0] == "mul" and inner[1][0][0] == "c":
                c, b = c * inner[1][0][1], inner[1][1]  # c (d x) = (c d) x
            sign = 1 if c > 0 else -1
            return (sign, b) if c * sign == 1.0 else (sign, self._node("mul", ("c", c * sign), b))
        if a[0] == "c":  # c ± b
            c = sa * a[1]
            inner = self.ops[b[1]] if b[0] == "n" and sb == 1 else None
            if inner is not None and inner[0] == "add" and inner[1][0][0] == "c":
                c, b = c + inner[1][0][1], inner[1][1]  # c + (d + x) = (c + d) + x
            return 1, self._node("add" if sb == 1 else "sub", ("c", c), b)
        if sa == sb:
            return sa, self._node("add", a, b)
        return (1, self._node("sub", a, b)) if sa == 1 else (1, self._node("sub", b, a))

    def _node(self, op, *args):
        if op in ("add", "mul"):  # a constant first, then the rest in a fixed order
            args = tuple(sorted(args, key=lambda r: (r[0] != "c", r[0], str(r[1]))))
        key = (op, *args)
        found = self._index.get(key)
        if found is None:
            i = len(self.ops)
            self.ops.append((op, args))
            found = self._index[key] = ("n", i)
            if all(a[0] == "c" or (a[0] == "v" and a[1][0] == "p") or
                   (a[0] == "n" and a[1] in self.fixed) for a in args):
                self.fixed.add(i)
        return found

    def _last_uses(self, order):
        """node -> the position in `order` of the last operation that reads it (len(order)
        for the outputs, which stay)."""
        position = {i: k for k, i in enumerate(order)}
        last = {}
        for i in order:
            for a in self.ops[i][1]:
                if a[0] == "n":
                    last[a[1]] = position[i]
        for _, r in self.outputs:
            if r[0] == "n":
                last[r[1]] = len(order)
        return last

    _SYMBOLS = {"add": "+", "sub": "-", "mul": "*"}

    def _expression(self, op, args, text):
        if op in self._SYMBOLS:
            return f"{text(args[0])} {self._SYMBOLS[op]} {text(args[1])}"
        return f"{op}({text(args[0])})"

    def _prologue(self, names):
        """Lines computing the parameter-only operations k<i> once (module level)."""
        lines = []
        for i in sorted(self.fixed & self.live):
            names[i] = f"k{i}"
        for i in sorted(self.fixed & self.live):
            op, args = self.ops[i]
            lines.append(f"k{i} = {self._expression(op, args, lambda r: _ref(r, names))}")
        return lines

    def scalar(self, indent="    "):
        """(prologue, body lines, output expressions) in plain Python: one operation a line,
        a few names reused as their values die (a float freed at once goes back to
        CPython's free list: keeping every temporary alive costs twice the time)."""
        names = {}
        prologue = self._prologue(names)
        order = [i for i in range(len(self.ops)) if i in self.live and i not in self.fixed]
        last = self._last_uses(order)
        free, lines, count = [], [], 0
        for k, i in enumerate(order):
            op, args = self.ops[i]
            expr = self._expression(op, args, lambda r: _ref(r, names))
            for a in set(args):  # operands read for the last time: their names are free
                if a[0] == "n" and a[1] not in self.fixed and last[a[1]] == k:
                    free.append(names[a[1]])
            if free:
                names[i] = free.pop()
            else:
                names[i], count = f"x{count}", count + 1
            lines.append(f"{indent}{names[i]} = {expr}")
        outputs = [_signed(s, r, names) for s, r in self.outputs]
        return prologue, lines, outputs

    def arrays(self, indent="    "):
        """(prologue, body lines, number of buffers) in numpy: every operation writes into a
        buffer (a ufunc's out), the buffers s0, s1, ... reused as values die, the outputs
        computed into o0, o1, ...; the sine and cosine of an angle come from one tangent of
        its half (a tenth of the cost of numpy's cos and sin), w a buffer for that."""
        names = {}
        prologue = self._prologue(names)
        order, placed, pairs = [], set(), {}
        for i in sorted(self.live - self.fixed):
            if self.ops[i][0] in ("cos", "sin"):
                pairs.setdefault(self.ops[i][1], []).append(i)
        for i in sorted(self.live - self.fixed):
            if i not in placed:
                group = pairs.get(self.ops[i][1], [i]) if self.ops[i][0] in ("cos", "sin") \
                    else [i]
                order += group
                placed.update(group)
        last = self._last_uses(order)
        outputs = {}
        for k, (s, r) in enumerate(self.outputs):
            if s == 1 and r[0] == "n" and r[1] not in self.fixed and r[1] not in outputs:
                outputs[r[1]] = f"o{k}"
        free, lines, count, k = [], [], 0, 0
        while k < len(order):
            i = order[k]
            op, args = self.ops[i]
            group = [j for j in order[k:k + 2] if self.ops[j][1] == args] \
                if op in ("cos", "sin") else [i]
            done = k + len(group) - 1
            for a in set(args):
                if a[0] == "n" and a[1] not in self.fixed and last[a[1]] == done \
                        and a[1] not in outputs:
                    free.append(names[a[1]])
            for j in group:
                if j in outputs:
                    names[j] = outputs[j]
                elif free:
                    names[j] = free.pop()
                else:
                    names[j], count = f"s{count}", count + 1
            x = _ref(args[0], names)
            if op in self._SYMBOLS:
                ufunc = {"add": "add", "sub": "subtract", "mul": "multiply"}[op]
                lines.append(f"{indent}{ufunc}({x}, {_ref(args[1], names)}, {names[i]})")
            else:  # u = tan(x/2): sin x = 2u/(1 + u²), cos x = 2/(1 + u²) - 1
                by = {self.ops[j][0]: names[j] for j in group}
                c, s = by.get("cos"), by.get("sin")
                u, r = (s, c) if c and s else (c, c) if c else ("w", s)
                lines += [f"{indent}multiply({x}, 0.5, {u})", f"{indent}tan({u}, {u})",
                          f"{indent}multiply({u}, {u}, {r})", f"{indent}add({r}, 1.0, {r})",
                          f"{indent}divide(2.0, {r}, {r})"]
                if s:
                    lines.append(f"{indent}multiply({u}, {r}, {s})")
                if c:
                    lines.append(f"{indent}subtract({c}, 1.0, {c})")
            k += len(group)
        for k, (s, r) in enumerate(self.outputs):
            target = f"o{k}"
            if r[0] == "n" and outputs.get(r[1]) == target:
                continue
            if s == 1:
                lines.append(f"{indent}copyto({target}, {_ref(r, names)})")
            else:
                lines.append(f"{indent}negative({_ref(r, names)}, {target})")
        return prologue, lines, count


def _ref(r, names):
    """An operand of a _Program as code: a number, a name, or the name of its value."""
    return repr(r[1]) if r[0] == "c" else r[1] if r[0] == "v" else names[r[1]]


def _signed(s, r, names):
    if r[0] == "c":
        return repr(s * r[1] + 0.0)
    return _ref(r, names) if s == 1 else f"-{_ref(r, names)}"


_BLOCK = 8192  # samples per block of a batch: the buffers stay in cache
_fromiter = np.fromiter  # looked up once: one state takes microseconds

# the names generated code calls: numeric.py's (math on plain floats, and on the parameters
# in the prologues of the array code), and numpy's ufuncs writing into buffers in the array
# code (its tan works on a block at once)
_GENERATED_NAMES = _MATH_NAMES | {"add": np.add, "subtract": np.subtract,
                                  "multiply": np.multiply, "divide": np.divide, "tan": np.tan,
                                  "negative": np.negative, "copyto": np.copyto}


class _ArmCode:
    """Generated code of one arm's recursions: the Newton–Euler sweeps recorded on a _Tape
    with the joint values, rates and parameters as names, rewritten as a _Program and
    printed three ways: plain Python on floats ("raw"), the same for one state given by a
    user, read and checked as it is unpacked ("one"), and numpy on blocks of samples, each
    operation into a buffer ("arrays"). The parameters are the globals p0, p1, ... of the
    scope a model executes the code in (bind), so new parameter values cost no generation;
    what depends on them alone is computed there, once. Programs: "tau" (inverse dynamics),
    "M", "h" (C q̇ + G), "Mh" (both: forward dynamics), "G" and "E" (the energy); and
    "rhs", q̈ from "Mh" by an unrolled Cholesky factorization, for the integrator and for
    forward_dynamics on one state. Each is made on first use."""

    _INPUTS = {"tau": "qva", "M": "q", "h": "qv", "Mh": "qv", "G": "q", "E": "qv"}

    def __init__(self, arm):
        self.arm, self.n = arm, arm.n
        self._programs, self._codes = {}, {}

    def program(self, name):
        if name not in self._programs:
            n, tape = self.n, _Tape()
            chain = _NumericChain(self.arm, tape=tape)
            q, v, a = ([tape.var(f"{x}{k}") for k in range(n)] for x in "qva")
            zeros = [0] * n
            if name == "tau":
                outputs = chain.torques(q, v, a, tape.cos, tape.sin)
            elif name == "G":
                outputs = chain.torques(q, zeros, zeros, tape.cos, tape.sin)
            elif name == "h":
                outputs = chain.torques(q, v, zeros, tape.cos, tape.sin)
            elif name in ("M", "Mh"):
                outputs = [x for row in chain.mass_matrix(q, tape.cos, tape.sin) for x in row]
                if name == "Mh":
                    outputs += chain.torques(q, v, zeros, tape.cos, tape.sin)
            elif name == "E":
                outputs = [chain.energy(q, v, tape.cos, tape.sin)]
            else:
                raise KeyError(name)
            self._programs[name] = _Program(tape, list(outputs))
        return self._programs[name]

    def _names(self, name):
        return [f"{x}{k}" for x in self._INPUTS[name] for k in range(self.n)]

    def source(self, name, kind="raw"):
        """The generated Python source of program `name`, printed as `kind`."""
        if kind == "rhs":
            return self._rhs_source()
        program = self.program(name)
        names = self._names(name)
        if kind == "arrays":
            prologue, body, count = program.arrays()
            head = [f"def {name}(s, o, w, {', '.join(names)}):"]
            if count:
                head.append(f"    {', '.join(f's{i}' for i in range(count))}, = s")
            head.append(f"    {', '.join(f'o{i}' for i in range(len(program.outputs)))}, = o")
            return "\n".join([*prologue, f"BUFFERS = {count}", *head, *body]) + "\n"
        prologue, body, outputs = program.scalar()
        if kind == "raw":
            head = [f"def {name}({', '.join(names)}):"]
        elif kind == "one":  # one state as a user gives it: read and checked
            groups = {x: [f"{x}{k}" for k in range(self.n)] for x in self._INPUTS[name]}
            head = [f"def {name}(time, {', '.join(groups)}):"]
            for x, group in groups.items():
                head += _read_state(x, group)
            head += _check_plain(names)
        else:
            raise KeyError(kind)
        if kind == "one" and name == "E":
            result = outputs[0]
        else:
            result = f"[{', '.join(outputs)}]"
        return "\n".join([*prologue, *head, *body, f"    return {result}"]) + "\n"

    def _rhs_source(self):
        """rhs(time, y, tau=None), the integrator's (q̇, q̈), and accelerations(time, q, v,
        tau=None), forward dynamics of one state read and checked: q̈ = M⁻¹ (τ - h) from the
        "Mh" program, M solved by _solve_lines. The same body twice, no call between."""
        n, program = self.n, self.program("Mh")
        prologue, body, outputs = program.scalar()
        q, v = self._names("Mh")[:n], self._names("Mh")[n:]
        torques = [f"tau{i}" for i in range(n)]

        def m(i, j):
            return f"({outputs[min(i, j) * n + max(i, j)]})"

        def b(i):
            return f"b{i}"

        h = [f"({x})" for x in outputs[n * n:]]
        unforced = [f"        b{i} = -{h[i]}" for i in range(n)]
        solve = _solve_lines(n, m, b, "qdd")
        accelerations = [f"qdd{i}" for i in range(n)]
        rhs = ["def rhs(time, y, tau=None):", f"    {', '.join(q + v)}, = y.tolist()", *body,
               "    if tau is None:", *unforced, "    else:",
               "        if tau.__class__ is ndarray:", "            tau = tau.tolist()",
               f"        {', '.join(torques)}, = tau",
               *(f"        b{i} = tau{i} - {h[i]}" for i in range(n)), *solve,
               f"    return [{', '.join(v + accelerations)}]"]
        one = ["def accelerations(time, q, v, tau=None):", *_read_state("q", q),
               *_read_state("v", v), *_check_plain(q + v), *body,
               "    if tau is None:", *unforced, "    else:",
               *_read_state("tau", torques, " " * 8), *_check_plain(torques, " " * 8),
               *(f"        b{i} = tau{i} - {h[i]}" for i in range(n)), *solve,
               f"    return [{', '.join(accelerations)}]"]
        return "\n".join([*prologue, *rhs, *one]) + "\n"

    def code(self, name, kind="raw"):
        """The compiled source (made once per arm, shared by its models)."""
        key = (name, kind)
        if key not in self._codes:
            self._codes[key] = compile(self.source(name, kind),
                                       f"<{name} of {self.arm.name}, {kind}>", "exec")
        return self._codes[key]

    def bind(self, name, kind, params):
        """The namespace of the generated code, executed with the parameters `params` (in
        the arm's order) as p0, p1, ...: its functions, and what the parameters fold into."""
        scope = dict(_GENERATED_NAMES)
        scope.update({f"p{k}": value for k, value in enumerate(params)})
        exec(self.code(name, kind), scope)
        return scope


# -- pictures: the arm in 3-D, its motion, an explorer -----------------------------------------
#
# matplotlib (and ipywidgets, for the explorer) are loaded on first use: the symbolic and
# numeric parts of this module do not need them. rd.plotting.plot_arm_3d calls draw_arm.

_AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")


def _arm_model(arm, params):
    """The numeric model of `arm`: an ArmModel as it is, or a SerialArm bound to params."""
    if isinstance(arm, SerialArm):
        return arm.numeric(params)
    if isinstance(arm, _arm_model_class()):
        if params is not None:
            raise ValueError("params must be None when arm is a numeric model (its "
                             "parameters are already bound)")
        return arm
    raise TypeError(f"arm must be a SerialArm (models.serial_arm, models.puma560, ...) or "
                    f"its numeric model, got {type(arm).__name__}")


def arm_geometry(model, q):
    """What a drawing of the arm needs, at one configuration: a dict of arrays.

    ``origins`` (n + 1, 3) of the frames, ``axes`` (n + 1, 3, 3) (column k the k-th axis of
    frame i), ``joints`` [(position, axis, kind)] of the n joints, ``coms`` (n, 3) the
    centres of mass, and ``reach``, the size of the drawing.

    Example:
        >>> import robodyn as rd
        >>> num = rd.models.elbow_arm().numeric(
        ...     dict.fromkeys(rd.models.elbow_arm().parameters, 0.5))
        >>> arm_geometry(num, [0.0, 0.0, 0.0])["origins"].round(3).tolist()[-1]
        [1.0, 0.0, 0.5]
    """
    frames = model.frames(q)
    system = model.system
    origins, axes = frames[:, :3, 3], frames[:, :3, :3]
    joints = []
    for j, kind in enumerate(system.joints):
        k = j if system.convention == "standard" else j + 1
        joints.append((origins[k], axes[k][:, 2], kind))
    chain = _NumericChain(system, model.params)
    coms = np.array([frames[i + 1][:3, 3] + frames[i + 1][:3, :3] @ np.array(c, dtype=float)
                     for i, (_, c, _) in enumerate(chain.links)])
    reach = max(np.abs(np.concatenate([origins, coms])).max(), 0.1)
    return {"origins": origins, "axes": axes, "joints": joints, "coms": coms, "reach": reach,
            "gravity": np.array([float(x) for x in system.gravity_direction])}


def draw_arm(arm, q, params=None, ax=None, frames=True, labels=True, coms=True,
             gravity=True):
    """A 3-D picture of a serial arm at the joint values q, with its link frames.

    The links join the frame origins (thick grey), each joint sits on its axis (a short
    bar for a revolute joint, a square and a dashed line for a prismatic one), each frame
    i shows x_i, y_i, z_i (red, green, blue), the centres of mass are dots, and an arrow
    points along gravity. Returns the Axes (3-D).

    Example:
        >>> import robodyn as rd
        >>> ax = draw_arm(rd.models.puma560(), [0, 0.5, -0.5, 0, 0.3, 0])
        >>> ax.name
        '3d'
    """
    import matplotlib.pyplot as plt

    model = _arm_model(arm, params)
    info = arm_geometry(model, q)
    if ax is None:
        fig = plt.figure(figsize=(5.0, 4.6))
        ax = fig.add_subplot(projection="3d")
    elif getattr(ax, "name", "") != "3d":
        raise TypeError("ax must be a 3-D Axes (fig.add_subplot(projection='3d')) or None")
    artists = _draw_arm_on(ax, info, frames=frames, labels=labels, coms=coms)
    ax._robodyn_arm = artists  # the lines an animation or explorer moves
    _fit_view(ax, [info])
    if gravity:  # an arrow along gravity, in a corner of the view
        (x0, x1), (_, y1), (z0, z1) = ax.get_xlim(), ax.get_ylim(), ax.get_zlim()
        size = 0.25 * (x1 - x0)
        down = info["gravity"]
        start = np.array([x0 + 0.1 * size, y1 - 0.1 * size,
                          z1 - 0.1 * size if down[2] <= 0 else z0 + 0.1 * size])
        ax.quiver(*start, *(size * down), color="0.3", lw=1.5, arrow_length_ratio=0.25)
        ax.text(*(start + 1.15 * size * down), "g", fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    return ax


def _draw_arm_on(ax, info, frames=True, labels=True, coms=True):
    origins, axes, reach = info["origins"], info["axes"], info["reach"]
    length = 0.18 * reach
    (links,) = ax.plot(*origins.T, "-", color="0.35", lw=5, solid_capstyle="round",
                       zorder=1)
    joint_lines = []
    for k, (p, z, kind) in enumerate(info["joints"]):
        half = 0.07 * reach * z
        if kind == "R":
            (line,) = ax.plot(*np.array([p - half, p + half]).T, "-", color="tab:orange",
                              lw=7, solid_capstyle="butt")
        else:
            (line,) = ax.plot(*np.array([p - 2 * half, p + 2 * half]).T, "s--",
                              color="tab:purple", lw=2, ms=7)
        joint_lines.append(line)
        if labels:  # the joint's coordinate (it turns about or slides along the bar drawn)
            ax.text(*(p - 1.6 * half), f"$q_{{{k + 1}}}$", fontsize=9, color="0.2")
    frame_lines = []
    if frames:
        for i, (o, R) in enumerate(zip(origins, axes)):
            for k in range(3):
                tip = o + length * R[:, k]
                (line,) = ax.plot(*np.array([o, tip]).T, color=_AXIS_COLORS[k], lw=1.6)
                frame_lines.append(line)
                if labels:
                    ax.text(*tip, f"${'xyz'[k]}_{i}$", fontsize=8, color=_AXIS_COLORS[k])
    com_line = None
    if coms:
        (com_line,) = ax.plot(*info["coms"].T, "o", color="black", ms=5, mfc="gold")
        # the centre of mass of link i, where c_i (in frame i) points; a six-axis arm's
        # wrist has three in one spot, and their labels would only cover each other
        if labels and len(info["coms"]) <= 3:
            for i, c in enumerate(info["coms"]):
                ax.text(*c, f" $c_{{{i + 1}}}$", fontsize=9, color="0.15")
    ax.plot([0], [0], [0], "ks", ms=8, zorder=3)  # the fixed base
    return {"links": links, "joints": joint_lines, "frames": frame_lines, "coms": com_line}


def _fit_view(ax, poses):
    """Equal scales on the three axes, the box around every pose (base included)."""
    points = np.concatenate([np.concatenate([p["origins"], p["coms"]]) for p in poses])
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, max((high - low).max() / 2, 0.05) * 1.15
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))


def _move_arm(artists, info):
    """Give the lines of _draw_arm_on the arm's new pose (no labels move)."""
    artists["links"].set_data_3d(*info["origins"].T)
    reach = info["reach"]
    for line, (p, z, kind) in zip(artists["joints"], info["joints"], strict=True):
        half = (0.07 if kind == "R" else 0.14) * reach * z
        line.set_data_3d(*np.array([p - half, p + half]).T)
    if artists["frames"]:
        length = 0.18 * reach
        lines = iter(artists["frames"])
        for o, R in zip(info["origins"], info["axes"], strict=True):
            for k in range(3):
                next(lines).set_data_3d(*np.array([o, o + length * R[:, k]]).T)
    if artists["coms"] is not None:
        artists["coms"].set_data_3d(*info["coms"].T)


def animate_arm(traj, fps=20, title=None, frames=False):
    """An animation of a simulated serial arm in 3-D (a Trajectory of rd.simulate).

    It plays in the notebook and in the static HTML pages, as rd.animation's do (the
    frames are embedded PNGs). The link frames are left out unless `frames`.

    Example:
        >>> import robodyn as rd
        >>> tr = rd.simulate(rd.models.puma560(), [0, 0.5, -0.5, 0, 0.3, 0], [0] * 6, (0, 0.5))
        >>> anim = animate_arm(tr, fps=4)
        >>> anim.frames, "<img" in anim.to_html()
        (3, True)
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from ._validate import check_real
    from .animation import Animation

    model = getattr(traj, "model", None)
    if model is None or not isinstance(getattr(model, "system", None), SerialArm):
        raise TypeError("traj must be a Trajectory of a serial arm, from rd.simulate(arm, ...)")
    fps = check_real(fps, "fps")
    if not 1 <= fps <= 60:
        raise ValueError(f"fps must be between 1 and 60, got {fps}")
    times = np.arange(traj.t[0], traj.t[-1] + 1e-9, 1.0 / fps)
    index = np.clip(np.searchsorted(traj.t, times), 0, traj.t.size - 1)
    poses = [arm_geometry(model, traj.q[i]) for i in index]
    reach = max(p["reach"] for p in poses)
    for p in poses:
        p["reach"] = reach
    fig = plt.figure(figsize=(4.0, 3.8), dpi=72)
    ax = fig.add_subplot(projection="3d")
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.92)
    artists = _draw_arm_on(ax, poses[0], frames=frames, labels=False, coms=True)
    _fit_view(ax, poses)
    ax.set_xticklabels([])
    ax.set_yticklabels([])
    ax.set_zticklabels([])
    (path,) = ax.plot([], [], [], "-", color="tab:orange", lw=1, alpha=0.8)
    tips = np.array([p["origins"][-1] for p in poses])
    ax.set_title(title or model.system.name, fontsize=10)
    clock = ax.text2D(0.03, 0.93, "", transform=ax.transAxes, fontsize=9)

    def draw(k):
        _move_arm(artists, poses[k])
        path.set_data_3d(*tips[:k + 1].T)
        clock.set_text(f"t = {traj.t[index[k]]:.2f} s")
        return []

    anim = FuncAnimation(fig, draw, frames=len(index), interval=1000 / fps, blit=False)
    return Animation(fig, anim, len(index), fps)


class ArmExplorer:
    """Joint sliders and what they drive: the pose in 3-D, the gravity torques G(q) and the
    entries of M(q). Made by `explore_arm`.

    Attributes: ``sliders`` (name -> slider), ``widget`` (the ipywidgets box; None in the
    static mode of rd.widgets, ROBODYN_STATIC_EXPLORERS=1), ``q``, ``G`` and ``M`` (the
    latest numbers), ``png`` (the latest picture), ``update()``.
    """

    def __init__(self, model, q, ranges, dpi=72):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from . import widgets

        self.model, n = model, model.n
        self._dpi = dpi
        static = widgets._static()
        slider = widgets._Setting if static else widgets.W.FloatSlider
        self.sliders = {}
        for k, (low, high) in enumerate(ranges):
            name = f"q{k + 1}"
            self.sliders[name] = slider(value=float(q[k]), min=low, max=high,
                                        step=(high - low) / 200, description=name,
                                        continuous_update=True)
            self.sliders[name].observe(lambda change: self.update(), names="value")
        fig = Figure(figsize=(9.0, 3.2), dpi=dpi)
        FigureCanvasAgg(fig)
        self.figure = fig
        ax3 = fig.add_subplot(1, 3, 1, projection="3d")
        axg, axm = fig.add_subplot(1, 3, 2), fig.add_subplot(1, 3, 3)
        fig.subplots_adjust(left=0.0, right=0.99, bottom=0.16, top=0.88, wspace=0.3)
        self._q = np.array(q, dtype=float)
        info = arm_geometry(model, self._q)
        self._artists = _draw_arm_on(ax3, info, frames=True, labels=False, coms=True)
        # the view holds every pose the sliders reach, without relimiting on each move
        corners = [arm_geometry(model, np.array([lo if (b >> k) & 1 else hi
                                                 for k, (lo, hi) in enumerate(ranges)]))
                   for b in range(min(2 ** n, 16))]
        _fit_view(ax3, [info] + corners)
        for setter in (ax3.set_xticklabels, ax3.set_yticklabels, ax3.set_zticklabels):
            setter([])
        ax3.set_title("pose", fontsize=9)
        G = self._numbers()[0]
        self._bars = axg.bar(range(1, n + 1), G, color="tab:blue")
        axg.axhline(0, color="0.5", lw=0.8)
        axg.set_xticks(range(1, n + 1))
        axg.set_xlabel("joint", fontsize=8)
        axg.set_title("gravity torques G(q) [N m, N]", fontsize=9)
        axg.tick_params(labelsize=8)
        axg.locator_params(axis="y", nbins=4)
        self._axg = axg
        scale = max(self._gravity_scale(ranges), 1e-9)
        axg.set_ylim(-1.05 * scale, 1.05 * scale)
        # M as colours (its numbers go to a table beside the picture: text is most of
        # the cost of drawing a frame)
        M = self._numbers()[1]
        top = np.abs(M).max() or 1.0
        from matplotlib.colors import SymLogNorm
        # a logarithmic scale beyond 1e-3 of the largest entry: the wrist's small entries
        # show too
        self._image = axm.imshow(M, cmap="coolwarm",
                                 norm=SymLogNorm(1e-3 * top, vmin=-top, vmax=top))
        axm.set_xticks(range(n))
        axm.set_yticks(range(n))
        axm.set_xticklabels(range(1, n + 1), fontsize=8)
        axm.set_yticklabels(range(1, n + 1), fontsize=8)
        axm.set_title("M(q): red > 0, blue < 0", fontsize=9)
        self._moving = [self._artists["links"], *self._artists["joints"],
                        *self._artists["frames"], self._artists["coms"], *self._bars,
                        self._image]
        for artist in self._moving:
            artist.set_animated(True)  # left out of the background
        self._background = None
        self.widget = self.output = self._table = None
        if not static:
            W = widgets.W
            self.output, self._table = W.Output(), W.HTML()
            self.widget = W.VBox([W.HBox(list(self.sliders.values()),
                                         layout=W.Layout(flex_flow="row wrap")),
                                  self.output, self._table])
        self.update()

    def table(self):
        """G and M at the sliders' pose as an HTML table (what the widget shows below)."""
        n = self.model.n
        head = "".join(f"<th>{j + 1}</th>" for j in range(n))
        rows = "".join(f"<tr><th>{i + 1}</th>" + "".join(f"<td>{x:.4g}</td>" for x in row)
                       + f"<td></td><td>{self.G[i]:.4g}</td></tr>"
                       for i, row in enumerate(self.M))
        return (f"<table><tr><th>M</th>{head}<td></td><th>G</th></tr>{rows}</table>")

    def _gravity_scale(self, ranges):
        rng = np.random.default_rng(0)
        samples = np.array([rng.uniform(lo, hi, 64) for lo, hi in ranges]).T
        return np.abs(self.model.gravity_vector(samples)).max()

    def _numbers(self):
        n, model = self.model.n, self.model
        q = self._q.tolist()
        G = np.array(model._eval_scalar("G", *q), dtype=float)
        M = np.array(model._eval_scalar("M", *q), dtype=float).reshape(n, n)
        return G, M

    def update(self):
        """Read the sliders, recompute pose, G and M, redraw, and show the new picture."""
        import io

        self._q = np.array([s.value for s in self.sliders.values()], dtype=float)
        self.q = self._q.copy()
        self.G, self.M = self._numbers()
        _move_arm(self._artists, arm_geometry(self.model, self._q))
        for bar, value in zip(self._bars, self.G, strict=True):
            bar.set_height(value)
        self._image.set_data(self.M)
        # blitting: the axes, ticks and titles were drawn once; only what moves is drawn
        # again on the saved background (a full redraw costs several times more)
        canvas = self.figure.canvas
        if self._background is None:
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.figure.bbox)
        canvas.restore_region(self._background)
        for artist in self._moving:
            artist.axes.draw_artist(artist)
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).save(
            buffer, format="png", compress_level=1)
        self.png = buffer.getvalue()
        if self._table is not None:
            self._table.value = self.table()
        from IPython import get_ipython
        if self.output is None or get_ipython() is None:
            return
        from IPython.display import Image, display
        with self.output:
            self.output.clear_output(wait=True)
            display(Image(data=self.png, format="png"))

    def _repr_mimebundle_(self, include=None, exclude=None):
        import base64
        bundle = {} if self.widget is None else dict(
            self.widget._repr_mimebundle_(include=include, exclude=exclude) or {})
        bundle["image/png"] = base64.b64encode(self.png).decode("ascii")
        bundle["text/plain"] = (f"<ArmExplorer of {self.model.system.name}: sliders "
                                f"{', '.join(self.sliders)}>")
        return bundle


def explore_arm(arm, params=None, q=None, ranges=None):
    """An explorer of a serial arm: one slider per joint; the pose, G(q) and M(q) follow.

    Args:
        arm: a SerialArm (with `params`, or a ready arm with its published values) or its
            numeric model.
        q: the starting joint values (zeros by default).
        ranges: one (min, max) per joint; by default ±π for a revolute joint and 0..1 m
            for a prismatic one.

    Each slider move costs one evaluation of G and of M (generated code, microseconds) and
    one redraw of the picture.

    Example:
        >>> import robodyn as rd
        >>> ex = explore_arm(rd.models.puma560())
        >>> ex.sliders['q2'].value = 0.5   # the picture and the numbers follow
        >>> round(float(ex.G[1]), 3)   # the shoulder holds the arm up
        28.198
    """
    model = _arm_model(arm, params)
    n = model.n
    q = np.zeros(n) if q is None else np.asarray(q, dtype=float)
    if q.shape != (n,):
        raise ValueError(f"q has {q.size} entries but {model.system.name} has {n} joints")
    if ranges is None:
        ranges = [(-math.pi, math.pi) if kind == "R" else (0.0, 1.0)
                  for kind in model.system.joints]
    ranges = [tuple(float(x) for x in r) for r in ranges]
    if len(ranges) != n or any(len(r) != 2 or not r[0] < r[1] for r in ranges):
        raise ValueError(f"ranges must be one (min, max) with min < max per joint ({n})")
    for k, (lo, hi) in enumerate(ranges):
        if not lo <= q[k] <= hi:
            raise ValueError(f"q[{k}] = {q[k]:g} lies outside ranges[{k}] = ({lo:g}, {hi:g})")
    return ArmExplorer(model, q, ranges)
