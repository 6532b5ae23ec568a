"""NumericModel: numbers against closed forms, batches against single states."""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import robodyn as rd
from robodyn.numeric import bind_parameters

PEND = {"m": 0.8, "l": 1.3, "g": 9.81, "c": 0.25}
N = 50


def arm_closed_form(p, q, qd):
    """Spong's 2R arm in numpy: M, C, G for one state."""
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    m11 = p["I1"] + p["I2"] + p["m1"] * p["r1"] ** 2 + p["m2"] * (
        p["l1"] ** 2 + p["r2"] ** 2 + 2 * p["l1"] * p["r2"] * c2)
    m12 = p["I2"] + p["m2"] * (p["r2"] ** 2 + p["l1"] * p["r2"] * c2)
    m22 = p["I2"] + p["m2"] * p["r2"] ** 2
    h = -p["m2"] * p["l1"] * p["r2"] * s2
    M = np.array([[m11, m12], [m12, m22]])
    C = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
    G = p["g"] * np.array([(p["m1"] * p["r1"] + p["m2"] * p["l1"]) * np.cos(q[0])
                           + p["m2"] * p["r2"] * np.cos(q[0] + q[1]),
                           p["m2"] * p["r2"] * np.cos(q[0] + q[1])])
    return M, C, G


@pytest.fixture(scope="module")
def damped_pendulum():
    return rd.models.pendulum(damping=True).numeric(PEND)


@pytest.fixture(scope="module")
def arm_num(arm, arm_params):
    return arm.system.numeric(arm_params)


def states(rng, n, size=N):
    return (rng.uniform(-np.pi, np.pi, (size, n)), rng.uniform(-3, 3, (size, n)),
            rng.uniform(-5, 5, (size, n)))


# -- closed forms ---------------------------------------------------------------------
def test_pendulum_against_closed_forms(damped_pendulum, rng):
    m, l, g, c = PEND["m"], PEND["l"], PEND["g"], PEND["c"]
    num = damped_pendulum
    for th, w, a in zip(*(s[:, 0] for s in states(rng, 1, 10)), strict=True):
        assert_allclose(num.mass_matrix([th]), [[m * l ** 2]], rtol=1e-14)
        assert_allclose(num.gravity_vector([th]), [m * g * l * np.sin(th)], rtol=1e-13)
        assert_allclose(num.coriolis_matrix([th], [w]), [[0.0]], atol=0)
        assert_allclose(num.generalized_forces([th], [w]), [-c * w], rtol=1e-14)
        assert_allclose(num.bias([th], [w]), [m * g * l * np.sin(th) + c * w], rtol=1e-13)
        tau = m * l ** 2 * a + m * g * l * np.sin(th) + c * w
        assert_allclose(num.inverse_dynamics([th], [w], [a]), [tau], rtol=1e-13)
        assert_allclose(num.forward_dynamics([th], [w], [0.0]),
                        [-(g / l) * np.sin(th) - c * w / (m * l ** 2)], rtol=1e-13)
        energy = m * l ** 2 * w ** 2 / 2 + m * g * l * (1 - np.cos(th))
        assert num.energy([th], [w]) == pytest.approx(energy, rel=1e-13)


def test_arm_against_closed_forms(arm_num, arm_params, rng):
    p = arm_params
    for q, qd, qdd in zip(*states(rng, 2, 10), strict=True):
        M, C, G = arm_closed_form(p, q, qd)
        Q = -np.array([p["c1"], p["c2"]]) * qd
        assert_allclose(arm_num.mass_matrix(q), M, rtol=1e-13)
        assert_allclose(arm_num.coriolis_matrix(q, qd), C, rtol=1e-12, atol=1e-14)
        assert_allclose(arm_num.gravity_vector(q), G, rtol=1e-12, atol=1e-14)
        assert_allclose(arm_num.generalized_forces(q, qd), Q, rtol=1e-14)
        tau = M @ qdd + C @ qd + G - Q
        assert_allclose(arm_num.inverse_dynamics(q, qd, qdd), tau, rtol=1e-12, atol=1e-12)
        assert_allclose(arm_num.forward_dynamics(q, qd, tau), qdd, rtol=1e-11, atol=1e-12)
        y = [p["r1"] * np.sin(q[0]), p["l1"] * np.sin(q[0]) + p["r2"] * np.sin(q[0] + q[1])]
        energy = qd @ M @ qd / 2 + p["g"] * (p["m1"] * y[0] + p["m2"] * y[1])
        assert arm_num.energy(q, qd) == pytest.approx(energy, rel=1e-12, abs=1e-12)


