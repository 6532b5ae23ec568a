"""simulate: exact solutions, energy conservation, the exact pendulum period, torques."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.special import ellipk

import robodyn as rd

PEND = {"m": 0.8, "l": 1.3, "g": 9.81}


def zero_crossings(t, y):
    """Times where y changes sign, by linear interpolation between samples."""
    k = np.nonzero(np.sign(y[:-1]) != np.sign(y[1:]))[0]
    return t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])


# -- exact solutions ------------------------------------------------------------------
def test_spring_mass_exact_solution():
    m, k, x0, v0 = 0.7, 5.0, 0.4, -1.1
    w = np.sqrt(k / m)
    tr = rd.simulate(rd.models.spring_mass(), [x0], [v0], (0, 10), params={"m": m, "k": k})
    exact = x0 * np.cos(w * tr.t) + v0 / w * np.sin(w * tr.t)
    assert_allclose(tr.q[:, 0], exact, rtol=0, atol=1e-8)
    assert_allclose(tr.qd[:, 0], -x0 * w * np.sin(w * tr.t) + v0 * np.cos(w * tr.t),
                    rtol=0, atol=1e-8)
    assert_allclose(tr.qdd[:, 0], -(k / m) * tr.q[:, 0], rtol=1e-12, atol=1e-12)
    assert_allclose(tr.energy, 0.5 * m * v0 ** 2 + 0.5 * k * x0 ** 2, rtol=1e-9)


def test_damped_spring_mass_exact_solution():
    m, k, c, x0, v0 = 1.2, 7.0, 0.6, 0.5, 0.3
    w0 = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wd = w0 * np.sqrt(1 - zeta ** 2)
    tr = rd.simulate(rd.models.spring_mass(damping=True), [x0], [v0], (0, 8),
                     params={"m": m, "k": k, "c": c})
    tt = tr.t
    exact = np.exp(-zeta * w0 * tt) * (x0 * np.cos(wd * tt)
                                       + (v0 + zeta * w0 * x0) / wd * np.sin(wd * tt))
    assert_allclose(tr.q[:, 0], exact, rtol=0, atol=1e-8)


def forced_exact(p, x0, tt):
    """x'' + w0^2 x = (F0/m) cos(w t), x(0) = x0, x'(0) = 0, off resonance."""
    w0 = np.sqrt(p["k"] / p["m"])
    A = p["F0"] / (p["m"] * (w0 ** 2 - p["omega"] ** 2))
    return (x0 - A) * np.cos(w0 * tt) + A * np.cos(p["omega"] * tt)


def test_forced_spring_mass_exact_solution():
    p = {"m": 1.5, "k": 6.0, "F0": 0.8, "omega": 1.3}
    tr = rd.simulate(rd.models.spring_mass(forcing=True), [0.2], [0.0], (0, 10), params=p)
    assert_allclose(tr.q[:, 0], forced_exact(p, 0.2, tr.t), rtol=0, atol=1e-8)


def test_tau_function_drives_the_system():
    """The same harmonic force given as an actuator torque tau(t, q, qd)."""
    p = {"m": 1.5, "k": 6.0, "F0": 0.8, "omega": 1.3}
    calls = []

    def tau(time, q, qd):
        calls.append((np.shape(q), np.shape(qd)))
        return [p["F0"] * np.cos(p["omega"] * time)]

    tr = rd.simulate(rd.models.spring_mass(), [0.2], [0.0], (0, 10),
                     params={"m": p["m"], "k": p["k"]}, tau=tau)
    assert_allclose(tr.q[:, 0], forced_exact(p, 0.2, tr.t), rtol=0, atol=1e-8)
    assert set(calls) == {((1,), (1,))}
    assert_allclose(tr.tau[:, 0], p["F0"] * np.cos(p["omega"] * tr.t), rtol=1e-14)
    # the recorded accelerations include the actuator: m x'' = tau - k x
    assert_allclose(tr.qdd[:, 0], (tr.tau[:, 0] - p["k"] * tr.q[:, 0]) / p["m"],
                    rtol=1e-12, atol=1e-12)


