"""The generated numeric code: equal to plain sympy evaluation, shared across parameter sets."""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd


def random_params(system, rng):
    return {k: float(rng.uniform(0.3, 1.5)) for k in system.parameters} | {"g": 9.81}


def plain(system, params, q, qd):
    """M and h = C q̇ + G - Q by substituting numbers into the sympy expressions."""
    subs = {**dict(zip(system.velocities, qd)), **dict(zip(system.coordinates, q))}
    values = {system.parameters[k]: v for k, v in params.items()}

    def number(matrix):
        return np.array(matrix.xreplace(subs).xreplace(values).evalf(30), dtype=float)
    Q = number(system.forces)[:, 0]
    G = number(system.gravity_vector)[:, 0]
    return number(system.mass_matrix), number(system.coriolis_matrix) @ np.asarray(qd) + G - Q


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_right_hand_side_equals_plain_evaluation(n):
    arm = rd.models.planar_arm(n)
    rng = np.random.default_rng(n)
    params = random_params(arm, rng)
    rhs = arm.numeric(params).ode_rhs()
    for _ in range(3):
        q, qd, tau = rng.uniform(-2, 2, (3, n))
        M, h = plain(arm, params, q, qd)
        expected = np.linalg.solve(M, tau - h)
        forced = arm.numeric(params).ode_rhs(lambda t, q_, v_, tau=tau: tau)
        got = np.array(forced(0.0, np.r_[q, qd]))
        np.testing.assert_allclose(got[:n], qd, rtol=0, atol=0)
        np.testing.assert_allclose(got[n:], expected, rtol=1e-12, atol=1e-12)
        free = np.array(rhs(0.0, np.r_[q, qd]))[n:]
        np.testing.assert_allclose(free, np.linalg.solve(M, -h), rtol=1e-12, atol=1e-12)


def test_batched_inverse_dynamics_over_several_blocks_equals_plain():
    arm = rd.models.planar_arm(3)
    rng = np.random.default_rng(7)
    params = random_params(arm, rng)
    num = arm.numeric(params)
    N = 10_000  # more than one block of samples
    q, qd, qdd = rng.uniform(-2, 2, (3, N, 3))
    tau = num.inverse_dynamics(q, qd, qdd)
    for i in (0, 4095, 4096, 9999):
        M, h = plain(arm, params, q[i], qd[i])
        np.testing.assert_allclose(tau[i], M @ qdd[i] + h, rtol=1e-12, atol=1e-12)
    M = num.mass_matrix(q)
    h = num.bias(q, qd)
    np.testing.assert_allclose(tau, np.einsum("sij,sj->si", M, qdd) + h, rtol=1e-12, atol=1e-12)


def test_time_dependent_forces_per_block():
    sm = rd.models.spring_mass(forcing=True)
    num = sm.numeric({"m": 1.0, "k": 2.0, "F0": 0.5, "omega": 3.0})
    t = np.linspace(0, 10, 9000)
    x = np.zeros((9000, 1))
    tau = num.inverse_dynamics(x, x, x, t=t)
    np.testing.assert_allclose(tau[:, 0], -0.5 * np.cos(3.0 * t), atol=1e-15)


def test_parameter_sets_share_the_generated_code():
    arm = rd.models.planar_arm(2)
    rng = np.random.default_rng(1)
    a, b = random_params(arm, rng), random_params(arm, rng)
    num_a, num_b = arm.numeric(a), arm.numeric(b)
    assert num_a._code is num_b._code  # generated once for the system
    q = np.array([0.4, -0.3])
    for params, num in ((a, num_a), (b, num_b)):
        M, _ = plain(arm, params, q, [0.0, 0.0])
        np.testing.assert_allclose(num.mass_matrix(q), M, rtol=1e-13)


def test_generated_source_has_no_parameter_values_baked_in():
    arm = rd.models.planar_arm(2)
    source = arm.numeric(random_params(arm, np.random.default_rng(0)))._code.rhs_source
    assert "9.81" not in source and "def rhs(time, y, tau=None):" in source
    assert sp.Symbol("p8").name in source  # g, read as a global


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_inverse_dynamics_equals_plain_evaluation(n):
    # whichever form the numeric layer picked (the closed forms or the recursion)
    arm = rd.models.planar_arm(n, friction="both", tip_force=True)
    rng = np.random.default_rng(20 + n)
    params = random_params(arm, rng) | {"Fx": 0.7, "Fy": -1.3}
    num = arm.numeric(params)
    q, qd, qdd = rng.uniform(-2, 2, (3, 6, n))
    q[0] = np.pi / 2  # the sines and cosines at their zeros and extremes
    q[1] = np.pi
    q[2] = 40.0
    tau = num.inverse_dynamics(q, qd, qdd)
    for i in range(len(q)):
        M, h = plain(arm, params, q[i], qd[i])
        expected = M @ qdd[i] + h
        scale = np.max(np.abs(M @ qdd[i])) + 1.0  # the size of the inertial torques
        np.testing.assert_allclose(tau[i], expected, rtol=1e-12, atol=1e-13 * scale)
        np.testing.assert_allclose(num.inverse_dynamics(q[i], qd[i], qdd[i]), tau[i],
                                   rtol=1e-14, atol=1e-14 * scale)


