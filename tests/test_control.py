"""Computed-torque and PD + gravity control of the 2R arm.

Independent reference: the closed-form solutions of ë + k_d ė + k_p e = 0 (critically damped
and underdamped), written out here; with an exact model the simulated error must follow them.
"""

import numpy as np
import pytest

import robodyn as rd
from robodyn import control

P2 = dict(m1=1.3, l1=0.9, r1=0.35, I1=0.07, m2=0.8, l2=0.7, r2=0.41, I2=0.03, g=9.81)
KP, KD = np.array([100.0, 400.0]), np.array([20.0, 16.0])   # joint 1 critical, joint 2 ζ = 0.4


def closed_form(t, kp, kd, e0, ed0):
    """e(t) of ë + kd ė + kp e = 0 for one joint, critically damped or underdamped."""
    w = np.sqrt(kp)
    zeta = kd / (2 * w)
    if np.isclose(zeta, 1.0):
        return (e0 + (ed0 + w * e0) * t) * np.exp(-w * t)
    wd = w * np.sqrt(1 - zeta ** 2)
    return np.exp(-zeta * w * t) * (e0 * np.cos(wd * t) + (ed0 + zeta * w * e0) / wd
                                    * np.sin(wd * t))


@pytest.fixture(scope="module")
def arm():
    return rd.models.planar_arm(2)


@pytest.fixture(scope="module")
def ref():
    return rd.trajectory.quintic([-1.2, 0.3], [0.6, 1.4], 1.5)


def test_closed_form_and_error_dynamics_agree():
    t = np.linspace(0, 2, 50)
    e, ed = control.error_dynamics(t, KP, KD, [0.05, -0.03], [0.2, 0.4])
    for j in range(2):
        np.testing.assert_allclose(e[:, j], closed_form(t, KP[j], KD[j], [0.05, -0.03][j],
                                                        [0.2, 0.4][j]), atol=1e-13)
    h = 1e-6
    for j in range(2):
        slope = (closed_form(t + h, KP[j], KD[j], [0.05, -0.03][j], [0.2, 0.4][j])
                 - closed_form(t - h, KP[j], KD[j], [0.05, -0.03][j], [0.2, 0.4][j])) / (2 * h)
        np.testing.assert_allclose(ed[:, j], slope, atol=1e-7)


def test_exact_model_error_follows_the_linear_error_dynamics(arm, ref):
    tau = control.computed_torque(arm.numeric(P2), ref, KP, KD)
    q0, qd0 = np.array([-1.15, 0.27]), np.array([0.2, -0.1])
    tr = rd.simulate(arm, q0, qd0, (0, 2), params=P2, tau=tau)
    e, _ = control.tracking_error(tr, ref)
    e0, ed0 = np.array([-1.2, 0.3]) - q0, -qd0
    for j in range(2):
        np.testing.assert_allclose(e[:, j], closed_form(tr.t, KP[j], KD[j], e0[j], ed0[j]),
                                   atol=1e-8)
    assert np.abs(e[0]).max() > 0.02 and np.abs(e[-1]).max() < 1e-5


def test_a_friction_model_is_compensated_too(ref):
    rough = rd.models.planar_arm(2, friction="viscous")
    p = P2 | dict(c1=0.5, c2=0.3)
    tau = control.computed_torque(rough, ref, KP, KD, params=p)
    tr = rd.simulate(rough, [-1.15, 0.27], [0, 0], (0, 1.5), params=p, tau=tau)
    e, _ = control.tracking_error(tr, ref)
    np.testing.assert_allclose(e[:, 1], closed_form(tr.t, KP[1], KD[1], 0.03, 0.0), atol=1e-8)