def test_scalar_returning_tau_function_for_one_coordinate():
    tr = rd.simulate(rd.models.spring_mass(), [0.0], [0.0], (0, 1), params={"m": 1, "k": 4},
                     tau=lambda time, q, qd: 4.0, t_eval=[0.0, 1.0])
    # x'' + 4 x = 4 from rest: x = 1 - cos 2t
    assert tr.q[-1, 0] == pytest.approx(1 - np.cos(2.0), abs=1e-9)


# -- energy ---------------------------------------------------------------------------
@pytest.mark.parametrize("theta0", [2.5, 3.0])
def test_pendulum_energy_is_conserved(theta0):
    tr = rd.simulate(rd.models.pendulum(), [theta0], [0.0], (0, 10), params=PEND)
    m, l, g = PEND["m"], PEND["l"], PEND["g"]
    E0 = m * g * l * (1 - np.cos(theta0))
    assert tr.energy[0] == pytest.approx(E0, rel=1e-14)
    assert np.max(np.abs(tr.energy - E0)) / E0 < 1e-8
    # the pendulum really swings (between -theta0 and theta0)
    assert tr.q[:, 0].min() == pytest.approx(-theta0, abs=1e-3)  # between samples


def test_arm_energy_is_conserved(arm, arm_params):
    params = {**arm_params, "c1": 0.0, "c2": 0.0}
    tr = rd.simulate(arm.system, [-1.0, 0.5], [1.5, -2.0], (0, 10), params=params)
    E = tr.energy
    assert np.max(np.abs(E - E[0])) / abs(E[0]) < 1e-8
    assert np.ptp(tr.q[:, 1]) > 1.0  # both joints move a lot
    # E = T + V recomputed from the closed forms at the last sample
    p, q, qd = params, tr.q[-1], tr.qd[-1]
    c2 = np.cos(q[1])
    M = np.array([[p["I1"] + p["I2"] + p["m1"] * p["r1"] ** 2
                   + p["m2"] * (p["l1"] ** 2 + p["r2"] ** 2 + 2 * p["l1"] * p["r2"] * c2),
                   p["I2"] + p["m2"] * (p["r2"] ** 2 + p["l1"] * p["r2"] * c2)],
                  [0.0, p["I2"] + p["m2"] * p["r2"] ** 2]])
    M[1, 0] = M[0, 1]
    V = p["g"] * (p["m1"] * p["r1"] * np.sin(q[0])
                  + p["m2"] * (p["l1"] * np.sin(q[0]) + p["r2"] * np.sin(q[0] + q[1])))
    assert qd @ M @ qd / 2 + V == pytest.approx(E[0], rel=1e-8)


def test_damped_energy_never_increases_and_matches_the_dissipated_power():
    p = {**PEND, "c": 0.4}
    tr = rd.simulate(rd.models.pendulum(damping=True), [2.5], [0.0], (0, 10), params=p,
                     t_eval=np.linspace(0, 10, 4001))
    E = tr.energy
    assert np.all(np.diff(E) <= 1e-10 * E[0])
    assert E[-1] < 0.5 * E[0]
    # E(0) - E(t) = integral of c theta_dot^2 (the work of the damper)
    power = p["c"] * tr.qd[:, 0] ** 2
    dissipated = np.sum((power[1:] + power[:-1]) / 2 * np.diff(tr.t))
    assert E[0] - E[-1] == pytest.approx(dissipated, rel=1e-5)


def test_damped_arm_energy_never_increases(arm, arm_params):
    tr = rd.simulate(arm.system, [0.3, 1.2], [0.5, -1.0], (0, 5), params=arm_params)
    E = tr.energy
    assert np.all(np.diff(E) <= 1e-10 * np.abs(E).max())
    assert E[-1] < E[0] - 1.0


