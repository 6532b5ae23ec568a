"""Exercises of lecture 5 (course content: the instructor's answer key).

The page works the pendulum in Cartesian coordinates with the constraint x² + y² − l² = 0:
its constraint matrix, the multiplier in closed form, λ as the rod tension, drift, a
four-bar linkage and a knife edge. The exercises ask for systems and states the page does
not work out:

* 5.1 ``parabola_jacobian``: the constraint matrix of a bead on the parabolic wire
  y = a x² (a row);
* 5.2 ``parabola_multiplier``: the multiplier of that bead, in x and ẋ (a formula);
* 5.3 ``incline_force``: the constraint force on a block pushed horizontally on a frictionless
  incline (a column);
* 5.4 ``slack_angle``: where a bob on a string, launched from the bottom at the speed v0,
  goes slack (a function of v0);
* 5.5 ``flipped_multiplier``: λ for the rod written as l − √(x² + y²) = 0, at a state above
  the pivot's height (a number, 3 significant figures, in N).
"""

import math

import numpy as np
import sympy as sp

import robodyn as rd
from robodyn.checking import Formula, Function, Number

t = rd.t
x, y = rd.dynamicsymbols("x y")
m, g, a, F, alpha = sp.symbols("m g a F alpha", positive=True)
xd = x.diff(t)

ALL_SYMBOLS = [m, g, a, F, alpha, x, y]


def _others(*own):
    return [s for s in ALL_SYMBOLS if s not in own]


# -- 5.1: the constraint matrix of the bead on the parabola ---------------------------------------

_JAC = [a, x, y]


def _jacobian_mistakes():
    return {
        "the factor 2 is missing: differentiating a x² with respect to x brings the exponent "
        "down.":
            sp.Matrix([[-a * x, 1]]),
        "the columns are in the wrong order: column j holds the derivative with respect to "
        "the j-th coordinate, and q = (x, y).":
            sp.Matrix([[1, -2 * a * x]]),
        "that is the matrix of a x² − y = 0, the same wire written with the opposite sign. "
        "The sign of η fixes the sign of λ, so keep η = y − a x² as the exercise writes it.":
            sp.Matrix([[2 * a * x, -1]]),
        "the entry for y is missing: η depends on y as well as on x, and Ψ holds the partial "
        "derivative with respect to each coordinate.":
            sp.Matrix([[-2 * a * x, 0]]),
    }


# -- 5.2: the multiplier of the bead ------------------------------------------------------------

_LAM = [m, g, a, x]


def _bead_lambda(rate=1, norm=None):
    norm = 1 + 4 * a**2 * x**2 if norm is None else norm
    return m * (g + rate * 2 * a * xd**2) / norm


def _lambda_mistakes():
    return {
        "the bead moves on a curved wire, and that needs a force of its own: the rate term "
        "Ψ̇ q̇ of the twice-differentiated constraint is missing (it holds ẋ²).":
            _bead_lambda(rate=0),
        "Ψ M⁻¹ Ψᵀ is not 1/m here: Ψ = (−2 a x, 1) is longer than 1 wherever x ≠ 0.":
            _bead_lambda(norm=1),
        "the rate term has the wrong sign: Ψ̇ = (−2 a ẋ, 0), so Ψ̇ q̇ = −2 a ẋ², and it enters "
        "the closed form of λ with a minus in front.":
            _bead_lambda(rate=-1),
        "that is the size of the force the wire exerts, |Ψᵀλ| = |λ| |Ψ|, not λ itself: Ψ has "
        "the length √(1 + 4 a² x²).":
            _bead_lambda(norm=sp.sqrt(1 + 4 * a**2 * x**2)),
        "the sign is flipped: with η = y − a x² the force on the bead is λ (−2 a x, 1), and "
        "the wire must hold the bead up against gravity, so λ is positive.":
            -_bead_lambda(),
    }


# -- 5.3: the block on the incline ------------------------------------------------------------

_INCLINE = [m, g, F, alpha]
_NORMAL = sp.Matrix([-sp.sin(alpha), sp.cos(alpha)])   # away from the plane, up and back


