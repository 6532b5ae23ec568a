"""Exercises of lecture 4: the 2R planar arm (M, C, G and the misprints of a course source).

The arm is that of `models.planar_arm(2)`: relative joint angles θ1, θ2 (θ1 from the +x
axis), gravity along -y, link i with mass m_i, length l_i, centre of mass at r_i from
joint i and inertia I_i about its centre of mass.

Example:
    >>> import robodyn as rd
    >>> ex = rd.checking.exercises("04")
    >>> sorted(vars(ex))
    ['coriolis_matrix', 'gravity_vector', 'mass_matrix', 'rod_arm_misprints']
"""

from __future__ import annotations

from itertools import combinations

import sympy as sp

from ..lagrange import dynamicsymbols, t
from .compare import Feedback, compare
from .registry import Exercise, register


def _arm():
    """θ1, θ2 and the parameters m1, l1, r1, I1, m2, l2, r2, I2, g (all positive)."""
    th1, th2 = dynamicsymbols("theta1 theta2")
    return (th1, th2, *sp.symbols("m1 l1 r1 I1 m2 l2 r2 I2 g", positive=True))


def _arm_symbols():
    """The symbols of the notebook's exercise cell: θ1, θ2 (their rates come with them)
    and the nine parameters; an answer using any of them is compared, not refused."""
    return list(_arm())


# -- 4.1 the mass matrix ------------------------------------------------------------------


def _mass_matrix(th2, m1, l1, r1, I1, m2, r2, I2):
    """M of the 2R arm, written out (König: ½ m v_c² + ½ I ω² for each link)."""
    c2 = sp.cos(th2)
    m11 = I1 + m1 * r1**2 + I2 + m2 * (l1**2 + r2**2 + 2 * l1 * r2 * c2)
    m12 = I2 + m2 * (r2**2 + l1 * r2 * c2)
    m22 = I2 + m2 * r2**2
    return sp.Matrix([[m11, m12], [m12, m22]])


def _M_expected():
    _, th2, m1, l1, r1, I1, m2, l2, r2, I2, g = _arm()
    return _mass_matrix(th2, m1, l1, r1, I1, m2, r2, I2)


def _M_mistakes():
    _, th2, m1, l1, r1, I1, m2, l2, r2, I2, g = _arm()
    M = _M_expected()
    twice = ("the inertia about the wrong point: I1 and I2 are about the centres of mass, "
             "and ½ m v_c² already holds the parallel-axis part m r². Using the inertia about "
             "the joint, I + m r², in ½ I ω² counts that part twice.")
    cross = ("M12 is ∂²T/∂θ̇1∂θ̇2, which is the whole coefficient of θ̇1 θ̇2 in T (the cross "
             "term appears twice in ½ q̇ᵀ M q̇, as M12 θ̇1 θ̇2 and M21 θ̇2 θ̇1).")
    off = sp.Matrix([[0, 1], [1, 0]])
    return {
        twice: _mass_matrix(th2, m1, l1, r1, I1 + m1 * r1**2, m2, r2, I2 + m2 * r2**2),
        twice + " (Here it happens for link 1.)":
            _mass_matrix(th2, m1, l1, r1, I1 + m1 * r1**2, m2, r2, I2),
        twice + " (Here it happens for link 2.)":
            _mass_matrix(th2, m1, l1, r1, I1, m2, r2, I2 + m2 * r2**2),
        "the inertia about the wrong point: I1 is link 1's inertia about its centre of mass, "
        "not about joint 1, so link 1's kinetic energy needs ½ m1 v_c1² besides ½ I1 θ̇1² "
        "(parallel-axis theorem).":
            _mass_matrix(th2, m1, l1, 0, I1, m2, r2, I2),
        "the link length l2 where the centre-of-mass distance r2 belongs: link 2's mass sits "
        "r2 from joint 2, not at the link's tip.": M.subs(r2, l2),
        "the link length l1 where the centre-of-mass distance r1 belongs: link 1's mass sits "
        "r1 from joint 1, not at the link's tip.": M.subs(r1, l1),
        "the centre-of-mass distance r1 where the link length l1 belongs: joint 2 sits at the "
        "end of link 1, l1 from joint 1, and link 2's centre of mass moves with it.":
            M.subs(l1, r1),
        "link 2's angular velocity is θ̇1 + θ̇2, not θ̇2: the joint angles are relative, so "
        "link 2 turns with link 1 as well.":
            M - I2 * sp.Matrix([[1, 1], [1, 0]]),
        "the off-diagonal entries are twice too large. " + cross:
            M + M.multiply_elementwise(off),
        "the off-diagonal entries are half what they should be. " + cross:
            M - M.multiply_elementwise(off) / 2,
    }


