"""Exercises of lecture 4 (course content: the instructor's answer key).

The page works the 2R planar arm of `rd.models.planar_arm(2)`: relative joint angles θ1, θ2
(θ1 from the +x axis), gravity along -y, link i with mass m_i, length l_i, centre of mass at
r_i from joint i and inertia I_i about it. The exercises ask for variants it does not work out:

* 4.1 ``payload_mass_matrix``: what a point payload m_p at the tip adds to M(q) (a 2x2
  matrix);
* 4.2 ``payload_coriolis_matrix``: the Christoffel C(q, q̇) of that arm (a 2x2 matrix);
* 4.3 ``tilted_gravity_vector``: G(q) of that arm when its plane of motion is tilted by the
  angle α from the horizontal (a column);
* 4.4 ``rp_arm_misprints``: a printed derivation of the RP arm (a revolute joint, then a
  slider that runs along link 1) has four errors; the corrected equations of motion (a column;
  find-the-misprint);
* 4.5 ``tilted_torque``: the torque at joint 1 of the page's arm with a 0.5 kg payload on a
  plane tilted by 25°, at one moving state (a number, 3 figures, N·m).
"""

from itertools import combinations

import numpy as np
import sympy as sp

import robodyn as rd
from robodyn.checking import Formula, Number

t = rd.t
th1, th2 = rd.dynamicsymbols("theta1 theta2")
th, d = rd.dynamicsymbols("theta d")
m1, l1, r1, I1, m2, l2, r2, I2, g = sp.symbols("m1 l1 r1 I1 m2 l2 r2 I2 g", positive=True)
m_p, alpha = sp.symbols("m_p alpha", positive=True)

CORIOLIS = [th1, th2, l1, l2, m2, r2, m_p]
GRAVITY = [th1, th2, m1, l1, r1, m2, l2, r2, m_p, g, alpha]
RP = [th, d, m1, r1, I1, m2, I2, g]
c2, s2 = sp.cos(th2), sp.sin(th2)
w1, w2 = th1.diff(t), th2.diff(t)


def _arm_M():
    """M of the arm without payload (lecture 4's (lec04-M))."""
    m11 = I1 + m1 * r1**2 + I2 + m2 * (l1**2 + r2**2 + 2 * l1 * r2 * c2)
    m12 = I2 + m2 * (r2**2 + l1 * r2 * c2)
    return sp.Matrix([[m11, m12], [m12, I2 + m2 * r2**2]])


def _point_at(dist):
    """The mass matrix of a unit point mass fixed on link 2 at `dist` from joint 2."""
    k12 = dist**2 + l1 * dist * c2
    return sp.Matrix([[l1**2 + dist**2 + 2 * l1 * dist * c2, k12], [k12, dist**2]])


# -- 4.1 what a tip payload adds to the mass matrix ---------------------------------------------

PAYLOAD = [th1, th2, l1, l2, m_p]


def _dM_expected():
    return m_p * _point_at(l2)


def _dM_mistakes():
    stretched = sp.Matrix([[(l1 + l2)**2, l2**2 + l1 * l2 * c2], [l2**2 + l1 * l2 * c2, l2**2]])
    absolute = sp.Matrix([[l1**2, l1 * l2 * c2], [l1 * l2 * c2, l2**2]])
    return {
        "that is the whole mass matrix of the loaded arm; the task asks only for what the "
        "payload adds to it (the arm's own share stays as on the page).":
            _arm_M() + m_p * _point_at(l2),
        "the payload sits at the tip, l2 from joint 2, not at link 2's centre of mass (r2 from "
        "joint 2): its kinetic energy is ½ m_p |v_tip|².": m_p * _point_at(r2),
        "a point mass has no inertia about its own centre: its whole kinetic energy is "
        "½ m_p |v_tip|², which already contains its turning about the joints. Adding m_p l2² "
        "as a rotational inertia as well counts that part twice.":
            m_p * _point_at(l2) + m_p * l2**2 * sp.ones(2, 2),
        "the payload's distance from joint 1 is l1 + l2 only with the arm stretched out: it "
        "changes as the elbow bends (law of cosines), so its share of M11 depends on θ2.":
            m_p * stretched,
        "link 2 turns at θ̇1 + θ̇2, not at θ̇2 (the joint angles are relative): the tip's "
        "velocity relative to the elbow is l2 (θ̇1 + θ̇2), perpendicular to link 2.":
            m_p * absolute,
    }


# -- 4.2 the Coriolis matrix with a tip payload ------------------------------------------------

def _C_of(b):
    return b * s2 * sp.Matrix([[-w2, -(w1 + w2)], [w1, 0]])


_B = l1 * (m2 * r2 + m_p * l2)


def _C_expected():
    return _C_of(_B)


