"""LagrangianSystem against sympy.physics.mechanics.LagrangesMethod and textbook forms.

Sign convention: LagrangesMethod.form_lagranges_equations() returns
d/dt dL/dqdot - dL/dq - Q (its forcelist terms enter with a minus sign), the same
convention as LagrangianSystem.equations_of_motion; ``test_sign_convention`` pins it
with the spring-mass system, where the answer m x'' + k x - F is known by hand.
"""

import pytest
import sympy as sp
from sympy.physics import mechanics as me

import robodyn as rd

t = rd.t


def is_zero(expr):
    """Symbolic zero test of a scalar or a matrix: cheap rewrites first, simplify last."""
    expr = sp.Matrix(expr) if isinstance(expr, (list, sp.MatrixBase)) else sp.Matrix([expr])
    for e in expr:
        e = sp.expand(sp.expand_trig(e))
        if e != 0 and sp.trigsimp(e) != 0 and sp.simplify(e) != 0:
            return False
    return True


# -- the same systems built with sympy.physics.mechanics --------------------------------
def mechanics_spring_mass(system, damping, forcing):
    p = system.parameters
    x = system.coordinates[0]
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", x * N.x)
    P.set_vel(N, x.diff(t) * N.x)
    body = me.Particle("body", P, p["m"])
    body.potential_energy = p["k"] * x ** 2 / 2
    force = 0
    if damping:
        force += -p["c"] * x.diff(t)
    if forcing:
        force += p["F0"] * sp.cos(p["omega"] * t)
    forcelist = [(P, force * N.x)] if force != 0 else None
    return me.LagrangesMethod(me.Lagrangian(N, body), [x], forcelist=forcelist, frame=N)


def mechanics_pendulum(system, rigid_body, damping):
    p = system.parameters
    th = system.coordinates[0]
    N = me.ReferenceFrame("N")  # N.y points up
    A = N.orientnew("A", "Axis", [th, N.z])
    O = me.Point("O")
    O.set_vel(N, 0)
    arm = p["r"] if rigid_body else p["l"]
    G = O.locatenew("G", -arm * A.y)  # straight down at theta = 0
    G.v2pt_theory(O, N, A)
    if rigid_body:
        body = me.RigidBody("body", G, A, p["m"], (me.inertia(A, 0, 0, p["I"]), G))
    else:
        body = me.Particle("body", G, p["m"])
    body.potential_energy = p["m"] * p["g"] * (G.pos_from(O).dot(N.y) + arm)
    forcelist = [(A, -p["c"] * th.diff(t) * N.z)] if damping else None
    return me.LagrangesMethod(me.Lagrangian(N, body), [th], forcelist=forcelist, frame=N)


def mechanics_arm(arm):
    """The 2R arm with RigidBody links and joint friction as torques on the link frames."""
    q1, q2, m1, m2, l1, r1, r2 = arm.q1, arm.q2, arm.m1, arm.m2, arm.l1, arm.r1, arm.r2
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q1, N.z])
    B = A.orientnew("B", "Axis", [q2, A.z])
    O = me.Point("O")
    O.set_vel(N, 0)
    G1 = O.locatenew("G1", r1 * A.x)
    E = O.locatenew("E", l1 * A.x)
    G2 = E.locatenew("G2", r2 * B.x)
    G1.v2pt_theory(O, N, A)
    E.v2pt_theory(O, N, A)
    G2.v2pt_theory(E, N, B)
    link1 = me.RigidBody("link1", G1, A, m1, (me.inertia(A, 0, 0, arm.I1), G1))
    link2 = me.RigidBody("link2", G2, B, m2, (me.inertia(B, 0, 0, arm.I2), G2))
    link1.potential_energy = m1 * arm.g * G1.pos_from(O).dot(N.y)
    link2.potential_energy = m2 * arm.g * G2.pos_from(O).dot(N.y)
    # joint 1 acts between ground and link 1, joint 2 between link 1 and link 2
    tau1, tau2 = -arm.c1 * q1.diff(t), -arm.c2 * q2.diff(t)
    forcelist = [(A, (tau1 - tau2) * N.z), (B, tau2 * N.z)]
    lm = me.LagrangesMethod(me.Lagrangian(N, link1, link2), [q1, q2], forcelist=forcelist,
                            frame=N)
    lm.form_lagranges_equations()
    return lm


