"""The ready-made models: textbook closed forms of their equations, and their options."""

import pytest
import sympy as sp

import robodyn as rd

t = rd.t


def is_zero(expr):
    expr = sp.Matrix(expr) if isinstance(expr, (list, sp.MatrixBase)) else sp.Matrix([expr])
    return all(sp.simplify(sp.expand(e)) == 0 for e in expr)


def symbols_of(system, names):
    assert list(system.parameters) == names.split()
    return [system.parameters[n] for n in names.split()]


def test_spring_mass_default_is_undamped():
    sm = rd.models.spring_mass()
    m, k = symbols_of(sm, "m k")
    x = rd.dynamicsymbols("x")
    assert sm.coordinates == [x]
    assert sm.forces == sp.Matrix([0])
    assert is_zero(sm.equations_of_motion[0] - (m * x.diff(t, 2) + k * x))
    assert is_zero(sm.mass_matrix - sp.Matrix([[m]]))
    assert sm.coriolis_matrix == sp.Matrix([[0]])
    assert is_zero(sm.gravity_vector[0] - k * x)
    assert is_zero(sm.energy - (m * x.diff(t) ** 2 / 2 + k * x ** 2 / 2))
    assert is_zero(sm.lagrangian - (m * x.diff(t) ** 2 / 2 - k * x ** 2 / 2))


def test_spring_mass_damped():
    sm = rd.models.spring_mass(damping=True)
    m, k, c = symbols_of(sm, "m k c")
    x = rd.dynamicsymbols("x")
    assert is_zero(sm.equations_of_motion[0] - (m * x.diff(t, 2) + c * x.diff(t) + k * x))
    assert is_zero(sm.forces[0] + c * x.diff(t))
    assert "damped" in sm.name


def test_spring_mass_forced():
    sm = rd.models.spring_mass(forcing=True)
    m, k, F0, w = symbols_of(sm, "m k F0 omega")
    x = rd.dynamicsymbols("x")
    assert is_zero(sm.equations_of_motion[0]
                   - (m * x.diff(t, 2) + k * x - F0 * sp.cos(w * t)))


def test_spring_mass_damped_and_forced():
    sm = rd.models.spring_mass(damping=True, forcing=True)
    m, k, c, F0, w = symbols_of(sm, "m k c F0 omega")
    x = rd.dynamicsymbols("x")
    assert is_zero(sm.equations_of_motion[0]
                   - (m * x.diff(t, 2) + c * x.diff(t) + k * x - F0 * sp.cos(w * t)))


def test_point_pendulum():
    pend = rd.models.pendulum()
    m, l, g = symbols_of(pend, "m l g")
    th = rd.dynamicsymbols("theta")
    assert pend.coordinates == [th]
    assert is_zero(pend.equations_of_motion[0]
                   - (m * l ** 2 * th.diff(t, 2) + m * g * l * sp.sin(th)))
    assert is_zero(pend.mass_matrix[0] - m * l ** 2)
    assert is_zero(pend.gravity_vector[0] - m * g * l * sp.sin(th))
    # zero potential energy at the bottom, m g l at the horizontal
    assert pend.potential.subs(th, 0) == 0
    assert is_zero(pend.potential.subs(th, sp.pi / 2) - m * g * l)


def test_damped_point_pendulum():
    pend = rd.models.pendulum(damping=True)
    m, l, g, c = symbols_of(pend, "m l g c")
    th = rd.dynamicsymbols("theta")
    assert is_zero(pend.equations_of_motion[0]
                   - (m * l ** 2 * th.diff(t, 2) + m * g * l * sp.sin(th) + c * th.diff(t)))
    assert pend.name == "the damped pendulum"


@pytest.mark.parametrize("damping", [False, True])
def test_rigid_body_pendulum(damping):
    pend = rd.models.pendulum(rigid_body=True, damping=damping)
    names = "m r I g c" if damping else "m r I g"
    params = symbols_of(pend, names)
    m, r, inertia, g = params[:4]
    th = rd.dynamicsymbols("theta")
    expected = (inertia + m * r ** 2) * th.diff(t, 2) + m * g * r * sp.sin(th)
    if damping:
        expected += params[4] * th.diff(t)
    assert is_zero(pend.equations_of_motion[0] - expected)
    assert is_zero(pend.mass_matrix[0] - (inertia + m * r ** 2))  # parallel-axis theorem


def test_rigid_body_pendulum_reduces_to_the_point_mass():
    rigid, point = rd.models.pendulum(rigid_body=True), rd.models.pendulum()
    rp, pp = rigid.parameters, point.parameters
    reduced = rigid.equations_of_motion[0].subs({rp["I"]: 0, rp["r"]: pp["l"]})
    assert is_zero(reduced - point.equations_of_motion[0])


def test_small_angle_frequency():
    """Linearized about the bottom, the pendulum is theta'' + (g/l) theta = 0."""
    pend = rd.models.pendulum()
    m, l, g = symbols_of(pend, "m l g")
    th = pend.coordinates[0]
    eps = sp.Symbol("eps")
    eom = pend.equations_of_motion[0].subs(th, eps * th).doit()
    linear = sp.series(eom, eps, 0, 2).removeO().coeff(eps)
    assert is_zero(linear / (m * l ** 2) - (th.diff(t, 2) + g / l * th))


def test_parameter_assumptions_allow_the_physical_values():
    """Masses, lengths and g are positive; damping may be zero; the force amplitude any sign."""
    p = rd.models.spring_mass(damping=True, forcing=True).parameters
    assert p["m"].is_positive and p["k"].is_positive and p["omega"].is_positive
    assert p["c"].is_nonnegative and not p["c"].is_positive
    assert p["F0"].is_real and p["F0"].is_positive is None


@pytest.mark.parametrize("make", [rd.models.spring_mass, rd.models.pendulum])
def test_models_are_independent_instances(make):
    a, b = make(), make()
    assert a is not b
    assert a.equations_of_motion == b.equations_of_motion