def test_time_dependent_force(rng):
    p = {"m": 2.0, "k": 3.0, "F0": -1.5, "omega": 2.5}
    num = rd.models.spring_mass(forcing=True).numeric(p)
    times = rng.uniform(0, 10, N)
    x, v, a = states(rng, 1)
    expected = p["F0"] * np.cos(p["omega"] * times)
    assert_allclose(num.generalized_forces(x, v, t=times)[:, 0], expected, rtol=1e-13)
    tau = num.inverse_dynamics(x, v, a, t=times)[:, 0]
    assert_allclose(tau, p["m"] * a[:, 0] + p["k"] * x[:, 0] - expected, rtol=1e-12)
    assert_allclose(num.inverse_dynamics([0.0], [0.0], [0.0], t=0.4),
                    [-p["F0"] * np.cos(p["omega"] * 0.4)], rtol=1e-14)


# -- batches --------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["pendulum", "arm"])
def test_batch_equals_single_states(which, damped_pendulum, arm_num, rng):
    num = damped_pendulum if which == "pendulum" else arm_num
    n = num.n
    q, qd, qdd = states(rng, n)
    tau = rng.uniform(-2, 2, (N, n))
    batch = {
        "mass_matrix": num.mass_matrix(q),
        "coriolis_matrix": num.coriolis_matrix(q, qd),
        "gravity_vector": num.gravity_vector(q),
        "generalized_forces": num.generalized_forces(q, qd),
        "bias": num.bias(q, qd),
        "inverse_dynamics": num.inverse_dynamics(q, qd, qdd),
        "forward_dynamics": num.forward_dynamics(q, qd, tau),
        "energy": num.energy(q, qd),
    }
    shapes = {"mass_matrix": (N, n, n), "coriolis_matrix": (N, n, n), "energy": (N,)}
    for name, values in batch.items():
        assert values.shape == shapes.get(name, (N, n)), name
    for s in range(N):
        single = {
            "mass_matrix": num.mass_matrix(q[s]),
            "coriolis_matrix": num.coriolis_matrix(q[s], qd[s]),
            "gravity_vector": num.gravity_vector(q[s]),
            "generalized_forces": num.generalized_forces(q[s], qd[s]),
            "bias": num.bias(q[s], qd[s]),
            "inverse_dynamics": num.inverse_dynamics(q[s], qd[s], qdd[s]),
            "forward_dynamics": num.forward_dynamics(q[s], qd[s], tau[s]),
            "energy": num.energy(q[s], qd[s]),
        }
        for name, value in single.items():
            assert np.shape(value) == shapes.get(name, (N, n))[1:], name
            assert_allclose(batch[name][s], value, rtol=1e-14, atol=1e-15, err_msg=name)


@pytest.mark.parametrize("which", ["pendulum", "arm"])
def test_forward_dynamics_inverts_inverse_dynamics(which, damped_pendulum, arm_num, rng):
    num = damped_pendulum if which == "pendulum" else arm_num
    q, qd, qdd = states(rng, num.n)
    tau = num.inverse_dynamics(q, qd, qdd)
    assert_allclose(num.forward_dynamics(q, qd, tau), qdd, rtol=1e-12, atol=1e-12)
    tau2 = rng.uniform(-3, 3, tau.shape)
    assert_allclose(num.inverse_dynamics(q, qd, num.forward_dynamics(q, qd, tau2)), tau2,
                    rtol=1e-12, atol=1e-12)


