"""The exercises of lecture 1 (why dynamics), and the physics the lecture states about its arm.

The expected answers are checked against computations that do not use them: the
library's gravity vector and inverse/forward dynamics, and a kinetic energy built by
hand. Every listed mistake must fail with its own hint; near misses must fail too.

The registry, missing answers, giveaways and wrong kinds of answer: test_exercise_registry.py.
"""

import time
from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

import robodyn as rd
from robodyn.checking.lecture01 import TASKS, _acceleration_mistakes, _holding_mistakes

NOTEBOOK = Path(__file__).resolve().parents[1] / "lectures" / "01_why_dynamics.ipynb"

ex = rd.checking.exercises("01")
m, g, r, I = sp.symbols("m g r I", positive=True)
theta, alpha = sp.symbols("theta alpha", real=True)
TH = rd.dynamicsymbols("theta")
ARM = rd.models.pendulum(rigid_body=True)
PARAMS = {"m": 1.5, "r": 0.3, "I": 0.045, "g": 9.81}
RIGHT_KINDS = ["forward", "inverse", "inverse", "forward", "inverse"]


def _value(expr, params, **coords):
    values = {sp.Symbol(k, positive=True): v for k, v in params.items()}
    values.update({sp.Symbol(k, real=True): v for k, v in coords.items()})
    return float(expr.xreplace(values))


# -- the expected answers, against independent computations ----------------------------

def test_holding_torque_is_the_librarys_gravity_vector():
    G = ARM.gravity_vector[0].xreplace({TH: theta})
    assert sp.simplify(G - ex.holding_torque.expected()) == 0


@pytest.mark.parametrize("angle", [-2.5, -0.4, 0.0, 0.7, np.pi / 2, 3.0])
def test_holding_torque_holds_the_arm_at_rest(angle):
    rng = np.random.default_rng(1)
    params = {k: float(v) for k, v in zip(PARAMS, rng.uniform(0.2, 3.0, 4), strict=True)}
    num = ARM.numeric(params)
    tau = _value(ex.holding_torque.expected(), params, theta=angle)
    assert num.inverse_dynamics([angle], [0.0], [0.0])[0] == pytest.approx(tau, abs=1e-12)
    assert abs(num.forward_dynamics([angle], [0.0], [tau])[0]) < 1e-12
    # and a simulation that starts there at rest stays there
    traj = rd.simulate(num, [angle], [0.0], (0.0, 2.0), tau=[tau])
    assert np.max(np.abs(traj.q[:, 0] - angle)) < 1e-8


def test_holding_torque_from_the_lever_arm_of_the_weight():
    # the weight m g (downwards) acts at the centre of mass p = r (sin θ, -cos θ):
    # the motor must cancel its moment about the pivot, -(p x (0, -m g))_z
    p = r * sp.Matrix([sp.sin(theta), -sp.cos(theta)])
    weight = sp.Matrix([0, -m * g])
    moment_of_weight = p[0] * weight[1] - p[1] * weight[0]
    assert sp.simplify(-moment_of_weight - ex.holding_torque.expected()) == 0


def test_acceleration_torque_from_a_kinetic_energy_built_by_hand():
    # T = ½ m |ṗ|² + ½ I θ̇² with p = r (sin θ, -cos θ): the inertia about the pivot
    p = r * sp.Matrix([sp.sin(TH), -sp.cos(TH)])
    v = p.diff(rd.t)
    T = m * (v.T * v)[0] / 2 + I * TH.diff(rd.t) ** 2 / 2
    J = sp.simplify(T.diff(TH.diff(rd.t), 2))
    assert sp.simplify(J * alpha - ex.torque_for_acceleration.expected()) == 0


@pytest.mark.parametrize("speed", [-3.0, 0.0, 1.7])
@pytest.mark.parametrize("acc", [-4.0, 0.5, 12.0])
def test_acceleration_torque_matches_inverse_and_forward_dynamics(speed, acc):
    rng = np.random.default_rng(7)
    params = {k: float(v) for k, v in zip(PARAMS, rng.uniform(0.2, 3.0, 4), strict=True)}
    num = ARM.numeric(params)
    tau = _value(ex.torque_for_acceleration.expected(), params, alpha=acc)
    assert num.inverse_dynamics([0.0], [speed], [acc])[0] == pytest.approx(tau, abs=1e-12)
    assert num.forward_dynamics([0.0], [speed], [tau])[0] == pytest.approx(acc, abs=1e-12)