# -- the exact period -----------------------------------------------------------------
def test_large_amplitude_pendulum_period():
    theta0 = 2.5
    l, g = PEND["l"], PEND["g"]
    exact = 4 * np.sqrt(l / g) * ellipk(np.sin(theta0 / 2) ** 2)  # scipy's K(m), m = k^2
    small_angle = 2 * np.pi * np.sqrt(l / g)
    assert exact > 1.5 * small_angle  # far from the small-angle period
    t_end = 2.2 * exact
    tr = rd.simulate(rd.models.pendulum(), [theta0], [0.0], (0, t_end), params=PEND,
                     t_eval=np.linspace(0, t_end, 20001))
    crossings = zero_crossings(tr.t, tr.q[:, 0])
    assert len(crossings) == 4
    assert crossings[0] == pytest.approx(exact / 4, rel=1e-6)
    assert crossings[2] - crossings[0] == pytest.approx(exact, rel=1e-6)
    assert crossings[3] - crossings[1] == pytest.approx(exact, rel=1e-6)


def test_small_amplitude_period_is_2pi_sqrt_l_over_g():
    l, g = PEND["l"], PEND["g"]
    T = 2 * np.pi * np.sqrt(l / g)
    tr = rd.simulate(rd.models.pendulum(), [1e-3], [0.0], (0, 2.2 * T), params=PEND,
                     t_eval=np.linspace(0, 2.2 * T, 8001))
    crossings = zero_crossings(tr.t, tr.q[:, 0])
    assert crossings[2] - crossings[0] == pytest.approx(T, rel=1e-6)


# -- torques --------------------------------------------------------------------------
@pytest.mark.parametrize("theta_star", [0.7, -2.0])
def test_constant_torque_holds_the_pendulum(theta_star):
    m, l, g = PEND["m"], PEND["l"], PEND["g"]
    hold = m * g * l * np.sin(theta_star)
    tr = rd.simulate(rd.models.pendulum(), [theta_star], [0.0], (0, 5), params=PEND,
                     tau=[hold])
    assert_allclose(tr.q[:, 0], theta_star, rtol=0, atol=1e-9)
    assert_allclose(tr.tau[:, 0], hold)
    # a scalar constant works for one coordinate; without it, the pendulum falls
    assert_allclose(rd.simulate(rd.models.pendulum(), [theta_star], [0.0], (0, 1),
                                params=PEND, tau=hold).q[:, 0], theta_star, atol=1e-9)
    free = rd.simulate(rd.models.pendulum(), [theta_star], [0.0], (0, 1), params=PEND)
    assert np.max(np.abs(free.q[:, 0] - theta_star)) > 0.1


def test_pd_plus_gravity_controller_reaches_the_target():
    m, l, g = PEND["m"], PEND["l"], PEND["g"]
    target = 1.2

    def tau(time, q, qd):
        return [m * g * l * np.sin(q[0]) + 20.0 * (target - q[0]) - 8.0 * qd[0]]

    tr = rd.simulate(rd.models.pendulum(), [0.0], [0.0], (0, 10), params=PEND, tau=tau)
    assert tr.q[-1, 0] == pytest.approx(target, abs=1e-6)
    assert tr.q[0, 0] == 0.0


def test_constant_torque_on_the_arm_gives_its_static_equilibrium(arm, arm_params):
    params = {**arm_params, "c1": 0.5, "c2": 0.5}
    num = arm.system.numeric(params)
    q_star = np.array([0.4, -0.9])
    tr = rd.simulate(num, q_star, [0.0, 0.0], (0, 3), tau=num.gravity_vector(q_star))
    assert_allclose(tr.q, np.tile(q_star, (len(tr.t), 1)), rtol=0, atol=1e-9)


# -- sampling and the Trajectory ------------------------------------------------------
def test_t_eval_is_honoured():
    t_eval = [0.0, 0.1, 0.25, 0.9, 1.7]
    tr = rd.simulate(rd.models.spring_mass(), [1.0], [0.0], (0, 2), params={"m": 1, "k": 1},
                     t_eval=t_eval)
    assert_allclose(tr.t, t_eval, rtol=0, atol=0)
    assert tr.q.shape == tr.qd.shape == tr.qdd.shape == tr.tau.shape == (5, 1)
    assert tr.energy.shape == (5,)
    assert_allclose(tr.q[:, 0], np.cos(t_eval), atol=1e-9)


