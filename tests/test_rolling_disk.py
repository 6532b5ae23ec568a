"""The thin disk rolling without slipping on a plane, rd.models.rolling_disk().

Independent references: the same disk built with sympy.physics.mechanics' KanesMethod (frames,
a rigid body, the no-slip velocity constraints derived by sympy from the contact point's
velocity, dependent speeds), compared through the accelerations at random admissible states;
energy conservation (rolling constraints do no work); steady upright rolling as an exact
solution; and the textbook stability of upright rolling, ψ̇² > g/(3R) for a thin disk.
"""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from sympy.physics import mechanics as me

import robodyn as rd

t = rd.t
P = {"m": 1.2, "R": 0.3, "g": 9.81}


@pytest.fixture(scope="module")
def disk():
    return rd.models.rolling_disk()


@pytest.fixture(scope="module")
def num(disk):
    return disk.numeric(P)


@pytest.fixture(scope="module")
def kane():
    """The rolling disk by Kane's method: q = (x, y, φ, θ, ψ), u = q̇, u1 and u2 (ẋ, ẏ)
    dependent through the velocity constraints sympy derives from the contact point.
    Returns a function (q, u) -> u̇ of all five speeds."""
    x, y, phi, th, psi = q = me.dynamicsymbols("x y phi theta psi")
    u = me.dynamicsymbols("u1:6")
    m, R, g = sp.symbols("m R g", positive=True)
    N = me.ReferenceFrame("N")
    heading = N.orientnew("Y", "Axis", [phi, N.z])
    lean = heading.orientnew("L", "Axis", [th, heading.x])
    body = lean.orientnew("B", "Axis", [psi, lean.y])
    rates = {qi.diff(t): ui for qi, ui in zip(q, u)}
    body.set_ang_vel(N, body.ang_vel_in(N).subs(rates))
    origin = me.Point("O")
    origin.set_vel(N, 0)
    contact = origin.locatenew("C", x * N.x + y * N.y)
    centre = contact.locatenew("D", R * lean.z)
    centre.set_vel(N, centre.pos_from(origin).dt(N).subs(rates))
    # the disk's material point at the contact: v_D + ω × (-R L.z) = 0 horizontally
    v_contact = centre.vel(N) + body.ang_vel_in(N).cross(-R * lean.z)
    constraints = [v_contact & N.x, v_contact & N.y]
    inertia = me.inertia(lean, m * R ** 2 / 4, m * R ** 2 / 2, m * R ** 2 / 4)
    rigid = me.RigidBody("disk", centre, body, m, (inertia, centre))
    km = me.KanesMethod(N, q_ind=q, u_ind=u[2:], u_dependent=u[:2],
                        kd_eqs=[ui - qi.diff(t) for qi, ui in zip(q, u)],
                        velocity_constraints=constraints)
    km.kanes_equations([rigid], [(centre, -m * g * N.z)])
    args = [*q, *u, m, R, g]
    mass = sp.lambdify(args, km.mass_matrix, modules="numpy")
    forcing = sp.lambdify(args, km.forcing, modules="numpy")
    vel = sp.lambdify(args, sp.Matrix(constraints), modules="numpy")
    order = [list(km.u).index(ui) for ui in u]  # Kane's speeds: independent ones first

    def accelerations(qs, us):
        values = [*qs, *us, P["m"], P["R"], P["g"]]
        assert np.max(np.abs(vel(*values))) < 1e-12  # an admissible state
        return np.linalg.solve(mass(*values), forcing(*values)[:, 0])[order]
    return accelerations


def admissible(rng):
    """A random state on the constraints: ẋ, ẏ from the spin and the heading."""
    q = rng.uniform(-1.0, 1.0, 5)
    qd = rng.uniform(-2.0, 2.0, 5)
    qd[0], qd[1] = P["R"] * qd[4] * np.cos(q[2]), P["R"] * qd[4] * np.sin(q[2])
    return q, qd