# -- Exercise 1.1: holding torque -----------------------------------------------------------

@pytest.mark.parametrize("answer", [
    m * g * r * sp.sin(theta),
    sp.sin(theta) * r * (g * m),
    2 * m * g * r * sp.sin(theta / 2) * sp.cos(theta / 2),
    m * g * r * sp.cos(theta - sp.pi / 2),
    sp.Symbol("m") * sp.Symbol("g") * sp.Symbol("r") * sp.sin(sp.Symbol("theta")),
    ARM.gravity_vector[0],                       # written with the coordinate θ(t)
    sp.Matrix([m * g * r * sp.sin(theta)]),
    [m * g * r * sp.sin(theta)],
], ids=["plain", "reordered", "double-angle", "shifted cos", "plain symbols", "theta(t)",
        "1x1 matrix", "list"])
def test_holding_right_answers_pass(answer):
    fb = ex.holding_torque.check(answer)
    assert fb.passed, fb.message
    assert fb.status == "correct"


@pytest.mark.parametrize("hint, wrong", list(_holding_mistakes().items()))
def test_holding_listed_mistakes_fail_with_their_hint(hint, wrong):
    fb = ex.holding_torque.check(wrong)
    assert not fb.passed
    assert fb.message == f"Not yet: {hint}"


@pytest.mark.parametrize("answer, words", [
    (-m * g * r * sp.sin(theta), "L = T + V"),
    (m * g * r * sp.cos(theta), "downward vertical"),
    (m * g * r * (1 - sp.cos(theta)), "potential energy"),
    (m * g * r * theta, "small-angle"),
    (m * g * sp.sin(theta), "lever arm"),
    (I * alpha + m * g * r * sp.sin(theta), "inertia asks for no torque"),
    (m * g * r * sp.sin(TH) + I * TH.diff(rd.t, 2), "at rest"),
    (1.001 * m * g * r * sp.sin(theta), "differs"),             # near misses
    (m * g * r * sp.sin(1.01 * theta), "differs"),
    (m * g * r * sp.sin(theta) + 1e-3 * m, "differs"),
    (m * g * sp.Symbol("l") * sp.sin(theta), "does not know"),
    ("m*g*r*sin(theta)", "string"),
])
def test_holding_wrong_answers_fail(answer, words):
    fb = ex.holding_torque.check(answer)
    assert not fb.passed
    assert words in fb.message


# -- Exercise 1.2: torque for an angular acceleration at θ = 0 --------------------------

@pytest.mark.parametrize("answer", [
    (I + m * r ** 2) * alpha,
    I * alpha + m * r ** 2 * alpha,
    alpha * (sp.Symbol("I") + sp.Symbol("m") * sp.Symbol("r") ** 2),
    (I + m * r ** 2) * alpha + m * g * r * sp.sin(theta),        # right at every θ
    ARM.equations_of_motion[0],                                  # θ̈ for α, θ(t) at 0
    sp.Matrix([(I + m * r ** 2) * alpha]),
], ids=["factored", "expanded", "plain symbols", "any angle", "library eom", "matrix"])
def test_acceleration_right_answers_pass(answer):
    fb = ex.torque_for_acceleration.check(answer)
    assert fb.passed, fb.message


@pytest.mark.parametrize("hint, wrong", list(_acceleration_mistakes().items()))
def test_acceleration_listed_mistakes_fail_with_their_hint(hint, wrong):
    fb = ex.torque_for_acceleration.check(wrong)
    assert not fb.passed
    assert fb.message == f"Not yet: {hint}"


