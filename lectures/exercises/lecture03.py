"""Exercises of lecture 3 (course content: the instructor's answer key).

The page derives the point-mass pendulum, the rigid-body pendulum in general (inertia I about
the centre of mass at r from the pivot), the uniform rod pivoted at its end, the exact period
of the point mass at large amplitude, damping and the one-link arm with a tip payload. The
exercises ask for variants the page does not work out:

* 3.1 ``hoop_eom``: the equation of motion of a thin hoop hung from a nail on its rim
  (a formula);
* 3.2 ``offset_rod_frequency``: the small-angle angular frequency of a uniform rod pivoted a
  distance d from its centre (a formula);
* 3.3 ``composite_period``: the period of a rod with a disk at its end, released from rest at
  60° (a number, 3 significant figures, in s);
* 3.4 ``spring_pendulum_misprint``: a printed derivation of the pendulum on a spring has a
  ½ error and a sign error; the corrected pair of equations (a column; find-the-misprint);
* 3.5 ``period_changes``: seven changes to a pendulum, each making the period longer,
  shorter, or leaving it unchanged (a choice list).
"""

import math

import sympy as sp

import robodyn as rd
from robodyn.checking import Choice, Formula, Number

t = rd.t
th = rd.dynamicsymbols("theta")
r = rd.dynamicsymbols("r")
m, g, R, l, d, k, l_0 = sp.symbols("m g R l d k l_0", positive=True)

ALL_SYMBOLS = [m, g, R, l, d, k, l_0, th, r]


def _others(*own):
    return [s for s in ALL_SYMBOLS if s not in own]


thd, thdd = th.diff(t), th.diff(t, 2)
rd_, rdd = r.diff(t), r.diff(t, 2)


# -- 3.1: the hoop on a nail -------------------------------------------------------------------

_HOOP = [m, R, g, th]


def _hoop(inertia, weight_arm):
    return inertia * thdd + m * g * weight_arm * sp.sin(th)


def _hoop_mistakes():
    return {
        "m R² is the hoop's inertia about its own centre, but the hoop turns about the nail on "
        "its rim, a distance R from the centre: the parallel-axis theorem adds the term that "
        "belongs to that distance.":
            _hoop(m * R**2, R),
        "½ m R² is the inertia of a uniform disk about its centre. In a thin hoop every bit of "
        "mass lies at the distance R from the centre.":
            _hoop(m * R**2 / 2, R),
        "that is a disk hung by its rim (½ m R² + m R²). In a thin hoop every bit of mass lies "
        "at the distance R from the centre, so its inertia about the centre is larger than a "
        "disk's.":
            _hoop(3 * m * R**2 / 2, R),
        "gravity acts at the centre of mass, which is the centre of the hoop, a distance R "
        "from the nail, not the far end of the diameter.":
            _hoop(2 * m * R**2, 2 * R),
        "that is a point mass at the far end of the diameter, 2R below the nail. The hoop's "
        "mass is spread around the ring: its centre of mass is only R from the nail, and its "
        "inertia about the nail is found with the parallel-axis theorem.":
            _hoop(4 * m * R**2, 2 * R),
    }


# -- 3.2: the rod pivoted off its end ------------------------------------------------------------

_ROD = [m, g, l, d]


def _omega(inertia_per_mass, arm):
    return sp.sqrt(g * arm / inertia_per_mass)


def _rod_expected():
    return _omega(l**2 / 12 + d**2, d)


def _rod_mistakes():
    return {
        "that is a point mass at the distance d: the rod's own inertia about its centre, "
        "spread along its length l, is missing, and it slows the swing.":
            sp.sqrt(g / d),
        "the inertia about the centre of mass alone: the rod turns about the pivot, a distance "
        "d from its centre, so the parallel-axis term belongs in the inertia too.":
            sp.sqrt(12 * g * d / l**2),
        "⅓ m l² is the inertia about the END of the rod; the parallel-axis theorem starts from "
        "the inertia about the centre of mass, which is four times smaller.":
            _omega(l**2 / 3 + d**2, d),
        "that is the frequency f = ω_n/(2π) in hertz (swings per second); the exercise asks "
        "for the natural (angular) frequency ω_n in rad/s.":
            _rod_expected() / (2 * sp.pi),
        "that is ω_n², not ω_n: take the square root.":
            _rod_expected()**2,
    }


# -- 3.3: the period of a rod with a disk, from 60° -----------------------------------------------

COMPOSITE = {"m_rod": 0.4, "L": 0.6, "m_disk": 1.2, "R": 0.2, "g": 9.81, "theta0_deg": 60.0}
"""The numbers of exercise 3.3: a uniform rod (m_rod, L) pivoted at its top end, with a uniform
disk (m_disk, radius R) fixed by its centre to the rod's lower end, swinging in the disk's
plane; released from rest at theta0_deg."""


def ellipk(parameter):
    """The complete elliptic integral of the first kind K(μ), μ the parameter (as scipy's)."""
    return float(sp.elliptic_k(sp.Float(parameter, 30)))