def test_constant_entries_broadcast_over_a_batch(arm_num, arm_params, rng):
    """M22 of the 2R arm and the whole M of the spring-mass system do not depend on q."""
    q = rng.uniform(-np.pi, np.pi, (N, 2))
    M = arm_num.mass_matrix(q)
    p = arm_params
    assert M.shape == (N, 2, 2)
    assert_allclose(M[:, 1, 1], np.full(N, p["I2"] + p["m2"] * p["r2"] ** 2), rtol=1e-14)
    assert np.ptp(M[:, 0, 0]) > 0.1  # the others do vary
    assert_allclose(arm_num.coriolis_matrix(q, np.ones((N, 2)))[:, 1, 1], 0.0, atol=0)

    sm = rd.models.spring_mass().numeric({"m": 2.0, "k": 5.0})
    x = rng.uniform(-1, 1, (N, 1))
    assert_allclose(sm.mass_matrix(x), np.full((N, 1, 1), 2.0))
    assert_allclose(sm.coriolis_matrix(x, x), np.zeros((N, 1, 1)))
    assert_allclose(sm.generalized_forces(x, x), np.zeros((N, 1)))
    assert_allclose(sm.forward_dynamics(x, x), -2.5 * x, rtol=1e-14)


def test_single_state_broadcasts_against_a_batch(arm_num, rng):
    q = rng.uniform(-1, 1, (N, 2))
    qd = np.array([0.3, -0.2])
    qdd = np.array([1.0, 2.0])
    tau = arm_num.inverse_dynamics(q, qd, qdd)
    assert tau.shape == (N, 2)
    assert_allclose(tau[7], arm_num.inverse_dynamics(q[7], qd, qdd), rtol=1e-14)


def test_one_coordinate_accepts_a_scalar(damped_pendulum):
    assert_allclose(damped_pendulum.mass_matrix(0.3), damped_pendulum.mass_matrix([0.3]))
    assert damped_pendulum.energy(0.3, 0.0) == damped_pendulum.energy([0.3], [0.0])


def test_energy_shapes(damped_pendulum, arm_num):
    e = damped_pendulum.energy([0.1], [0.2])
    assert isinstance(e, float)
    assert damped_pendulum.energy(np.zeros((1, 1)), np.zeros((1, 1))).shape == (1,)
    assert damped_pendulum.energy(np.zeros((4, 1)), [0.0]).shape == (4,)
    assert isinstance(arm_num.energy([0.0, 0.0], [0.0, 0.0]), float)
    assert arm_num.energy(np.zeros((3, 2)), np.zeros((3, 2))).shape == (3,)
    assert damped_pendulum.energy([0.0], [0.0]) == 0.0  # zero at rest at the bottom


def test_forward_dynamics_defaults_to_no_actuator(damped_pendulum):
    assert_allclose(damped_pendulum.forward_dynamics([0.4], [0.1]),
                    damped_pendulum.forward_dynamics([0.4], [0.1], [0.0]))


# -- binding the parameters -----------------------------------------------------------
def test_params_accept_symbol_keys_and_numeric_types():
    pend = rd.models.pendulum()
    p = pend.parameters
    a = pend.numeric({p["m"]: 2, p["l"]: sp.Rational(1, 2), "g": np.float32(9.5)})
    b = pend.numeric({"m": 2.0, "l": 0.5, "g": 9.5})
    assert a.params == b.params == {"m": 2.0, "l": 0.5, "g": 9.5}
    assert list(a.params) == list(p)  # the system's order, not the caller's
    assert_allclose(a.mass_matrix([0.0]), [[0.5]])
    # a plain Symbol with the same name (no assumptions) names the same parameter
    c = pend.numeric({sp.Symbol("m"): 2, sp.Symbol("l"): 0.5, sp.Symbol("g"): 9.5})
    assert c.params == b.params


def test_bind_parameters_order_and_nonnegative_zero():
    sm = rd.models.spring_mass(damping=True)
    assert list(bind_parameters(sm, {"c": 0, "k": 1, "m": 2})) == ["m", "k", "c"]
    assert bind_parameters(sm, {"c": 0, "k": 1, "m": 2})["c"] == 0.0
    free = rd.models.spring_mass(forcing=True)
    assert bind_parameters(free, {"m": 1, "k": 1, "F0": -2, "omega": 1})["F0"] == -2.0


def test_system_without_parameters():
    x = rd.dynamicsymbols("x")
    system = rd.LagrangianSystem([x], x.diff(rd.t) ** 2 / 2, x ** 2 / 2)
    num = system.numeric()
    assert num.params == {}
    assert_allclose(num.forward_dynamics([2.0], [0.0]), [-2.0])


def test_repr(damped_pendulum):
    assert repr(damped_pendulum) == \
        "<NumericModel of the damped pendulum: m=0.8, l=1.3, g=9.81, c=0.25>"