def test_default_sampling_and_trajectory_fields(arm, arm_params):
    tr = rd.simulate(rd.models.pendulum(), [0.5], [0.0], (0, 1), params=PEND)
    assert len(tr.t) == 201 and tr.t[0] == 0 and tr.t[-1] == 1
    tr = rd.simulate(rd.models.pendulum(), [0.5], [0.0], (1, 4), params=PEND)
    assert len(tr.t) == 301 and tr.t[0] == 1 and tr.t[-1] == 4
    assert tr.coordinates == ["theta"]
    assert tr.multipliers is None and tr.constraint_forces is None
    assert np.all(tr.tau == 0)
    assert "the pendulum" in repr(tr) and "301 samples" in repr(tr)
    tr2 = rd.simulate(arm.system, [0.0, 0.0], [0.0, 0.0], (0, 0.5), params=arm_params)
    assert tr2.coordinates == ["q1", "q2"]
    assert tr2.q.shape == (201, 2) and tr2.qd.shape == (201, 2)
    assert isinstance(tr2.model, rd.NumericModel)
    # qdd is the forward dynamics at the samples
    assert_allclose(tr2.qdd, tr2.model.forward_dynamics(tr2.q, tr2.qd), rtol=1e-13)


def test_simulate_accepts_a_numeric_model_and_other_methods():
    num = rd.models.spring_mass().numeric({"m": 1.0, "k": 1.0})
    tr = rd.simulate(num, [1.0], [0.0], (0, 1), t_eval=[1.0])
    assert tr.q[0, 0] == pytest.approx(np.cos(1.0), abs=1e-9)
    assert tr.model is num
    loose = rd.simulate(num, [1.0], [0.0], (0, 1), t_eval=[1.0], method="RK45", rtol=1e-6,
                        atol=1e-8)
    assert loose.q[0, 0] == pytest.approx(np.cos(1.0), abs=1e-5)
    assert loose.q[0, 0] != tr.q[0, 0]  # the tolerances were used


def test_initial_state_is_reproduced():
    tr = rd.simulate(rd.models.pendulum(), np.array([0.3]), (0.2,), (0, 1), params=PEND)
    assert tr.q[0, 0] == 0.3 and tr.qd[0, 0] == 0.2


def test_odeint_method_gives_the_exact_spring_solution_at_the_asked_times():
    sm = rd.models.spring_mass()
    for t_eval in (None, [0.5, 1.0, 2.5]):  # starting at t0, or after it
        tr = rd.simulate(sm, [1.0], [0.0], (0, 3), params={"m": 1.0, "k": 4.0},
                         t_eval=t_eval, method="odeint")
        if t_eval is not None:
            assert_allclose(tr.t, t_eval)
        assert_allclose(tr.q[:, 0], np.cos(2 * tr.t), atol=1e-8)
        assert_allclose(tr.qd[:, 0], -2 * np.sin(2 * tr.t), atol=1e-8)


def test_odeint_method_matches_dop853_with_a_torque_and_with_constraints():
    arm = rd.models.planar_arm(2)
    p2 = {"m1": 1.0, "l1": 1.0, "r1": 0.5, "I1": 0.1, "m2": 0.7, "l2": 0.8, "r2": 0.4,
          "I2": 0.05, "g": 9.81}

    def torque(t, q, qd):
        return [np.sin(t), -0.5 * qd[1]]
    a = rd.simulate(arm, [0.3, -0.2], [0.0, 0.4], (0, 2), params=p2, tau=torque)
    b = rd.simulate(arm, [0.3, -0.2], [0.0, 0.4], (0, 2), params=p2, tau=torque,
                    method="odeint")
    assert_allclose(b.q, a.q, atol=1e-7)
    assert_allclose(b.tau, a.tau, atol=1e-7)
    cp = rd.models.cartesian_pendulum()
    p = {"m": 1.0, "l": 1.0, "g": 9.81}
    start = [np.sin(1.0), -np.cos(1.0)]
    c = rd.simulate(cp, start, [0.0, 0.0], (0, 2), params=p)
    d = rd.simulate(cp, start, [0.0, 0.0], (0, 2), params=p, method="odeint")
    assert_allclose(d.q, c.q, atol=1e-7)
    assert_allclose(d.multipliers, c.multipliers, atol=1e-6)


