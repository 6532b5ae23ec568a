"""Exercises of lecture 6 (course content: the instructor's answer key).

The page puts friction, tool forces and geared motors into the 2R arm of lecture 4 (relative
joint angles θ1, θ2, link lengths l1, l2). The exercises ask for variants it does not work out:

* 6.1 ``absolute_angle_friction``: the viscous and (smoothed) Coulomb friction of both
  bearings as a generalized force when the coordinates are the links' absolute angles φ1, φ2
  (a column);
* 6.2 ``forearm_push_torques``: the motor torques with which the arm, at rest and without
  gravity, pushes on a post with the side of link 2, at a distance a from the elbow (a column);
* 6.3 ``belt_reflected_inertia``: what the rotors add to M when both motors sit at the base,
  motor 2 driving the elbow through a 1:1 belt along link 1 (a 2x2 matrix);
* 6.4 ``motor_torque``: the torque of motor 1 at one state of a fast motion of the page's arm,
  rotor inertia included (a number, 3 figures, N·m);
* 6.5 ``belt_motor_speed``: the speed of motor 2 of 6.3's arm at that state (a number,
  3 figures, rad/s).
"""

import numpy as np
import sympy as sp

import robodyn as rd
from robodyn.checking import Formula, Number

t = rd.t
th1, th2 = rd.dynamicsymbols("theta1 theta2")
phi1, phi2 = rd.dynamicsymbols("phi1 phi2")
c1, c2, tau_C1, tau_C2, eps = sp.symbols("c1 c2 tau_C1 tau_C2 eps", positive=True)
l1, l2, a, F_n = sp.symbols("l1 l2 a F_n", positive=True)
N1, N2, J_m1, J_m2 = sp.symbols("N1 N2 J_m1 J_m2", positive=True)

FRICTION = [phi1, phi2, c1, c2, tau_C1, tau_C2, eps]
PUSH = [th1, th2, l1, a, F_n]
GEARS = [N1, N2, J_m1, J_m2]


# -- 6.1 friction in absolute angles -----------------------------------------------------------

def smooth_sign(rate):
    """The smoothed Coulomb law of the page's section 2.2: tanh(rate/ε) for sgn(rate)."""
    return sp.tanh(rate / eps)


def _friction(elbow_rate=None, reaction=1, coulomb_rate=None, coulomb=smooth_sign):
    """Q of the two bearings in the absolute angles; the switches put back 6.1's mistakes."""
    p1, p2 = phi1.diff(t), phi2.diff(t)
    rel = p2 - p1 if elbow_rate is None else elbow_rate
    crel = rel if coulomb_rate is None else coulomb_rate
    base = -c1 * p1 - tau_C1 * coulomb(p1)
    elbow = -c2 * rel - tau_C2 * coulomb(crel)       # the elbow bearing's torque on link 2
    return sp.Matrix([base - reaction * elbow, elbow])


def _friction_expected():
    return _friction()


def _friction_mistakes():
    p2 = phi2.diff(t)
    return {
        "the elbow bearing rubs at the rate at which its two sides turn against each other, "
        "the rate of link 2 relative to link 1, and with absolute angles that is not φ̇2. "
        "(Your answer is the friction of the relative-angle model of the page, written in "
        "the new symbols.)": _friction(elbow_rate=p2, reaction=0),
        "the elbow bearing's friction acts on both links it joins, equal and opposite "
        "(Newton's third law), and φ1 is link 1's own angle: so Q1 feels the elbow's "
        "friction too. Check with the power: Q·φ̇ must be minus the heat of both bearings.":
            _friction(reaction=0),
        "the elbow's reaction on link 1 has the wrong sign: the torque the bearing puts on "
        "link 1 is the opposite of the one it puts on link 2. Check with the power: Q·φ̇ "
        "must be minus the heat of both bearings, never positive.": _friction(reaction=-1),
        "Coulomb friction, like viscous friction, opposes the sliding of the bearing's two "
        "sides against each other: its direction follows the relative rate φ̇2 − φ̇1, not "
        "φ̇2.": _friction(coulomb_rate=p2),
        "that is the exact Coulomb law with sgn; the task asks for the smoothed law of "
        "section 2.2, τ_C tanh(rate/ε), with the symbol eps.": _friction(coulomb=sp.sign),
    }


# -- 6.2 pushing with the forearm ---------------------------------------------------------------