def _C_mistakes():
    b = _B
    rates_right = ("your C q̇ gives the right velocity torques, but your C is not the one built "
                   "from the Christoffel symbols of M (for that one Ṁ − 2C is skew-symmetric; "
                   "for yours it is not). ")
    return {
        "the payload is missing: it changes how M depends on θ2 (through the cos θ2 of its "
        "share of M), and C is made of the derivatives of M.": _C_of(m2 * l1 * r2),
        "the payload sits at the tip, l2 from joint 2, not at r2: its share of M, and so of C, "
        "is that of a point mass at distance l2.": _C_of(l1 * r2 * (m2 + m_p)),
        rates_right + "You put the whole θ̇1 θ̇2 term of row 1 into C11 θ̇1; the "
        "Christoffel C shares it between C11 and C12. Build C_kj = Σ_i Γ_kij θ̇_i.":
            b * s2 * sp.Matrix([[-2 * w2, -w2], [w1, 0]]),
        rates_right + "You put the whole of row 1 into C12 θ̇2; the Christoffel C shares the "
        "θ̇1 θ̇2 term between C11 and C12. Build C_kj = Σ_i Γ_kij θ̇_i.":
            b * s2 * sp.Matrix([[0, -(2 * w1 + w2)], [w1, 0]]),
    }


# -- 4.3 the gravity vector on a tilted plane ---------------------------------------------------

def _G_of(gravity, joint1_payload=True, dist=l2, with_payload=True):
    mp = m_p if with_payload else 0
    c1, c12 = sp.cos(th1), sp.cos(th1 + th2)
    outer = m2 * r2 + mp * dist
    inner = m1 * r1 + (m2 + (mp if joint1_payload else 0)) * l1
    return sp.Matrix([gravity * (inner * c1 + outer * c12), gravity * outer * c12])


def _G_expected():
    return _G_of(g * sp.sin(alpha))


def _G_mistakes():
    tilt = g * sp.sin(alpha)
    return {
        "α is the tilt of the plane from the horizontal: the part of gravity that lies in the "
        "plane is g sin α, which vanishes when the plane is horizontal (α = 0), where the arm "
        "can be moved without lifting anything.": _G_of(g * sp.cos(alpha)),
        "only the part of gravity that lies in the plane of motion does work as the arm "
        "moves: on a plane tilted by α from the horizontal a point rises by sin α for every "
        "unit it moves along the plane's y axis.": _G_of(g),
        "joint 1 holds up the payload as well, and the payload's weight has a lever arm about "
        "joint 1 that runs along link 1 first (like link 2's own weight).":
            _G_of(tilt, joint1_payload=False),
        "the payload sits at the tip, l2 from joint 2, not at link 2's centre of mass: its "
        "weight has its own lever arm.": _G_of(tilt, dist=r2),
        "the payload's weight is missing: the motors hold up what the arm carries.":
            _G_of(tilt, with_payload=False),
    }


# -- 4.4 the misprints of a printed derivation of the RP arm -----------------------------------

RP_MISPRINTS = {
    "inertia": "the slider turns with link 1, so besides ½ m2 |v_c2|² it has the kinetic "
               "energy of its rotation, ½ I2 θ̇², and I2 belongs in the θ̈ coefficient.",
    "coriolis": "the product term of τ is half what it should be: d/dt (m2 d² θ̇) gives a term "
                "in ḋ θ̇ besides m2 d² θ̈; the power test (dE/dt = τ θ̇ + f ḋ) fails with "
                "the printed one.",
    "centrifugal": "the sign of the θ̇² term of f is wrong: ∂L/∂d holds + m2 d θ̇², and it "
                   "moves to the other side. The slider is flung outwards, so holding it at "
                   "a fixed d while the link turns takes a force pulling it inwards.",
    "gravity": "the gravity term of f does not follow from V: the weight's component along "
               "the slide is m2 g sin θ (a horizontal link, θ = 0, does not pull the slider "
               "along it), and that is ∂V/∂d.",
}
"""The deliberate errors of the printed RP derivation (exercise 4.4), by key."""


def rp_equations(errors=(), coriolis=2, centrifugal=-1, slider_inertia=True):
    """[τ, f] of the RP arm in a vertical plane, with the listed misprints put back.

    θ is link 1's angle from the +x axis, d the distance of the slider's centre of mass from
    joint 1 along link 1; link 1 has m1, r1, I1, the slider m2 and I2 about its centre of mass.
    """
    inertia = I1 + m1 * r1**2 + m2 * d**2 + (I2 if slider_inertia and "inertia" not in errors
                                            else 0)
    cor = 1 if "coriolis" in errors else coriolis
    cen = 1 if "centrifugal" in errors else centrifugal
    grav = sp.cos(th) if "gravity" in errors else sp.sin(th)
    tau = inertia * th.diff(t, 2) + cor * m2 * d * d.diff(t) * th.diff(t) \
        + (m1 * r1 + m2 * d) * g * sp.cos(th)
    f = m2 * d.diff(t, 2) + cen * m2 * d * th.diff(t)**2 + m2 * g * grav
    return sp.Matrix([tau, f])