@pytest.mark.parametrize("answer, words", [
    (I * alpha, "parallel-axis"),
    (m * r ** 2 * alpha, "own inertia"),
    ((I + m * r ** 2) * alpha + m * g * r, "no lever arm"),
    # a formula for every angle is checked at every angle, not only at θ = 0
    ((I + m * r ** 2) * alpha + m * g * r * sp.cos(theta), "downward vertical"),
    ((I + m * r ** 2) * alpha - m * g * r * sp.sin(theta), "T − V"),
    ((I + m * r ** 2) * alpha + 5 * m * g * r * sp.sin(theta), "differs"),
    ((I + m * r ** 2) * alpha * sp.cos(theta), "differs"),
    (I * alpha * sp.cos(theta) + m * r ** 2 * alpha, "differs"),
    (I * alpha + m * g * r * sp.sin(theta), "parallel-axis"),
    ((I + m * r ** 2) * alpha / 2 + m * g * r * sp.sin(theta), "½"),
    ((I + m * r ** 2) * alpha + g, "depends on g"),
    ((I + m * r ** 2) * alpha / 2, "½"),
    ((I + m * r ** 2) * alpha + m * r * TH.diff(rd.t) ** 2, "angular velocity"),
    ((I + 2 * m * r ** 2) * alpha, "counted twice"),
    ((I + m * r ** 2 / 3) * alpha, "differs"),
    ((I + m * r ** 2) * alpha * 1.0001, "differs"),                # near misses
    ((I + m * r ** 2) * (alpha + 1e-3), "differs"),
    (-(I + m * r ** 2) * alpha, "sign"),
    (2 * (I + m * r ** 2) * alpha, "twice"),
])
def test_acceleration_wrong_answers_fail(answer, words):
    fb = ex.torque_for_acceleration.check(answer)
    assert not fb.passed
    assert words in fb.message, fb.message


# -- Exercise 1.3: forward or inverse --------------------------------------------------------

@pytest.mark.parametrize("answer", [
    RIGHT_KINDS,
    tuple(RIGHT_KINDS),
    ["Forward", " inverse ", "INVERSE", "forward dynamics", "Inverse Dynamics"],
])
def test_classification_right_answers_pass(answer):
    fb = ex.forward_or_inverse.check(answer)
    assert fb.passed, fb.message
    assert fb.score == 1.0


def test_classification_swapped_all():
    swapped = ["inverse" if w == "forward" else "forward" for w in RIGHT_KINDS]
    fb = ex.forward_or_inverse.check(swapped)
    assert not fb.passed and "wrong way round" in fb.message and fb.score == 0.0


@pytest.mark.parametrize("word", ["forward", "inverse"])
def test_classification_all_the_same(word):
    fb = ex.forward_or_inverse.check([word] * 5)
    assert not fb.passed and "for every task" in fb.message
    assert fb.score == pytest.approx(RIGHT_KINDS.count(word) / 5)


@pytest.mark.parametrize("k", range(5))
def test_classification_each_single_slip_fails(k):
    answer = list(RIGHT_KINDS)
    answer[k] = "inverse" if answer[k] == "forward" else "forward"
    fb = ex.forward_or_inverse.check(answer)
    assert not fb.passed and "1 of the 5" in fb.message and fb.score == pytest.approx(0.8)
    # the feedback counts, it does not point at the task (a two-way choice would give it away)
    assert f"task {k + 1}" not in fb.message.lower()


@pytest.mark.parametrize("answer, words", [
    ("forward", "single string"),
    ({"1": "forward"}, "dict"),
    (RIGHT_KINDS[:4], "4 entries"),
    (RIGHT_KINDS + ["forward"], "6 entries"),
    (["forward", "inverse", 3, "forward", "inverse"], "Entry 3"),
    (["forward", "inverse", "inverse", "fwd", "inverse"], "Entry 4"),
])
def test_classification_malformed_answers(answer, words):
    fb = ex.forward_or_inverse.check(answer)
    assert not fb.passed and fb.status == "invalid"
    assert words in fb.message


def test_notebook_lists_the_tasks_in_the_checked_order():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    text = next(c.source for c in nb.cells
                if c.cell_type == "markdown" and "Exercise 1.3" in c.source)
    positions = [text.find(f"{k}. {task}") for k, task in enumerate(TASKS, start=1)]
    assert -1 not in positions, positions
    assert positions == sorted(positions)


def test_solution_cells_are_the_answers_and_pass():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    solutions = [c.source for c in nb.cells if "solution" in c.metadata.get("tags", [])]
    assert len(solutions) == 3
    scope = {"sp": sp, "m": m, "g": g, "r": r, "I": I, "theta": theta, "alpha": alpha}
    for source in solutions:
        exec(source, scope)
    assert ex.holding_torque.check(scope["answer_hold"]).passed
    assert ex.torque_for_acceleration.check(scope["answer_accel"]).passed
    assert ex.forward_or_inverse.check(scope["answer_kind"]).passed


def test_checks_are_fast():
    answers = {"holding_torque": m * g * r * sp.cos(theta),
               "torque_for_acceleration": (I + m * r ** 2) * alpha + m * g * r,
               "forward_or_inverse": RIGHT_KINDS}
    for name, answer in answers.items():
        start = time.perf_counter()
        getattr(ex, name).check(answer)
        assert time.perf_counter() - start < 1.0, name


