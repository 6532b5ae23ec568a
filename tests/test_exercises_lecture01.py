"""The exercises of lecture 1 (why dynamics), and the physics the lecture states about its arm.

Every expected answer is verified against a computation that does not use it: the arm built
from scratch with sympy.physics.mechanics (a rigid link, point masses, gravity as applied
forces, the motor torque on the link) and solved by its LagrangesMethod, the moments of the
weights about the pivot, and, for the peak torque, that model evaluated along the quintic
(differentiated by sympy) and played back into a simulation. Then: right answers pass however
they are written, every listed mistake fails with its own hint, generic slips are named, and
missing or malformed answers get "not attempted" or "invalid" without raising.
"""

import importlib.util
import time
from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as me
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

import robodyn as rd

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "lectures" / "01_why_dynamics.ipynb"

ex = rd.checking.exercises("01")
m, g, r, I = sp.symbols("m g r I", positive=True)
m_p, l, m_c, l_c = sp.symbols("m_p l m_c l_c", positive=True)
theta, alpha = sp.symbols("theta alpha", real=True)
TH = rd.dynamicsymbols("theta")
ARM = rd.models.pendulum(rigid_body=True)
PARAMS = {"m": 1.5, "r": 0.3, "I": 0.045, "g": 9.81}


def _exercise_module():
    """The exercise file itself (for its data and its listed mistakes)."""
    path = ROOT / "lectures" / "exercises" / "lecture01.py"
    spec = importlib.util.spec_from_file_location("lecture01_exercises_under_test", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MODULE = _exercise_module()
BY_NAME = {s.name: s for s in (m, g, r, I, m_p, l, m_c, l_c, theta, alpha)}


def ours(expr):
    """expr with its symbols replaced by this file's symbols of the same name."""
    return expr.xreplace({s: BY_NAME[s.name] for s in expr.free_symbols if s.name in BY_NAME})


def expected(name):
    return getattr(ex, name).expected_answer()


def mistakes(name):
    return getattr(ex, name).mistake_answers()


def assert_hint(feedback, hint):
    assert not feedback.passed, feedback.message
    assert feedback.status == "incorrect", feedback
    assert hint in feedback.message, feedback.message


def assert_malformed_answers_are_handled(check):
    for answer in (None, rd.checking.NOT_ATTEMPTED):
        assert check(answer).status == "not attempted"
    for answer in ("m*g*r", {"tau": 1.0}, object()):
        fb = check(answer)
        assert not fb.passed and fb.status == "invalid", (answer, fb)


# -- an independent model: the arm from sympy.physics.mechanics -----------------------------------

def mechanics_torque(payload=False, counterweight=False):
    """τ(θ, θ̇, θ̈) of the one-link arm, optionally with a point payload m_p at l (on the side
    of the centre of mass) and a counterweight m_c at l_c (on the other side), solved from
    sympy's LagrangesMethod with gravity as applied forces; returned in plain symbols
    (θ -> theta, θ̈ -> alpha, θ̇ -> omega)."""
    q = me.dynamicsymbols("q")
    tau, omega = sp.symbols("tau omega")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (q, N.z))          # the link, turned by θ about z
    O = me.Point("O")
    O.set_vel(N, 0)
    down = -A.y                                     # (sin θ, -cos θ) in N: along the link
    com = O.locatenew("P", r * down)
    com.v2pt_theory(O, N, A)
    link = me.RigidBody("link", com, A, m, (me.inertia(A, 0, 0, I), com))
    bodies = [link]
    loads = [(com, -m * g * N.y), (A, tau * N.z)]
    if payload:
        tip = O.locatenew("T", l * down)
        tip.v2pt_theory(O, N, A)
        bodies.append(me.Particle("payload", tip, m_p))
        loads.append((tip, -m_p * g * N.y))
    if counterweight:
        back = O.locatenew("B", -l_c * down)
        back.v2pt_theory(O, N, A)
        bodies.append(me.Particle("counterweight", back, m_c))
        loads.append((back, -m_c * g * N.y))
    lm = me.LagrangesMethod(me.Lagrangian(N, *bodies), [q], forcelist=loads, frame=N)
    eom = lm.form_lagranges_equations()[0]
    solved = sp.solve(eom, tau)[0]
    return solved.subs({q.diff(rd.t, 2): alpha}).subs({q.diff(rd.t): omega}).subs({q: theta})