def _push(dist=a, lever1=None, relative=True):
    cos = sp.cos(th2) if relative else sp.cos(th2 - th1)
    first = dist + l1 * cos if lever1 is None else lever1
    return F_n * sp.Matrix([first, dist])


def _push_expected():
    return _push()


def _push_mistakes():
    sin1, cos1 = sp.sin(th1), sp.cos(th1)
    s12, c12 = sp.sin(th1 + th2), sp.cos(th1 + th2)
    J_a = sp.Matrix([[-l1 * sin1 - a * s12, -a * s12], [l1 * cos1 + a * c12, a * c12]])
    force = F_n * sp.Matrix([-s12, c12])
    return {
        "the post touches link 2 at the distance a from the elbow, not at the tip: the force's "
        "virtual work uses the velocity of the contact point, so J is that point's Jacobian.":
            _push(dist=l2),
        "the sign is flipped: that is the generalized force of the post's push on the arm. "
        "To press on the post the motors must supply the opposite of it.": -_push(),
        "J is not transposed: the virtual work is Fᵀ δp = Fᵀ J δq, so the torque at joint i "
        "is column i of J dotted with F, not row i.": J_a * force,
        "joint 1's lever arm is the perpendicular distance from joint 1 to the force's line of "
        "action, not the length of the path l1 + a along the links: link 1 meets link 2 at "
        "the angle θ2.": _push(lever1=l1 + a),
        "θ2 is the angle of link 2 relative to link 1: link 2 points along θ1 + θ2, and its "
        "normal n as well.": _push(relative=False),
    }


# -- 6.3 the reflected inertia with both motors at the base ---------------------------------

def _belt(divided=False, rotor2_in_m11=True, off=1, square=True):
    """ΔM of the two rotors at the base; the switches put back the mistakes of 6.3."""
    n1, n2 = (N1**2, N2**2) if square else (N1, N2)
    r1, r2 = (J_m1 / n1, J_m2 / n2) if divided else (n1 * J_m1, n2 * J_m2)
    return sp.Matrix([[r1 + (r2 if rotor2_in_m11 else 0), off * r2], [off * r2, r2]])


def _belt_expected():
    return _belt()


def _belt_mistakes():
    return {
        "rotor 2 sits at the base, and the belt makes the elbow pulley turn relative to link 1 "
        "as the base pulley does: so rotor 2 turns with link 2's absolute angle θ1 + θ2, and "
        "its energy ½ J_m2 (N2 (θ̇1 + θ̇2))² couples the joints. (Yours is the page's diagonal "
        "formula, for motors that sit at their joints.)":
            sp.diag(N1**2 * J_m1, N2**2 * J_m2),
        "rotor 2's kinetic energy ½ J_m2 N2² (θ̇1 + θ̇2)² holds a θ̇1² term too: it adds to "
        "M11 as well as to M12 and M22.": _belt(rotor2_in_m11=False),
        "M12 is the whole coefficient of θ̇1 θ̇2 in T: in ½ q̇ᵀ M q̇ the cross term appears "
        "twice, as M12 θ̇1 θ̇2 and M21 θ̇2 θ̇1.": _belt(off=2),
        "a rotor's kinetic energy holds the square of its speed, ½ J_m (N θ̇)²: the gear ratio "
        "enters squared.": _belt(square=False),
        "the gears work the other way round: a rotor turns N times faster than what it "
        "drives, so it stores more energy than it would turning with the joint, not less.":
            _belt(divided=True),
    }


# -- 6.4 and 6.5: motor torque and speed at one state ------------------------------------------

ARM_P = {"m1": 2.0, "l1": 0.5, "r1": 0.25, "I1": 2.0 * 0.5**2 / 12,
         "m2": 1.5, "l2": 0.4, "r2": 0.2, "I2": 1.5 * 0.4**2 / 12, "g": 9.81}
"""The arm of lecture 6's page (kg, m, kg m², m/s²)."""
STATE = {"q": (-0.4, 1.1), "qd": (1.3, -2.15), "qdd": (6.0, 4.0)}
"""The state of exercises 6.4 and 6.5: rad, rad/s, rad/s²."""
GEAR_1 = {"N1": 60.0, "J_m": 1.5e-5}
"""Exercise 6.4: joint 1's gear ratio and rotor inertia (kg m²)."""
GEAR_2 = 72.0
"""Exercise 6.5: the gear ratio of motor 2 (at the base, behind the belt)."""


