"""Exercises of lecture 1 (course content: the instructor's answer key).

The arm of the lecture is the rigid-body pendulum: a link of mass m whose centre of mass
lies at r from the pivot, inertia I about the centre of mass, angle θ from the downward
vertical, gravity g. The exercises ask for variants the page does not work out:

* 1.1 ``payload_holding_torque``: the torque that holds the arm at θ with a point payload
  m_p at the distance l from the pivot (a formula);
* 1.2 ``counterweight_torque``: a printed derivation for the arm with a counterweight m_c at
  the distance l_c on the far side of the pivot has one wrong line; the corrected torque for
  the acceleration α at the angle θ (a formula; find-the-misprint);
* 1.3 ``payload_peak_torque``: the largest torque of the quintic swing 0 → π/2 of the
  lecture's arm with a 0.4 kg payload at its tip, in 0.5 s (a number, 3 figures, N·m);
* 1.4 ``forward_or_inverse``: six new tasks, each "forward" or "inverse" dynamics.
"""

import numpy as np
import sympy as sp

from robodyn.checking import Choice, Formula, Number

m, g, r, I, m_p, l, m_c, l_c = sp.symbols("m g r I m_p l m_c l_c", positive=True)
theta, alpha = sp.symbols("theta alpha", real=True)

ALL_SYMBOLS = [m, g, r, I, m_p, l, m_c, l_c, theta, alpha]


def _others(*own):
    return [s for s in ALL_SYMBOLS if s not in own]


# -- 1.1: the holding torque with a payload at the tip ----------------------------------------

_HOLD_SYMBOLS = [m, g, r, m_p, l, theta]


def _hold_mistakes():
    return {
        "the payload sits at the tip, a distance l from the pivot, not at the centre of mass of "
        "the link: its weight has its own lever arm.":
            (m + m_p) * g * r * sp.sin(theta),
        "the payload's weight is missing: the motor carries the link and what the link holds.":
            m * g * r * sp.sin(theta),
        "θ is measured from the downward vertical, so the lever arm of a weight at the distance "
        "d from the pivot is not d cos θ. Draw the arm and find the horizontal distance of each "
        "weight from the pivot.":
            (m * r + m_p * l) * g * sp.cos(theta),
        "that is the potential energy of the loaded arm, not a torque: the gravity torque is "
        "the derivative of V with respect to θ.":
            (m * r + m_p * l) * g * (1 - sp.cos(theta)),
    }


# -- 1.2: the counterweight, find the misprint ------------------------------------------------

_CW_SYMBOLS = [m, g, r, I, m_c, l_c, theta, alpha]


def _cw_expected():
    return (I + m * r**2 + m_c * l_c**2) * alpha + (m * r - m_c * l_c) * g * sp.sin(theta)


def _cw_mistakes():
    inertia = I + m * r**2 + m_c * l_c**2
    return {
        "that is the printed result, and one line of the printed derivation is wrong. Where is "
        "the counterweight when the arm hangs straight down, and does its height grow or shrink "
        "as θ grows from 0?":
            inertia * alpha + (m * r + m_c * l_c) * g * sp.sin(theta),
        "the counterweight turns with the link: it adds its own inertia about the pivot, as the "
        "kinetic energy of line 2 says.":
            (I + m * r**2) * alpha + (m * r - m_c * l_c) * g * sp.sin(theta),
        "a mass on the far side of the pivot still adds inertia: its kinetic energy is positive "
        "whichever side it is on (the distance enters squared).":
            (I + m * r**2 - m_c * l_c**2) * alpha + (m * r - m_c * l_c) * g * sp.sin(theta),
        "the counterweight is missing from the gravity torque: its weight has a lever arm too, "
        "on the other side of the pivot.":
            inertia * alpha + m * r * g * sp.sin(theta),
    }


# -- 1.3: the peak torque of the loaded, faster swing -----------------------------------------

ARM = {"m": 1.5, "r": 0.3, "I": 0.045, "g": 9.81}
PAYLOAD = {"m_p": 0.4, "l": 0.6}
T_FINAL = 0.5
THETA_FINAL = np.pi / 2


def swing_torque(u, inertia, weight, t_final=T_FINAL):
    """τ at u = t / t_f of the quintic swing 0 → π/2, for τ = inertia θ̈ + weight sin θ."""
    theta_u = THETA_FINAL * (10 * u**3 - 15 * u**4 + 6 * u**5)
    theta_dd = THETA_FINAL * (60 * u - 180 * u**2 + 120 * u**3) / t_final**2
    return inertia * theta_dd + weight * np.sin(theta_u)


def peak_torque(inertia, weight, t_final=T_FINAL):
    """The largest |τ| over the swing: a grid, then a finer grid around its best sample."""
    u = np.linspace(0.0, 1.0, 2001)
    tau = np.abs(swing_torque(u, inertia, weight, t_final))
    k = int(np.argmax(tau))
    fine = np.linspace(u[max(k - 1, 0)], u[min(k + 1, len(u) - 1)], 20001)
    return float(np.max(np.abs(swing_torque(fine, inertia, weight, t_final))))


def _loaded():
    link_inertia = ARM["I"] + ARM["m"] * ARM["r"] ** 2
    payload_inertia = PAYLOAD["m_p"] * PAYLOAD["l"] ** 2
    link_weight = ARM["m"] * ARM["g"] * ARM["r"]
    payload_weight = PAYLOAD["m_p"] * ARM["g"] * PAYLOAD["l"]
    return link_inertia, payload_inertia, link_weight, payload_weight