def quintic_samples(t_final, n=4001):
    """θ, θ̇, θ̈ of the quintic 0 -> π/2 in t_final, differentiated by sympy."""
    tt = sp.Symbol("tt")
    u = tt / t_final
    th = sp.pi / 2 * (10 * u**3 - 15 * u**4 + 6 * u**5)
    fns = [sp.lambdify(tt, th.diff(tt, k), "numpy") for k in range(3)]
    times = np.linspace(0.0, t_final, n)
    return times, [np.broadcast_to(f(times), times.shape).astype(float) for f in fns], fns


# -- Exercise 1.1: the holding torque with a payload ----------------------------------------------

def test_payload_holding_torque_agrees_with_sympy_mechanics():
    at_rest = mechanics_torque(payload=True).subs({alpha: 0, sp.Symbol("omega"): 0})
    assert sp.simplify(at_rest - expected("payload_holding_torque")) == 0


def test_payload_holding_torque_is_the_moment_of_the_two_weights():
    # the motor cancels the moments about the pivot of m g at r and m_p g at l along the link
    along = sp.Matrix([sp.sin(theta), -sp.cos(theta)])
    moment = 0
    for mass, distance in ((m, r), (m_p, l)):
        p, weight = distance * along, sp.Matrix([0, -mass * g])
        moment += p[0] * weight[1] - p[1] * weight[0]
    assert sp.simplify(-moment - expected("payload_holding_torque")) == 0


def test_payload_holding_torque_right_answers_pass():
    check = ex.payload_holding_torque.check
    for answer in [(m * r + m_p * l) * g * sp.sin(theta),
                   m * g * r * sp.sin(theta) + m_p * g * l * sp.sin(theta),
                   sp.Eq(sp.Symbol("tau"), g * sp.sin(theta) * (m * r + m_p * l)),
                   (m * r + m_p * l) * g * sp.cos(theta - sp.pi / 2),
                   2 * (m * r + m_p * l) * g * sp.sin(theta / 2) * sp.cos(theta / 2)]:
        fb = check(answer)
        assert fb.passed, (answer, fb.message)


@pytest.mark.parametrize("hint", list(MODULE._hold_mistakes()))
def test_payload_holding_torque_listed_mistakes_fail_with_their_hint(hint):
    assert_hint(ex.payload_holding_torque.check(MODULE._hold_mistakes()[hint]), hint)


def test_payload_holding_torque_generic_slips():
    check = ex.payload_holding_torque.check
    right = (m * r + m_p * l) * g * sp.sin(theta)
    assert "sign of your whole answer" in check(-right).message
    assert "small-angle" in check((m * r + m_p * l) * g * theta).message
    fb = check(right + sp.Symbol("zeta"))
    assert fb.status == "invalid" and "zeta" in fb.message
    assert not check(1.001 * right).passed                                   # a near miss
    assert not check((m * r + m_p * l) * g * sp.sin(TH)).passed              # θ(t), not theta


def test_payload_holding_torque_malformed_answers():
    assert_malformed_answers_are_handled(ex.payload_holding_torque.check)


def test_formula_wrong_shape_is_named():
    fb = ex.payload_holding_torque.check(sp.Matrix([m * g * r, m_p * g * l]))
    assert not fb.passed and fb.diagnosis == "wrong shape" and "column of 2" in fb.message


def test_formula_wrong_shape_is_invalid():
    fb = ex.payload_holding_torque.check(sp.Matrix([m * g * r, m_p * g * l]))
    assert fb.status == "invalid"