def joint_torques(q, qd, qdd, p=None, velocity=True, gravity=True):
    """τ = M q̈ + C q̇ + G of the 2R arm (lecture 4's closed forms), as numbers."""
    p = ARM_P if p is None else p
    m1, l1_, r1, I1, m2, l2_, r2, I2, g = (p[k] for k in ("m1", "l1", "r1", "I1", "m2", "l2",
                                                           "r2", "I2", "g"))
    c2_, s2_ = np.cos(q[1]), np.sin(q[1])
    m11 = I1 + m1 * r1**2 + I2 + m2 * (l1_**2 + r2**2 + 2 * l1_ * r2 * c2_)
    m12 = I2 + m2 * (r2**2 + l1_ * r2 * c2_)
    m22 = I2 + m2 * r2**2
    b = m2 * l1_ * r2 * s2_
    h = np.array([-b * (2 * qd[0] * qd[1] + qd[1]**2), b * qd[0]**2])
    G = g * np.array([(m1 * r1 + m2 * l1_) * np.cos(q[0]) + m2 * r2 * np.cos(q[0] + q[1]),
                      m2 * r2 * np.cos(q[0] + q[1])])
    return np.array([m11 * qdd[0] + m12 * qdd[1], m12 * qdd[0] + m22 * qdd[1]]) \
        + velocity * h + gravity * G


def motor_torque_1(rotor=1.0, divide=True, velocity=True):
    """Motor 1's torque τ1/N + N J_m q̈1 at the state of exercise 6.4, with mistakes put back."""
    q, qd, qdd = (np.array(STATE[k]) for k in ("q", "qd", "qdd"))
    tau1 = joint_torques(q, qd, qdd, velocity=velocity)[0]
    n, jm = GEAR_1["N1"], GEAR_1["J_m"]
    if not divide:
        return float(tau1 + n**2 * jm * qdd[0])
    return float(tau1 / n + rotor * n * jm * qdd[0])


def _torque_mistakes():
    q, qd, qdd = (np.array(STATE[k]) for k in ("q", "qd", "qdd"))
    n = GEAR_1["N1"]
    return {
        "the rotor's own inertia is missing: motor 1 also accelerates its rotor, at N q̈1, "
        "which takes J_m N q̈1 at the motor (N² J_m q̈1 seen from the joint).":
            motor_torque_1(rotor=0.0),
        "the rotor's inertia is counted with N² at the motor: N² J_m is what it looks like "
        "from the joint; at the motor shaft the rotor needs J_m times its own acceleration, "
        "N q̈1.": motor_torque_1(rotor=n),
        "that is the torque at the joint, behind the gear: the motor supplies it divided by N "
        "(an ideal gear passes the power τ q̇ and the motor turns N times faster).":
            motor_torque_1(divide=False),
        "that is the joint torque of the arm alone, behind the gear: the motor supplies it "
        "divided by N, and it accelerates its own rotor as well.":
            float(joint_torques(q, qd, qdd)[0]),
        "the arm is moving: its velocity torques (C q̇)_1 are part of what motor 1 supplies.":
            motor_torque_1(velocity=False),
        "that is only what holds the arm against gravity: the motion needs the inertial "
        "torque M q̈ and the velocity torque C q̇ as well.":
            float(joint_torques(q, qd, 0 * qdd, velocity=False)[0] / n),
    }


def belt_speed_2(absolute=True):
    """Motor 2's speed N2 (θ̇1 + θ̇2) at the state of 6.4 (or N2 θ̇2 with absolute=False)."""
    qd = STATE["qd"]
    return float(GEAR_2 * ((qd[0] + qd[1]) if absolute else qd[1]))


def _speed_mistakes():
    return {
        "with the belt, motor 2 turns with link 2's absolute angle θ1 + θ2, not with the "
        "joint angle θ2 (that is the page's arm, with the motor at the elbow).":
            belt_speed_2(absolute=False),
        "the sign: link 2 turns clockwise here (θ̇1 + θ̇2 < 0), and the motor turns with it.":
            -belt_speed_2(),
        "the gear is missing: the motor turns N2 times faster than the pulley it drives.":
            belt_speed_2() / GEAR_2,
    }