def period_from_rest(inertia, weight_moment, theta0):
    """The exact period of J θ̈ + M g d sin θ = 0 from rest at theta0 (rad): the point-mass
    formula with l/g replaced by J / (M g d); `weight_moment` is M g d."""
    return 4 * math.sqrt(inertia / weight_moment) * ellipk(math.sin(theta0 / 2) ** 2)


def _composite(rod_inertia=None, disk_own=None, disk_at=None, modulus=False, small=False):
    c = COMPOSITE
    mr, L, md, Rd, g_ = c["m_rod"], c["L"], c["m_disk"], c["R"], c["g"]
    rod = mr * L**2 / 3 if rod_inertia is None else rod_inertia
    own = md * Rd**2 / 2 if disk_own is None else disk_own
    shift = md * L**2 if disk_at is None else disk_at
    inertia = rod + own + shift
    weight = (mr * L / 2 + md * L) * g_
    th0 = math.radians(c["theta0_deg"])
    if small:
        return 2 * math.pi * math.sqrt(inertia / weight)
    if modulus:
        return 4 * math.sqrt(inertia / weight) * ellipk(math.sin(th0 / 2))
    return period_from_rest(inertia, weight, th0)


def _composite_mistakes():
    c = COMPOSITE
    return {
        "that is the small-angle period 2π/ω_n. Released from 60° the pendulum swings well "
        "beyond the small-angle range, and its period is longer: section 4's exact period "
        "holds for any pendulum whose equation has the form J θ̈ + (weight × lever arm) sin θ "
        "= 0.":
            _composite(small=True),
        "the disk is treated as a point mass at the rod's end: it is a body of its own size, "
        "and its own inertia ½ m R² about its centre adds to the inertia about the pivot.":
            _composite(disk_own=0.0),
        "the rod's inertia about the pivot is ⅓ m L² (about its end), not 1/12 m L² (about its "
        "centre): the rod turns about its top end.":
            _composite(rod_inertia=c["m_rod"] * c["L"] ** 2 / 12),
        "the disk's inertia is taken about its own centre only, but the disk swings around the "
        "pivot, L away: use the parallel-axis theorem.":
            _composite(disk_at=0.0),
        "scipy.special.ellipk takes the PARAMETER sin²(θ0/2), not the modulus sin(θ0/2).":
            _composite(modulus=True),
    }


# -- 3.4: the pendulum on a spring, find the misprint ---------------------------------------------

_SPRING = [m, g, k, l_0, r, th]


def _spring(centrifugal=1, coriolis=2, gravity=1):
    return sp.Matrix([
        m * rdd - centrifugal * m * r * thd**2 - m * g * sp.cos(th) + k * (r - l_0),
        m * r**2 * thdd + coriolis * m * r * rd_ * thd + gravity * m * g * r * sp.sin(th)])


def _spring_mistakes():
    half = sp.Rational(1, 2)
    return {
        "that is the printed result, with both errors still in it. Check each partial "
        "derivative of lines 3 to 6 again, one by one.":
            _spring(centrifugal=half, gravity=-1),
        "the r equation is right now, but the θ equation still makes gravity push the bob "
        "away from the bottom: for small swings it would not come back. Check the sign of "
        "∂L/∂θ, with L = T − V.":
            _spring(gravity=-1),
        "the θ equation is right now, but the r equation still has one term too small. "
        "Differentiate the kinetic energy with respect to r once more: r appears squared in "
        "it.":
            _spring(centrifugal=half),
        "d/dt (m r² θ̇) needs the product rule, and d/dt (r²) = 2 r ṙ: the Coriolis term of the "
        "θ equation is half what it should be.":
            _spring(coriolis=1),
        "the centrifugal term has the wrong sign: whirling the bob round stretches the spring, "
        "so the term in θ̇² must act outwards, against the spring force k (r − l₀).":
            _spring(centrifugal=-1),
    }


# -- 3.5: longer, shorter or unchanged ----------------------------------------------------------

CHANGES = (
    "The hoop of exercise 3.1 is replaced by a uniform disk of the same mass and radius, hung "
    "from a nail at its rim.",
    "The bob of a point-mass pendulum is replaced by one twice as heavy, on the same rod.",
    "A pendulum clock is taken from the Earth to the Moon.",
    "A uniform rod that swings about one end is re-hung from a pivot a quarter of its length "
    "from that end.",
    "A lump of putty (a point mass) is stuck to a uniform rod swinging about its end, at the "
    "rod's midpoint.",
    "The amplitude of a point-mass pendulum is raised from 5° to 40°.",
    "A little viscous damping is added at the pivot (the pendulum still oscillates).",
)
CHANGE_ANSWERS = ["shorter", "unchanged", "longer", "shorter", "shorter", "longer", "longer"]