# -- Exercise 1.2: the counterweight (find the misprint) -------------------------------------------

def test_counterweight_torque_agrees_with_sympy_mechanics():
    reference = mechanics_torque(counterweight=True)
    assert sp.simplify(reference - expected("counterweight_torque")) == 0
    assert not reference.has(sp.Symbol("omega"))        # one joint: no velocity term


def test_the_printed_derivation_has_exactly_the_misprint_of_line_3():
    # lines 1 and 2 are right: the kinetic energy of the printed positions is line 2
    p = r * sp.Matrix([sp.sin(TH), -sp.cos(TH)])
    pc = l_c * sp.Matrix([-sp.sin(TH), sp.cos(TH)])
    T = (m * p.diff(rd.t).dot(p.diff(rd.t)) + m_c * pc.diff(rd.t).dot(pc.diff(rd.t))
         + I * TH.diff(rd.t) ** 2) / 2
    line2 = ((I + m * r**2) + m_c * l_c**2) * TH.diff(rd.t) ** 2 / 2
    assert sp.simplify(T - line2) == 0
    # the right potential is the heights of the printed positions; line 3 flips one sign
    V_right = m * g * (p[1] + r) + m_c * g * pc[1]
    V_line3 = m * g * r * (1 - sp.cos(TH)) - m_c * g * l_c * sp.cos(TH)
    assert sp.simplify(V_right - V_line3 - 2 * m_c * g * l_c * sp.cos(TH)) == 0

    def torque(V):
        sys = rd.LagrangianSystem([TH], line2, V)
        eom = sys.equations_of_motion[0]
        return ours(eom.subs(TH.diff(rd.t, 2), alpha).subs(TH, theta))

    printed = (I + m * r**2 + m_c * l_c**2) * alpha + (m * r + m_c * l_c) * g * sp.sin(theta)
    assert sp.simplify(torque(V_line3) - printed) == 0            # line 4 follows from line 3
    assert sp.simplify(torque(V_right) - expected("counterweight_torque")) == 0
    assert sp.simplify(printed - expected("counterweight_torque")) != 0


def test_a_matched_counterweight_balances_the_arm_at_every_angle():
    balanced = expected("counterweight_torque").subs(m_c, m * r / l_c)
    assert not sp.simplify(balanced).has(g)


def test_counterweight_torque_right_answers_pass():
    check = ex.counterweight_torque.check
    right = expected("counterweight_torque")
    for answer in [right, sp.expand(right),
                   sp.Eq(sp.Symbol("tau"), I * alpha + m * r * (r * alpha + g * sp.sin(theta))
                         + m_c * l_c * (l_c * alpha - g * sp.sin(theta)))]:
        fb = check(answer)
        assert fb.passed, (answer, fb.message)


@pytest.mark.parametrize("hint", list(MODULE._cw_mistakes()))
def test_counterweight_torque_listed_mistakes_fail_with_their_hint(hint):
    assert_hint(ex.counterweight_torque.check(MODULE._cw_mistakes()[hint]), hint)


def test_counterweight_torque_generic_slips():
    check = ex.counterweight_torque.check
    J = I + m * r**2 + m_c * l_c**2
    fb = check(J * alpha - (m * r - m_c * l_c) * g * sp.sin(theta))
    assert not fb.passed and "gravity terms have the wrong sign" in fb.message
    fb = check(J * alpha / 2 + (m * r - m_c * l_c) * g * sp.sin(theta))
    assert not fb.passed and "half" in fb.message
    fb = check((I + m_c * l_c**2) * alpha + (m * r - m_c * l_c) * g * sp.sin(theta))
    assert not fb.passed and "parallel-axis" in fb.message


def test_counterweight_torque_malformed_answers():
    assert_malformed_answers_are_handled(ex.counterweight_torque.check)


# -- Exercise 1.3: the peak torque of the faster, loaded swing -------------------------------------

