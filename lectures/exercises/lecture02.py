"""Exercises of lecture 2 (course content: the instructor's answer key).

The page works the cart on one spring, with a damper and a harmonic force. The exercises
ask for variants it does not work out:

* 2.1 ``two_springs_eom``: the cart between two walls, a spring k1 on one side, k2 on the
  other, and a damper c (the equation of motion);
* 2.2 ``incline_eom``: a block on a frictionless slope of angle β, held by a spring along the
  slope, x from the relaxed spring down the slope (the equation of motion);
* 2.3 ``series_frequency``: the natural frequency of a mass hanging from two springs one
  below the other (a number, 3 figures, rad/s);
* 2.4 ``incline_free_response``: the free response x(t) of the damped block on the slope,
  for given x0, v0, x measured from the relaxed spring (a function);
* 2.5 ``shaken_wall_amplitude``: the steady-state amplitude of the damped cart whose spring
  is tied to a wall shaken as Y cos(ω t) (a formula; ω is the symbol `omega`, `w` in code).
"""

import numpy as np
import sympy as sp

import robodyn as rd
from robodyn.checking import Formula, Function, Number

t = rd.t
x = rd.dynamicsymbols("x")
xd, xdd = x.diff(t), x.diff(t, 2)
m, k, c, g, k1, k2, Y = sp.symbols("m k c g k1 k2 Y", positive=True)
w = sp.Symbol("omega", positive=True)      # the driving frequency ω
beta = sp.Symbol("beta", positive=True)

ALL_SYMBOLS = [m, k, c, g, k1, k2, w, Y, beta, x]


def _others(*own):
    return [s for s in ALL_SYMBOLS if s not in own]


# -- 2.1: the cart between two springs, with a damper -----------------------------------------

_TWO_SYMBOLS = [m, c, k1, k2, x]


def _two_mistakes():
    return {
        "when the cart moves, one spring is stretched and the other compressed, and both push it "
        "back towards the middle: their energies ½ k1 x² and ½ k2 x² add up.":
            m * xdd + c * xd + (k1 - k2) * x,
        "that is the stiffness of two springs one after the other (in series). Here each spring "
        "ties the cart to its own wall, so each changes its length by the whole x.":
            m * xdd + c * xd + k1 * k2 / (k1 + k2) * x,
        "one of the springs is missing: both act on the cart.":
            m * xdd + c * xd + k1 * x,
        "the other spring is missing: both act on the cart.":
            m * xdd + c * xd + k2 * x,
    }


# -- 2.2: the block on a slope ------------------------------------------------------------------

_INCLINE_SYMBOLS = [m, k, g, beta, x]


def _incline_mistakes():
    return {
        "gravity is missing: on a slope the weight has a component along x, so V has a gravity "
        "term besides the spring's ½ k x².":
            m * xdd + k * x,
        "the whole weight m g does not act along the slope: only its component along x does "
        "(the normal force of the slope takes the rest). Check your answer at β = 0, level "
        "ground, where gravity must drop out.":
            m * xdd + k * x - m * g,
        "check the factor of the gravity term at β = 0, level ground: gravity must drop out "
        "there, and a vertical slope (β = π/2) must give a hanging spring.":
            m * xdd + k * x - m * g * sp.cos(beta),
        "x grows down the slope, so the block loses height, and potential energy of gravity, "
        "as x grows: check the sign that gives in ∂L/∂x.":
            m * xdd + k * x + m * g * sp.sin(beta),
    }


# -- 2.3: two springs one below the other ------------------------------------------------------

HANGING = {"m": 0.8, "k1": 12.0, "k2": 24.0, "g": 9.81}


def _series_stiffness():
    return HANGING["k1"] * HANGING["k2"] / (HANGING["k1"] + HANGING["k2"])


def _series_expected():
    return float(np.sqrt(_series_stiffness() / HANGING["m"]))


def _series_mistakes():
    mass, up, low = HANGING["m"], HANGING["k1"], HANGING["k2"]
    return {
        "that adds the two stiffnesses, as for two springs side by side (in parallel). One "
        "below the other, both springs carry the same force and their stretches add up.":
            float(np.sqrt((up + low) / mass)),
        "that is the upper spring alone; the lower spring stretches too, which makes the "
        "pair softer than either spring.": float(np.sqrt(up / mass)),
        "that is the lower spring alone; the upper spring stretches too, which makes the "
        "pair softer than either spring.": float(np.sqrt(low / mass)),
        "that is the period of the oscillation, in seconds, not its natural frequency.":
            float(2 * np.pi / _series_expected()),
        "that is the square of the natural frequency: ω_n² = k/m.":
            float(_series_stiffness() / mass),
        "a stiffness alone is not a frequency: the mass sets how fast the spring can swing it.":
            float(np.sqrt(_series_stiffness())),
    }