def _rp_expected():
    return rp_equations()


def _rp_mistakes():
    keys = list(RP_MISPRINTS)
    mistakes = {}
    for k in range(len(keys), 0, -1):
        for left in combinations(keys, k):
            if k == len(keys):
                hint = ("these are the printed equations, with all four of their errors. Test "
                        "them: against the T and V printed above them, against the power "
                        "balance dE/dt = τ θ̇ + f ḋ, and against a slider that does not move.")
            else:
                still = [RP_MISPRINTS[key] for key in left]
                listed = still[0] if len(still) == 1 else \
                    " ".join(f"({i + 1}) {text}" for i, text in enumerate(still))
                hint = f"you found {len(keys) - k} of the 4 errors; still there: {listed}"
            mistakes[hint] = rp_equations(left)
    mistakes["the θ̇² term of f belongs there: the slider is flung outwards when the link "
             "turns (∂L/∂d holds m2 d θ̇²); only its sign was wrong."] = \
        rp_equations(centrifugal=0)
    mistakes["the ḋ θ̇ term of τ belongs there (d/dt of m2 d² θ̇); only its factor was "
             "wrong."] = rp_equations(coriolis=0)
    return mistakes


# -- 4.5 a torque of the loaded arm on a tilted plane -------------------------------------------

ARM_P = {"m1": 3.0, "l1": 0.5, "r1": 0.3, "I1": 0.08,
         "m2": 1.2, "l2": 0.4, "r2": 0.25, "I2": 0.012, "g": 9.81}
"""The arm of lecture 4's page (kg, m, kg m², m/s²)."""
STATE = {"m_p": 0.5, "alpha_deg": 25.0, "q_deg": (50.0, -80.0), "qd": (1.5, -2.0)}
"""Exercise 4.5: payload (kg), tilt (degrees), angles (degrees), rates (rad/s); q̈ = 0."""


def tilted_torque_1(params=None, m_p=None, alpha=None, q=None, qd=None, coriolis=2.0,
                    velocity=True, gravity=True, payload_at_joint1=True):
    """τ1 = (C q̇)_1 + G_1 of the loaded arm on the tilted plane, with q̈ = 0 (numbers).

    Angles in radians; the keyword switches put back the mistakes of exercise 4.5.
    """
    p = ARM_P if params is None else params
    mp = STATE["m_p"] if m_p is None else m_p
    a = np.radians(STATE["alpha_deg"]) if alpha is None else alpha
    q = np.radians(STATE["q_deg"]) if q is None else np.asarray(q, dtype=float)
    qd = np.asarray(STATE["qd"] if qd is None else qd, dtype=float)
    b = p["l1"] * (p["m2"] * p["r2"] + mp * p["l2"])
    h1 = -b * np.sin(q[1]) * (coriolis * qd[0] * qd[1] + qd[1]**2)
    inner = p["m1"] * p["r1"] + (p["m2"] + (mp if payload_at_joint1 else 0.0)) * p["l1"]
    outer = p["m2"] * p["r2"] + mp * p["l2"]
    g1 = p["g"] * np.sin(a) * (inner * np.cos(q[0]) + outer * np.cos(q[0] + q[1]))
    return float(velocity * h1 + gravity * g1)


def _torque_mistakes():
    deg_q = np.array(STATE["q_deg"])
    return {
        "the angles went into the cosines in degrees: np.cos and np.sin take radians "
        "(np.radians converts).": tilted_torque_1(q=deg_q, alpha=STATE["alpha_deg"]),
        "the joint angles went into the cosines in degrees: np.cos and np.sin take radians "
        "(np.radians converts).": tilted_torque_1(q=deg_q),
        "the plane is tilted: only g sin α of gravity lies in it.":
            tilted_torque_1(alpha=np.pi / 2),
        "the arm is moving: at this instant the velocity torques (C q̇)_1 act as well as "
        "gravity, though the accelerations are zero.": tilted_torque_1(velocity=False),
        "the payload is missing: it is part of M, C and G.": tilted_torque_1(m_p=0.0),
        "the Coriolis term of τ1 is halved: the product θ̇1 θ̇2 arrives in row 1 twice, once "
        "from Γ_112 and once from Γ_121.": tilted_torque_1(coriolis=1.0),
    }


