"""Exercises of lecture 7 (course content: the instructor's answer key).

The page works the RP polar arm (a revolute joint about the vertical, then a horizontal slider)
and the Puma 560 of `rd.models.puma560()`. The exercises ask for what it does not work out:

* 7.1 ``pr_mass_matrix``: M(q) of the PR arm, a slider on a vertical rail that carries a link
  turning about a horizontal axis (a prismatic joint first; a 2x2 matrix);
* 7.2 ``pr_coriolis_matrix``: the Christoffel C(q, q̇) of that arm (a 2x2 matrix);
* 7.3 ``pr_tip_jacobian``: the 3 x 2 Jacobian J_v of its tip, v_tip = J_v q̇, in the base
  frame (a prismatic column and a revolute one);
* 7.4 ``puma_payload_torque``: the shoulder's holding torque G_2 of the Puma 560 with a
  1.5 kg payload 0.1 m beyond the wrist centre, at one pose (a number, 4 figures, N·m).

The PR arm: q1 is the slider's height along z0 (up; gravity along -z0), joint 2 turns link 2
about the horizontal axis -y0, so that q2 = 0 points link 2 along +x0 and q2 > 0 lifts it.
The slider has mass m1; link 2 has mass m2, its centre of mass r2 from joint 2 along the link,
its moment of inertia I2 about the axis of joint 2 (not about its centre of mass), and its tip
at l2. Its DH table
(standard): (0, π/2, 0, 0) P and (l2, 0, 0, 0) R.
"""

from functools import lru_cache

import numpy as np
import sympy as sp

import robodyn as rd
from robodyn.checking import Formula, Number

t = rd.t
q1, q2 = rd.dynamicsymbols("q1 q2")
m1, m2, r2, l2, I2 = sp.symbols("m1 m2 r2 l2 I2", positive=True)
c2, s2 = sp.cos(q2), sp.sin(q2)
w1, w2 = q1.diff(t), q2.diff(t)

PR = [q1, q2, m1, m2, r2, I2]
PR_TIP = [q1, q2, l2]


# -- 7.1 the PR arm's mass matrix -----------------------------------------------------------------

def pr_mass_matrix(slider=True, coupling=True, twice=False, arm=None):
    """M of the PR arm (I2 about the joint axis); the switches put back the mistakes of 7.1."""
    r = r2 if arm is None else arm
    m11 = m2 + (m1 if slider else 0)
    m12 = m2 * r * c2 if coupling else 0
    m22 = I2 + (m2 * r**2 if twice else 0)
    return sp.Matrix([[m11, m12], [m12, m22]])


def _mass_mistakes():
    return {
        "the slider (link 1) moves with q̇1 too: its own ½ m1 q̇1² belongs in T, so m1 belongs "
        "in M11 beside the m2 that link 2 adds.": pr_mass_matrix(slider=False),
        "the two joints are coupled: when link 2 turns, its centre of mass also moves up and "
        "down (its height is q1 + r2 sin q2), so T has a term in q̇1 q̇2.":
            pr_mass_matrix(coupling=False),
        "I2 is the inertia about the joint axis already: it holds the m2 r2² of the "
        "parallel-axis theorem, so adding m2 r2² again counts the centre of mass's motion "
        "twice.": pr_mass_matrix(twice=True),
        "link 2's mass sits at its centre of mass, r2 from joint 2, not at its tip (l2).":
            pr_mass_matrix(arm=l2),
    }


# -- 7.2 its Coriolis matrix ----------------------------------------------------------------------

def pr_coriolis_matrix():
    """C of the PR arm from the Christoffel symbols of its M."""
    return sp.Matrix([[0, -m2 * r2 * s2 * w2], [0, 0]])


def _coriolis_mistakes():
    Mdot = sp.Matrix([[0, -m2 * r2 * s2 * w2], [-m2 * r2 * s2 * w2, 0]])
    return {
        "that is Ṁ, the rate of change of M: C is built from the Christoffel symbols "
        "Γ_kij = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j - ∂M_ij/∂q_k), and Ṁ - 2C is skew-symmetric.": Mdot,
        "that is ½ Ṁ: it gives the right symmetric part but not C. Build C_kj = Σ_i Γ_kij q̇_i "
        "from the Christoffel symbols; for it Ṁ - 2C is skew-symmetric.": Mdot / 2,
    }