# -- 2.4: the free response on the slope -------------------------------------------------------

SLOPE = {"m": 0.4, "k": 10.0, "c": 0.8, "g": 9.81, "beta": np.pi / 6}


def _slope_numbers():
    mass, stiff, damp = SLOPE["m"], SLOPE["k"], SLOPE["c"]
    wn = np.sqrt(stiff / mass)
    zeta = damp / (2 * np.sqrt(stiff * mass))
    shift = mass * SLOPE["g"] * np.sin(SLOPE["beta"]) / stiff
    return wn, zeta, shift


def _decaying(t, x0, v0, wn, zeta, wd=None):
    """The underdamped free response about x = 0 (the page's closed form)."""
    wd = wn * np.sqrt(1 - zeta**2) if wd is None else wd
    return np.exp(-zeta * wn * t) * (x0 * np.cos(wd * t)
                                     + (v0 + zeta * wn * x0) / wd * np.sin(wd * t))


def _slope_expected(t, x0, v0):
    wn, zeta, shift = _slope_numbers()
    return shift + _decaying(t, x0 - shift, v0, wn, zeta)


def _slope_mistakes():
    wn, zeta, shift = _slope_numbers()
    cos_shift = SLOPE["m"] * SLOPE["g"] * np.cos(SLOPE["beta"]) / SLOPE["k"]
    return {
        "that oscillates about the relaxed spring, x = 0; on the slope the weight stretches "
        "the spring, and the block oscillates about the position where the spring force "
        "balances the weight's component along the slope.":
            lambda t, x0, v0: _decaying(t, x0, v0, wn, zeta),
        "the equilibrium is shifted, but the oscillation must start from the given x0: what "
        "decays is the distance from the equilibrium, whose start is not x0.":
            lambda t, x0, v0: shift + _decaying(t, x0, v0, wn, zeta),
        "the shift of the equilibrium has the wrong sign: x grows down the slope, and the "
        "weight pulls the block that way.":
            lambda t, x0, v0: -shift + _decaying(t, x0 + shift, v0, wn, zeta),
        "the shift of the equilibrium uses the weight's component across the slope; along "
        "the slope (along x) it is the other one.":
            lambda t, x0, v0: cos_shift + _decaying(t, x0 - cos_shift, v0, wn, zeta),
        "the damper is missing: the oscillation must die out.":
            lambda t, x0, v0: shift + _decaying(t, x0 - shift, v0, wn, 0.0),
        "a damped oscillator swings at the damped frequency ω_d = ω_n √(1 − ζ²), a little "
        "slower than ω_n.":
            lambda t, x0, v0: shift + _decaying(t, x0 - shift, v0, wn, zeta, wd=wn),
    }


# -- 2.5: the cart on a shaken wall ------------------------------------------------------------

_SHAKEN_SYMBOLS = [m, k, c, w, Y]


def _shaken_expected():
    return k * Y / sp.sqrt((k - m * w**2) ** 2 + (c * w) ** 2)


def _shaken_mistakes():
    root = sp.sqrt((k - m * w**2) ** 2 + (c * w) ** 2)
    return {
        "the shaken wall acts on the cart through the spring: the force it adds is not its "
        "displacement Y but the spring force that displacement makes.":
            Y / root,
        "that would be right if the damper were tied to the shaken wall too; here it is tied "
        "to the fixed floor, so only the spring passes the wall's motion on.":
            Y * sp.sqrt(k**2 + (c * w) ** 2) / root,
        "that is the motion of the wall itself: the cart follows it only when the shaking is "
        "slow (ω → 0).":
            Y,
        "the amplitude of A cos ωt + B sin ωt is √(A² + B²): the square root is missing.":
            k * Y / root**2,
    }