def test_coordinates_parameters_and_constraints(disk):
    x, y, phi, th, psi = disk.coordinates
    R = disk.parameters["R"]
    assert [str(c.func) for c in disk.coordinates] == ["x", "y", "phi", "theta", "psi"]
    assert list(disk.parameters) == ["m", "R", "g"]
    assert disk.constraints.kinds == ["pfaffian", "pfaffian"]
    assert disk.constraint_jacobian == sp.Matrix([[1, 0, 0, 0, -R * sp.cos(phi)],
                                                  [0, 1, 0, 0, -R * sp.sin(phi)]])
    assert disk.constraints.scleronomic
    assert disk.potential == disk.parameters["m"] * disk.parameters["g"] * R * sp.cos(th)


def test_accelerations_agree_with_sympy_kanes_method(num, kane, rng):
    for _ in range(5):
        q, qd = admissible(rng)
        ours, _ = num.constraints.accelerations(q, qd)
        assert_allclose(ours, kane(q, qd), rtol=1e-10, atol=1e-10)


def test_upright_at_rest_and_the_multipliers_of_rolling(num):
    # upright, at rest: nothing moves, the rolling constraints carry no force
    qdd, lam = num.constraints.accelerations([0.0, 0.0, 0.3, 0.0, 0.0], np.zeros(5))
    assert_allclose(qdd, 0.0, atol=1e-14)
    assert_allclose(lam, 0.0, atol=1e-14)
    # leaning at rest: the disk starts to fall, and the floor's friction pushes the contact
    # point sideways (λ ≠ 0), so that it does not slide
    qdd, lam = num.constraints.accelerations([0.0, 0.0, 0.0, 0.2, 0.0], np.zeros(5))
    assert qdd[3] > 0 and np.max(np.abs(lam)) > 0.1


def test_steady_upright_rolling_is_a_solution(disk):
    spin, heading = 4.0, 0.7
    speed = P["R"] * spin
    q0 = [0.1, -0.2, heading, 0.0, 0.0]
    qd0 = [speed * np.cos(heading), speed * np.sin(heading), 0.0, 0.0, spin]
    tr = rd.simulate(disk, q0, qd0, (0, 3), params=P)
    assert_allclose(tr.q[:, 0], 0.1 + speed * np.cos(heading) * tr.t, atol=1e-10)
    assert_allclose(tr.q[:, 1], -0.2 + speed * np.sin(heading) * tr.t, atol=1e-10)
    assert_allclose(tr.q[:, 2:4], 0.0 * tr.q[:, 2:4] + [heading, 0.0], atol=1e-12)
    assert_allclose(tr.qd[:, 4], spin, atol=1e-12)
    assert_allclose(tr.multipliers, 0.0, atol=1e-10)


def test_energy_is_conserved_while_leaning_and_turning(disk):
    q0, qd0 = [0.0, 0.0, 0.0, 0.3, 0.0], [0.3 * 6.0, 0.0, 1.0, 0.2, 6.0]
    tr = rd.simulate(disk, q0, qd0, (0, 4), params=P)
    assert np.ptp(tr.q[:, 2]) > 1.0  # it really turns: the heading moves by over a radian
    assert_allclose(tr.energy, tr.energy[0], rtol=1e-9)
    # the constraints hold: the contact point moves along the heading at R ψ̇
    assert np.max(np.abs(tr.model.constraints.velocity_residual(tr.q, tr.qd))) < 1e-9
    # and the rolling forces do no work, sample by sample
    power = np.einsum("si,si->s", tr.constraint_forces, tr.qd)
    assert np.max(np.abs(power)) < 1e-8


@pytest.mark.parametrize("factor, stays_up", [(2.0, True), (0.3, False)])
def test_upright_rolling_is_stable_above_the_critical_spin(disk, factor, stays_up):
    # a thin disk rolls upright stably when ψ̇² > g / (3 R)
    spin = factor * np.sqrt(P["g"] / (3 * P["R"]))
    q0, qd0 = [0.0, 0.0, 0.0, 0.05, 0.0], [P["R"] * spin, 0.0, 0.0, 0.0, spin]
    tr = rd.simulate(disk, q0, qd0, (0, 4), params=P, rtol=1e-9, atol=1e-11)
    lean = np.max(np.abs(tr.q[:, 3]))
    assert (lean < 0.15) if stays_up else (lean > 0.8)