@pytest.fixture(scope="module")
def arm_lm(arm):
    return mechanics_arm(arm)


# -- 1-DoF models -----------------------------------------------------------------------
def test_sign_convention():
    """Both sides use d/dt dL/dqdot - dL/dq - Q: m x'' + k x - F0 cos(w t) by hand."""
    sm = rd.models.spring_mass(forcing=True)
    p, x = sm.parameters, sm.coordinates[0]
    by_hand = p["m"] * x.diff(t, 2) + p["k"] * x - p["F0"] * sp.cos(p["omega"] * t)
    lm_eom = mechanics_spring_mass(sm, False, True).form_lagranges_equations()
    assert sp.expand(lm_eom[0] - by_hand) == 0
    assert sp.expand(sm.equations_of_motion[0] - by_hand) == 0


@pytest.mark.parametrize("damping", [False, True])
@pytest.mark.parametrize("forcing", [False, True])
def test_spring_mass_agrees_with_lagranges_method(damping, forcing):
    sm = rd.models.spring_mass(damping=damping, forcing=forcing)
    lm = mechanics_spring_mass(sm, damping, forcing)
    assert is_zero(lm.form_lagranges_equations() - sm.equations_of_motion)
    assert is_zero(lm.mass_matrix - sm.mass_matrix)


@pytest.mark.parametrize("rigid_body", [False, True])
@pytest.mark.parametrize("damping", [False, True])
def test_pendulum_agrees_with_lagranges_method(rigid_body, damping):
    pend = rd.models.pendulum(rigid_body=rigid_body, damping=damping)
    lm = mechanics_pendulum(pend, rigid_body, damping)
    assert is_zero(lm.form_lagranges_equations() - pend.equations_of_motion)
    assert is_zero(lm.mass_matrix - pend.mass_matrix)
    # the forcing vector of LagrangesMethod is -(C qdot + G - Q)
    h = pend.coriolis_matrix * sp.Matrix(pend.velocities) + pend.gravity_vector - pend.forces
    assert is_zero(h + lm.forcing)


# -- a 2-DoF system built by hand -----------------------------------------------------
def test_arm_equations_agree_with_lagranges_method(arm, arm_lm):
    assert is_zero(arm_lm.form_lagranges_equations() - arm.system.equations_of_motion)


def test_arm_mass_matrix_agrees_with_lagranges_method(arm, arm_lm):
    M = arm.system.mass_matrix
    assert M.shape == (2, 2)
    assert is_zero(M - M.T)
    assert is_zero(arm_lm.mass_matrix - M)


def test_arm_split_rebuilds_the_equations(arm, arm_lm):
    s = arm.system
    qdd, qd = sp.Matrix(s.accelerations), sp.Matrix(s.velocities)
    rebuilt = s.mass_matrix * qdd + s.coriolis_matrix * qd + s.gravity_vector - s.forces
    assert is_zero(rebuilt - s.equations_of_motion)
    # C qdot + G - Q is exactly the part of the equations without accelerations
    assert is_zero(s.coriolis_matrix * qd + s.gravity_vector - s.forces + arm_lm.forcing)