def _without_theta1(answer):
    """The answer with sin²θ1 + cos²θ1 = 1 applied, when it still holds θ1 (as an M built
    from the raw centre-of-mass velocities does); anything else unchanged."""
    th1, th2 = _arm()[:2]
    if not isinstance(answer, (sp.MatrixBase, list, tuple)):
        return answer
    try:
        matrix = sp.Matrix(answer)
        if not matrix.has(th1) or matrix.has(th1.diff(t)):
            return answer
        pythagoras = {sp.sin(q)**2: 1 - sp.cos(q)**2 for q in (th1, th2)}
        return matrix.applyfunc(
            lambda e: sp.expand(sp.expand(sp.expand_trig(e)).subs(pythagoras)))
    except Exception:  # not a matrix of formulas: compare says what is wrong with it
        return answer


def _depends_on_theta1(answer):
    """Whether a matrix answer changes when θ1 alone changes (not just holds it)."""
    th1 = _arm()[0]
    try:
        matrix = sp.Matrix(answer)
        if not matrix.has(th1):
            return False
        return not compare(matrix.xreplace({th1: th1 + sp.Rational(7, 10)}), matrix,
                           symbols=_arm_symbols()).passed
    except Exception:  # not a matrix of formulas: compare has said what is wrong with it
        return False


def _check_M(answer):
    answer = _without_theta1(answer)
    fb = compare(answer, _M_expected(), mistakes=_M_mistakes(), symbols=_arm_symbols())
    if fb.status == "incorrect" and _depends_on_theta1(answer):
        return Feedback(False, "Not yet: M cannot depend on θ1: turning the whole arm about "
                               "joint 1 does not change its inertia.", status="incorrect",
                        score=fb.score, diagnosis="depends on θ1")
    return fb


register(Exercise(
    lecture="04", name="mass_matrix", title="The mass matrix of the 2R arm",
    expected=_M_expected, mistakes=_M_mistakes, check_fn=_check_M,
    hint_text="Write each link's kinetic energy as ½ m_i |v_ci|² + ½ I_i ω_i², with the "
              "centre-of-mass velocities from the positions and ω1 = θ̇1, ω2 = θ̇1 + θ̇2. "
              "Then M_ij = ∂²T/∂θ̇_i∂θ̇_j.",
    solution_text="With c2 = cos θ2: M11 = I1 + m1 r1² + I2 + m2 (l1² + r2² + 2 l1 r2 c2), "
                  "M12 = M21 = I2 + m2 (r2² + l1 r2 c2), M22 = I2 + m2 r2².",
))


# -- 4.2 the Coriolis matrix ------------------------------------------------------------------


def _C_expected():
    th1, th2, m1, l1, r1, I1, m2, l2, r2, I2, g = _arm()
    b, s = m2 * l1 * r2, sp.sin(th2)
    w1, w2 = th1.diff(t), th2.diff(t)
    return sp.Matrix([[-b * s * w2, -b * s * (w1 + w2)], [b * s * w1, 0]])


def _rates():
    th1, th2 = _arm()[:2]
    return sp.Matrix([th1.diff(t), th2.diff(t)])


