"""Joint friction and tip forces of the planar arm (planar_arm's friction= and tip_force=).

Independent references: the energy balance (friction only takes energy out, and exactly the
work ∫ Q·q̇ dt it does), virtual work by finite differences of a tip position written here in
numpy, the static balance of a held force, and the energy of a point payload.
"""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd

P2 = dict(m1=1.3, l1=0.9, r1=0.35, I1=0.07, m2=0.8, l2=0.7, r2=0.41, I2=0.03, g=9.81)
FRICTION = dict(c1=0.4, c2=0.25, tau_C1=0.6, tau_C2=0.3)


def tip(q, lengths):
    """The tip of a planar chain with relative angles q, in plain numpy."""
    phi = np.cumsum(q)
    return np.array([np.sum(lengths * np.cos(phi)), np.sum(lengths * np.sin(phi))])


def test_the_default_arm_is_unchanged():
    arm = rd.models.planar_arm(2)
    assert list(arm.parameters) == ["m1", "l1", "r1", "I1", "m2", "l2", "r2", "I2", "g"]
    assert arm.forces == sp.zeros(2, 1)
    rough = rd.models.planar_arm(2, friction="both", tip_force=True)
    assert list(rough.parameters) == [*arm.parameters, "c1", "c2", "tau_C1", "tau_C2", "Fx", "Fy"]
    assert rough.mass_matrix == arm.mass_matrix
    assert rough.coriolis_matrix == arm.coriolis_matrix
    assert rough.gravity_vector == arm.gravity_vector


@pytest.mark.parametrize("kind", ["viscous", "coulomb", "both"])
def test_friction_never_adds_energy_and_takes_exactly_its_work(kind):
    arm = rd.models.planar_arm(2, friction=kind, epsilon=0.05)
    keys = {"viscous": ["c1", "c2"], "coulomb": ["tau_C1", "tau_C2"], "both": list(FRICTION)}[kind]
    p = P2 | {k: FRICTION[k] for k in keys}
    t = np.linspace(0, 2, 4001)
    tr = rd.simulate(arm, [0.3, -0.8], [2.0, -3.0], (0, 2), params=p, t_eval=t)
    scale = abs(tr.energy).max()
    assert np.all(np.diff(tr.energy) <= 1e-9 * scale)          # never increases
    assert tr.energy[0] - tr.energy[-1] > 0.1 * scale            # and friction does act
    # where the energy went: the work of friction, -∫ Q·q̇ dt, integrated here independently
    d = np.array([p.get("c1", 0.0), p.get("c2", 0.0)])
    fc = np.array([p.get("tau_C1", 0.0), p.get("tau_C2", 0.0)])
    heat = np.sum(d * tr.qd ** 2 + fc * tr.qd * np.tanh(tr.qd / 0.05), axis=1)
    lost = np.concatenate([[0], np.cumsum((heat[1:] + heat[:-1]) / 2 * np.diff(t))])
    np.testing.assert_allclose(tr.energy[0] - tr.energy, lost, atol=2e-5 * scale)


def test_coulomb_friction_is_smoothed_by_epsilon_and_exact_at_zero():
    w = rd.models.planar_arm(1, friction="coulomb", epsilon=0).forces[0]
    thd = rd.dynamicsymbols("theta1").diff(rd.t)
    assert w == -sp.Symbol("tau_C1", nonnegative=True) * sp.sign(thd)
    for eps in (0.1, 0.001):
        num = rd.models.planar_arm(1, friction="coulomb", epsilon=eps).numeric(
            dict(m1=1, l1=1, r1=0.5, I1=0.1, g=9.81, tau_C1=2.0))
        rates = np.array([[-1.0], [-0.05], [0.0], [0.05], [1.0]])
        Q = num.generalized_forces(np.zeros((5, 1)), rates)[:, 0]
        np.testing.assert_allclose(Q, -2.0 * np.tanh(rates[:, 0] / eps), rtol=1e-12)
        assert Q[2] == 0.0 and np.all(np.abs(Q) <= 2.0)