def test_arm_matrices_equal_the_textbook_forms(arm):
    """Spong's 2R arm: M, C (Christoffel), G for links with centres of mass at r_i."""
    s = arm.system
    q1, q2, m1, m2, l1, r1, r2, I1, I2, g = (arm.q1, arm.q2, arm.m1, arm.m2, arm.l1, arm.r1,
                                             arm.r2, arm.I1, arm.I2, arm.g)
    qd1, qd2 = q1.diff(t), q2.diff(t)
    c2 = sp.cos(q2)
    M = sp.Matrix([[I1 + I2 + m1 * r1 ** 2 + m2 * (l1 ** 2 + r2 ** 2 + 2 * l1 * r2 * c2),
                    I2 + m2 * (r2 ** 2 + l1 * r2 * c2)],
                   [I2 + m2 * (r2 ** 2 + l1 * r2 * c2), I2 + m2 * r2 ** 2]])
    h = -m2 * l1 * r2 * sp.sin(q2)
    C = sp.Matrix([[h * qd2, h * (qd1 + qd2)], [-h * qd1, 0]])
    G = sp.Matrix([(m1 * r1 + m2 * l1) * g * sp.cos(q1) + m2 * r2 * g * sp.cos(q1 + q2),
                   m2 * r2 * g * sp.cos(q1 + q2)])
    assert is_zero(s.mass_matrix - M)
    assert is_zero(s.coriolis_matrix - C)
    assert is_zero(s.gravity_vector - G)
    assert is_zero(s.forces - sp.Matrix([-arm.c1 * qd1, -arm.c2 * qd2]))
    energy = (sp.Matrix([qd1, qd2]).T * M * sp.Matrix([qd1, qd2]))[0] / 2 \
        + m1 * g * r1 * sp.sin(q1) + m2 * g * (l1 * sp.sin(q1) + r2 * sp.sin(q1 + q2))
    assert is_zero(s.energy - energy)


def test_arm_Mdot_minus_2C_is_skew_symmetric(arm):
    s = arm.system
    N = s.mass_matrix.diff(t) - 2 * s.coriolis_matrix
    assert not is_zero(N)  # the property is not a triviality here
    assert is_zero(N + N.T)


def test_arm_gravity_vector_and_energy(arm):
    s = arm.system
    assert is_zero(s.gravity_vector - sp.Matrix([arm.V.diff(q) for q in s.coordinates]))
    assert is_zero(s.energy - (arm.T + arm.V))
    assert is_zero(s.lagrangian - (arm.T - arm.V))


def test_arm_christoffel_symbols_are_symmetric_in_the_last_two_indices(arm):
    gam = arm.system.christoffel_symbols
    for k in range(2):
        for i in range(2):
            for j in range(2):
                assert is_zero(gam[k][i][j] - gam[k][j][i])


def test_power_balance():
    """dE/dt = qdot . Q along the motion (no actuator): the energy theorem, symbolically."""
    for system in [rd.models.pendulum(rigid_body=True, damping=True),
                   rd.models.spring_mass(damping=True)]:
        qd, qdd = system.velocities[0], system.accelerations[0]
        # the acceleration that the equation of motion gives (tau = 0)
        acc = sp.solve(system.equations_of_motion[0], qdd)[0]
        dE = system.energy.diff(t).subs(qdd, acc)
        assert is_zero(dE - qd * system.forces[0]), system.name


# -- the derivation display -----------------------------------------------------------
@pytest.mark.parametrize("make", [rd.models.spring_mass,
                                  lambda: rd.models.pendulum(rigid_body=True, damping=True)])
def test_derivation_steps_are_consistent(make):
    system = make()
    d = system.derivation()
    names = [name for name, _ in d.steps]
    assert names == ["L", "dL/dqdot", "d/dt dL/dqdot", "dL/dq", "Q", "result"]
    L = system.kinetic - system.potential
    assert is_zero(d["L"] - L)
    assert is_zero(d["dL/dqdot"] - sp.Matrix([L.diff(v) for v in system.velocities]))
    assert is_zero(d["d/dt dL/dqdot"] - d["dL/dqdot"].diff(t))
    assert is_zero(d["dL/dq"] - sp.Matrix([L.diff(q) for q in system.coordinates]))
    assert d["Q"] == system.forces
    assert is_zero(d["d/dt dL/dqdot"] - d["dL/dq"] - d["Q"] - d["result"])
    assert d["result"] == system.equations_of_motion
    with pytest.raises(KeyError, match="no step"):
        d["nonsense"]


def test_derivation_latex_and_repr():
    pend = rd.models.pendulum(damping=True)
    latex = pend.derivation()._repr_latex_()
    assert isinstance(latex, str)
    assert latex.startswith("$$") and latex.endswith("$$")
    assert r"\begin{aligned}" in latex and r"\frac{d}{dt}" in latex
    assert "Q_" in latex  # the damping force is shown
    assert "result:" in repr(pend.derivation())
    assert "theta" in repr(pend) and "m, l, g, c" in repr(pend)