def _C_mistakes():
    r2, l2 = _arm()[8], _arm()[7]
    C = _C_expected()
    return {
        "this is C transposed. Row k of C q̇ is the velocity torque at joint k, so "
        "C_kj = Σ_i Γ_kij θ̇_i multiplies θ̇_j in row k; with the transpose, C q̇ no longer "
        "gives the velocity terms of the equations of motion.": C.T,
        "the ½ of the Christoffel symbols is missing: "
        "Γ_kij = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k).": 2 * C,
        "the link length l2 where the centre-of-mass distance r2 belongs: M, and so C, "
        "depends on where link 2's mass sits, r2 from joint 2.": C.subs(r2, l2),
    }


def _C_rate_mistakes():
    """Wrong velocity torques C q̇, whatever matrix they were factored into."""
    th1, th2, m1, l1, r1, I1, m2, l2, r2, I2, g = _arm()
    b, s = m2 * l1 * r2, sp.sin(th2)
    w1, w2 = th1.diff(t), th2.diff(t)
    return {
        "the Coriolis term is dropped: your C q̇ has the centrifugal terms (in θ̇1², θ̇2²) "
        "but no term in the product θ̇1 θ̇2.":
            sp.Matrix([-b * s * w2**2, b * s * w1**2]),
        "the Coriolis term is halved: in joint 1's row the product θ̇1 θ̇2 arrives twice, "
        "once from Γ_112 θ̇1 θ̇2 and once from Γ_121 θ̇2 θ̇1.":
            sp.Matrix([-b * s * (w1 * w2 + w2**2), b * s * w1**2]),
        "the centrifugal terms (in θ̇1² and θ̇2²) are missing from your C q̇; only the "
        "Coriolis product θ̇1 θ̇2 is there.":
            sp.Matrix([-2 * b * s * w1 * w2, 0]),
    }


def _check_C(answer):
    expected = _C_expected()
    mistakes = _C_mistakes()
    fb = compare(answer, expected, mistakes=mistakes, symbols=_arm_symbols())
    if fb.passed or fb.status in ("not attempted", "invalid") \
            or any(hint in fb.message for hint in mistakes):
        return fb
    try:
        product = sp.Matrix(answer) * _rates()
    except Exception:  # not a 2x2 matrix of formulas: the first message says why
        return fb
    for hint, wrong in _C_rate_mistakes().items():
        if compare(product, wrong).passed:
            return Feedback(False, f"Not yet: {hint}", status="incorrect")
    if compare(product, expected * _rates()).passed:
        return Feedback(False, "Not yet: your C q̇ gives the right velocity torques, but your "
                               "C is not the one built from the Christoffel symbols of M "
                               "(for that one Ṁ − 2C is skew-symmetric, for yours it is "
                               "not). Build C_kj = Σ_i Γ_kij θ̇_i.", status="incorrect")
    return fb


register(Exercise(
    lecture="04", name="coriolis_matrix", title="The Coriolis matrix of the 2R arm",
    expected=_C_expected, mistakes=_C_mistakes, check_fn=_check_C,
    hint_text="Only M11 and M12 depend on θ2, through cos θ2, and nothing depends on θ1. "
              "So most Christoffel symbols Γ_kij = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k) "
              "vanish; compute the others, then C_kj = Σ_i Γ_kij θ̇_i.",
    solution_text="With b = m2 l1 r2 and s2 = sin θ2: C = [[−b s2 θ̇2, −b s2 (θ̇1 + θ̇2)], "
                  "[b s2 θ̇1, 0]], so C q̇ = (−b s2 (2 θ̇1 θ̇2 + θ̇2²), b s2 θ̇1²).",
))


# -- 4.3 the gravity vector ----------------------------------------------------------------------


def _gravity(th1, th2, m1, l1, r1, m2, r2, g):
    c1, c12 = sp.cos(th1), sp.cos(th1 + th2)
    return sp.Matrix([g * (m1 * r1 + m2 * l1) * c1 + g * m2 * r2 * c12, g * m2 * r2 * c12])


def _G_expected():
    th1, th2, m1, l1, r1, I1, m2, l2, r2, I2, g = _arm()
    return _gravity(th1, th2, m1, l1, r1, m2, r2, g)


