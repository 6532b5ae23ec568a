"""The checked exercises of lecture 6 (friction, tip forces, reflected inertia, motor torque).

Right answers written in different ways pass, the known mistakes fail with their specific
hint, and each expected answer agrees with the library's model of the arm (friction forces,
tip force, rotor inertia, gravity vector), built another way.

The registry, missing answers, giveaways and wrong kinds of answer: test_exercise_registry.py.
"""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn.actuators import with_rotor_inertia
from robodyn.checking.lecture06 import HOLD

ex = rd.checking.exercises("06")
t = rd.t
th1, th2 = rd.dynamicsymbols("theta1 theta2")
w1, w2 = th1.diff(t), th2.diff(t)
d1, d2 = sp.symbols("d1 d2", nonnegative=True)
l1, l2 = sp.symbols("l1 l2", positive=True)
Fx, Fy = sp.symbols("Fx Fy", real=True)
N, Jm = sp.symbols("N J_m", positive=True)


# -- 6.1 viscous friction -----------------------------------------------------------------------

@pytest.mark.parametrize("answer", [
    sp.Matrix([-d1 * w1, -d2 * w2]),
    [-w1 * d1, -(d2 * w2)],
    -sp.diag(d1, d2) * sp.Matrix([w1, w2]),
    rd.models.planar_arm(2, friction="viscous").forces,
])
def test_viscous_friction_accepts_right_answers(answer):
    fb = ex.viscous_friction.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (sp.Matrix([d1 * w1, d2 * w2]), "feed energy into the arm"),
    (sp.Matrix([-d1 * w1, -d2 * (w1 + w2)]), "relative rate"),
    (sp.Matrix([-d1 * th1, -d2 * th2]), "like a spring"),
    (sp.Matrix([-d1 * w1, -d1 * w2]), "its own friction coefficient"),
    (sp.Matrix([[-d1 * w1, -d2 * w2]]), "transpose it"),
])
def test_viscous_friction_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.viscous_friction.check(answer)
    assert not fb.passed and fragment in fb.message


# -- 6.2 the torques that press a force on a surface ------------------------------------------

def test_pressing_torques_accept_right_answers():
    F = sp.Matrix([Fx, Fy])
    J = rd.models.arm_jacobian(2)
    tip = sp.Matrix([l1 * sp.cos(th1) + l2 * sp.cos(th1 + th2),
                     l1 * sp.sin(th1) + l2 * sp.sin(th1 + th2)])
    by_virtual_work = [F.dot(tip.diff(q)) for q in (th1, th2)]
    c12, s12 = sp.cos(th1 + th2), sp.sin(th1 + th2)
    expanded = sp.Matrix([-Fx * (l1 * sp.sin(th1) + l2 * s12) + Fy * (l1 * sp.cos(th1) + l2 * c12),
                          l2 * (Fy * c12 - Fx * s12)])
    for answer in [J.T * F, by_virtual_work, expanded, (F.T * J).T]:
        fb = ex.pressing_torques.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("make, fragment", [
    (lambda J, F: J * F, "not transposed"),
    (lambda J, F: -J.T * F, "reaction -F"),
    (lambda J, F: J.T * F.subs(Fx, 2 * Fx), "entries differ from the right answer"),
])
def test_pressing_torques_reject_mistakes_with_their_hint(make, fragment):
    fb = ex.pressing_torques.check(make(rd.models.arm_jacobian(2), sp.Matrix([Fx, Fy])))
    assert not fb.passed and fragment in fb.message


def test_pressing_torques_with_absolute_angles_are_diagnosed():
    J = sp.Matrix([[-l1 * sp.sin(th1) - l2 * sp.sin(th2), -l2 * sp.sin(th2)],
                   [l1 * sp.cos(th1) + l2 * sp.cos(th2), l2 * sp.cos(th2)]])
    fb = ex.pressing_torques.check(J.T * sp.Matrix([Fx, Fy]))
    assert not fb.passed and "relative to link 1" in fb.message


def test_pressing_torques_are_minus_the_tip_force_model():
    # the surface pushes back with -F: with Fx, Fy of the model set to -F, Q = -τ
    arm = rd.models.planar_arm(2, tip_force=True)
    Q = arm.forces.subs({arm.parameters["Fx"]: -Fx, arm.parameters["Fy"]: -Fy})
    assert (Q + ex.pressing_torques.expected()).expand() == sp.zeros(2, 1)


# -- 6.3 reflected inertia -------------------------------------------------------------------

def test_reflected_inertia_accepts_right_answers():
    thd = sp.Symbol("thetadot")
    T_rotor = Jm * (N * thd) ** 2 / 2
    for answer in [N**2 * Jm, Jm * N * N, sp.diff(T_rotor, thd, 2),
                   sp.Symbol("N") ** 2 * sp.Symbol("J_m")]:
        fb = ex.reflected_inertia.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("answer, fragment", [
    (N * Jm, "enters squared"),
    (Jm / N**2, "other way round"),
    (Jm / N, "the square is missing"),
    (Jm, "the gear is missing"),
    (N**2 * Jm / 2, "half the right value"),
])
def test_reflected_inertia_rejects_mistakes_with_their_hint(answer, fragment):
    fb = ex.reflected_inertia.check(answer)
    assert not fb.passed and fragment in fb.message


def test_reflected_inertia_agrees_with_the_library():
    pend = rd.models.pendulum()
    geared = with_rotor_inertia(pend, [37.0], [3e-5])
    added = sp.simplify(geared.mass_matrix[0, 0] - pend.mass_matrix[0, 0])
    assert float(added) == pytest.approx(float(ex.reflected_inertia.expected().subs(
        {N: 37.0, Jm: 3e-5})), rel=1e-14)


# -- 6.4 the motor torque that holds the arm -------------------------------------------------

def held_torque():
    """Joint 1's holding torque at θ = 0 from the library's gravity vector."""
    p = {k: v for k, v in HOLD.items() if k != "N"} | {"I1": 0.04, "l2": HOLD["l2"], "I2": 0.02}
    return float(rd.models.planar_arm(2).numeric(p).gravity_vector([0.0, 0.0])[0])


def test_holding_motor_torque_accepts_right_answers():
    h = HOLD
    for answer in [held_torque() / h["N"],
                   h["g"] * (h["m1"] * h["r1"] + h["m2"] * (h["l1"] + h["r2"])) / h["N"],
                   np.float64(0.1520550)]:
        fb = ex.holding_motor_torque.check(answer)
        assert fb.passed, fb.message


@pytest.mark.parametrize("factor_or_value, fragment", [
    ("times N", "divided by N, not times N"),
    ("joint", "that is the joint torque"),
    ("N squared", "not by N²"),
    (9.81 * 2.0 * 0.25 / 100, "link 2's weight is missing"),
    (9.81 * (2.0 * 0.25 + 1.5 * 0.2) / 100, "at l1 + r2 from joint 1"),
    (9.81 * (2.0 * 0.5 + 1.5 * 0.7) / 100, "at its centre of mass"),
    (0.1521, "close (0.03 % off) but not exact"),             # rounded
    (0.16, "not the right number"),
])
def test_holding_motor_torque_rejects_mistakes_with_their_hint(factor_or_value, fragment):
    tau = held_torque()
    answer = {"times N": tau * 100, "joint": tau, "N squared": tau / 100**2}.get(
        factor_or_value, factor_or_value)
    fb = ex.holding_motor_torque.check(answer)
    assert not fb.passed and fragment in fb.message