# -- 7.3 the Jacobian of its tip ------------------------------------------------------------------

def pr_tip_jacobian(prismatic_as_revolute=False, axis_sign=1, point=None):
    """J_v of the PR arm's tip (3 x 2); the switches put back the mistakes of 7.3."""
    d = l2 if point is None else point
    first = sp.Matrix([0, d * c2, 0]) if prismatic_as_revolute else sp.Matrix([0, 0, 1])
    second = axis_sign * sp.Matrix([-d * s2, 0, d * c2])
    return first.row_join(second)


def _jacobian_mistakes():
    return {
        "joint 1 slides: its column of J_v is the unit vector along its axis, z0, not "
        "z0 × (p - o0), which is the column of a revolute joint.":
            pr_tip_jacobian(prismatic_as_revolute=True),
        "joint 2 turns about -y0 (the z axis of frame 1): a positive q2 lifts the link, so "
        "the tip then moves up (+z0) and back, not down.": pr_tip_jacobian(axis_sign=-1),
        "the tip is l2 from joint 2; r2 is where the centre of mass is.":
            pr_tip_jacobian(point=r2),
    }


# -- 7.4 the Puma's shoulder with a payload -------------------------------------------------------

PAYLOAD = {"m_p": 1.5, "offset": 0.1, "q_deg": (0.0, 30.0, -45.0, 0.0, 60.0, 0.0)}
"""Exercise 7.4: the payload (kg), its distance beyond the wrist centre along z6 (m), and the
pose (degrees)."""


def puma_payload_torque(m_p=None, offset=None, q=None, joint=2, merge="weighted"):
    """G_joint of the Puma 560 with a point payload m_p at `offset` along z6 from the origin of
    frame 6, merged into link 6 (its mass and centre of mass; G needs nothing else). `merge`
    puts back the slips of merging: "weighted" (right), "payload" (the centre of mass moved to
    the payload's, link 6's own forgotten), "unmoved" (the mass added, the centre of mass
    left), "replaced" (link 6 replaced by the payload)."""
    m_p = PAYLOAD["m_p"] if m_p is None else m_p
    offset = PAYLOAD["offset"] if offset is None else offset
    q = np.radians(PAYLOAD["q_deg"]) if q is None else np.asarray(q, dtype=float)
    p = dict(rd.models.PUMA560_PARAMETERS)
    m6 = p["m6"]
    c6 = np.array([p["cx6"], p["cy6"], p["cz6"]])
    at = np.array([0.0, 0.0, offset])
    total = m_p if merge == "replaced" else m6 + m_p
    centre = {"weighted": (m6 * c6 + m_p * at) / (m6 + m_p), "payload": at, "replaced": at,
              "unmoved": c6}[merge]
    p.update({"m6": total, "cx6": centre[0], "cy6": centre[1], "cz6": centre[2]})
    return float(_puma().numeric(p).gravity_vector(q)[joint - 1])


@lru_cache(maxsize=1)
def _puma():
    """The Puma 560 with symbols for its masses and inertias (built once: it takes a second)."""
    return rd.models.serial_arm(rd.models.PUMA560_DH, "RRRRRR")


def _torque_mistakes():
    degrees = np.array(PAYLOAD["q_deg"])
    return {
        "the payload is missing: that is the bare arm's holding torque. The payload's weight "
        "pulls at the wrist too, with its own lever arm about the shoulder axis.":
            puma_payload_torque(m_p=0.0),
        "the payload sits 0.1 m beyond the wrist centre, along z6: with the wrist bent that "
        "changes its lever arm about the shoulder.": puma_payload_torque(offset=0.0),
        "the angles went into the cosines in degrees: convert them to radians first "
        "(np.radians).": puma_payload_torque(q=degrees),
        "that is joint 3's (the elbow's) torque; the shoulder is joint 2.":
            puma_payload_torque(joint=3),
        "link 6's own 0.09 kg is still there, with its centre of mass: the merged centre of "
        "mass is the mass-weighted mean of link 6's and the payload's, not the payload's.":
            puma_payload_torque(merge="payload"),
        "the mass went up but the centre of mass did not move: it shifts towards the payload, "
        "to the mass-weighted mean of link 6's and the payload's.":
            puma_payload_torque(merge="unmoved"),
        "link 6 itself stays: add the payload to its 0.09 kg rather than replacing it.":
            puma_payload_torque(merge="replaced"),
    }