def _G_mistakes():
    th1, th2, m1, l1, r1, I1, m2, l2, r2, I2, g = _arm()
    G = _G_expected()
    return {
        "the sign of the gravity term is flipped. G = ∂V/∂q with V = g Σ m_i y_ci (y up): "
        "to hold the straight arm horizontal (θ1 = θ2 = 0) the motors must lift it, with "
        "positive torques.": -G,
        "sin and cos are swapped: θ1 is measured from the horizontal +x axis, so a weight's "
        "lever arm about a joint is a horizontal distance, with cosines; the gravity torques "
        "vanish with the arm pointing straight up.":
            G.subs({sp.cos(th1): sp.sin(th1), sp.cos(th1 + th2): sp.sin(th1 + th2)}),
        "the link length l2 where the centre-of-mass distance r2 belongs: link 2's weight "
        "acts at its centre of mass, r2 from joint 2.": G.subs(r2, l2),
        "the centre-of-mass distance r1 where the link length l1 belongs: link 2 hangs from "
        "joint 2, which is l1 from joint 1, and that sets the lever arm of its weight about "
        "joint 1.": G.subs(l1, r1),
        "the link length l1 where the centre-of-mass distance r1 belongs: link 1's weight "
        "acts at its centre of mass, r1 from joint 1.": G.subs(r1, l1),
        "joint 1 holds up link 2 as well: the weight of link 2 is missing from G1.":
            sp.Matrix([g * m1 * r1 * sp.cos(th1), G[1]]),
        "link 2 points along θ1 + θ2 (the joint angles are relative), not along θ2.":
            G.subs(th1 + th2, th2),
    }


register(Exercise(
    lecture="04", name="gravity_vector", title="The gravity vector of the 2R arm",
    expected=_G_expected, mistakes=_G_mistakes, symbols=_arm_symbols,
    hint_text="Write the heights of the two centres of mass, y_c1 and y_c2, then "
              "V = m1 g y_c1 + m2 g y_c2 and G_i = ∂V/∂θ_i.",
    solution_text="V = m1 g r1 sin θ1 + m2 g (l1 sin θ1 + r2 sin(θ1 + θ2)), so "
                  "G1 = g (m1 r1 + m2 l1) cos θ1 + g m2 r2 cos(θ1 + θ2), "
                  "G2 = g m2 r2 cos(θ1 + θ2).",
))


# -- 4.4 the misprints of the course source's uniform-rod equations ----------------------------

MISPRINTS = {
    "tau1_acc2": "τ1's θ̈2 term has m1 where m2 belongs: M is symmetric, so the coefficient of "
                 "θ̈2 in τ1 must match the coefficient of θ̈1 in τ2.",
    "tau2_acc2": "τ2's θ̈2 term has m1 where m2 belongs: joint 2 carries link 2 only, so link "
                 "1's mass cannot appear anywhere in τ2.",
    "coriolis": "τ1's Coriolis term (in θ̇1 θ̇2) has m1 where m2 belongs: with a massless link "
                "2 the arm is one rigid link of constant inertia, and no velocity term may "
                "remain.",
    "tau1_g2": "τ1 still has the symbol g2: there is only one gravitational acceleration, g.",
    "tau2_g2": "τ2 still has the symbol g2: there is only one gravitational acceleration, g.",
}
"""The printing errors of the source's final 2R equations (seed 002), by key."""