def test_sines_and_cosines_from_tangents_within_2_to_the_minus_52():
    from robodyn.numeric import _Batch
    x, y = sp.symbols("x y", real=True)
    batch = _Batch([x, y], [sp.sin(x), sp.cos(x), sp.sin(x + y), sp.cos(x - 2 * y)], [])
    rng = np.random.default_rng(3)
    special = np.array([0.0, 1e-300, 1e-9, np.pi / 2, -np.pi / 2, np.pi, -np.pi, 2 * np.pi,
                        3 * np.pi / 2, 1e3, -7.5e4])
    xs = np.concatenate([special, rng.uniform(-50, 50, 100_000)])
    ys = np.concatenate([special[::-1], rng.uniform(-50, 50, 100_000)])
    got = batch.function(xs, ys)
    for value, exact in zip(got, [np.sin(xs), np.cos(xs), np.sin(xs + ys), np.cos(xs - 2 * ys)]):
        assert np.max(np.abs(value - exact)) <= 2 * np.finfo(float).eps
    assert np.all(got[0][:3] == [0.0, 1e-300, np.sin(1e-9)])  # tiny angles stay exact
    import inspect
    code = inspect.getsource(batch.function)
    assert "tan(" in code and "sin(" not in code and "cos(" not in code, code


def test_the_cheaper_of_the_equivalent_forms_is_used():
    for n in (2, 6):
        arm = rd.models.planar_arm(n)
        code = arm.numeric(random_params(arm, np.random.default_rng(0)))._code
        for name in ("tau", "h"):
            chosen = code.batch[name]
            closed, recursive = chosen.costs  # M q̈ + C q̇ + G - Q, then the recursion
            assert chosen.cost == min(closed, recursive)
            if n == 6:  # O(n) against O(n³) operations
                assert recursive < closed
    spring = rd.models.spring_mass().numeric({"m": 1.0, "k": 2.0})._code
    assert spring.batch["tau"].costs == [spring.batch["tau"].cost]  # nothing else to choose


def test_rigid_body_torques_are_checked():
    th = rd.dynamicsymbols("th")
    m, k, c = sp.symbols("m k c", positive=True)
    T, V = m * th.diff(rd.t) ** 2 / 2, k * th ** 2 / 2
    with pytest.raises(ValueError, match="rigid_body_torques must have one entry per coordinate"):
        rd.LagrangianSystem([th], T, V, rigid_body_torques=[1, 2])
    odd = rd.LagrangianSystem([th], T, V, rigid_body_torques=[m * th.diff(rd.t, 2) + c * th])
    with pytest.raises(ValueError, match="rigid_body_torques contains"):
        odd.numeric({"m": 1.0, "k": 1.0})
    # the spring force forgotten: cheaper, but not the same torques, so refused
    wrong = rd.LagrangianSystem([th], T, V, rigid_body_torques=[m * th.diff(rd.t, 2)])
    with pytest.raises(ValueError, match=r"rigid_body_torques\[0\] is not \(M q̈ \+ C q̇ \+ G\)"):
        wrong.numeric({"m": 1.0, "k": 1.0})
    right = rd.LagrangianSystem([th], T, V, rigid_body_torques=[k * th + m * th.diff(rd.t, 2)])
    assert right.numeric({"m": 2.0, "k": 3.0}).inverse_dynamics([1.0], [0.0], [0.5])[0] == 4.0


def test_batched_inverse_dynamics_is_c_ordered_like_the_other_methods():
    arm = rd.models.planar_arm(3)
    num = arm.numeric(random_params(arm, np.random.default_rng(2)))
    q = np.zeros((5000, 3))
    tau = num.inverse_dynamics(q, q, q)
    assert tau.shape == (5000, 3) and tau.flags.c_contiguous


@pytest.mark.parametrize("system, extra", [
    (rd.models.planar_arm(3, friction="both", tip_force=True), {"Fx": 0.4, "Fy": -0.9}),
    (rd.models.pendulum(damping=True), {}),
    (rd.models.spring_mass(forcing=True), {}),
])
def test_single_state_code_equals_the_batch_code(system, extra):
    # the math-module functions a controller calls equal the numpy ones, entry by entry
    rng = np.random.default_rng(8)
    params = {k: float(rng.uniform(0.3, 1.5)) for k in system.parameters} | extra
    num = system.numeric(params)
    n = system.n
    q, qd, qdd = rng.uniform(-2, 2, (3, n))
    time = 0.7
    state = {"M": [*q, time], "G": [*q, time], "C": [*q, *qd, time], "Q": [*q, *qd, time],
             "h": [*q, *qd, time], "E": [*q, *qd, time], "tau": [*q, *qd, *qdd, time]}
    for name, args in state.items():
        values = num._eval(name, *(np.array([a]) for a in args))  # a batch of one
        batch = np.array([np.broadcast_to(v, (1,))[0] for v in values])
        single = np.array(num._eval_scalar(name, *map(float, args)), dtype=float)
        np.testing.assert_allclose(single, batch, rtol=1e-13, atol=1e-13, err_msg=name)
