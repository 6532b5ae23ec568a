"""Geared motors: reflected inertia, motor torque and speed, and the sizing report.

Independent references: M of the bare arm plus an explicit diagonal, the energy of the
spinning rotors, power through an ideal gear, and maxima taken with numpy of a simulated run.
"""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn import actuators, control
from robodyn.actuators import Motor, sizing_report, with_rotor_inertia

P2 = dict(m1=1.3, l1=0.9, r1=0.35, I1=0.07, m2=0.8, l2=0.7, r2=0.41, I2=0.03, g=9.81)
N = np.array([120.0, 80.0])
JM = np.array([3.0e-5, 1.5e-5])
MOTOR = Motor("test motor", 2.0e-5, rated_torque=0.3, peak_torque=1.0, max_speed=500.0,
              rated_power=200.0)


@pytest.fixture(scope="module")
def arm():
    return rd.models.planar_arm(2)


def test_reflected_inertia_adds_exactly_n_squared_jm_on_the_diagonal(arm):
    geared = with_rotor_inertia(arm, N, JM)
    extra = np.diag(N ** 2 * JM)
    diff = geared.mass_matrix - arm.mass_matrix
    assert diff.is_diagonal() and all(e.is_number for e in diff)
    np.testing.assert_allclose(np.array(diff, dtype=float), extra, rtol=1e-15, atol=0)
    rng = np.random.default_rng(0)
    q = rng.uniform(-3, 3, (20, 2))
    np.testing.assert_allclose(geared.numeric(P2).mass_matrix(q) - arm.numeric(P2).mass_matrix(q),
                               np.broadcast_to(extra, (20, 2, 2)), rtol=0, atol=1e-15)
    assert geared.coriolis_matrix == arm.coriolis_matrix
    assert geared.gravity_vector == arm.gravity_vector
    # the energy holds the rotors' ½ J_m (N q̇)²
    qd = rng.uniform(-2, 2, (20, 2))
    np.testing.assert_allclose(geared.numeric(P2).energy(q, qd) - arm.numeric(P2).energy(q, qd),
                               0.5 * np.sum(JM * (N * qd) ** 2, axis=1), rtol=1e-12)
    np.testing.assert_allclose(actuators.reflected_inertia(N, JM), N ** 2 * JM, rtol=1e-15)


def test_reflected_inertia_of_a_derived_system_and_its_motion():
    pend = rd.models.pendulum(damping=True)
    geared = with_rotor_inertia(pend, 50, 4e-5)   # one number for the one joint
    m, l = sp.symbols("m l", positive=True)
    assert sp.simplify(geared.mass_matrix[0, 0] - m * l ** 2) == sp.Float(0.1)
    assert geared.forces == pend.forces
    p = {"m": 1.0, "l": 0.5, "g": 9.81, "c": 0.0}
    # small swings: ω² = m g l / (m l² + N² J_m)
    tr = rd.simulate(geared, [1e-3], [0.0], (0, 3), params=p, t_eval=np.linspace(0, 3, 3001))
    omega = np.sqrt(9.81 * 0.5 / (0.25 + 0.1))
    np.testing.assert_allclose(tr.q[:, 0], 1e-3 * np.cos(omega * tr.t), atol=1e-9)


def test_motor_torque_and_speed_pass_the_power_through_the_gear():
    rng = np.random.default_rng(3)
    tau, qd = rng.normal(size=(7, 2)), rng.normal(size=(7, 2))
    tm, wm = actuators.motor_torque(tau, N), actuators.motor_speed(qd, N)
    np.testing.assert_allclose(tm, tau / N)
    np.testing.assert_allclose(wm, qd * N)
    np.testing.assert_allclose(tm * wm, tau * qd, rtol=1e-14)
    assert actuators.motor_torque([12.0], [100]).tolist() == [0.12]