def loaded_values():
    return {m: 1.5, r: 0.3, I: 0.045, g: 9.81, m_p: 0.4, l: 0.6}


def test_the_exercise_data_is_the_lecture_rod_with_the_stated_payload():
    assert MODULE.ARM == PARAMS
    assert MODULE.PAYLOAD == {"m_p": 0.4, "l": 0.6} and MODULE.T_FINAL == 0.5
    nb = nbformat.read(NOTEBOOK, as_version=4)
    task = next(c.source for c in nb.cells if "Exercise 1.3" in c.source)
    for text in ("0.4 kg", "0.6 m", "$t_f = 0.5$ s", "three significant figures", "N·m"):
        assert text in task, text


def test_payload_peak_torque_from_the_mechanics_model_along_the_quintic():
    omega = sp.Symbol("omega")
    tau = sp.lambdify((theta, omega, alpha), mechanics_torque(payload=True).subs(loaded_values()))
    times, (th, thd, thdd), fns = quintic_samples(0.5)
    values = np.abs(tau(th, thd, thdd))
    k = int(np.argmax(values))

    def minus_abs_tau(time):
        return -abs(float(tau(*(float(f(time)) for f in fns))))

    best = minimize_scalar(minus_abs_tau, bounds=(times[k - 1], times[k + 1]), method="bounded",
                           options={"xatol": 1e-12})
    peak = -best.fun
    assert 0.0 < best.x < 0.25                          # while accelerating, not at the end
    assert peak == pytest.approx(expected("payload_peak_torque"), rel=1e-9)
    assert round(peak, 2) == 12.57


def test_the_peak_torque_drives_the_loaded_arm_along_the_quintic():
    # forward dynamics of the mechanics model under its own inverse-dynamics torque: the arm
    # follows the quintic, so the torque whose peak is the answer is the one the swing needs
    omega = sp.Symbol("omega")
    tau_expr = mechanics_torque(payload=True).subs(loaded_values())
    inertia = float(sp.diff(tau_expr, alpha))
    rest = sp.lambdify(theta, tau_expr.subs(alpha, 0).subs(omega, 0))
    _, _, fns = quintic_samples(0.5)
    needed = sp.lambdify((theta, omega, alpha), tau_expr)

    def rhs(time, y):
        torque = needed(*(float(f(time)) for f in fns))
        return [y[1], (torque - rest(y[0])) / inertia]

    sol = solve_ivp(rhs, (0.0, 0.5), [0.0, 0.0], rtol=1e-11, atol=1e-12, dense_output=True)
    assert sol.y[0, -1] == pytest.approx(np.pi / 2, abs=1e-7)


def test_payload_peak_torque_rounding():
    check = ex.payload_peak_torque.check
    for answer in (12.6, 12.57, 12.575, 12.5748, np.float64(12.5748154)):
        fb = check(answer)
        assert fb.passed, (answer, fb.message)
    assert "N·m" in check(12.6).message
    for answer in (12.5, 12.7):                          # one unit off in the third figure
        assert not check(answer).passed, answer
    fb = check(13)
    assert not fb.passed and fb.diagnosis == "too coarse" and "too coarsely" in fb.message


@pytest.mark.parametrize("hint", list(MODULE._peak_mistakes()))
def test_payload_peak_torque_listed_mistakes_fail_with_their_hint(hint):
    value = MODULE._peak_mistakes()[hint]
    assert f"{value:.3g}" != f"{expected('payload_peak_torque'):.3g}"
    assert_hint(ex.payload_peak_torque.check(round(value, 3)), hint)


def test_payload_peak_torque_generic_slips_and_the_lectures_numbers():
    check = ex.payload_peak_torque.check
    assert "N·mm" in check(12574.8).message
    assert "sign" in check(-12.57).message
    for page_value in (4.4145, 1.6324, 11.111111):       # printed by the lecture: all fail
        assert not check(page_value).passed