def _incline_mistakes():
    return {
        "the push is missing from the normal force: a horizontal push towards the slope has a "
        "component into the plane too, and the plane must answer it.":
            m * g * sp.cos(alpha) * _NORMAL,
        "the push's component has the wrong sign: pushing towards +x drives the block into "
        "the plane (which rises to the right), so the plane pushes back harder.":
            (m * g * sp.cos(alpha) - F * sp.sin(alpha)) * _NORMAL,
        "the plane does not carry the whole weight: along the slope the block is free to "
        "accelerate, so only the parts of the forces normal to the plane are held by it.":
            sp.Matrix([0, m * g]),
        "those are the components of the forces along the plane; the plane carries the "
        "components normal to it (the weight's normal part is m g cos α).":
            (m * g * sp.sin(alpha) + F * sp.cos(alpha)) * _NORMAL,
        "the force points into the plane: a frictionless plane can only push the block away "
        "from its surface.":
            -(m * g * sp.cos(alpha) + F * sp.sin(alpha)) * _NORMAL,
    }


# -- 5.4: where the string goes slack -------------------------------------------------------------

STRING = {"l": 0.8, "g": 9.81}
"""The numbers of exercise 5.4: the string's length (m) and gravity (m/s²)."""


def slack_angle(v0, l=STRING["l"], g_=STRING["g"]):
    """The angle θ from the downward vertical (rad) at which a bob launched from the bottom
    with the speed v0 on a string of length l goes slack (for 2 g l < v0² < 5 g l)."""
    return np.arccos((2 * g_ - v0**2 / l) / (3 * g_))


def _slack_mistakes():
    l, g_ = STRING["l"], STRING["g"]
    return {
        "that is where the bob would come to rest if a rigid rod held it. A string cannot "
        "push: it goes slack earlier, where the tension m l θ̇² + m g cos θ reaches zero "
        "while the bob is still moving.":
            lambda v0: np.arccos(1 - v0**2 / (2 * g_ * l)),
        "that angle is measured from the upward vertical; θ is measured from the downward "
        "vertical, where the bob starts.":
            lambda v0: np.pi - slack_angle(v0),
        "your function returns degrees; the exercise asks for radians.":
            lambda v0: np.degrees(slack_angle(v0)),
        "v0 is the bob's speed in m/s, not the angular rate: at the bottom θ̇ = v0 / l.":
            lambda v0: np.arccos((2 * g_ - v0**2 * l) / (3 * g_)),
    }


# -- 5.5: the multiplier of the flipped rod constraint ---------------------------------------------

FLIP = {"m": 0.5, "l": 1.2, "g": 9.81, "theta_deg": 110.0, "theta_dot": 2.5}
"""The numbers of exercise 5.5: bob (kg), rod (m), g, the angle from the downward vertical
(degrees) and the rate θ̇ (rad/s) at that instant."""


def _tension(m_, l, g_, angle, rate):
    return m_ * l * rate**2 + m_ * g_ * math.cos(angle)


def _flip_values():
    p = FLIP
    return p["m"], p["l"], p["g"], math.radians(p["theta_deg"]), p["theta_dot"]


def _flip_expected():
    return _tension(*_flip_values())


def _flip_mistakes():
    m_, l, g_, angle, rate = _flip_values()
    T = _tension(m_, l, g_, angle, rate)
    return {
        "the sign is flipped. With η = l − √(x² + y²), Ψ = −(x, y)/√(x² + y²) is the unit "
        "vector from the bob towards the pivot, so Ψᵀλ pulls towards the pivot when λ > 0.":
            -T,
        "at 110° the bob is above the pivot's height, where cos θ < 0: there the weight's "
        "component along the rod points away from the pivot and lowers the tension.":
            m_ * l * rate**2 - m_ * g_ * math.cos(angle),
        "the weight's component along the rod is missing: the rod supplies the centripetal "
        "force and also holds (or here, pushes against) the weight's part along it.":
            m_ * l * rate**2,
        "that is the multiplier of the page's form x² + y² − l² = 0 with its sign flipped; "
        "the size of λ depends on how η is written, and here Ψ has length 1.":
            T / (2 * l),
        "that is the multiplier of the page's form x² + y² − l² = 0; the exercise writes the "
        "constraint as l − √(x² + y²) = 0, whose Ψ has length 1 and points to the pivot.":
            -T / (2 * l),
        "math.cos and np.cos take radians: convert the 110° first.":
            _tension(m_, l, g_, FLIP["theta_deg"], rate),
    }