def _rod_tau(errors=(), coriolis_factor=1, link1_mass=None):
    """τ1, τ2 of the uniform-rod arm (r = l/2, I = m l²/12), with some misprints put back.

    `errors` holds keys of MISPRINTS; `coriolis_factor` scales the θ̇1 θ̇2 term and
    `link1_mass` replaces m1 in link 1's own terms (for the over-corrected answer).
    """
    th1, th2, m1, l1, r1, I1, m2, l2, r2, I2, g = _arm()
    g2 = sp.Symbol("g2", positive=True)
    w1, w2, a1, a2 = th1.diff(t), th2.diff(t), th1.diff(t, 2), th2.diff(t, 2)
    c1, c2, s2, c12 = sp.cos(th1), sp.cos(th2), sp.sin(th2), sp.cos(th1 + th2)
    own = m1 if link1_mass is None else link1_mass
    half, third = sp.Rational(1, 2), sp.Rational(1, 3)

    def mass(key):
        return m1 if key in errors else m2

    def grav(key):
        return g2 if key in errors else g

    tau1 = ((third * own * l1**2 + m2 * l1**2 + third * m2 * l2**2 + m2 * l1 * l2 * c2) * a1
            + (third * mass("tau1_acc2") * l2**2 + half * m2 * l1 * l2 * c2) * a2
            - coriolis_factor * mass("coriolis") * l1 * l2 * s2 * w1 * w2
            - half * m2 * l1 * l2 * s2 * w2**2
            + (half * own + m2) * g * l1 * c1 + half * m2 * grav("tau1_g2") * l2 * c12)
    tau2 = ((third * m2 * l2**2 + half * m2 * l1 * l2 * c2) * a1
            + third * mass("tau2_acc2") * l2**2 * a2
            + half * m2 * l1 * l2 * s2 * w1**2 + half * m2 * grav("tau2_g2") * l2 * c12)
    return sp.Matrix([tau1, tau2])


def _rod_expected():
    return _rod_tau()


def _rod_mistakes():
    keys = list(MISPRINTS)
    mistakes = {}
    for k in range(len(keys), 0, -1):
        for left in combinations(keys, k):
            if k == len(keys):
                hint = ("these are the equations exactly as the source prints them. Compare them "
                        "with the general equations of motion at r = l/2, I = m l²/12.")
            else:
                found = len(keys) - k
                still = [MISPRINTS[key] for key in left]
                listed = still[0] if len(still) == 1 else \
                    " ".join(f"({i + 1}) {text}" for i, text in enumerate(still))
                hint = f"you found {found} of the {len(keys)} misprints; still there: {listed}"
            mistakes[hint] = _rod_tau(left)
    m2 = _arm()[6]
    mistakes["the terms (1/3) m1 l1² θ̈1 and (1/2) m1 g l1 cos θ1 of τ1 were right: they "
              "belong to link 1 itself, which turns about joint 1 with the inertia "
              "m1 l1²/3 about its end."] = _rod_tau(link1_mass=m2)
    mistakes["the Coriolis term of τ1 is halved: the product θ̇1 θ̇2 arrives in τ1 twice, "
              "once from Γ_112 θ̇1 θ̇2 and once from Γ_121 θ̇2 θ̇1."] = \
        _rod_tau(coriolis_factor=sp.S.Half)
    mistakes["the Coriolis term of τ1 is missing: a product θ̇1 θ̇2 of the two rates "
              "belongs in τ1."] = _rod_tau(coriolis_factor=0)
    return mistakes


register(Exercise(
    lecture="04", name="rod_arm_misprints",
    title="The misprints in a course source's uniform-rod equations",
    # each row, τ_i = ..., is an equation of its own: it may be written with its sides
    # swapped (its sign flipped) on its own, as 3.1's single equation may
    expected=_rod_expected, mistakes=_rod_mistakes, up_to_sign=True, symbols=_arm_symbols,
    hint_text="Test the printed equations against facts that must hold: M is symmetric; τ2 "
              "cannot depend on link 1's mass; with m2 = 0 the arm is one rigid link, with "
              "no velocity terms; only symbols of the model may appear. Or substitute "
              "r = l/2, I = m l²/12 into the general M, C, G.",
    solution_text="τ1 = (m1 l1²/3 + m2 l1² + m2 l2²/3 + m2 l1 l2 c2) θ̈1 + (m2 l2²/3 + "
                  "m2 l1 l2 c2/2) θ̈2 − m2 l1 l2 s2 θ̇1 θ̇2 − m2 l1 l2 s2 θ̇2²/2 + "
                  "(m1/2 + m2) g l1 c1 + m2 g l2 c12/2; τ2 = (m2 l2²/3 + m2 l1 l2 c2/2) θ̈1 + "
                  "m2 l2²/3 θ̈2 + m2 l1 l2 s2 θ̇1²/2 + m2 g l2 c12/2. The source prints m1 for "
                  "m2 in both θ̈2 coefficients m2 l2²/3 and in the Coriolis term, and g2 for g.",
))