def test_payload_peak_torque_malformed_answers():
    check = ex.payload_peak_torque.check
    assert_malformed_answers_are_handled(check)
    fb = check([12.6, 7.0])
    assert fb.status == "invalid"
    fb = check(m * g * r)
    assert fb.status == "invalid" and "number" in fb.message


# -- Exercise 1.4: forward or inverse, six new tasks ---------------------------------------------

RIGHT_KINDS = ["forward", "inverse", "forward", "inverse", "inverse", "forward"]


def test_notebook_lists_the_tasks_in_the_checked_order():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    text = next(c.source for c in nb.cells
                if c.cell_type == "markdown" and "Exercise 1.4" in c.source)
    positions = [text.find(f"{k}. {task}") for k, task in enumerate(MODULE.TASKS, start=1)]
    assert -1 not in positions, positions
    assert positions == sorted(positions)
    assert len(MODULE.TASKS) == len(RIGHT_KINDS) == 6


def test_the_tasks_are_new_not_the_lectures_examples():
    # the lecture's own examples (simulation, model-based control, actuator sizing) and the
    # tasks of the earlier version of this exercise are not asked again
    old = ("video game", "Choosing a motor", "every millisecond", "A motor fails",
           "logged joint angles")
    for task in MODULE.TASKS:
        assert not any(phrase in task for phrase in old), task


def test_classification_right_answers_pass():
    check = ex.forward_or_inverse.check
    for answer in (RIGHT_KINDS, tuple(RIGHT_KINDS), [w.upper() for w in RIGHT_KINDS],
                   np.array(RIGHT_KINDS)):
        fb = check(answer)
        assert fb.passed, (answer, fb.message)


@pytest.mark.parametrize("k", range(6))
def test_classification_each_single_slip_fails(k):
    answer = list(RIGHT_KINDS)
    answer[k] = "inverse" if answer[k] == "forward" else "forward"
    fb = ex.forward_or_inverse.check(answer)
    assert not fb.passed and "1 of the 6" in fb.message


def test_classification_generic_slips():
    check = ex.forward_or_inverse.check
    swapped = ["inverse" if w == "forward" else "forward" for w in RIGHT_KINDS]
    assert "every item" in check(swapped).message
    assert "for every item" in check(["inverse"] * 6).message


def test_classification_malformed_answers():
    check = ex.forward_or_inverse.check
    assert_malformed_answers_are_handled(check)
    assert check(RIGHT_KINDS[:5]).status == "invalid"
    assert check(["forward", "inverse", "sideways", "inverse", "inverse", "forward"]
                 ).status == "invalid"


# -- the notebook's solution cells, speed ---------------------------------------------------------

def test_solution_cells_are_the_answers_and_pass():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    solutions = [c.source for c in nb.cells if "solution" in c.metadata.get("tags", [])]
    assert len(solutions) == 4
    scope = {"sp": sp, "np": np, **BY_NAME, "I": I}
    for source in solutions:
        exec(source, scope)
    assert ex.payload_holding_torque.check(scope["answer_hold"]).passed
    assert ex.counterweight_torque.check(scope["answer_counter"]).passed
    assert ex.payload_peak_torque.check(scope["answer_peak"]).passed
    assert ex.forward_or_inverse.check(scope["answer_kind"]).passed


def test_every_exercise_compiles_and_checks_fast():
    answers = {"payload_holding_torque": m * g * r * sp.cos(theta),
               "counterweight_torque": I * alpha,
               "payload_peak_torque": 7.0,
               "forward_or_inverse": ["forward"] * 6}
    assert sorted(answers) == sorted(e.name for e in ex)
    for name, answer in answers.items():
        getattr(ex, name).key()                          # a set-up error raises here
        start = time.perf_counter()
        fb = getattr(ex, name).check(answer)
        assert time.perf_counter() - start < 1.0, name
        assert fb.diagnosis != "misconfigured" and not fb.passed, (name, fb)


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