def test_an_unknown_payload_leaves_an_error_that_pd_gravity_shares(arm, ref):
    heavy = rd.models.tip_payload(P2, 0.5)
    model = arm.numeric(P2)                  # the controller does not know the payload
    start = ref(0.0)[0]
    ct = rd.simulate(arm, start, [0, 0], (0, 5), params=heavy,
                     tau=control.computed_torque(model, ref, KP, KD))
    exact = rd.simulate(arm, start, [0, 0], (0, 2.5), params=heavy,
                        tau=control.computed_torque(arm.numeric(heavy), ref, KP, KD))
    pd = rd.simulate(arm, start, [0, 0], (0, 2.5), params=P2,
                     tau=control.pd_gravity(model, ref, KP, KD))
    err = {k: np.abs(control.tracking_error(tr, ref)[0]).max()
           for k, tr in dict(ct=ct, exact=exact, pd=pd).items()}
    assert err["exact"] < 1e-8                # starting on the reference, it stays on it
    assert err["ct"] > 1e-3                   # the model error drives an error
    assert err["pd"] > 1e-3                   # PD + gravity lags the moving reference
    # at rest at the end, the payload's weight is balanced by a steady offset K_p e = ΔG
    e_end = control.tracking_error(ct, ref)[0][-1]
    num_heavy = arm.numeric(heavy)
    q_end = ct.q[-1]
    dG = num_heavy.gravity_vector(q_end) - model.gravity_vector(q_end)
    M_model = model.mass_matrix(q_end)
    np.testing.assert_allclose(M_model @ (KP * e_end), dG, rtol=1e-4, atol=1e-9)


def test_pd_gravity_holds_a_set_point_exactly(arm):
    hold = rd.trajectory.quintic([0.5, -0.7], [0.5, -0.7], 1.0)
    tr = rd.simulate(arm, [0.45, -0.6], [0, 0], (0, 4), params=P2,
                     tau=control.pd_gravity(arm.numeric(P2), hold, KP, KD))
    e, ed = control.tracking_error(tr, hold)
    assert np.abs(e[-1]).max() < 1e-5 and np.abs(e[0]).max() > 0.09


@pytest.mark.parametrize("kwargs, error, words", [
    (dict(kp=[100.0, 100.0, 100.0]), ValueError, "kp has 3 entries but the model has 2"),
    (dict(kd=[20.0]), ValueError, "kd has 1 entries"),
    (dict(kp=[100.0, -1.0]), ValueError, "kp must be positive"),
    (dict(kd=np.ones((3, 3))), ValueError, "kd must be"),
    (dict(kp=np.array([[1.0, 2.0], [0.0, 1.0]])), ValueError, "kp must be symmetric"),
    (dict(kp="high"), TypeError, "kp must be"),
])
def test_bad_gains_are_named(arm, ref, kwargs, error, words):
    gains = dict(kp=KP, kd=KD) | kwargs
    for make in (control.computed_torque, control.pd_gravity):
        with pytest.raises(error, match=words):
            make(arm.numeric(P2), ref, **gains)


def test_bad_model_and_reference_are_named(arm, ref):
    with pytest.raises(TypeError, match="model must be"):
        control.computed_torque("arm", ref, KP, KD)
    with pytest.raises(ValueError, match="params must be None"):
        control.computed_torque(arm.numeric(P2), ref, KP, KD, params=P2)
    with pytest.raises(ValueError, match="2 numbers each"):
        control.computed_torque(arm.numeric(P2), rd.trajectory.quintic([0], [1], 1), KP, KD)
    with pytest.raises(TypeError, match="reference must be"):
        control.pd_gravity(arm.numeric(P2), [0.0, 1.0], KP, KD)
    with pytest.raises(ValueError, match="e0 and ed0"):
        control.error_dynamics([0, 1], KP, KD, [0.1, 0.2], [0.0])


def test_a_diverging_state_gives_inf_torques_not_an_exception():
    # the controller's plain-float code would raise OverflowError; the integrator must see
    # the inf instead and stop with its own message
    import robodyn as rd
    from robodyn.control import computed_torque
    p = {"m1": 1.0, "l1": 1.0, "r1": 0.5, "I1": 0.1, "m2": 1.0, "l2": 1.0, "r2": 0.5,
         "I2": 0.1, "g": 9.81}
    num = rd.models.planar_arm(2).numeric(p)
    ref = rd.trajectory.quintic([0.0, 0.0], [1.0, 1.0], 1.0)
    ct = computed_torque(num, ref, kp=100.0, kd=20.0)
    tau = ct(0.5, np.array([0.1, 0.2]), np.array([1e160, 1e160]))
    assert np.all(np.isinf(tau))