def test_sizing_report_peaks_are_the_maxima_of_the_simulated_signals(arm):
    ref = rd.trajectory.quintic([-1.0, 0.4], [0.8, -0.9], 1.2)   # joint 2 turns backwards
    geared = with_rotor_inertia(arm, N, [MOTOR.rotor_inertia] * 2)
    tau = control.computed_torque(geared.numeric(P2), ref, kp=400.0, kd=40.0)
    tr = rd.simulate(geared, [-1.0, 0.4], [0.0, 0.0], (0, 1.5), params=P2, tau=tau)
    rep = sizing_report(arm, tr, N, MOTOR, params=P2)
    np.testing.assert_allclose(rep.peak_torque, np.max(np.abs(tr.tau / N), axis=0), rtol=1e-7)
    np.testing.assert_allclose(rep.rms_torque, np.sqrt(np.mean((tr.tau / N) ** 2, axis=0)),
                               rtol=1e-7)
    np.testing.assert_array_equal(rep.peak_speed, np.max(np.abs(N * tr.qd), axis=0))
    np.testing.assert_allclose(rep.peak_power, np.max(np.abs(tr.tau * tr.qd), axis=0),
                               rtol=1e-7)
    # and the report's own signals
    np.testing.assert_array_equal(rep.peak_torque, np.max(np.abs(rep.motor_torque), axis=0))
    np.testing.assert_array_equal(rep.peak_power, np.max(np.abs(rep.power), axis=0))
    assert rep.motor_torque.shape == tr.q.shape and np.all(rep.peak_torque > 0)
    assert tr.qd[:, 1].min() < -1.0   # the peak is that of |ω_m|, not of ω_m


def test_sizing_report_along_a_joint_motion_includes_the_rotors(arm):
    ref = rd.trajectory.quintic([-1.0, 0.4], [0.8, 1.3], 1.2)
    t = np.linspace(0, 1.2, 121)
    rep = sizing_report(arm, ref, N, [MOTOR, MOTOR], t=t, params=P2)
    q, qd, qdd = ref(t)
    bare = arm.numeric(P2).inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(rep.joint_torque, bare + N ** 2 * MOTOR.rotor_inertia * qdd,
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(rep.motor_speed, N * qd)
    geared = with_rotor_inertia(arm, N, [MOTOR.rotor_inertia] * 2).numeric(P2)
    np.testing.assert_allclose(rep.joint_torque, geared.inverse_dynamics(q, qd, qdd),
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(rep.motor_torque, rep.joint_torque / N, rtol=1e-15)


def test_sizing_report_passes_and_fails_per_check(arm):
    ref = rd.trajectory.quintic([-1.0, 0.4], [0.8, 1.3], 1.2)
    t = np.linspace(0, 1.2, 121)
    rep = sizing_report(arm, ref, N, MOTOR, t=t, params=P2)
    demand = dict(peak_torque=rep.peak_torque.max(), rated_torque=rep.rms_torque.max(),
                  max_speed=rep.peak_speed.max(), rated_power=rep.peak_power.max())
    roomy = Motor("roomy", MOTOR.rotor_inertia, **{k: 1.01 * v for k, v in demand.items()})
    assert sizing_report(arm, ref, N, roomy, t=t, params=P2).passed.tolist() == [True, True]
    for key, check in [("peak_torque", "peak torque"), ("max_speed", "speed"),
                       ("rated_power", "power")]:
        tight = Motor("tight", MOTOR.rotor_inertia,
                      **({k: 1.01 * v for k, v in demand.items()} | {key: 0.99 * demand[key]}))
        r = sizing_report(arm, ref, N, tight, t=t, params=P2)
        assert not r.passed.all() and not r.checks[check].all()
        assert "FAIL" in r.summary() and "TOO HIGH" in r.summary()
    assert "PASS" in sizing_report(arm, ref, N, roomy, t=t, params=P2).summary()


@pytest.mark.parametrize("call, error, words", [
    (lambda a: with_rotor_inertia(a, [-50, 80], JM), ValueError, r"gear_ratios\[0\] must be pos"),
    (lambda a: with_rotor_inertia(a, [50, 80, 10], JM), ValueError, "gear_ratios has 3 entries"),
    (lambda a: with_rotor_inertia(a, N, [1e-5, -1e-5]), ValueError, "rotor_inertias"),
    (lambda a: with_rotor_inertia(a, "fifty", JM), TypeError, "gear_ratios"),
    (lambda a: actuators.motor_torque([1.0, 2.0, 3.0], N), ValueError, "tau must have 2"),
    (lambda a: actuators.motor_speed([1.0, 2.0], [10, 0]), ValueError, "gear_ratios"),
    (lambda a: sizing_report(a, rd.trajectory.quintic([0, 0], [1, 1], 1), N, [MOTOR],
                             t=[0, 1], params=P2), ValueError, "motors has 1 entries"),
    (lambda a: sizing_report(a, rd.trajectory.quintic([0, 0], [1, 1], 1), N, "big",
                             t=[0, 1], params=P2), TypeError, "motors must be"),
    (lambda a: Motor("m", 1e-5, -0.3, 1.0, 100.0, 10.0), ValueError, "rated_torque"),
    (lambda a: Motor("m", 1e-5, 0.3, 0.1, 100.0, 10.0), ValueError, "peak_torque"),
])
def test_bad_input_is_named(arm, call, error, words):
    with pytest.raises(error, match=words):
        call(arm)