EXERCISES = [
    Formula(
        name="payload_mass_matrix",
        title="What a payload at the tip adds to the mass matrix of the 2R arm",
        expected=_dM_expected, mistakes=_dM_mistakes, symbols=PAYLOAD,
        hint="Kinetic energies add: the loaded arm's T is the arm's own T plus the payload's "
             "½ m_p |v_tip|². Write the tip velocity from the tip position "
             "l1 (c1, s1) + l2 (c12, s12) and take ΔM_ij = ∂²(½ m_p |v_tip|²)/∂θ̇_i∂θ̇_j.",
        solution="|v_tip|² = l1² θ̇1² + l2² (θ̇1 + θ̇2)² + 2 l1 l2 c2 θ̇1 (θ̇1 + θ̇2) (law of "
                 "cosines, as for link 2's centre of mass), so ΔM = m_p [[l1² + l2² + "
                 "2 l1 l2 c2, l2² + l1 l2 c2], [l2² + l1 l2 c2, l2²]]: link 2's share with "
                 "r2 → l2, m2 → m_p and no I2.",
    ),
    Formula(
        name="payload_coriolis_matrix",
        title="The Coriolis matrix of the 2R arm with a payload at its tip",
        expected=_C_expected, mistakes=_C_mistakes, symbols=CORIOLIS,
        hint="Only the cos θ2 terms of M depend on an angle. With the payload, collect them: "
             "M11 holds 2 b cos θ2 and M12 holds b cos θ2 for one constant b. Then the "
             "Christoffel symbols, and C_kj = Σ_i Γ_kij θ̇_i, follow as in section 6.",
        solution="The cos θ2 terms of M are those of the bare arm with b = m2 l1 r2 replaced "
                 "by b = l1 (m2 r2 + m_p l2). So, with s2 = sin θ2, C = b s2 [[−θ̇2, "
                 "−(θ̇1 + θ̇2)], [θ̇1, 0]], and C q̇ = b s2 (−2 θ̇1 θ̇2 − θ̇2², θ̇1²).",
    ),
    Formula(
        name="tilted_gravity_vector",
        title="The gravity vector of the loaded arm on a tilted plane",
        expected=_G_expected, mistakes=_G_mistakes, symbols=GRAVITY,
        hint="How high above the level is a point (x, y) of the tilted plane? Write the "
             "potential energy of link 1, link 2 and the payload with those heights, then "
             "G_i = ∂V/∂θ_i.",
        solution="V = g sin α [m1 r1 s1 + m2 (l1 s1 + r2 s12) + m_p (l1 s1 + l2 s12)], so "
                 "G1 = g sin α [(m1 r1 + (m2 + m_p) l1) c1 + (m2 r2 + m_p l2) c12] and "
                 "G2 = g sin α (m2 r2 + m_p l2) c12.",
    ),
    Formula(
        name="rp_arm_misprints",
        title="The errors in a printed derivation of the RP arm",
        expected=_rp_expected, mistakes=_rp_mistakes, symbols=RP,
        # each row, τ = ... and f = ..., is an equation of its own (sides may be swapped)
        up_to_sign=True,
        hint="Test each line. Does the kinetic energy hold everything that moves, and every "
             "way it moves? Differentiate d² θ̇ by the product rule. With the slider held at a "
             "fixed d on a turning link, which way must f pull? And does the gravity term of "
             "f agree with ∂V/∂d?",
        solution="T = ½ (I1 + m1 r1² + I2 + m2 d²) θ̇² + ½ m2 ḋ², V = (m1 r1 + m2 d) g sin θ. "
                 "τ = (I1 + m1 r1² + I2 + m2 d²) θ̈ + 2 m2 d ḋ θ̇ + (m1 r1 + m2 d) g cos θ, "
                 "f = m2 d̈ − m2 d θ̇² + m2 g sin θ. The printed lines drop ½ I2 θ̇², halve the "
                 "ḋ θ̇ term, flip the sign of the θ̇² term and put cos θ in f's gravity term.",
    ),
    Number(
        name="tilted_torque",
        title="A joint torque of the loaded arm on a tilted plane",
        expected=tilted_torque_1, precision=3, unit="N·m", mistakes=_torque_mistakes,
        hint="Use 4.2 and 4.3 with the page's numbers P, m_p = 0.5 kg and α = 25°: with "
             "θ̈ = 0 the torque is (C q̇)_1 + G_1. Convert the angles to radians first.",
        solution="b = l1 (m2 r2 + m_p l2) = 0.25 kg m²; (C q̇)_1 = −b sin θ2 (2 θ̇1 θ̇2 + θ̇2²) "
                 "= −0.4924 N m; G_1 = 9.81 sin 25° [(0.9 + 1.7·0.5) cos 50° + 0.5 cos(−30°)] "
                 "= 6.4588 N m; τ1 = 5.966 N m, 5.97 to three figures.",
    ),
]