EXERCISES = [
    Formula(
        name="pr_mass_matrix",
        title="The mass matrix of the PR arm",
        expected=pr_mass_matrix, mistakes=_mass_mistakes, symbols=PR, others=[l2],
        hint="Write the position of link 2's centre of mass, (r2 cos q2, 0, q1 + r2 sin q2), "
             "and its velocity. Link 2's kinetic energy is ½ m2 |v_c|² plus its turning about "
             "the centre of mass, whose inertia there is I2 - m2 r2². Add the slider's "
             "½ m1 q̇1²; then M_ij = ∂²T/∂q̇_i∂q̇_j.",
        solution="T = ½ m1 q̇1² + ½ m2 [(r2 sin q2 q̇2)² + (q̇1 + r2 cos q2 q̇2)²] + "
                 "½ (I2 - m2 r2²) q̇2², so M = [[m1 + m2, m2 r2 cos q2], [m2 r2 cos q2, I2]]. "
                 "With serial_arm([(0, π/2, 0, 0), (l2, 0, 0, 0)], 'PR') and cx2 = r2 - l2, "
                 "Izz2 = I2 - m2 r2² (the rest 0) the library gives the same.",
    ),
    Formula(
        name="pr_coriolis_matrix",
        title="The Coriolis matrix of the PR arm",
        expected=pr_coriolis_matrix, mistakes=_coriolis_mistakes, symbols=PR, others=[l2],
        hint="Only M12 = M21 depends on an angle (q2). Write the eight Christoffel symbols "
             "Γ_kij = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j - ∂M_ij/∂q_k); most vanish. Then C_kj = "
             "Σ_i Γ_kij q̇_i.",
        solution="∂M12/∂q2 = -m2 r2 sin q2 is the only nonzero derivative, so Γ_122 = -m2 r2 "
                 "sin q2 and every other Γ_kij vanishes: C = [[0, -m2 r2 sin q2 q̇2], [0, 0]]. "
                 "C q̇ = (-m2 r2 sin q2 q̇2², 0): the slider feels link 2's centripetal pull.",
    ),
    Formula(
        name="pr_tip_jacobian",
        title="The Jacobian of the PR arm's tip",
        expected=pr_tip_jacobian, mistakes=_jacobian_mistakes, symbols=PR_TIP,
        others=[m1, m2, r2, I2],
        hint="A prismatic joint's column is the unit vector along its axis; a revolute one's is "
             "z × (p - o), with z the joint's axis and o a point on it. Or differentiate the "
             "tip's position (l2 cos q2, 0, q1 + l2 sin q2).",
        solution="Column 1 is z0 = (0, 0, 1). Column 2 is (-y0) × (p - o1) with p - o1 = "
                 "(l2 cos q2, 0, l2 sin q2): (-l2 sin q2, 0, l2 cos q2). J_v = [[0, -l2 sin q2], "
                 "[0, 0], [1, l2 cos q2]].",
    ),
    Number(
        name="puma_payload_torque",
        title="The Puma's shoulder torque with a payload",
        expected=puma_payload_torque, precision=4, unit="N·m", mistakes=_torque_mistakes,
        hint="G needs only the masses and the centres of mass. Merge the payload into link 6: "
             "its mass grows by m_p and its centre of mass moves to the weighted mean of c6 and "
             "(0, 0, 0.1) in frame 6. Then build serial_arm(rd.models.PUMA560_DH, 'RRRRRR') "
             "and evaluate G at the pose (in radians) with the changed parameters.",
        solution="m6 = 0.09 + 1.5 = 1.59 kg, c6 = (0.09·(0, 0, 0.032) + 1.5·(0, 0, 0.1))/1.59 = "
                 "(0, 0, 0.09615) m. With these in PUMA560_PARAMETERS, G_2 at (0°, 30°, -45°, "
                 "0°, 60°, 0°) is 40.61 N m to four figures (the bare arm needs 34.22 N m).",
    ),
]