EXERCISES = [
    Formula(
        name="hoop_eom",
        title="The equation of motion of a hoop on a nail",
        expected=lambda: _hoop(2 * m * R**2, R),
        mistakes=_hoop_mistakes,
        symbols=_HOOP,
        others=_others(*_HOOP),
        up_to_sign=True,
        hint="Treat the hoop as a rigid-body pendulum: find its inertia about its centre (all "
             "the mass is at the distance R from it), move it to the nail with the "
             "parallel-axis theorem, and note where the centre of mass sits.",
        solution="About its centre a thin hoop has I = m R² (every bit of mass is R away). The "
                 "nail is on the rim, R from the centre, so the pivot sees I + m R² = 2 m R², "
                 "and the centre of mass hangs R below the nail: "
                 "2 m R² θ̈ + m g R sin θ = τ. (It swings like a point-mass pendulum of length "
                 "2R, its diameter.)",
    ),
    Formula(
        name="offset_rod_frequency",
        title="The natural frequency of a rod pivoted off its end",
        expected=_rod_expected,
        mistakes=_rod_mistakes,
        symbols=_ROD,
        others=_others(*_ROD),
        ranges={"l": (1.0, 2.0), "d": (0.05, 0.5)},
        hint="ω_n² is the stiffness of the gravity torque at the bottom divided by the inertia "
             "about the pivot. Start from the rod's inertia about its centre and move it to "
             "the pivot; the weight acts at the centre.",
        solution="About its centre the rod has I = m l²/12; the pivot is d away, so it sees "
                 "m (l²/12 + d²). Gravity's torque is m g d sin θ ≈ m g d θ. Hence "
                 "ω_n = √(g d / (l²/12 + d²)) = √(12 g d / (l² + 12 d²)); the mass cancels. For "
                 "d = l/2 this is the page's √(3 g/(2 l)); the swing is fastest for d = l/√12.",
    ),
    Number(
        name="composite_period",
        title="The period of a rod with a disk, released from 60°",
        expected=lambda: _composite(),
        precision=3,
        unit="s",
        mistakes=_composite_mistakes,
        hint="Find the inertia about the pivot (rod about its end, plus disk about its centre "
             "moved to the pivot) and the weight's moment M g d (each weight times its "
             "distance from the pivot). The equation J θ̈ + M g d sin θ = 0 is the point-mass "
             "pendulum's with g/l replaced by M g d / J, so section 4's exact period applies.",
        solution="J = 0.4·0.6²/3 + ½·1.2·0.2² + 1.2·0.6² = 0.048 + 0.024 + 0.432 = 0.504 kg·m²; "
                 "M g d = (0.4·0.3 + 1.2·0.6)·9.81 = 8.2404 N·m. "
                 "T = 4 √(J / (M g d)) K(sin² 30°) = 4·0.24731·1.68575 = 1.668 s, so 1.67 s "
                 "(the small-angle value 2π √(J/(M g d)) = 1.554 s is 7 % short).",
    ),
    Formula(
        name="spring_pendulum_misprint",
        title="Find the misprints: the pendulum on a spring",
        expected=lambda: _spring(),
        mistakes=_spring_mistakes,
        symbols=_SPRING,
        others=_others(*_SPRING),
        up_to_sign=True,
        hint="Redo each partial derivative of L = T − V yourself and compare line by line. "
             "Then test the result with physics: in a slow, small swing the θ equation must "
             "pull the bob back to θ = 0, and whirling the bob round must stretch the spring.",
        solution="Line 4 is wrong: ∂(½ m r² θ̇²)/∂r = m r θ̇² (the ½ cancels against the 2 of "
                 "r²), so ∂L/∂r = m r θ̇² + m g cos θ − k (r − l₀). Line 6 is wrong: "
                 "∂L/∂θ = −∂V/∂θ = −m g r sin θ. The equations are "
                 "m r̈ − m r θ̇² − m g cos θ + k (r − l₀) = 0 and "
                 "m r² θ̈ + 2 m r ṙ θ̇ + m g r sin θ = 0.",
    ),
    Choice(
        name="period_changes",
        title="Longer, shorter or unchanged?",
        options=("longer", "shorter", "unchanged"),
        expected=CHANGE_ANSWERS,
        hint="For small swings T = 2π √(J / (M g d)): J the inertia about the pivot, M g d the "
             "weight times the distance from the pivot to the centre of mass. Ask how each "
             "change moves J and M g d. Two items are about effects beyond the small-angle, "
             "undamped model (sections 4 and 6).",
        solution="1 shorter: the disk has J = (3/2) m R² instead of 2 m R², the same m g R. "
                 "2 unchanged: m cancels from J/(m g l). 3 longer: g is six times smaller. "
                 "4 shorter: J/(M g d) = (l²/12 + d²)/(g d) is 2 l/(3 g) at d = l/2 but "
                 "7 l/(12 g) at d = l/4. 5 shorter: a point mass at l/2 alone would swing like a "
                 "pendulum of length l/2, faster than the rod (2 l/3); the pair lies between. "
                 "6 longer: the period grows with the amplitude (about 3 % at 40°). "
                 "7 longer: ω_d = √(ω_n² − σ²) < ω_n.",
    ),
]
