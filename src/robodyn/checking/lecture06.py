"""Exercises of lecture 6: joint friction, tip forces, reflected inertia, motor torque."""

from __future__ import annotations

import sympy as sp

from ..lagrange import dynamicsymbols, t
from .registry import Exercise, register

# -- 6.1 the viscous friction of the 2R arm as a generalized force -----------------------


def _rates():
    th1, th2 = dynamicsymbols("theta1 theta2")
    d1, d2 = sp.symbols("d1 d2", nonnegative=True)
    return th1, th2, d1, d2


def _friction_expected():
    th1, th2, d1, d2 = _rates()
    return sp.Matrix([-d1 * th1.diff(t), -d2 * th2.diff(t)])


def _friction_mistakes():
    th1, th2, d1, d2 = _rates()
    w1, w2 = th1.diff(t), th2.diff(t)
    return {
        "the sign is flipped: friction opposes the motion. With this sign it would push each "
        "joint along the way it already turns and feed energy into the arm.":
            sp.Matrix([d1 * w1, d2 * w2]),
        "joint 2's friction acts on the joint's own rate, the relative rate θ̇₂ between link "
        "1 and link 2, not on link 2's absolute rate θ̇₁ + θ̇₂: a bearing only rubs when its "
        "two sides turn against each other.":
            sp.Matrix([-d1 * w1, -d2 * (w1 + w2)]),
        "that force depends on the angles, like a spring; viscous friction depends on the "
        "rates of the joints.":
            sp.Matrix([-d1 * th1, -d2 * th2]),
        "each joint has its own friction coefficient: joint 1 has d1, joint 2 has d2.":
            sp.Matrix([-d1 * w1, -d1 * w2]),
    }


register(Exercise(
    lecture="06", name="viscous_friction",
    title="The viscous joint friction of the 2R arm as a generalized force",
    expected=_friction_expected, mistakes=_friction_mistakes,
    hint_text="A viscous damper at joint i gives a torque proportional to that joint's rate and "
              "against it. Its power, Q·q̇, must never be positive.",
    solution_text="Q = (-d1 θ̇₁, -d2 θ̇₂): each joint's friction opposes its own relative rate; "
                  "the power Q·q̇ = -(d1 θ̇₁² + d2 θ̇₂²) is never positive.",
))


# -- 6.2 the joint torques that press a force on a surface --------------------------------


def _arm_symbols():
    th1, th2 = dynamicsymbols("theta1 theta2")
    l1, l2 = sp.symbols("l1 l2", positive=True)
    Fx, Fy = sp.symbols("Fx Fy", real=True)
    return th1, th2, l1, l2, sp.Matrix([Fx, Fy])


def _jacobian(th1, th2, l1, l2):
    return sp.Matrix([[-l1 * sp.sin(th1) - l2 * sp.sin(th1 + th2), -l2 * sp.sin(th1 + th2)],
                      [l1 * sp.cos(th1) + l2 * sp.cos(th1 + th2), l2 * sp.cos(th1 + th2)]])


def _press_expected():
    th1, th2, l1, l2, F = _arm_symbols()
    return _jacobian(th1, th2, l1, l2).T * F


def _press_mistakes():
    th1, th2, l1, l2, F = _arm_symbols()
    J = _jacobian(th1, th2, l1, l2)
    absolute = sp.Matrix([[-l1 * sp.sin(th1) - l2 * sp.sin(th2), -l2 * sp.sin(th2)],
                          [l1 * sp.cos(th1) + l2 * sp.cos(th2), l2 * sp.cos(th2)]])
    return {
        "J is not transposed: the virtual work is Fᵀ δp = Fᵀ J δq, so the torque on joint i "
        "is column i of J dotted with F, not row i.":
            J * F,
        "the sign is flipped: that is the generalized force of the reaction -F that the "
        "surface exerts on the tool; the motors must supply the opposite of it to press "
        "with F.":
            -J.T * F,
        "θ₂ is the angle of link 2 relative to link 1: link 2 points along θ₁ + θ₂, and that "
        "sum belongs in the tip position and in the Jacobian.":
            absolute.T * F,
    }


