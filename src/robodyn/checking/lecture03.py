"""Exercises of lecture 3: the pendulum (point mass, rigid body, small swings, holding torque)."""

from __future__ import annotations

import math

import sympy as sp

from ..lagrange import dynamicsymbols, t
from .registry import Exercise, own_symbols, register


def _notebook_symbols():
    """The symbols the notebook's exercise section defines: m, l, g, r, I (and θ(t))."""
    return list(sp.symbols("m l g r I", positive=True))


# -- 3.1 the equation of motion of the point-mass pendulum ---------------------------


def _point_mass():
    th = dynamicsymbols("theta")
    m, l, g = sp.symbols("m l g", positive=True)
    return th, m, l, g


def _eom_expected():
    th, m, l, g = _point_mass()
    return m * l**2 * th.diff(t, 2) + m * g * l * sp.sin(th)


def _eom_mistakes():
    th, m, l, g = _point_mass()
    acc = th.diff(t, 2)
    return {
        "the gravity term has the wrong sign. The potential energy enters the Lagrangian as "
        "L = T - V; with its sign flipped, gravity would push the bob away from the bottom "
        "and the hanging position would be unstable.":
            m * l**2 * acc - m * g * l * sp.sin(th),
        "sin and cos are swapped in the gravity term. θ is measured from the downward "
        "vertical, so gravity's torque must vanish when the pendulum hangs straight down "
        "(θ = 0).":
            m * l**2 * acc + m * g * l * sp.cos(th),
        "the ½ of the kinetic energy is still in the inertia term: differentiating "
        "½ m l² θ̇² with respect to θ̇ brings down a 2 that cancels it.":
            m * l**2 * acc / 2 + m * g * l * sp.sin(th),
        "the inertia term is twice too large: the kinetic energy is ½ m v², with the ½.":
            2 * m * l**2 * acc + m * g * l * sp.sin(th),
        "the inertia term has one factor l too few: the bob moves at the speed l θ̇, and the "
        "kinetic energy holds the square of it.":
            m * l * acc + m * g * l * sp.sin(th),
    }


register(Exercise(
    lecture="03", name="pendulum_eom", title="The equation of motion of the pendulum",
    # the exercise asks for the torque τ: a multiple of it is named, not passed
    **own_symbols(_notebook_symbols, "m l g"),
    expected=_eom_expected, mistakes=_eom_mistakes, up_to_sign=True,
    hint_text="With T = ½ m (l θ̇)² and V = m g l (1 - cos θ), compute ∂L/∂θ̇, its time "
              "derivative and ∂L/∂θ for L = T - V; the torque is d/dt ∂L/∂θ̇ - ∂L/∂θ. Mind the "
              "sign that L gives to V.",
    solution_text="∂L/∂θ̇ = m l² θ̇, d/dt ∂L/∂θ̇ = m l² θ̈, ∂L/∂θ = -m g l sin θ, so "
                  "τ = m l² θ̈ + m g l sin θ.",
))


# -- 3.2 the rigid body's inertia about the pivot --------------------------------------


def _rigid_symbols():
    m, r, inertia, g = sp.symbols("m r I g", positive=True)
    return m, r, inertia, g


def _pivot_inertia_expected():
    m, r, inertia, _ = _rigid_symbols()
    return inertia + m * r**2


def _pivot_inertia_mistakes():
    m, r, inertia, _ = _rigid_symbols()
    return {
        "inertia about the wrong point: I is the inertia about the centre of mass, but the "
        "body turns about the pivot, a distance r away (parallel-axis theorem).":
            inertia,
        "this treats the body as a point mass at its centre of mass: its own rotational "
        "inertia I about the centre of mass is missing.":
            m * r**2,
        "the parallel-axis term is added, never subtracted: the inertia about an axis "
        "through the centre of mass is the smallest of all parallel axes.":
            inertia - m * r**2,
        "check the units: the parallel-axis term is a mass times a distance squared.":
            inertia + m * r,
    }


register(Exercise(
    lecture="03", name="pivot_inertia", title="The rigid body's inertia about the pivot",
    **own_symbols(_notebook_symbols, "m r I"),
    expected=_pivot_inertia_expected, mistakes=_pivot_inertia_mistakes,
    hint_text="Write the kinetic energy as that of the centre of mass, ½ m v_c² with "
              "v_c = r θ̇, plus that of the rotation about the centre of mass, ½ I θ̇²; the "
              "inertia about the pivot is the factor in front of ½ θ̇².",
    solution_text="T = ½ m (r θ̇)² + ½ I θ̇² = ½ (I + m r²) θ̇², so the pivot sees I + m r² "
                  "(the parallel-axis theorem).",
))


