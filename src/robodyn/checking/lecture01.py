"""Exercises of lecture 1: why dynamics (forward and inverse dynamics, sources of torque).

The arm of the lecture is the rigid-body pendulum, ``rd.models.pendulum(rigid_body=True)``:
mass m, centre of mass at distance r from the pivot, inertia I about the centre of
mass, gravity g, angle θ from the downward vertical.

* ``holding_torque``: the motor torque that holds the arm at rest at angle θ
  (a formula in m, g, r, θ; θ may be a plain symbol or the coordinate θ(t)).
* ``torque_for_acceleration``: the torque that gives the angular acceleration α
  as the arm passes θ = 0 (a formula in m, r, I, α; a formula for every angle θ
  is accepted when it is right at every θ, and θ̈ may stand for α).
* ``forward_or_inverse``: five tasks (listed in the notebook, in the order of
  `TASKS`), each classified as "forward" or "inverse" dynamics.

Example:
    >>> import sympy as sp, robodyn as rd
    >>> ex = rd.checking.exercises("01")
    >>> m, g, r = sp.symbols('m g r', positive=True); theta = sp.Symbol('theta', real=True)
    >>> ex.holding_torque.check(m*g*r*sp.sin(theta)).passed
    True
    >>> ex.forward_or_inverse.check(None).status
    'not attempted'
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..lagrange import dynamicsymbols, t
from .compare import NOT_ATTEMPTED, Feedback, compare
from .registry import Exercise, register

__all__ = ["TASKS"]

_THETA_T = dynamicsymbols("theta")


def _symbols():
    m, g, r, inertia = sp.symbols("m g r I", positive=True)
    theta, alpha = sp.symbols("theta alpha", real=True)
    return m, g, r, inertia, theta, alpha


def _plain(answer, alpha=None):
    """θ(t) -> the symbol θ (and θ̈ -> α when `alpha` is given) in a sympy answer.

    Anything else is left as it is; an answer that still has a rate of θ(t) after
    that is left as it is too (see `_has_rates`).
    """
    if not isinstance(answer, (sp.Basic, sp.MatrixBase)):
        return answer
    if alpha is not None:
        answer = answer.xreplace({_THETA_T.diff(t, 2): alpha})
    if _has_rates(answer):
        return answer
    return answer.xreplace({_THETA_T: _symbols()[4]})


def _has_rates(answer):
    """Whether a sympy answer has a derivative of θ(t) in it (θ̇ or θ̈)."""
    return isinstance(answer, (sp.Basic, sp.MatrixBase)) and any(
        d.has(_THETA_T) for d in answer.atoms(sp.Derivative))


def _names(answer):
    """The names of the free symbols of a sympy answer (empty for anything else)."""
    if not isinstance(answer, (sp.Basic, sp.MatrixBase)):
        return set()
    return {s.name for s in answer.free_symbols}


def _invalid(message, diagnosis):
    return Feedback(False, message, status="invalid", diagnosis=diagnosis)


# -- Exercise 1.1: the torque that holds the arm at angle θ ---------------------------

def _holding_expected():
    m, g, r, _, theta, _ = _symbols()
    return m * g * r * sp.sin(theta)


def _holding_mistakes():
    m, g, r, _, theta, _ = _symbols()
    return {
        "the motor has to hold the arm up against gravity, so for θ > 0 its torque points "
        "the way θ grows (it is positive). A flipped sign is what the slip L = T + V gives: "
        "the Lagrangian is T − V.": -m * g * r * sp.sin(theta),
        "θ is measured from the downward vertical, so the lever arm of the weight about the "
        "pivot is not r cos θ (that would be right for an angle from the horizontal). Draw "
        "the arm and find the horizontal distance from the pivot to the centre of mass.":
            m * g * r * sp.cos(theta),
        "that is the potential energy V(θ) of the arm, not a torque: the gravity torque is "
        "the derivative of V with respect to θ.": m * g * r * (1 - sp.cos(theta)),
        "that is the small-angle approximation; the exercise asks for the torque at any "
        "angle θ, exactly.": m * g * r * theta,
        "a torque is a force times a lever arm: the weight m g acts at the centre of mass, "
        "a distance r from the pivot.": m * g * sp.sin(theta),
    }


def _check_holding(answer):
    answer = _plain(answer)
    if _has_rates(answer):
        return _invalid("Your answer has a rate of θ in it (θ̇ or θ̈), but the arm is held "
                        "at rest: write the torque in m, g, r and θ.", "unknown symbol")
    extra = sorted(_names(answer) & {"I", "alpha"})
    if extra:
        return _invalid(f"Your answer depends on {' and '.join(extra)}, but an arm held at rest "
                        "does not accelerate: its inertia asks for no torque. Write the "
                        "torque in m, g, r and θ.", "inertia at rest")
    m, g, r, inertia, theta, alpha = _symbols()
    return compare(answer, _holding_expected(), mistakes=_holding_mistakes(),
                   symbols=[m, g, r, theta], others=[inertia, alpha])


register(Exercise(
    lecture="01", name="holding_torque", title="The torque that holds the arm at an angle",
    expected=_holding_expected, mistakes=_holding_mistakes, check_fn=_check_holding,
    hint_text="At rest θ̇ = θ̈ = 0, so only one source of torque is left in "
              "M θ̈ + C θ̇ + G = τ. Differentiate V = m g r (1 − cos θ).",
    solution_text="τ = G(θ) = ∂V/∂θ = m g r sin θ: the weight m g times its lever arm "
                  "r sin θ about the pivot.",
))


# -- Exercise 1.2: the torque for an angular acceleration α at θ = 0 ----------------------

def _acceleration_expected():
    m, _, r, inertia, _, alpha = _symbols()
    return (inertia + m * r ** 2) * alpha


def _acceleration_mistakes():
    m, g, r, inertia, _, alpha = _symbols()
    return {
        "I is the inertia about the centre of mass, but the arm turns about the pivot: it "
        "needs the inertia about the pivot (the parallel-axis theorem).": inertia * alpha,
        "m r² is the inertia of a point mass at the centre of mass; a rigid body adds its "
        "own inertia I about the centre of mass.": m * r ** 2 * alpha,
        "at θ = 0 the arm hangs straight down, where the weight has no lever arm about the "
        "pivot: gravity asks for no torque there.": (inertia + m * r ** 2) * alpha + m * g * r,
        "the ½ of the kinetic energy does not survive the Euler–Lagrange equation: the "
        "derivative of θ̇² with respect to θ̇ is 2 θ̇.": (inertia + m * r ** 2) * alpha / 2,
    }


def _general_acceleration_mistakes():
    """The slips of 1.1 and 1.2 in an answer written for every angle θ."""
    m, g, r, inertia, theta, alpha = _symbols()
    inertial, gravity = _acceleration_expected(), m * g * r * sp.sin(theta)
    return ({hint: inertial + wrong for hint, wrong in _holding_mistakes().items()}
            | {hint: wrong + gravity for hint, wrong in _acceleration_mistakes().items()
               if not wrong.has(g)})


def _check_acceleration(answer):
    m, g, r, inertia, theta, alpha = _symbols()
    answer = _plain(answer, alpha=alpha)
    if _has_rates(answer):
        return _invalid("Your answer has θ̇ in it. For a single joint the torque does not "
                        "depend on the angular velocity (C = 0): write it in m, r, I and α.",
                        "unknown symbol")
    if "theta" in _names(answer):
        # a formula for every angle: right only if it is right at every θ, not just at 0
        general = _acceleration_expected() + m * g * r * sp.sin(theta)
        feedback = compare(answer, general, mistakes=_general_acceleration_mistakes(),
                           symbols=_symbols())
        if feedback.passed:
            return Feedback(True, "Right, and for every angle: τ = (I + m r²) α + m g r sin θ, "
                                  "which at θ = 0 is (I + m r²) α.")
        return feedback
    mistakes = _acceleration_mistakes()
    if "g" in _names(answer):
        # the expected answer has no g, so compare would call g unknown: name the mistake
        for hint, wrong in mistakes.items():
            if wrong.has(g) and compare(answer, wrong).passed:
                return Feedback(False, f"Not yet: {hint}", diagnosis=hint)
        return Feedback(False, "Not yet: your answer depends on g, but at θ = 0 the weight "
                               "has no lever arm about the pivot, so gravity asks for no "
                               "torque there.", diagnosis="gravity at the bottom")
    return compare(answer, _acceleration_expected(), mistakes=mistakes,
                   symbols=[m, r, inertia, alpha], others=[g, theta])


register(Exercise(
    lecture="01", name="torque_for_acceleration",
    title="The torque for an angular acceleration at the bottom",
    expected=_acceleration_expected, mistakes=_acceleration_mistakes,
    check_fn=_check_acceleration,
    hint_text="Evaluate each term of M θ̈ + C θ̇ + G(θ) = τ at θ = 0 and θ̈ = α. Which "
              "inertia does M hold for a body turning about a pivot?",
    solution_text="τ = (I + m r²) α: at θ = 0 the gravity torque m g r sin θ vanishes, a "
                  "single joint has no Coriolis or centripetal torque (C = 0), and M is the "
                  "inertia about the pivot, I + m r² (parallel axes).",
))


# -- Exercise 1.3: forward or inverse dynamics? ------------------------------------------

TASKS = (
    "A video game animates a robot arm whose motors apply torques that the player sets.",
    "Choosing a motor: the largest torque the joint needs to follow a planned "
    "pick-and-place motion.",
    "A model-based controller computes, every millisecond, the torques that make the arm "
    "follow its desired accelerations.",
    "A motor fails (its torque drops to zero): how far does the arm fall in 0.3 s?",
    "From logged joint angles (and their rates), estimate the torques the motors delivered.",
)
_TASK_ANSWERS = ("forward", "inverse", "inverse", "forward", "inverse")


def _classification_expected():
    return list(_TASK_ANSWERS)


def _classification_fail(message, status="incorrect", score=0.0, diagnosis=None):
    return Feedback(False, message, status=status, score=score, diagnosis=diagnosis)


def _check_classification(answer):
    n = len(_TASK_ANSWERS)
    if answer is None or answer is Ellipsis or answer is NOT_ATTEMPTED:
        return _classification_fail("Not attempted yet: replace the placeholder with your "
                                    "answer.", status="not attempted")
    if isinstance(answer, np.ndarray):  # an array of the words is the list of them
        answer = answer.tolist()
    if isinstance(answer, str):
        return _classification_fail(
            f"Your answer is a single string; write a list of {n} words, one per task in "
            "order, each 'forward' or 'inverse'.", status="invalid", diagnosis="wrong shape")
    if not isinstance(answer, (list, tuple)):
        return _classification_fail(
            f"Your answer is a {type(answer).__name__}; write a list of {n} words, one per "
            "task in order, each 'forward' or 'inverse'.", status="invalid",
            diagnosis="wrong shape")
    if len(answer) != n:
        return _classification_fail(
            f"Your answer has {len(answer)} entries, but there are {n} tasks: give one word "
            "per task, in order.", status="invalid", diagnosis="wrong shape")
    words = []
    for k, entry in enumerate(answer, start=1):
        word = entry.strip().lower() if isinstance(entry, str) else None
        if word is not None and word.endswith(" dynamics"):
            word = word[: -len(" dynamics")].strip()
        if word not in ("forward", "inverse"):
            return _classification_fail(
                f"Entry {k} of your answer is {entry!r}; each entry must be the word "
                "'forward' or 'inverse' (in quotes).", status="invalid",
                diagnosis="unknown word")
        words.append(word)
    right = sum(w == e for w, e in zip(words, _TASK_ANSWERS))
    if right == n:
        return Feedback(True, "Correct.")
    rule = ("For each task ask what is known and what is wanted: torques known and motion "
            "wanted is forward dynamics; motion known and torques wanted is inverse dynamics.")
    if right == 0:
        return _classification_fail("Not yet: every task is the wrong way round. " + rule,
                                    diagnosis="swapped")
    if len(set(words)) == 1:
        return _classification_fail(
            f"Not yet: you answered '{words[0]}' for every task, but the five tasks are not "
            f"all of one kind. {rule}", score=right / n, diagnosis="all the same")
    wrong = n - right
    return _classification_fail(
        f"Not yet: {wrong} of the {n} tasks {'is' if wrong == 1 else 'are'} classified the "
        f"wrong way. {rule}", score=right / n, diagnosis="some wrong")


register(Exercise(
    lecture="01", name="forward_or_inverse", title="Forward or inverse dynamics?",
    expected=_classification_expected, check_fn=_check_classification,
    hint_text="Forward dynamics: torques in, motion out (simulation). Inverse dynamics: "
              "motion in, torques out (control, actuator sizing).",
    solution_text="forward (simulation from given torques), inverse (actuator sizing), "
                  "inverse (model-based control), forward (the motion under zero torque), "
                  "inverse (torques from a measured motion).",
))