register(Exercise(
    lecture="06", name="pressing_torques",
    title="The joint torques with which the 2R arm presses a force on a surface",
    expected=_press_expected, mistakes=_press_mistakes,
    hint_text="Write the tip position p(θ₁, θ₂), differentiate it to get J = ∂p/∂q, and use "
              "virtual work: the torques do the same work τᵀ δq as the tool does on the "
              "surface, Fᵀ δp.",
    solution_text="τᵀ δq = Fᵀ δp = Fᵀ J δq for every δq, so τ = Jᵀ F with "
                  "J = [[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2 c12]].",
))


# -- 6.3 the reflected inertia of a geared rotor --------------------------------------------


def _gear_symbols():
    return sp.symbols("N J_m", positive=True)


def _reflected_expected():
    N, Jm = _gear_symbols()
    return N**2 * Jm


def _reflected_mistakes():
    N, Jm = _gear_symbols()
    return {
        "the rotor's kinetic energy holds the square of its speed, ½ J_m (N θ̇)²: the gear "
        "ratio enters squared.":
            N * Jm,
        "the gear works the other way round here: the rotor turns N times faster than the "
        "joint, so it stores more energy than it would turning with the joint, not less.":
            Jm / N**2,
        "the same mix-up, and the square is missing as well: the rotor turns N times faster "
        "than the joint and its energy grows with the square of its speed.":
            Jm / N,
        "the gear is missing: the rotor does not turn with the joint but N times faster.":
            Jm,
    }


register(Exercise(
    lecture="06", name="reflected_inertia",
    title="The inertia a geared rotor adds to the joint",
    expected=_reflected_expected, mistakes=_reflected_mistakes,
    hint_text="Write the rotor's kinetic energy in terms of the joint rate θ̇ (the rotor turns "
              "at N θ̇) and read off the factor in front of ½ θ̇².",
    solution_text="T_rotor = ½ J_m (N θ̇)² = ½ (N² J_m) θ̇², so M₁₁ grows by N² J_m.",
))


# -- 6.4 the motor torque that holds the arm stretched out -----------------------------------

HOLD = {"m1": 2.0, "l1": 0.5, "r1": 0.25, "m2": 1.5, "l2": 0.4, "r2": 0.2, "g": 9.81,
        "N": 100.0}
"""The numbers of exercise 6.4: the 2R arm held horizontal, motor 1 behind a gear of ratio N."""


def _g1(m1, r1, m2, l1, r2, g):
    return g * (m1 * r1 + m2 * (l1 + r2))


def _motor_expected():
    h = HOLD
    return _g1(h["m1"], h["r1"], h["m2"], h["l1"], h["r2"], h["g"]) / h["N"]


def _motor_mistakes():
    h = HOLD
    m1, r1, m2, l1, r2, g, N = (h[k] for k in ("m1", "r1", "m2", "l1", "r2", "g", "N"))
    G1 = _g1(m1, r1, m2, l1, r2, g)
    return {
        "the gear multiplies the motor's torque on its way to the joint, so the motor "
        "supplies the joint torque divided by N, not times N.":
            G1 * N,
        "that is the joint torque: the motor sits before the gear, which multiplies its "
        "torque by N.":
            G1,
        "the torque is divided by N, not by N²: power τ θ̇ passes through an ideal gear, and "
        "the motor turns N times faster.":
            G1 / N**2,
        "link 2's weight is missing: motor 1 holds both links.":
            g * m1 * r1 / N,
        "link 2's centre of mass is at l1 + r2 from joint 1, not at r2: its lever arm about "
        "joint 1 runs along all of link 1 first.":
            g * (m1 * r1 + m2 * r2) / N,
        "link 1's weight acts at its centre of mass, r1 from the joint, not at its end.":
            g * (m1 * l1 + m2 * (l1 + r2)) / N,
    }


register(Exercise(
    lecture="06", name="holding_motor_torque",
    title="The motor torque that holds the 2R arm stretched out",
    expected=_motor_expected, mistakes=_motor_mistakes, rtol=1e-6,
    hint_text="At rest only gravity is left at joint 1: add the moments of both links' weights "
              "about joint 1 (each weight times its horizontal distance from the joint), then "
              "pass that torque back through the gear to the motor.",
    solution_text="τ₁ = g (m1 r1 + m2 (l1 + r2)) = 9.81 (0.5 + 1.05) = 15.2055 N m at the joint; "
                  "the motor supplies τ₁ / N = 0.152055 N m.",
))