EXERCISES = [
    Formula(
        name="two_springs_eom",
        title="A cart between two springs, with a damper",
        expected=lambda: m * xdd + c * xd + (k1 + k2) * x,
        mistakes=_two_mistakes,
        symbols=_TWO_SYMBOLS,
        others=_others(*_TWO_SYMBOLS),
        up_to_sign=True,
        up_to_factor=True,
        hint="Write the potential energy of each spring: by how much does each change its length "
             "when the cart moves by x? The damper enters through its generalized force, not "
             "through L.",
        solution="T = ½ m ẋ², V = ½ k1 x² + ½ k2 x² (one spring stretched by x, the other "
                 "compressed by x), Q = −c ẋ. The Euler–Lagrange equation gives m ẍ + (k1 + k2) x "
                 "= −c ẋ, that is m ẍ + c ẋ + (k1 + k2) x = 0: springs side by side add their "
                 "stiffnesses.",
    ),
    Formula(
        name="incline_eom",
        title="A block on a slope, held by a spring",
        expected=lambda: m * xdd + k * x - m * g * sp.sin(beta),
        mistakes=_incline_mistakes,
        symbols=_INCLINE_SYMBOLS,
        others=_others(*_INCLINE_SYMBOLS),
        ranges={"beta": (0.1, 1.4)},
        up_to_sign=True,
        up_to_factor=True,
        hint="Besides the spring's ½ k x², V has a gravity term: how much height does the block "
             "lose when it slides a distance x down the slope?",
        solution="The block is at the height −x sin β (relative to where the spring is relaxed), "
                 "so V = ½ k x² − m g x sin β and T = ½ m ẋ². The Euler–Lagrange equation gives "
                 "m ẍ + k x − m g sin β = 0. The block oscillates about x = m g sin β / k with the "
                 "same ω_n = √(k/m) as on level ground.",
    ),
    Number(
        name="series_frequency",
        title="A mass hanging from two springs, one below the other",
        expected=_series_expected,
        precision=3,
        unit="rad/s",
        mistakes=_series_mistakes,
        hint="Let the mass move by x below its equilibrium. The two springs carry the same "
             "force, so each stretches in inverse proportion to its stiffness, and the two "
             "stretches add up to x. Which single spring would do the same?",
        solution="The same force F stretches the springs by F/k1 and F/k2, so x = F (1/k1 + 1/k2) "
                 "and the pair acts as one spring of k = k1 k2 / (k1 + k2) = 12·24/36 = 8 N/m. "
                 "Gravity only shifts the equilibrium, so ω_n = √(k/m) = √(8/0.8) = 3.16 rad/s.",
    ),
    Function(
        name="incline_free_response",
        title="The free response of the damped block on a slope",
        expected=_slope_expected,
        arguments={"t": (0.0, 4.0), "x0": (-0.3, 0.5), "v0": (-1.5, 1.5)},
        mistakes=_slope_mistakes,
        rtol=1e-6,
        hint="Write the equation of motion with the damper, and move the origin to the "
             "equilibrium, where the spring balances the weight's component along the slope: "
             "about it the equation is the damped cart's of section 6, with shifted initial "
             "conditions.",
        solution="m ẍ + c ẋ + k x = m g sin β. With δ = m g sin β / k = 0.1962 m and y = x − δ: "
                 "m ÿ + c ẏ + k y = 0, ω_n = √(k/m) = 5 rad/s, ζ = c / (2 √(k m)) = 0.2, "
                 "ω_d = ω_n √(1 − ζ²). So x(t) = δ + e^(−ζ ω_n t) ((x0 − δ) cos ω_d t + "
                 "(v0 + ζ ω_n (x0 − δ)) / ω_d sin ω_d t).",
    ),
    Formula(
        name="shaken_wall_amplitude",
        title="A cart whose wall is shaken",
        expected=_shaken_expected,
        mistakes=_shaken_mistakes,
        symbols=_SHAKEN_SYMBOLS,
        others=_others(*_SHAKEN_SYMBOLS),
        hint="The spring's length changes by x − Y cos(ω t), so the wall's motion enters V. "
             "Write the equation of motion, move everything that does not depend on x to the "
             "right: it is a harmonic force. Which amplitude does it have?",
        solution="V = ½ k (x − Y cos ωt)², Q = −c ẋ, so m ẍ + c ẋ + k x = k Y cos ωt: the cart "
                 "of section 7 driven by F0 = k Y. Its steady-state amplitude is "
                 "X = k Y / √((k − m ω²)² + (c ω)²).",
    ),
]