def _peak_expected():
    ji, jp, wl, wp = _loaded()
    return peak_torque(ji + jp, wl + wp)


def _peak_mistakes():
    ji, jp, wl, wp = _loaded()
    return {
        "that is the swing of the arm without its payload: the payload adds both weight and "
        "inertia about the pivot.": peak_torque(ji, wl),
        "the payload's inertia about the pivot is missing: a point mass at the distance l adds "
        "m_p l² to the inertia that multiplies θ̈.": peak_torque(ji, wl + wp),
        "the payload's weight is missing: it adds m_p g l sin θ to the gravity torque.":
            peak_torque(ji + jp, wl),
        "that is only the largest inertial torque; gravity is still acting while the arm "
        "accelerates, and the two add up.": peak_torque(ji + jp, 0.0),
        "that is the torque that holds the loaded arm at the end of the swing; in a fast swing "
        "the largest torque comes earlier, while the arm accelerates.": wl + wp,
    }


# -- 1.4: forward or inverse, six new tasks ---------------------------------------------------

TASKS = (
    "Emergency stop: the brakes clamp each joint with a known torque while the arm moves at "
    "full speed. How far does the arm travel before it stands still?",
    "Hand guiding: at every pose the operator pushes the arm to, the drives must give exactly "
    "the torques that cancel the weight of the links, so that the arm floats.",
    "A digital twin predicts where the arm will be 50 ms from now, from the torque commands "
    "just sent to the drives.",
    "Collision detection: at each instant, compare the measured motor torques with the torques "
    "that the commanded motion needs; a large gap means the arm has hit something.",
    "A gearbox maker asks for the torque the gearbox of joint 2 has to carry while the arm "
    "follows a given welding path.",
    "Before a PD controller runs on the real robot, its gains are tried in software: how does "
    "the arm respond to a step in the set point under the controller's torque law?",
)
KINDS = ["forward", "inverse", "forward", "inverse", "inverse", "forward"]


EXERCISES = [
    Formula(
        name="payload_holding_torque",
        title="Holding the arm with a payload at its tip",
        expected=lambda: (m * r + m_p * l) * g * sp.sin(theta),
        mistakes=_hold_mistakes,
        symbols=_HOLD_SYMBOLS,
        others=_others(*_HOLD_SYMBOLS),
        hint="At rest only the gravity term G(θ) = ∂V/∂θ of the standard form is left. Write "
             "the potential energy of the link and of the payload, each from the height of its "
             "own mass, and differentiate.",
        solution="V = m g r (1 − cos θ) + m_p g l (1 − cos θ), so τ = G(θ) = (m r + m_p l) g "
                 "sin θ: each weight times its own lever arm, r sin θ and l sin θ.",
    ),
    Formula(
        name="counterweight_torque",
        title="Find the misprint: the arm with a counterweight",
        expected=_cw_expected,
        mistakes=_cw_mistakes,
        symbols=_CW_SYMBOLS,
        others=_others(*_CW_SYMBOLS),
        hint="Check each printed line with θ = 0 in mind: the arm hangs down, so the "
             "counterweight is above the pivot. Is its potential energy largest or smallest "
             "there?",
        solution="Line 3 is wrong. The counterweight is at the height l_c cos θ, so its "
                 "potential energy is + m_c g l_c cos θ (largest at θ = 0, where it is on top), "
                 "and V = m g r (1 − cos θ) + m_c g l_c cos θ. Then ∂V/∂θ = (m r − m_c l_c) g "
                 "sin θ and τ = (I + m r² + m_c l_c²) α + (m r − m_c l_c) g sin θ. The "
                 "counterweight adds inertia but takes gravity torque away; with m_c l_c = m r "
                 "the arm balances at every angle.",
    ),
    Number(
        name="payload_peak_torque",
        title="The peak torque of a faster swing with a payload",
        expected=_peak_expected,
        precision=3,
        unit="N·m",
        mistakes=_peak_mistakes,
        hint="The loaded arm obeys τ = (I + m r² + m_p l²) θ̈ + (m r + m_p l) g sin θ. Sample the "
             "quintic of section 5 with t_f = 0.5 s finely, evaluate τ at every sample and take "
             "the largest |τ|.",
        solution="Inertia about the pivot 0.045 + 1.5·0.3² + 0.4·0.6² = 0.324 kg·m², weight "
                 "term (1.5·0.3 + 0.4·0.6)·9.81 = 6.7689 N·m. Along θ(t) = (π/2)(10u³ − 15u⁴ + "
                 "6u⁵), u = t/0.5, the torque 0.324 θ̈ + 6.7689 sin θ peaks at 12.57 N·m, at "
                 "t ≈ 0.12 s, early in the acceleration phase.",
    ),
    Choice(
        name="forward_or_inverse",
        title="Forward or inverse dynamics? Six tasks",
        options=("forward", "inverse"),
        expected=KINDS,
        hint="For each task ask what is given and what is wanted. Torques given (a fixed "
             "torque, commands, or a control law), motion wanted: forward dynamics. Motion "
             "given (a path, a pose, a commanded motion), torques wanted: inverse dynamics.",
        solution="1 forward (braking torques given, the motion wanted); 2 inverse (the pose "
                 "given, the torques that hold it wanted); 3 forward (torques given, the "
                 "future motion wanted); 4 inverse (the commanded motion gives the expected "
                 "torques); 5 inverse (a path given, the joint torque wanted); 6 forward (the "
                 "torque law given, the closed-loop motion wanted: a simulation).",
    ),
]