def test_odeint_failure_is_a_clear_error():
    sm = rd.models.spring_mass()

    def blowing_up(t, q, qd):  # finite at the start, then faster than any step can follow
        return [1.0 / (1.0 - t) ** 4]
    with pytest.raises(RuntimeError, match="the spring-mass system stopped at t = 1:"):
        rd.simulate(sm, [0.0], [0.0], (0, 2), params={"m": 1.0, "k": 1.0}, tau=blowing_up,
                    method="odeint")


def test_odeint_never_asks_beyond_the_span_and_takes_far_apart_samples():
    sm = rd.models.spring_mass()
    asked = []

    def tau(t, q, qd):
        asked.append(t)
        return [0.0]
    rd.simulate(sm, [1.0], [0.0], (0, 1), params={"m": 1.0, "k": 1.0}, tau=tau,
                method="odeint")
    assert max(asked) <= 1.0
    far = rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 20), params=PEND,
                      t_eval=[0.0, 20.0], method="odeint")
    near = rd.simulate(rd.models.pendulum(), [1.0], [0.0], (0, 20), params=PEND,
                       t_eval=[0.0, 20.0])
    assert_allclose(far.q, near.q, atol=1e-6)


def test_odeint_reports_a_tau_that_turned_nan():
    # caught where tau's value is taken, by every method alike (odeint steps past 0.5)
    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) returned a NaN or infinite value "
                                         r"\[nan\] at t = 0\.5"):
        rd.simulate(rd.models.spring_mass(), [1.0], [0.0], (0, 1), params={"m": 1.0, "k": 1.0},
                    tau=lambda t, q, qd: [np.nan if t > 0.5 else 0.0], method="odeint",
                    t_eval=np.linspace(0, 1, 201))


@pytest.mark.parametrize("kwargs, message", [
    ({"max_step": 0.0}, "max_step must be a positive number"),
    ({"max_step": -1.0}, "max_step must be a positive number"),
    ({"max_step": "1"}, "max_step must be a positive number"),
    ({"method": "odient"}, "method must be one of .*'odeint'.*got 'odient'"),
])
def test_integrator_options_are_checked(kwargs, message):
    with pytest.raises(ValueError, match=message):
        rd.simulate(rd.models.spring_mass(), [1.0], [0.0], (0, 1),
                    params={"m": 1.0, "k": 1.0}, **kwargs)


@pytest.mark.parametrize("system, q0, params", [
    ("planar_arm", [0.3, -0.2], {"m1": 1.0, "l1": 1.0, "r1": 0.5, "I1": 0.1, "m2": 0.7,
                                 "l2": 0.8, "r2": 0.4, "I2": 0.05, "g": 9.81}),
    ("cartesian_pendulum", [np.sin(1.0), -np.cos(1.0)], {"m": 1.0, "l": 1.0, "g": 9.81})])
@pytest.mark.parametrize("method", ["DOP853", "odeint"])
def test_tau_changing_its_arguments_in_place_changes_nothing(system, q0, params, method):
    # tau gets copies of the solver's state (before: views, and q -= q_ref moved the arm)
    q_ref = np.array([0.1, 0.2])

    def gentle(t, q, qd):
        return -2.0 * (q - q_ref) - 0.5 * qd

    def in_place(t, q, qd):
        q -= q_ref
        qd *= 0.5
        return -2.0 * q - qd
    model = getattr(rd.models, system)()
    a = rd.simulate(model, q0, [0.0, 0.0], (0, 1), params=params, tau=gentle, method=method)
    b = rd.simulate(model, q0, [0.0, 0.0], (0, 1), params=params, tau=in_place, method=method)
    for name in ("q", "qd", "qdd", "tau"):
        assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-12)