# -- 3.3 the small-angle natural frequency of the rigid-body pendulum ---------------------


def _omega_expected():
    m, r, inertia, g = _rigid_symbols()
    return sp.sqrt(m * g * r / (inertia + m * r**2))


def _omega_mistakes():
    m, r, inertia, g = _rigid_symbols()
    w = _omega_expected()
    return {
        "inertia about the wrong point: the swinging body turns about the pivot, so its "
        "inertia about the pivot belongs under the root, not I about the centre of mass.":
            sp.sqrt(m * g * r / inertia),
        "that is the point-mass pendulum of length r: the body's own inertia I about its "
        "centre of mass is missing, and it makes the swing slower.":
            sp.sqrt(g / r),
        "that is ω², not ω: take the square root.":
            m * g * r / (inertia + m * r**2),
        "the ratio is upside down: ω² is the restoring stiffness divided by the inertia.":
            1 / w,
        "that is the frequency f in hertz (swings per second); the exercise asks for the "
        "angular frequency ω in rad/s, which is 2π times larger.":
            w / (2 * sp.pi),
        "that is the period T = 2π/ω, not the angular frequency ω.":
            2 * sp.pi / w,
    }


register(Exercise(
    lecture="03", name="natural_frequency", **own_symbols(_notebook_symbols, "m r I g"),
    title="The small-angle natural frequency of the rigid-body pendulum",
    expected=_omega_expected, mistakes=_omega_mistakes,
    hint_text="Replace sin θ by θ in the equation of motion with τ = 0 and bring it to the "
              "form θ̈ + ω² θ = 0; ω² is the stiffness of the gravity term divided by the "
              "inertia about the pivot.",
    solution_text="(I + m r²) θ̈ + m g r θ = 0 for small θ, so ω = √(m g r / (I + m r²)); "
                  "for a point mass (I = 0, r = l) this is √(g/l).",
))


# -- 3.4 the torque that holds a one-link arm with a payload --------------------------------

HOLD = {"m": 2.0, "L": 0.5, "m_p": 1.5, "g": 9.81, "theta_deg": 60.0}
"""The numbers of exercise 3.4: a uniform link (m, L) with a point payload m_p at its tip."""


def _hold(m, L, m_p, g, angle):
    return (m * L / 2 + m_p * L) * g * math.sin(angle)


def _hold_expected():
    h = HOLD
    return _hold(h["m"], h["L"], h["m_p"], h["g"], math.radians(h["theta_deg"]))


def _hold_mistakes():
    h = HOLD
    m, L, m_p, g, a = h["m"], h["L"], h["m_p"], h["g"], math.radians(h["theta_deg"])
    return {
        "sin and cos are swapped: θ is measured from the downward vertical, where the "
        "arm hangs freely and needs no torque at all.":
            (m * L / 2 + m_p * L) * g * math.cos(a),
        "the payload at the tip is missing: its weight pulls with the lever arm of the "
        "whole link.":
            _hold(m, L, 0.0, g, a),
        "the link's own weight is missing: it pulls too, at the link's centre of mass.":
            _hold(0.0, L, m_p, g, a),
        "the link's own weight acts at its centre of mass, halfway along the link, not at "
        "its tip.":
            (m * L + m_p * L) * g * math.sin(a),
        "np.sin and math.sin take radians: convert the 60° first (np.radians or "
        "np.deg2rad).":
            _hold(m, L, m_p, g, h["theta_deg"]),
        "that is the torque with the arm horizontal (θ = 90°), where the lever arm is "
        "longest; at 60° gravity's lever arm is shorter.":
            _hold(m, L, m_p, g, math.pi / 2),
        "use g = 9.81 m/s², as the exercise states.":
            _hold(m, L, m_p, 9.80665, a),
        "that is the arm of section 7, with its payload of 1 kg; the exercise's payload is "
        "1.5 kg.":
            _hold(m, L, 1.0, g, a),
    }


register(Exercise(
    lecture="03", name="holding_torque",
    title="The torque that holds a one-link arm with a payload",
    expected=_hold_expected, mistakes=_hold_mistakes, rtol=1e-6,
    hint_text="At rest θ̇ = θ̈ = 0, so only gravity is left: add the moments of the two "
              "weights about the joint, each weight times its horizontal distance from the "
              "joint. Compute the number with Python rather than typing a rounded one.",
    solution_text="τ = (m L/2 + m_p L) g sin θ = (2·0.25 + 1.5·0.5)·9.81·sin 60° "
                  "= 10.6196365 N·m (to the 8 digits the check needs: enter it unrounded).",
))