def test_arm_derivation_result(arm):
    d = arm.system.derivation()
    assert d["result"] == arm.system.equations_of_motion
    assert d._repr_latex_().startswith("$$")


# -- construction ---------------------------------------------------------------------
def test_parameters_default_to_sorted_free_symbols():
    x = rd.dynamicsymbols("x")
    k, m, a = sp.symbols("k m a", positive=True)
    s = rd.LagrangianSystem([x], m * x.diff(t) ** 2 / 2, k * x ** 2 / 2 + a * x)
    assert list(s.parameters) == ["a", "k", "m"]
    assert s.parameters["m"] is m
    s2 = rd.LagrangianSystem(x, m * x.diff(t) ** 2 / 2, k * x ** 2 / 2 + a * x,
                             parameters={"m": m, "k": k, "a": a})
    assert list(s2.parameters) == ["m", "k", "a"]
    assert s2.coordinates == [x] and s2.n == 1


def test_single_force_for_one_coordinate_and_matrix_forces():
    x = rd.dynamicsymbols("x")
    m, c = sp.symbols("m c", positive=True)
    a = rd.LagrangianSystem([x], m * x.diff(t) ** 2 / 2, 0, forces=-c * x.diff(t))
    b = rd.LagrangianSystem([x], m * x.diff(t) ** 2 / 2, 0, forces=sp.Matrix([-c * x.diff(t)]))
    expected = m * x.diff(t, 2) + c * x.diff(t)
    assert is_zero(a.equations_of_motion[0] - expected)
    assert is_zero(b.equations_of_motion[0] - expected)


def test_coordinates_made_by_hand_with_function_of_t():
    x = sp.Function("x")(t)
    m, k = sp.symbols("m k", positive=True)
    s = rd.LagrangianSystem([x], m * x.diff(t) ** 2 / 2, k * x ** 2 / 2)
    assert is_zero(s.equations_of_motion[0] - (m * x.diff(t, 2) + k * x))


def test_the_tidy_up_skips_trigsimp_only_where_trigsimp_changes_nothing():
    """_tidy leaves out trigsimp where no identity can apply: on random sums of angle
    functions, whenever it does, trigsimp would have given the same expression."""
    import random

    from robodyn.lagrange import _tidy, _trig_identity_may_apply

    q1, q2 = rd.dynamicsymbols("q1 q2")
    a, b = sp.symbols("a b", positive=True)
    qd1, qd2 = q1.diff(t), q2.diff(t)
    angles = [sp.sin(q1), sp.cos(q1), sp.cos(q2), sp.sin(q2), sp.sin(q1 + q2), sp.cos(2 * q1),
              sp.sin(q1 - q2), sp.tan(q1), sp.sin(a), sp.cos(a), sp.sinh(q2), 1]
    others = [a, b, qd1, qd1 ** 2, a * b, qd1 * qd2, 1, q1, sp.exp(-a * t)]
    rng, skipped = random.Random(7), 0
    while skipped < 60:
        e = sp.expand(sp.Add(*(rng.choice([-3, -1, 1, 2, sp.Rational(1, 2)]) * rng.choice(others)
                               * rng.choice(angles) for _ in range(rng.randint(1, 5)))))
        if not _trig_identity_may_apply(e):
            skipped += 1
            assert sp.factor_terms(sp.trigsimp(e)) == sp.factor_terms(e), e
    # where an identity applies, the test says so (and trigsimp runs)
    for e in (sp.sin(q1) ** 2 + sp.cos(q1) ** 2, sp.sin(q1) * sp.cos(q2), 1 / sp.cos(q1),
              sp.cos(2 * q1), sp.sin(q1 - q2) + sp.sin(q1 + q2), a * sp.sin(q1) + a * sp.cos(q1),
              sp.cosh(q1) ** 2, sp.sqrt(1 - sp.sin(q1) ** 2)):
        assert _trig_identity_may_apply(e), e
    assert sp.simplify(_tidy(sp.sin(q1) ** 2 * qd1 + sp.cos(q1) ** 2 * qd1) - qd1) == 0
    assert _tidy(sp.sin(q1) ** 2 * qd1 + sp.cos(q1) ** 2 * qd1) == qd1
