"""Cubic and quintic joint motions: boundary conditions and consistent derivatives."""

import numpy as np
import pytest

from robodyn.trajectory import cubic, quintic


def finite_difference_check(motion, T):
    t = np.linspace(0, T, 40001)
    q, qd, qdd = motion(t)
    inner = slice(2, -2)
    np.testing.assert_allclose(np.gradient(q, t, axis=0)[inner], qd[inner], atol=1e-6)
    np.testing.assert_allclose(np.gradient(qd, t, axis=0)[inner], qdd[inner], atol=1e-5)


def test_quintic_meets_all_six_conditions():
    m = quintic([0.2, -1.0], [1.0, 0.5], 1.5, v0=[0.3, 0], vf=[-0.2, 0.1], a0=[1, 0], af=[0, -2])
    q, qd, qdd = m(0.0)
    np.testing.assert_allclose([q, qd, qdd], [[0.2, -1], [0.3, 0], [1, 0]], atol=1e-12)
    q, qd, qdd = m(1.5)
    np.testing.assert_allclose([q, qd, qdd], [[1.0, 0.5], [-0.2, 0.1], [0, -2]], atol=1e-10)
    finite_difference_check(m, 1.5)


def test_cubic_meets_its_four_conditions():
    m = cubic([0.0, 1.0], [1.0, 2.0], 2.0, v0=[0.5, 0.0], vf=[0.0, -1.0])
    q, qd, _ = m(0.0)
    np.testing.assert_allclose([q, qd], [[0, 1], [0.5, 0]], atol=1e-12)
    q, qd, _ = m(2.0)
    np.testing.assert_allclose([q, qd], [[1, 2], [0, -1]], atol=1e-12)
    finite_difference_check(m, 2.0)


def test_rest_to_rest_quintic_is_symmetric_with_known_peak_speed():
    # the rest-to-rest quintic's peak speed is 15/8 of the mean speed, at mid-way
    m = quintic(0.0, 2.0, 4.0)
    _, qd, qdd = m(2.0)
    assert qd[0] == pytest.approx(15 / 8 * 2.0 / 4.0)
    assert qdd[0] == pytest.approx(0.0, abs=1e-12)


def test_held_at_the_ends_outside_the_motion():
    m = quintic(0.0, 1.0, 1.0)
    q, qd, qdd = m(np.array([-1.0, 2.0]))
    np.testing.assert_allclose(q[:, 0], [0.0, 1.0])
    np.testing.assert_allclose(qd, 0.0)
    np.testing.assert_allclose(qdd, 0.0)


def test_bad_input():
    with pytest.raises(ValueError, match="duration must be positive"):
        quintic(0, 1, 0.0)
    with pytest.raises(ValueError, match="qf has 3 entries but q0 has 2"):
        cubic([0, 0], [1, 1, 1], 1.0)
    with pytest.raises(TypeError, match="q0"):
        quintic("a", 1, 1.0)


@pytest.mark.parametrize("make", [cubic, quintic])
def test_one_time_equals_the_batch_inside_and_outside(make):
    motion = make([0.2, -1.0, 0.5], [1.1, 0.4, -0.3], 1.7)
    times = np.array([-0.5, 0.0, 0.3, 0.85, 1.7, 2.4])
    batch = motion(times)
    for i, time in enumerate(times):
        for single, many in zip(motion(float(time)), batch):
            assert single.shape == (3,)
            np.testing.assert_allclose(single, many[i], rtol=1e-13, atol=1e-13)