EXERCISES = [
    Formula(
        name="parabola_jacobian",
        title="The constraint matrix of a bead on a parabolic wire",
        expected=lambda: sp.Matrix([[-2 * a * x, 1]]),
        mistakes=_jacobian_mistakes,
        symbols=_JAC,
        others=_others(*_JAC),
        hint="Ψ has one row per constraint and one column per coordinate, in the order "
             "q = (x, y): the partial derivatives of η = y − a x².",
        solution="Ψ = [∂η/∂x, ∂η/∂y] = [−2 a x, 1]. It is normal to the wire: the wire's "
                 "tangent (1, 2 a x) gives Ψ · (1, 2 a x) = 0.",
    ),
    Formula(
        name="parabola_multiplier",
        title="The multiplier of the bead on the parabola",
        expected=lambda: _bead_lambda(),
        mistakes=_lambda_mistakes,
        symbols=_LAM,
        others=[F, alpha],
        ranges={"a": (0.3, 2.0)},
        hint="Use the closed form of λ with M = m·1, G = (0, m g), τ = Q = 0 and Ψ from 5.1 (or "
             "eliminate the accelerations by hand as on the page): you need Ψ M⁻¹ Ψᵀ and "
             "Ψ̇ q̇. Replace y and ẏ with y = a x² and ẏ = 2 a x ẋ at the end.",
        solution="Ψ = (−2 a x, 1), Ψ M⁻¹ Ψᵀ = (1 + 4 a² x²)/m, Ψ M⁻¹ (−G) = −g, "
                 "Ψ̇ q̇ = −2 a ẋ². So λ = −m (−g − 2 a ẋ²)/(1 + 4 a² x²) "
                 "= m (g + 2 a ẋ²)/(1 + 4 a² x²). At the vertex this is m g + m v²/ρ, the "
                 "weight plus the centripetal force on the circle of curvature ρ = 1/(2a).",
    ),
    Formula(
        name="incline_force",
        title="The force of an incline on a pushed block",
        expected=lambda: (m * g * sp.cos(alpha) + F * sp.sin(alpha)) * _NORMAL,
        mistakes=_incline_mistakes,
        symbols=_INCLINE,
        others=_others(*_INCLINE),
        ranges={"alpha": (0.1, 1.3)},
        hint="Here M = m·1, G = (0, m g), τ = 0, Q = (F, 0) and Ψ = (sin α, −cos α) is constant "
             "(Ψ̇ = 0). Find λ from the closed form and then the force Ψᵀλ; check that it is "
             "normal to the plane.",
        solution="Ψ M⁻¹ Ψᵀ = 1/m and Ψ M⁻¹ (τ + Q − G) = (F sin α + m g cos α)/m, so "
                 "λ = −(m g cos α + F sin α) and Ψᵀλ = (m g cos α + F sin α) (−sin α, cos α)ᵀ: "
                 "the normal force N = m g cos α + F sin α along the plane's outward normal. "
                 "Rewriting η with another factor changes λ but not this force.",
    ),
    Function(
        name="slack_angle",
        title="Where the string goes slack",
        expected=slack_angle,
        arguments={"v0": (4.2, 5.5)},
        mistakes=_slack_mistakes,
        rtol=1e-6,
        hint="A string pulls but cannot push: it goes slack where the rod tension of section "
             "3 would turn negative. Find θ̇² at the angle θ from energy conservation, put it "
             "into the tension and solve for cos θ.",
        solution="Energy: ½ m l² θ̇² = ½ m v0² − m g l (1 − cos θ), so "
                 "m l θ̇² = m v0²/l − 2 m g (1 − cos θ). The tension "
                 "m v0²/l − 2 m g + 3 m g cos θ is zero at cos θ = (2 g − v0²/l)/(3 g): "
                 "answer_slack = lambda v0: np.arccos((2*9.81 - v0**2/0.8) / (3*9.81)). For "
                 "v0 = 5 m/s that is 1.98 rad (113°), short of the 2.21 rad where a rod would "
                 "stop the bob.",
    ),
    Number(
        name="flipped_multiplier",
        title="The multiplier of the rod written as l − √(x² + y²) = 0",
        expected=_flip_expected,
        precision=3,
        unit="N",
        mistakes=_flip_mistakes,
        hint="Find the tension from θ and θ̇ first. Then work out Ψ = ∂η/∂(x, y) for this η, "
             "and ask which λ makes the force Ψᵀλ equal to the rod's pull on the bob.",
        solution="T = m l θ̇² + m g cos θ = 0.5·1.2·2.5² + 0.5·9.81·cos 110° "
                 "= 3.75 − 1.678 = 2.072 N (the rod pulls). Ψ = −(x, y)/√(x² + y²) is the unit "
                 "vector towards the pivot, so Ψᵀλ = T·(towards the pivot) gives λ = T = "
                 "2.07 N. (The page's x² + y² − l² = 0 would give −T/(2l).)",
    ),
]
