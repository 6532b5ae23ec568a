"""models.planar_arm: compact closed forms checked against Spong's 2R arm and Newton–Euler."""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn import newton_euler as ne

from .test_newton_euler import P2, spong_2r


def random_params(arm, rng):
    p = {k: float(rng.uniform(0.3, 1.5)) for k in arm.parameters}
    p["g"] = 9.81
    return p


def test_two_link_matches_spong():
    arm = rd.models.planar_arm(2)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 30, 2))
    tau = arm.numeric(P2).inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(tau, spong_2r(q, qd, qdd, P2), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_closed_forms_match_newton_euler(n):
    # M q̈ + C q̇ + G from the Lagrangian closed forms, each evaluated on its own (the
    # inverse dynamics itself may be evaluated through the recursion, see below)
    arm = rd.models.planar_arm(n)
    rng = np.random.default_rng(n)
    p = random_params(arm, rng)
    num = arm.numeric(p)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 20, n))
    lagrange = (np.einsum("sij,sj->si", num.mass_matrix(q), qdd)
                + np.einsum("sij,sj->si", num.coriolis_matrix(q, qd), qd) + num.gravity_vector(q))
    np.testing.assert_allclose(lagrange, ne.inverse_dynamics(q, qd, qdd, p),
                               rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_recursive_form_equals_the_closed_forms(n):
    # the nested Newton–Euler form that planar_arm hands the numeric layer is the same
    # M q̈ + C q̇ + G, symbol for symbol (checked at random numbers, exactly as sympy sees it)
    arm = rd.models.planar_arm(n)
    given = arm.rigid_body_torques
    closed = arm.mass_matrix * sp.Matrix(arm.accelerations) \
        + arm.coriolis_matrix * sp.Matrix(arm.velocities) + arm.gravity_vector
    rng = np.random.default_rng(10 + n)
    for _ in range(3):
        point = {s: sp.Float(rng.uniform(0.3, 1.5), 30) for s in arm.parameters.values()}
        for group in (arm.accelerations, arm.velocities, arm.coordinates):
            point.update({x: sp.Float(rng.uniform(-2, 2), 30) for x in group})
        diff = (given - closed).xreplace(point).evalf(30)
        assert max(abs(float(x)) for x in diff) < 1e-20


def test_options_keep_the_recursive_form_and_add_their_forces():
    arm = rd.models.planar_arm(3, friction="both", tip_force=True)
    assert arm.rigid_body_torques == rd.models.planar_arm(3).rigid_body_torques
    rng = np.random.default_rng(4)
    p = random_params(arm, rng)
    num = arm.numeric(p)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 50, 3))
    expected = (np.einsum("sij,sj->si", num.mass_matrix(q), qdd)
                + np.einsum("sij,sj->si", num.coriolis_matrix(q, qd), qd)
                + num.gravity_vector(q) - num.generalized_forces(q, qd))
    np.testing.assert_allclose(num.inverse_dynamics(q, qd, qdd), expected, rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_allclose(num.bias(q, qd), expected - np.einsum(
        "sij,sj->si", num.mass_matrix(q), qdd), rtol=1e-12, atol=1e-12)


def test_closed_forms_agree_with_the_energies():
    # M is the Hessian of T in q̇ and G the gradient of V: check the given closed forms
    arm = rd.models.planar_arm(3)
    v = arm.velocities
    rng = np.random.default_rng(0)
    hessian = sp.hessian(arm.kinetic, v)
    grad = sp.Matrix([arm.potential.diff(q) for q in arm.coordinates])
    point = {s: float(rng.uniform(0.3, 1.5)) for s in arm.parameters.values()}
    point.update({q: float(rng.uniform(-2, 2)) for q in arm.coordinates})
    for given, derived in ((arm.mass_matrix, hessian), (arm.gravity_vector, grad)):
        diff = (given - derived).xreplace(point)
        assert max(abs(float(x)) for x in diff) < 1e-12


def test_mdot_minus_2c_is_skew_for_three_links():
    arm = rd.models.planar_arm(3)
    M, C = arm.mass_matrix, arm.coriolis_matrix
    N = M.diff(rd.t) - 2 * C
    rng = np.random.default_rng(3)
    point = {s: float(rng.uniform(0.3, 1.5)) for s in arm.parameters.values()}
    for v in arm.velocities:
        point[v] = float(rng.uniform(-2, 2))
    vals = (N.xreplace({v: point[v] for v in arm.velocities})
            .xreplace({q: float(rng.uniform(-2, 2)) for q in arm.coordinates})
            .xreplace(point))
    A = np.array(vals.tolist(), dtype=float)
    assert np.max(np.abs(A)) > 1e-3  # not trivially zero
    np.testing.assert_allclose(A + A.T, 0, atol=1e-12)


def test_sums_of_angles_stay_together():
    M = rd.models.planar_arm(3).mass_matrix
    th = rd.models.planar_arm(3).coordinates
    assert M[0, 0].has(sp.cos(th[1] + th[2]))
    assert not M[0, 0].has(sp.sin(th[1]))  # no expanded products of sines and cosines


def test_energy_conserved_in_a_free_swing():
    arm = rd.models.planar_arm(2)
    num = arm.numeric(P2)
    # the error is the integrator's, so it shrinks with the tolerance (DOP853 is 8th order)
    drift = []
    for rtol in (1e-10, 1e-12):
        tr = rd.simulate(num, [0.3, -0.8], [0.0, 0.0], (0, 10), rtol=rtol, atol=rtol / 100)
        drift.append(np.ptp(tr.energy) / abs(tr.energy[0]))
    assert drift[0] < 3e-8 and drift[1] < 3e-10


def test_textbook_arm_swing_keeps_its_energy_to_1e_9_at_the_default_tolerances():
    # the free swing of benchmarks/numeric.py (issue 7's drift goal): two uniform 1 kg, 1 m
    # rods released level; E measured from the arm hanging at rest, V_rest = -g (m1 r1 +
    # m2 (l1 + r2)), so that E0 = 2 g here and the figure does not depend on where V = 0
    p = {"m1": 1.0, "l1": 1.0, "r1": 0.5, "I1": 1 / 12,
         "m2": 1.0, "l2": 1.0, "r2": 0.5, "I2": 1 / 12, "g": 9.81}
    tr = rd.simulate(rd.models.planar_arm(2), [0.0, 0.0], [0.0, 0.0], (0, 10), params=p)
    energy = tr.energy + p["g"] * (p["m1"] * p["r1"] + p["m2"] * (p["l1"] + p["r2"]))
    assert energy[0] == pytest.approx(2 * p["g"], rel=1e-15)
    assert np.ptp(energy) / energy[0] <= 1e-9
    assert np.ptp(tr.q[:, 1]) > 3.0  # the elbow swings far: not a gentle motion


@pytest.mark.parametrize("bad", [0, -1, 2.0, "2", True, None])
def test_n_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="n must be a positive integer"):
        rd.models.planar_arm(bad)