@pytest.mark.parametrize("n", [2, 3])
def test_tip_force_is_the_virtual_work_of_the_force(n):
    arm = rd.models.planar_arm(n, tip_force=True)
    p = {f"{k}{i}": v for i in range(1, n + 1)
         for k, v in dict(m=1.0, l=0.4 + 0.15 * i, r=0.2, I=0.02).items()}
    p |= dict(g=9.81, Fx=3.0, Fy=-7.0)
    num = arm.numeric(p)
    lengths = np.array([p[f"l{i}"] for i in range(1, n + 1)])
    F = np.array([3.0, -7.0])
    rng = np.random.default_rng(1)
    h = 1e-6
    for q in rng.uniform(-np.pi, np.pi, (5, n)):
        # the virtual work F · δp of a small joint displacement δq_i, by central differences
        work = [F @ (tip(q + h * e, lengths) - tip(q - h * e, lengths)) / (2 * h)
                for e in np.eye(n)]
        np.testing.assert_allclose(num.generalized_forces(q, np.zeros(n)), work, atol=1e-8)


def test_arm_jacobian_is_the_derivative_of_the_tip_and_maps_rates():
    th = rd.dynamicsymbols("theta1:4")
    J, p = rd.models.arm_jacobian(3), rd.models.arm_tip(3)
    assert (J - p.jacobian(th)).expand() == sp.zeros(2, 3)
    assert J.shape == (2, 3)
    # the 2R Jacobian of the textbooks (Spong, Craig)
    l1, l2 = sp.symbols("l1 l2", positive=True)
    q1, q2 = th[:2]
    spong = sp.Matrix([[-l1 * sp.sin(q1) - l2 * sp.sin(q1 + q2), -l2 * sp.sin(q1 + q2)],
                       [l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l2 * sp.cos(q1 + q2)]])
    assert (rd.models.arm_jacobian(2) - spong).expand() == sp.zeros(2, 2)


def test_the_torque_that_holds_a_tip_force_keeps_the_arm_still():
    arm = rd.models.planar_arm(2, tip_force=True)
    p = P2 | dict(Fx=5.0, Fy=-12.0)
    q0 = np.array([0.4, 0.9])
    num = arm.numeric(p)
    hold = num.gravity_vector(q0) - num.generalized_forces(q0, np.zeros(2))  # G - Jᵀ F
    tr = rd.simulate(arm, q0, [0, 0], (0, 1), params=p, tau=hold)
    assert np.abs(tr.q - q0).max() < 1e-9
    nudge = rd.simulate(arm, q0, [0, 0], (0, 1), params=p, tau=hold * 0.9)
    assert np.abs(nudge.q - q0).max() > 1e-2   # any other torque moves it


def test_tip_payload_adds_the_energy_of_a_point_mass_at_the_tip():
    payload = 0.7
    arm = rd.models.planar_arm(2)
    plain, loaded = arm.numeric(P2), arm.numeric(rd.models.tip_payload(P2, payload))
    rng = np.random.default_rng(2)
    lengths = np.array([P2["l1"], P2["l2"]])
    for q, qd in zip(rng.uniform(-3, 3, (5, 2)), rng.uniform(-2, 2, (5, 2)), strict=True):
        h = 1e-6
        v = sum((tip(q + h * qd * e, lengths) - tip(q - h * qd * e, lengths)) / (2 * h)
                for e in np.eye(2))
        extra = payload * v @ v / 2 + payload * P2["g"] * tip(q, lengths)[1]
        assert loaded.energy(q, qd) == pytest.approx(plain.energy(q, qd) + extra, abs=1e-8)


@pytest.mark.parametrize("kwargs, error, words", [
    (dict(friction="dry"), ValueError, "friction must be one of"),
    (dict(friction="viscous", epsilon=-0.1), ValueError, "epsilon"),
    (dict(epsilon="small"), TypeError, "epsilon"),
    (dict(tip_force="yes"), TypeError, "tip_force"),
])
def test_bad_options_are_named(kwargs, error, words):
    with pytest.raises(error, match=words):
        rd.models.planar_arm(2, **kwargs)


def test_bad_payloads_are_named():
    with pytest.raises(ValueError, match="mass"):
        rd.models.tip_payload(P2, -1.0)
    with pytest.raises(ValueError, match="lacks"):
        rd.models.tip_payload({"m2": 1.0}, 1.0)
    with pytest.raises(ValueError, match="n must be"):
        rd.models.arm_jacobian(0)