EXERCISES = [
    Formula(
        name="absolute_angle_friction",
        title="Joint friction as a generalized force in absolute angles",
        expected=_friction_expected, mistakes=_friction_mistakes, symbols=FRICTION,
        hint="Write each bearing's friction torque on its outer link (viscous plus smoothed "
             "Coulomb, against the relative rate of its two sides), remember that the elbow "
             "bearing pushes back on link 1, and find the generalized force from the power: "
             "Q·φ̇ = Σ (bearing torque × its relative rate).",
        solution="With s(x) = tanh(x/ε): the base bearing turns at φ̇1 and puts τ_b1 = "
                 "−c1 φ̇1 − τ_C1 s(φ̇1) on link 1; the elbow bearing turns at u = φ̇2 − φ̇1 and "
                 "puts τ_b2 = −c2 u − τ_C2 s(u) on link 2 and −τ_b2 on link 1. Power: "
                 "τ_b1 φ̇1 + τ_b2 (φ̇2 − φ̇1), so Q = (τ_b1 − τ_b2, τ_b2) = (−c1 φ̇1 − "
                 "τ_C1 s(φ̇1) + c2 u + τ_C2 s(u), −c2 u − τ_C2 s(u)).",
    ),
    Formula(
        name="forearm_push_torques",
        title="Pushing on a post with the side of link 2",
        expected=_push_expected, mistakes=_push_mistakes, symbols=PUSH,
        hint="The contact point is p = l1 (cos θ1, sin θ1) + a (cos θ12, sin θ12), with "
             "θ12 = θ1 + θ2, and the force on the post is F_n n with n = (−sin θ12, cos θ12). "
             "By virtual work τ = J_pᵀ F with J_p = ∂p/∂q; or take "
             "the moment of the force about each joint. Simplify with the angle-difference "
             "formula.",
        solution="J_p = [[−l1 sin θ1 − a sin θ12, −a sin θ12], [l1 cos θ1 + a cos θ12, "
                 "a cos θ12]], F = F_n (−sin θ12, cos θ12): τ1 = F_n (l1 (sin θ1 sin θ12 + "
                 "cos θ1 cos θ12) + a) = F_n (a + l1 cos θ2), "
                 "τ2 = F_n a. The torques do not depend on θ1: turning the whole arm turns "
                 "the force with it.",
    ),
    Formula(
        name="belt_reflected_inertia",
        title="The reflected inertia of motors at the base",
        expected=_belt_expected, mistakes=_belt_mistakes, symbols=GEARS,
        hint="Find each rotor's angular velocity in terms of θ̇1 and θ̇2. For rotor 2: how "
             "does the elbow pulley turn relative to link 1, and so how does link 2 turn "
             "relative to the ground? Then write the rotors' kinetic energy and read off the "
             "matrix in ½ q̇ᵀ ΔM q̇.",
        solution="Rotor 1 turns at N1 θ̇1. The belt makes the elbow pulley (fixed to link 2) "
                 "turn relative to link 1 as the base pulley does, so link 2's absolute rate "
                 "θ̇1 + θ̇2 is the base pulley's rate, and rotor 2 turns at N2 (θ̇1 + θ̇2). "
                 "T = ½ J_m1 N1² θ̇1² + ½ J_m2 N2² (θ̇1 + θ̇2)², so ΔM = [[N1² J_m1 + "
                 "N2² J_m2, N2² J_m2], [N2² J_m2, N2² J_m2]].",
    ),
    Number(
        name="motor_torque",
        title="The torque of motor 1 during a fast motion",
        expected=motor_torque_1, precision=3, unit="N·m", mistakes=_torque_mistakes,
        hint="Compute the joint torque τ1 = (M q̈ + C q̇ + G)_1 of the page's arm at this "
             "state, then the motor's torque: τ1 / N plus what the rotor itself needs, J_m "
             "times its own acceleration N q̈1.",
        solution="At q = (−0.4, 1.1), q̇ = (1.3, −2.15), q̈ = (6, 4): τ1 = 18.8134 N m (M q̈ "
                 "+ C q̇ + G of the page's arm); τ_m = τ1/60 + 60 · 1.5e−5 · 6 = 0.31356 + "
                 "0.0054 = 0.3190 N m, 0.319 to three figures.",
    ),
    Number(
        name="belt_motor_speed",
        title="The speed of motor 2 behind the belt",
        expected=belt_speed_2, precision=3, unit="rad/s", mistakes=_speed_mistakes,
        hint="Exercise 6.3 says how fast rotor 2 turns in terms of the joint rates.",
        solution="ω_m2 = N2 (θ̇1 + θ̇2) = 72 · (1.3 − 2.15) = −61.2 rad/s.",
    ),
]
