"""Inverse dynamics along a motion, split into its sources, against Spong and Newton–Euler."""

import numpy as np
import pytest

import robodyn as rd
from robodyn import newton_euler as ne
from robodyn.trajectory import quintic

from .test_newton_euler import P2, spong_2r


@pytest.fixture(scope="module")
def arm2():
    return rd.models.planar_arm(2)


@pytest.fixture(scope="module")
def swing():
    return quintic([0.2, -0.4], [1.6, 1.1], 1.5)


def test_parts_of_the_2r_arm_match_spong(arm2, swing):
    t = np.linspace(0, 1.5, 61)
    br = rd.torque_breakdown(arm2, swing, t, params=P2)
    q, qd, qdd = swing(t)
    h = -P2["m2"] * P2["l1"] * P2["r2"] * np.sin(q[:, 1])
    np.testing.assert_allclose(br.centrifugal, np.c_[h * qd[:, 1] ** 2, -h * qd[:, 0] ** 2],
                               atol=1e-12)
    np.testing.assert_allclose(br.coriolis, np.c_[2 * h * qd[:, 0] * qd[:, 1], 0 * h],
                               atol=1e-12)
    np.testing.assert_allclose(br.total, spong_2r(q, qd, qdd, P2), rtol=1e-12, atol=1e-12)
    zero = np.zeros_like(q)
    np.testing.assert_allclose(br.gravity, spong_2r(q, zero, zero, P2), atol=1e-12)
    np.testing.assert_allclose(br.inertial + br.gravity, spong_2r(q, zero, qdd, P2), atol=1e-12)
    assert np.max(np.abs(br.coriolis)) > 0.1 and np.max(np.abs(br.centrifugal)) > 0.1
    np.testing.assert_array_equal(br.external, 0.0)


def test_three_links_total_matches_newton_euler(swing):
    arm = rd.models.planar_arm(3)
    p = P2 | {"m3": 0.5, "l3": 0.4, "r3": 0.15, "I3": 0.01}
    motion = quintic([0.1, 0.5, -0.3], [1.0, -0.7, 0.9], 1.2)
    t = np.linspace(0, 1.2, 25)
    br = rd.torque_breakdown(arm, motion, t, params=p)
    np.testing.assert_allclose(br.total, ne.inverse_dynamics(*motion(t), p), rtol=1e-10,
                               atol=1e-10)
    # the velocity terms are quadratic in q̇: doubling the speed along the same path
    # (the same motion in half the time) quadruples them, and the inertial part too
    fast = quintic([0.1, 0.5, -0.3], [1.0, -0.7, 0.9], 0.6)
    br2 = rd.torque_breakdown(arm, fast, t / 2, params=p)
    for part in ("centrifugal", "coriolis", "inertial"):
        np.testing.assert_allclose(getattr(br2, part), 4 * getattr(br, part), rtol=1e-9,
                                   atol=1e-12)
    np.testing.assert_allclose(br2.gravity, br.gravity, atol=1e-12)


def test_peak_and_rms_are_those_of_the_signals(arm2, swing):
    t = np.linspace(0, 1.5, 101)
    br = rd.torque_breakdown(arm2, swing, t, params=P2)
    np.testing.assert_allclose(br.peak["total"], np.abs(br.total).max(axis=0))
    np.testing.assert_allclose(br.rms["gravity"], np.sqrt((br.gravity ** 2).mean(axis=0)))
    assert set(br.peak) == {"inertial", "centrifugal", "coriolis", "gravity", "external",
                            "total"}
    text = br.summary()
    assert "theta1 peak" in text and "theta2 RMS" in text
    assert f"{br.peak['total'][0]:.4f}" in text


def test_damping_and_external_forces_are_balanced_by_the_actuator():
    pend = rd.models.pendulum(damping=True)
    motion = quintic([0.0], [1.0], 1.0)
    t = np.linspace(0, 1, 11)
    p = {"m": 1.0, "l": 0.5, "g": 9.81, "c": 0.3}
    push = np.full((11, 1), 0.2)  # an external torque helping the motion
    br = rd.torque_breakdown(pend, motion, t, params=p, external=push)
    _, qd, _ = motion(t)
    np.testing.assert_allclose(br.external, 0.3 * qd - 0.2, atol=1e-12)
    by_function = rd.torque_breakdown(pend, motion, t, params=p,
                                      external=lambda time, q, v: [0.2])
    np.testing.assert_allclose(by_function.external, br.external)


def test_a_simulated_trajectory_gives_back_its_torques(arm2):
    tau = lambda time, q, qd: np.array([2.0 * np.cos(time), -0.5])  # noqa: E731
    tr = rd.simulate(arm2, [0.1, 0.2], [0.0, 0.0], (0, 1), params=P2, tau=tau)
    br = rd.torque_breakdown(arm2.numeric(P2), tr)
    np.testing.assert_allclose(br.total, tr.tau, atol=1e-9)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"motion": "swing"}, TypeError, "motion must be a joint motion"),
    ({"t": None}, ValueError, r"t \(the sample times\) is needed"),
    ({"motion": quintic([0.0], [1.0], 1.0)}, ValueError, "motion moves 1 joints but"),
    ({"external": np.zeros((3, 2))}, ValueError, "external must give 2 forces per sample"),
    ({"external": lambda t, q, v: 1 / 0}, ValueError, "external.*raised ZeroDivisionError"),
    ({"params": None}, ValueError, "params is missing"),
])
def test_bad_input(arm2, swing, kwargs, error, match):
    args = {"motion": swing, "t": np.linspace(0, 1, 5), "params": P2} | kwargs
    with pytest.raises(error, match=match):
        rd.torque_breakdown(arm2, **args)