# -- what the lecture says about its arm ---------------------------------------------------

def _turning_angle(params, tau0):
    traj = rd.simulate(ARM, [0.0], [0.0], (0.0, 4.0), params=params, tau=[tau0],
                       t_eval=np.linspace(0.0, 4.0, 4001))
    return traj.q[:, 0].max()


def test_turning_angle_under_constant_torque_does_not_depend_on_the_inertia():
    # the explorer's second question: τ0 θmax = m g r (1 - cos θmax) has no I in it
    angles = [_turning_angle({**PARAMS, "I": inertia}, 2.0) for inertia in (0.01, 0.045, 0.12)]
    mgr = PARAMS["m"] * PARAMS["g"] * PARAMS["r"]
    expected = brentq(lambda th: 2.0 * th - mgr * (1 - np.cos(th)), 0.1, np.pi)
    assert np.allclose(angles, expected, atol=1e-5)


def test_going_over_the_top_starts_above_the_no_balance_mass():
    # the explorer's first question: the arm goes over the top already for some masses with
    # m g r > τ0 (a balance angle exists, but the swing overshoots past the hump)
    tau0, r_, g_ = 2.0, PARAMS["r"], PARAMS["g"]
    no_balance_mass = tau0 / (g_ * r_)

    def hump(mgr):  # potential m g r (1 - cos θ) - τ0 θ at its maximum θ = π - θ*
        top = np.pi - np.arcsin(tau0 / mgr)
        return mgr * (1 - np.cos(top)) - tau0 * top

    threshold = brentq(hump, tau0 * (1 + 1e-9), 10 * tau0) / (g_ * r_)
    assert threshold > 1.3 * no_balance_mass
    over = _turning_angle({**PARAMS, "m": 0.99 * threshold}, tau0)
    back = _turning_angle({**PARAMS, "m": 1.01 * threshold}, tau0)
    assert over > np.pi and back < np.pi


def test_friction_enters_as_minus_d_qdot_in_q():
    # Q = τ + Jᵀ F - d q̇: with Q = -c θ̇ the equation of motion gains + c θ̇ on the left
    damped = rd.models.pendulum(rigid_body=True, damping=True)
    c = damped.parameters["c"]
    gap = damped.equations_of_motion[0] - ARM.equations_of_motion[0]
    assert sp.simplify(gap - c * TH.diff(rd.t)) == 0


def test_an_end_effector_force_reaches_the_joint_as_j_transpose_f():
    # a constant force F at the tip p = l (sin θ, -cos θ) is conservative, with potential
    # -F·p: putting it in V, or putting Jᵀ F (J = ∂p/∂θ) in Q, gives one equation of motion
    l = sp.Symbol("l", positive=True)
    Fx, Fy = sp.symbols("Fx Fy", real=True)
    tip = l * sp.Matrix([sp.sin(TH), -sp.cos(TH)])
    F = sp.Matrix([Fx, Fy])
    J = tip.diff(TH)
    with_potential = rd.LagrangianSystem([TH], ARM.kinetic, ARM.potential - F.dot(tip))
    with_force = rd.LagrangianSystem([TH], ARM.kinetic, ARM.potential, forces=[(J.T * F)[0]])
    gap = with_potential.equations_of_motion[0] - with_force.equations_of_motion[0]
    assert sp.simplify(gap) == 0
    assert sp.simplify(with_force.equations_of_motion[0] - ARM.equations_of_motion[0]
                       + (J.T * F)[0]) == 0


# -- the student review: τ = ..., numbers, own symbols, arrays ----------------------------------

def test_review_holding_torque_forms_and_messages():
    assert ex.holding_torque.check(sp.Eq(sp.Symbol("tau"), m * g * r * sp.sin(theta))).passed
    fb = ex.holding_torque.check(4.4145)
    assert "your answer is a number; the exercise asks for a formula in g, m, r and theta" \
        in fb.message
    fb = ex.holding_torque.check(g * r * sp.sin(theta))
    assert not fb.passed and "you divided by m" in fb.message
    fb = ex.holding_torque.check(m * g * r * sp.sin(theta) + sp.Symbol("zeta"))
    assert "are g, m, r and theta." in fb.message          # not I and alpha of 1.2


def test_review_forward_or_inverse_accepts_an_array():
    assert ex.forward_or_inverse.check(np.array(RIGHT_KINDS)).passed
    assert not ex.forward_or_inverse.check(np.array(RIGHT_KINDS[::-1])).passed