def test_n_may_be_any_integer_type():
    # e.g. a numpy integer from `for n in np.arange(1, 4)`
    assert rd.models.planar_arm(np.int64(2)).mass_matrix == rd.models.planar_arm(2).mass_matrix
    assert rd.models.arm_tip(np.int64(2)) == rd.models.arm_tip(2)
    assert rd.models.arm_jacobian(np.int64(2)) == rd.models.arm_jacobian(2)


def _at_random_state(exprs, subs_of, rng, n):
    """Evaluate sympy matrices at one random state; subs_of(q, qd, params) gives the mapping."""
    q, qd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
    params = {name: float(rng.uniform(0.3, 1.5)) for name in
              [f"{s}{i}" for i in range(1, n + 1) for s in "mlrI"]} | {"g": 9.81}
    return [np.array(e.xreplace(subs_of(q, qd, params)).evalf(), dtype=float) for e in exprs]


def test_agrees_with_sympy_kanes_method_for_three_links():
    import sympy.physics.mechanics as me

    from .mechanics_reference import sympy_arm
    n = 3
    q, u, bodies, loads, frame = sympy_arm(n)
    kane = me.KanesMethod(frame, q_ind=q, u_ind=u,
                          kd_eqs=[qi.diff() - ui for qi, ui in zip(q, u)])
    kane.kanes_equations(bodies, loads)
    arm = rd.models.planar_arm(n)
    qd = sp.Matrix(arm.velocities)
    ours = [arm.mass_matrix, arm.coriolis_matrix * qd + arm.gravity_vector]
    theirs = [kane.mass_matrix, -kane.forcing]  # Kane: M u̇ = forcing = -(C u + G)

    def ours_at(qv, qdv, p):
        return {**dict(zip(arm.velocities, qdv)), **dict(zip(arm.coordinates, qv)),
                **{arm.parameters[k]: v for k, v in p.items()}}

    def theirs_at(qv, qdv, p):
        symbols = {s.name: s for s in set().union(*(e.free_symbols for e in theirs))}
        return {**dict(zip(u, qdv)), **dict(zip(q, qv)),
                **{symbols[k]: v for k, v in p.items() if k in symbols}}

    for seed in range(3):
        a = _at_random_state(ours, ours_at, np.random.default_rng(seed), n)
        b = _at_random_state(theirs, theirs_at, np.random.default_rng(seed), n)
        for x, y in zip(a, b):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [3, 4])
def test_closed_form_coriolis_equals_christoffel_of_mass_matrix(n):
    arm = rd.models.planar_arm(n)
    # the same M, but C left to the general Christoffel-symbol path of LagrangianSystem
    general = rd.LagrangianSystem(arm.coordinates, arm.kinetic, arm.potential,
                                  parameters=arm.parameters, mass_matrix=arm.mass_matrix)
    rng = np.random.default_rng(n)
    point = {s: float(rng.uniform(0.3, 1.5)) for s in arm.parameters.values()}
    rates = {v: float(rng.uniform(-2, 2)) for v in arm.velocities}
    angles = {q: float(rng.uniform(-2, 2)) for q in arm.coordinates}
    diff = (arm.coriolis_matrix - general.coriolis_matrix).xreplace(rates).xreplace(angles)
    assert max(abs(float(x)) for x in diff.xreplace(point)) < 1e-12
    assert any(abs(float(x)) > 1e-3 for x in
               arm.coriolis_matrix.xreplace(rates).xreplace(angles).xreplace(point))


def test_compact_for_six_links():
    # closed forms without simplification: sizes stay in the hundreds/thousands, not 10^4+
    arm = rd.models.planar_arm(6)
    assert sp.count_ops(arm.mass_matrix) < 3500
    assert sp.count_ops(arm.coriolis_matrix) < 5000
    th = arm.coordinates
    assert arm.mass_matrix[0, 0].has(sp.cos(th[1] + th[2] + th[3] + th[4] + th[5]))
