"""Bad input raises ValueError or TypeError with a message that names the argument."""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd

t = rd.t
PEND = {"m": 1.0, "l": 1.0, "g": 9.81}
x = rd.dynamicsymbols("x")
m, k = sp.symbols("m k", positive=True)
T_X, V_X = m * x.diff(t) ** 2 / 2, k * x ** 2 / 2


@pytest.fixture(scope="module")
def pend():
    return rd.models.pendulum()


def sim(system, q0=(0.5,), qd0=(0.0,), t_span=(0, 0.1), **kw):
    kw.setdefault("params", PEND)
    return rd.simulate(system, q0, qd0, t_span, **kw)


# -- simulate -------------------------------------------------------------------------
def test_q0_of_the_wrong_length(pend):
    with pytest.raises(ValueError, match=r"^q0 has 3 entries but the pendulum has 1 coordinate$"):
        sim(pend, q0=[0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match=r"qd0 has 2 entries but the pendulum has 1"):
        sim(pend, qd0=[0.0, 0.0])


def test_q0_of_the_wrong_length_for_two_coordinates(arm, arm_params):
    with pytest.raises(ValueError, match=r"q0 has 3 entries but the 2R arm has 2 coordinates"):
        rd.simulate(arm.system, [0, 0, 0], [0, 0], (0, 1), params=arm_params)
    with pytest.raises(ValueError, match=r"q0 and qd0 must be single states"):
        rd.simulate(arm.system, np.zeros((4, 2)), [0, 0], (0, 1), params=arm_params)


@pytest.mark.parametrize("q0, what", [([np.nan], "q0"), ([np.inf], "q0")])
def test_nan_in_the_initial_state(pend, q0, what):
    with pytest.raises(ValueError, match=rf"^{what} contains a NaN or infinite value"):
        sim(pend, q0=q0)
    with pytest.raises(ValueError, match=r"^qd0 contains a NaN"):
        sim(pend, qd0=q0)


@pytest.mark.parametrize("q0", [["a"], [None], "x", [[1.0], [2.0]], np.zeros((1, 1, 1))])
def test_q0_that_is_not_numbers(pend, q0):
    with pytest.raises((TypeError, ValueError), match=r"^q0"):
        sim(pend, q0=q0)


def test_decreasing_or_empty_t_span(pend):
    with pytest.raises(ValueError, match=r"^t_span must increase \(t1 > t0\), got \(1, 0\)"):
        sim(pend, t_span=(1, 0))
    with pytest.raises(ValueError, match=r"^t_span must increase"):
        sim(pend, t_span=(2, 2))


@pytest.mark.parametrize("t_span", [5, (0, 1, 2), (1,), None, [[0, 1]]])
def test_t_span_not_a_pair(pend, t_span):
    with pytest.raises((TypeError, ValueError), match=r"^t_span"):
        sim(pend, t_span=t_span)


@pytest.mark.parametrize("t_span, which", [(("a", 1), r"t_span\[0\]"),
                                           ((0, np.inf), r"t_span\[1\]"),
                                           ((0, np.nan), r"t_span\[1\]")])
def test_t_span_entries_not_finite_numbers(pend, t_span, which):
    with pytest.raises((TypeError, ValueError), match=rf"^{which} must be"):
        sim(pend, t_span=t_span)


def test_unknown_parameter_name(pend):
    with pytest.raises(ValueError, match=r"^params has unknown name 'k'; the parameters of "
                                         r"the pendulum are m, l, g"):
        sim(pend, params={**PEND, "k": 2.0})
    with pytest.raises(ValueError, match=r"^params has unknown names 'a', 'b'"):
        sim(pend, params={**PEND, "a": 1, "b": 2})


def test_missing_parameter(pend):
    with pytest.raises(ValueError, match=r"^params is missing 'g'; the pendulum needs m, l, g"):
        sim(pend, params={"m": 1.0, "l": 1.0})
    with pytest.raises(ValueError, match=r"^params is missing 'm', 'l', 'g'"):
        sim(pend, params=None)


@pytest.mark.parametrize("value", ["heavy", None, [1.0], 1 + 2j, True, sp.Symbol("z")])
def test_non_numeric_parameter_value(pend, value):
    with pytest.raises(TypeError, match=r"^params\['m'\] must be a real number"):
        sim(pend, params={**PEND, "m": value})


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_non_finite_parameter_value(pend, value):
    with pytest.raises(ValueError, match=r"^params\['l'\] must be finite"):
        sim(pend, params={**PEND, "l": value})


def test_negative_value_for_a_positive_parameter(pend):
    with pytest.raises(ValueError, match=r"^params\['l'\] must not be negative, got -1.0"):
        sim(pend, params={**PEND, "l": -1.0})


def test_zero_length_pendulum_is_refused_for_its_singular_mass_matrix(pend):
    # l = 0 passes the parameter check (zero is allowed where physics allows it) but
    # leaves M = m l² = 0: simulate refuses it there, and says why
    with pytest.raises(ValueError, match=r"^M\(q0\) of the pendulum is not positive definite"):
        sim(pend, params={**PEND, "l": 0})


def test_negative_damping():
    with pytest.raises(ValueError, match=r"^params\['c'\] must not be negative, got -0.1"):
        sim(rd.models.pendulum(damping=True), params={**PEND, "c": -0.1})


def test_params_not_a_dict_or_bad_keys(pend):
    with pytest.raises(TypeError, match=r"^params must be a dict"):
        sim(pend, params=[1.0, 1.0, 9.81])
    with pytest.raises(TypeError, match=r"^params keys must be parameter names"):
        sim(pend, params={1: 1.0, "l": 1.0, "g": 9.81})


def test_tau_function_returning_the_wrong_length(pend):
    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) must return 1 number, "
                                         r"returned shape \(2,\)"):
        sim(pend, tau=lambda time, q, qd: [1.0, 2.0])


def test_tau_function_changing_its_length_later(pend):
    def tau(time, q, qd):
        return [0.0] if time < 0.05 else [0.0, 0.0]

    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) must return 1 number, "
                                         r"returned shape \(2,\) at t = "):
        sim(pend, tau=tau)


def test_tau_function_that_raises(pend):
    def tau(time, q, qd):
        return [1.0 / 0.0]

    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) raised ZeroDivisionError: "
                                         r"float division by zero when called at t = 0"):
        sim(pend, tau=tau)


def test_tau_function_with_the_wrong_signature(pend):
    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) raised TypeError"):
        sim(pend, tau=lambda time: [0.0])


@pytest.mark.parametrize("tau, error, text", [
    ([1.0, 2.0], ValueError, r"^tau has 2 entries but the pendulum has 1 coordinate$"),
    ("x", TypeError, r"^tau must be a list of 1 real number, got 'x'"),
    ([np.nan], ValueError, r"^tau contains a NaN"),
    (np.zeros((3, 1)), ValueError, r"^tau must be 1 number or a function"),
])
def test_constant_tau_that_is_wrong(pend, tau, error, text):
    with pytest.raises(error, match=text):
        sim(pend, tau=tau)


@pytest.mark.parametrize("system", ["pendulum", None, 3, sp.Symbol("x")])
def test_wrong_system_type_for_simulate(system):
    with pytest.raises(TypeError, match=r"^system must be a LagrangianSystem or a NumericModel"
                                        rf", got {type(system).__name__}"):
        sim(system)


def test_params_given_with_a_numeric_model(pend):
    num = pend.numeric(PEND)
    with pytest.raises(ValueError, match=r"^params must be None when system is a "
                                         r"NumericModel"):
        sim(num, params=PEND)
    sim(num, params=None)  # fine without


@pytest.mark.parametrize("t_eval", [[0.05, 0.01], [0.0, 0.2], [-0.1, 0.05], [0.0, 0.0]])
def test_t_eval_outside_or_not_increasing(pend, t_eval):
    with pytest.raises(ValueError, match=r"^t_eval must increase and lie inside t_span"):
        sim(pend, t_eval=t_eval)


@pytest.mark.parametrize("t_eval", [[], [[0.0, 0.1]]])
def test_t_eval_of_the_wrong_shape(pend, t_eval):
    with pytest.raises(ValueError, match=r"^t_eval must be a 1-D array"):
        sim(pend, t_eval=t_eval)


@pytest.mark.parametrize("name", ["rtol", "atol"])
def test_bad_tolerances(pend, name):
    with pytest.raises(ValueError, match=rf"^{name} must be positive"):
        sim(pend, **{name: -1e-3})
    with pytest.raises(TypeError, match=rf"^{name} must be a real number"):
        sim(pend, **{name: "tight"})


# -- LagrangianSystem -----------------------------------------------------------------
@pytest.mark.parametrize("coordinates", [[sp.Symbol("x")], [sp.sin(t)], [x.diff(t)],
                                         [sp.Function("x")(t, sp.Symbol("s"))],
                                         [sp.Function("x")(sp.Symbol("tau"))], ["x"], [1]])
def test_coordinates_not_functions_of_time(coordinates):
    with pytest.raises(TypeError, match=r"^coordinates\[0\] must be a function of time t "
                                        r"made with dynamicsymbols"):
        rd.LagrangianSystem(coordinates, T_X, V_X)


@pytest.mark.parametrize("coordinates", [[], None, "x", 3])
def test_coordinates_not_a_list(coordinates):
    with pytest.raises(TypeError, match=r"^coordinates must be a non-empty list"):
        rd.LagrangianSystem(coordinates, T_X, V_X)


def test_repeated_coordinate():
    with pytest.raises(ValueError, match=r"^coordinates has a repeated entry"):
        rd.LagrangianSystem([x, x], T_X, V_X)


@pytest.mark.parametrize("kinetic, text", [
    ("m*x'**2/2", r"^kinetic must be a sympy expression, got the string"),
    (None, r"^kinetic must be a sympy expression, got NoneType"),
    (lambda: 0, r"^kinetic must be a sympy expression, got function"),
    ([T_X], r"^kinetic must be a scalar expression, got list"),
    (sp.Matrix([T_X]), r"^kinetic must be a scalar expression"),
    (sp.Eq(sp.Symbol("T"), T_X), r"^kinetic must be an expression, not an equation"),
])
def test_kinetic_not_an_expression(kinetic, text):
    with pytest.raises(TypeError, match=text):
        rd.LagrangianSystem([x], kinetic, V_X)


def test_potential_not_an_expression_or_not_finite():
    with pytest.raises(TypeError, match=r"^potential must be a sympy expression"):
        rd.LagrangianSystem([x], T_X, "k*x**2/2")
    with pytest.raises(ValueError, match=r"^potential is not finite"):
        rd.LagrangianSystem([x], T_X, sp.zoo * x)


def test_potential_depending_on_velocities():
    with pytest.raises(ValueError, match=r"^potential must depend on the coordinates only"):
        rd.LagrangianSystem([x], T_X, V_X + x.diff(t))


def test_kinetic_not_quadratic_in_the_velocities():
    with pytest.raises(ValueError, match=r"^kinetic must be quadratic in the velocities"):
        _ = rd.LagrangianSystem([x], x.diff(t) ** 4, V_X).mass_matrix
    with pytest.raises(ValueError, match=r"^kinetic must be a quadratic form"):
        _ = rd.LagrangianSystem([x], T_X + m * x.diff(t), V_X).mass_matrix


@pytest.mark.parametrize("forces", [[0, 0], [], (1, 2, 3)])
def test_forces_of_the_wrong_length(forces):
    with pytest.raises(ValueError, match=rf"^forces has {len(forces)} entries but the system "
                                         r"has 1 coordinates"):
        rd.LagrangianSystem([x], T_X, V_X, forces=forces)


def test_forces_of_the_wrong_kind():
    with pytest.raises(TypeError, match=r"^forces must be a list with one generalized force "
                                        r"per coordinate, got str"):
        rd.LagrangianSystem([x], T_X, V_X, forces="-c*x'")
    with pytest.raises(TypeError, match=r"^forces\[1\] must be a sympy expression"):
        q1, q2 = rd.dynamicsymbols("q1 q2")
        rd.LagrangianSystem([q1, q2], T_X.subs(x, q1) + T_X.subs(x, q2), 0, forces=[0, "f"])


def test_forces_depending_on_an_acceleration():
    with pytest.raises(ValueError, match=r"^forces\[0\] depends on an acceleration"):
        rd.LagrangianSystem([x], T_X, V_X, forces=[-0.1 * x.diff(t, 2)])


def test_two_symbols_with_one_name():
    """Symbol('m') in T and Symbol('m', positive=True) in V would be two parameters 'm'."""
    with pytest.raises(ValueError, match=r"^the energies or forces use two different symbols "
                                         r"named 'm'"):
        rd.LagrangianSystem([x], sp.Symbol("m") * x.diff(t) ** 2 / 2, m * x ** 2 / 2)


def test_parameters_argument_checked():
    with pytest.raises(ValueError, match=r"^parameters does not list k, which the energies"):
        rd.LagrangianSystem([x], T_X, V_X, parameters=[m])
    with pytest.raises(TypeError, match=r"^parameters must hold sympy Symbols, got 'm'"):
        rd.LagrangianSystem([x], T_X, V_X, parameters=["m", "k"])
    with pytest.raises(TypeError, match=r"^parameters must be a list"):
        rd.LagrangianSystem([x], T_X, V_X, parameters="m k")


def test_parameters_keys_must_be_the_symbol_names():
    # the keys used to be ignored: {'mass': m} gave sys.parameters {'m': m}
    with pytest.raises(ValueError, match=r"^parameters has the key 'mass' for the symbol m: "
                                         r"each key must be its symbol's name \('m'\)"):
        rd.LagrangianSystem([x], T_X, V_X, parameters={"mass": m, "k": k})
    with pytest.raises(ValueError, match=r"^parameters lists the name 'm' twice"):
        rd.LagrangianSystem([x], T_X, V_X, parameters=[m, k, m])
    with pytest.raises(ValueError, match=r"^parameters lists the name 'm' twice"):
        rd.LagrangianSystem([x], T_X, V_X, parameters=[m, k, sp.Symbol("m")])
    assert list(rd.LagrangianSystem([x], T_X, V_X, parameters={"k": k, "m": m}).parameters) \
        == ["k", "m"]


def test_functions_of_time_that_are_not_coordinates():
    arm = rd.models.planar_arm(2)
    th1, th2 = arm.coordinates
    # theta2(t) used to pass as a given function; mass_matrix then blamed the form of T
    with pytest.raises(ValueError, match=r"^kinetic uses theta2\(t\), which is not among the "
                                         r"coordinates \[theta1\(t\)\] of the system: add it"):
        rd.LagrangianSystem([th1], arm.kinetic, arm.potential)
    y = rd.dynamicsymbols("y")
    with pytest.raises(ValueError, match=r"^potential uses y\(t\), which is not among"):
        rd.LagrangianSystem([x], T_X, V_X + k * y ** 2)
    with pytest.raises(ValueError, match=r"^kinetic uses y\(t\)"):  # through a rate only
        rd.LagrangianSystem([x], T_X + m * y.diff(t) ** 2, V_X)
    u = sp.Function("u")(t)
    with pytest.raises(ValueError, match=r"^forces\[0\] uses u\(t\), which is not among the "
                                         r"coordinates \[x\(t\)\].*expression in t such as"):
        rd.LagrangianSystem([x], T_X, V_X, forces=[u])
    with pytest.raises(ValueError, match=r"involves y, which is not one of the coordinates"):
        rd.LagrangianSystem([x, rd.dynamicsymbols("z")], T_X, V_X, constraints=[x - y])


def test_allowed_functions_of_time():
    # a prescribed force as an expression in t, and a generic potential V(x) on paper
    forced = rd.LagrangianSystem([x], T_X, V_X, forces=[sp.sin(t)])
    tr = rd.simulate(forced, [0.0], [0.0], (0, 0.5), params={"m": 1.0, "k": 1.0})
    # x'' + x = sin t from rest: x = (sin t - t cos t)/2
    assert tr.q[-1, 0] == pytest.approx((np.sin(0.5) - 0.5 * np.cos(0.5)) / 2, abs=1e-8)
    generic = rd.LagrangianSystem([x], T_X, sp.Function("V")(x))
    assert generic.equations_of_motion[0].has(sp.Function("V"))


@pytest.mark.parametrize("where", ["kinetic", "potential"])
def test_explicit_time_in_the_energies(where):
    # once refused (the numeric model failed with "NameError: name 'time' is not defined"),
    # now supported (tests/test_rheonomic.py): q̈ at a given time is that of the equation
    # m (1 + sin t) ẍ + m cos t ẋ + k x = 0, or m ẍ + k (1 + sin t) x = 0
    T, V = (T_X * (1 + sp.sin(t)), V_X) if where == "kinetic" else (T_X, V_X * (1 + sp.sin(t)))
    num = rd.LagrangianSystem([x], T, V).numeric({"m": 2.0, "k": 3.0})
    time, q, v = 0.7, 0.4, -0.9
    s = np.sin(time)
    expected = -(2.0 * np.cos(time) * v + 3.0 * q) / (2.0 * (1 + s)) if where == "kinetic" \
        else -3.0 * (1 + s) * q / 2.0
    assert num.forward_dynamics([q], [v], t=time)[0] == pytest.approx(expected, rel=1e-12)


def test_as_many_constraints_as_coordinates():
    # constraints are supported since lecture 5 (tests/test_constraints.py); one per
    # coordinate would leave nothing to move
    with pytest.raises(ValueError, match=r"^constraints has 1 entries but the system has 1 "
                                         r"coordinates"):
        rd.LagrangianSystem([x], T_X, V_X, constraints=[x])


# -- models ---------------------------------------------------------------------------
@pytest.mark.parametrize("make, option", [(rd.models.pendulum, "damping"),
                                          (rd.models.pendulum, "rigid_body"),
                                          (rd.models.spring_mass, "damping"),
                                          (rd.models.spring_mass, "forcing")])
@pytest.mark.parametrize("value", [1, "yes", None])
def test_non_bool_model_options(make, option, value):
    with pytest.raises(TypeError, match=rf"^{option} must be True or False, got"):
        make(**{option: value})


# -- NumericModel ---------------------------------------------------------------------
def test_numeric_model_checks_its_states(pend):
    num = pend.numeric(PEND)
    with pytest.raises(ValueError, match=r"^q has 2 entries but the pendulum has 1 coordinate$"):
        num.mass_matrix([0.1, 0.2])
    with pytest.raises(ValueError, match=r"^qd contains a NaN"):
        num.energy([0.1], [np.nan])
    with pytest.raises(ValueError, match=r"^q must have shape \(1,\) or \(samples, 1\)"):
        num.gravity_vector(np.zeros((2, 2, 1)))
    with pytest.raises(ValueError, match=r"^the sample axes differ: q \(3, 1\), qd \(4, 1\)"):
        num.inverse_dynamics(np.zeros((3, 1)), np.zeros((4, 1)), [0.0])
    with pytest.raises(ValueError, match=r"^t must be a number or have one entry per sample"):
        num.bias(np.zeros((3, 1)), np.zeros((3, 1)), t=[0.0, 1.0])
    with pytest.raises(TypeError, match=r"^tau must be a list of 1 real number, got .up."):
        num.forward_dynamics([0.0], [0.0], "up")


# -- closed forms given to LagrangianSystem ---------------------------------------------
def test_closed_forms_must_agree_with_the_energies():
    # each used to be taken as given, so the dynamics disagreed with the energy
    with pytest.raises(ValueError, match=r"^mass_matrix\[0, 0\] does not agree with the "
                                         r"energies of the system: it must equal ∂²T"):
        rd.LagrangianSystem([x], T_X, V_X, mass_matrix=[[2 * m]])
    with pytest.raises(ValueError, match=r"^\(coriolis_matrix q̇\)\[0\] does not agree"):
        rd.LagrangianSystem([x], T_X, V_X, coriolis_matrix=[[m * x.diff(t)]])  # no M given
    with pytest.raises(ValueError, match=r"^gravity_vector\[0\] does not agree"):
        rd.LagrangianSystem([x], T_X, V_X, gravity_vector=[2 * k * x])
    arm = rd.models.planar_arm(2)
    C = arm.coriolis_matrix.copy()
    C[1, 0] = 0
    with pytest.raises(ValueError, match=r"^\(coriolis_matrix q̇\)\[1\] does not agree with "
                                         r"the energies of the system"):
        rd.LagrangianSystem(arm.coordinates, arm.kinetic, arm.potential,
                            mass_matrix=arm.mass_matrix, coriolis_matrix=C)
    M = arm.mass_matrix.copy()
    M[0, 1] = M[1, 0] = M[0, 1] + arm.parameters["m1"]
    with pytest.raises(ValueError, match=r"^mass_matrix\[0, 1\] does not agree"):
        rd.LagrangianSystem(arm.coordinates, arm.kinetic, arm.potential, mass_matrix=M)
    # the right ones pass, with or without the others
    ok = rd.LagrangianSystem(arm.coordinates, arm.kinetic, arm.potential,
                             coriolis_matrix=arm.coriolis_matrix,
                             gravity_vector=arm.gravity_vector)
    assert ok.coriolis_matrix == arm.coriolis_matrix


def test_closed_forms_type_and_shape():
    with pytest.raises(TypeError, match=r"^mass_matrix must be a sympy Matrix or a nested list "
                                        r"of shape \(1, 1\), got str"):
        rd.LagrangianSystem([x], T_X, V_X, mass_matrix="M")
    with pytest.raises(TypeError, match=r"^coriolis_matrix must be a sympy Matrix"):
        rd.LagrangianSystem([x], T_X, V_X, coriolis_matrix=[[m], [k, m]])
    with pytest.raises(ValueError, match=r"^mass_matrix must have shape \(1, 1\), got \(1, 2\)"):
        rd.LagrangianSystem([x], T_X, V_X, mass_matrix=[[m, m]])
    with pytest.raises(ValueError, match=r"^mass_matrix\[0, 0\] uses M0, which is neither a "
                                         r"coordinate nor a parameter"):
        rd.LagrangianSystem([x], T_X, V_X, mass_matrix=[[sp.Symbol("M0")]])
    with pytest.raises(ValueError, match=r"^kinetic must be a quadratic form"):
        rd.LagrangianSystem([x], T_X + m * x.diff(t), V_X, mass_matrix=[[m]])


# -- simulate: what tau returns or raises, at any time --------------------------------
CART = {"m": 1.0, "l": 1.0, "g": 9.81}


def nan_after(t_nan, n):
    return lambda time, q, qd: [np.nan if time > t_nan else 0.0] + [0.0] * (n - 1)


@pytest.mark.parametrize("method", ["DOP853", "LSODA", "odeint"])
@pytest.mark.parametrize("t_nan", [-1.0, 0.5])  # from the start, or later
def test_tau_returning_nan_is_named_with_its_time(arm, arm_params, method, t_nan):
    # before: IndexError (sol.t[-1] of an empty solution), scipy's RuntimeError, or
    # "q contains a NaN" with the whole array
    when = "0" if t_nan < 0 else r"0\.5"
    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) returned a NaN or infinite value "
                                         rf"\[nan, 0\.0\] at t = {when}"):
        rd.simulate(arm.system, [0.0, 0.0], [0.0, 0.0], (0, 1), params=arm_params,
                    tau=nan_after(t_nan, 2), method=method)


@pytest.mark.parametrize("t_nan", [-1.0, 0.5])
def test_tau_returning_nan_on_a_constrained_system_ends(t_nan):
    # before: the integrator shrank its step for ever
    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) returned a NaN or infinite value"):
        rd.simulate(rd.models.cartesian_pendulum(), [0.0, -1.0], [0.0, 0.0], (0, 1),
                    params=CART, tau=nan_after(t_nan, 2))


@pytest.mark.parametrize("system, q0, params", [
    ("pendulum", [0.5], PEND), ("cartesian_pendulum", [0.0, -1.0], CART)])
@pytest.mark.parametrize("method", ["DOP853", "odeint"])
def test_tau_raising_later_is_reported_as_at_the_start(system, q0, params, method):
    def tau(time, q, qd):
        return [1.0 / 0.0 if time > 0.05 else 0.0] + [0.0] * (len(q) - 1)

    with pytest.raises(ValueError, match=r"^tau\(t, q, qd\) raised ZeroDivisionError: float "
                                         r"division by zero when called at t = 0\.0[5-9]") as info:
        rd.simulate(getattr(rd.models, system)(), q0, [0.0] * len(q0), (0, 0.1),
                    params=params, tau=tau, method=method)
    assert isinstance(info.value.__cause__, ZeroDivisionError)


def test_tau_returning_text_later_is_a_type_error(pend):
    with pytest.raises(TypeError, match=r"^tau\(t, q, qd\) must return numbers, returned "
                                        r"\['up'\] at t = 0\.0[5-9]"):
        sim(pend, tau=lambda time, q, qd: ["up"] if time > 0.05 else [0.0])


@pytest.mark.parametrize("t_eval, error, text", [
    ([0.0, np.nan], ValueError, r"^t_eval contains a NaN or infinite value: t_eval\[1\] = nan"),
    ("abc", TypeError, r"^t_eval must be a 1-D array of increasing times, got 'abc'"),
])
def test_t_eval_not_finite_numbers(pend, t_eval, error, text):
    with pytest.raises(error, match=text):  # before: 1 sample, or numpy's message
        sim(pend, t_eval=t_eval)


m_free = sp.Symbol("m")  # no sign declared: params may bind it to 0 or -1


@pytest.mark.parametrize("kinetic, params", [
    (0 * x, {"k": 1.0}),                                     # before: ZeroDivisionError
    (m_free * x.diff(t) ** 2 / 2, {"m": 0.0, "k": 1.0}),     # before: ZeroDivisionError
    (m_free * x.diff(t) ** 2 / 2, {"m": -1.0, "k": 1.0}),    # before: simulated
    (-m * x.diff(t) ** 2 / 2, {"m": 1.0, "k": 1.0}),         # before: simulated
])
def test_mass_matrix_not_positive_definite_at_the_start(kinetic, params):
    system = rd.LagrangianSystem([x], kinetic, V_X)
    with pytest.raises(ValueError, match=r"^M\(q0\) of the system is not positive definite "
                                         r"\(its eigenvalues are \[-?[01]\.0\]\).*kinetic "
                                         r"energy.*parameters"):
        rd.simulate(system, [1.0], [0.0], (0, 1), params=params)


@pytest.mark.parametrize("method", ["DOP853", "odeint"])
def test_equations_that_divide_by_zero_later(method):
    from robodyn.simulate import _integrate

    def rhs(time, y):  # as the generated right-hand side does where det M = 0
        return [y[1], 1.0 / 0.0 if time > 0.5 else 0.0]
    with pytest.raises(ValueError, match=r"^the equations of motion of the box could not be "
                                         r"evaluated near t = (0\.[5-9]\d*|1) \(ZeroDivisionError: "
                                         r"float division by zero\): M\(q\) became singular"):
        _integrate(rhs, (0.0, 1.0), np.zeros(2), np.linspace(0, 1, 11), method=method,
                   rtol=1e-8, atol=1e-10, max_step=np.inf, name="the box")


@pytest.mark.parametrize("method", [None, 5, "RK45".lower, int])
def test_method_that_is_not_a_name_or_a_solver(pend, method):
    with pytest.raises(TypeError, match=r"^method must be one of 'DOP853', .* or an OdeSolver "
                                        r"subclass, got "):
        sim(pend, method=method)


def test_method_may_be_an_ode_solver_class(pend):
    from scipy.integrate import RK45

    a, b = sim(pend, method=RK45), sim(pend, method="RK45")
    np.testing.assert_array_equal(a.q, b.q)


@pytest.mark.parametrize("time, error, text", [
    (np.nan, ValueError, r"^t must be finite, got nan"),
    ("a", TypeError, r"^t must be a number, or one time per sample \(1\), got 'a'"),
    (True, TypeError, r"^t must be a number"),
])
def test_numeric_model_time_must_be_a_finite_number(pend, time, error, text):
    num = pend.numeric(PEND)
    with pytest.raises(error, match=text):  # before: nan accepted, numpy's message
        num.inverse_dynamics([0.1], [0.0], [0.0], t=time)
    with pytest.raises(ValueError, match=r"^t contains a NaN or infinite value: t\[1\] = inf"):
        num.bias(np.zeros((2, 1)), np.zeros((2, 1)), t=[0.0, np.inf])


def test_none_for_a_state_is_named_as_such(pend, arm, arm_params):
    with pytest.raises(TypeError, match=r"^q0 must be a list of 1 real number, got None$"):
        sim(pend, q0=None)
    with pytest.raises(TypeError, match=r"^q must be a list of 2 real numbers, got None$"):
        arm.system.numeric(arm_params).mass_matrix(None)


def test_bool_is_not_a_number(pend, arm, arm_params):
    with pytest.raises(TypeError, match=r"^q0 must be a list of 1 real number, got \[True\]"):
        sim(pend, q0=[True])
    with pytest.raises(TypeError, match=r"^tau must be a list of 1 real number, got True"):
        sim(pend, tau=True)
    with pytest.raises(TypeError, match=r"^tau\(t, q, qd\) must return numbers, returned "
                                        r"\[True\] at t = 0"):
        sim(pend, tau=lambda time, q, qd: [True])
    with pytest.raises(TypeError, match=r"^q must be a list of 2 real numbers, got "
                                        r"\[True, False\]"):
        arm.system.numeric(arm_params).mass_matrix([True, False])


def test_a_valid_array_is_not_printed_for_a_message_it_does_not_need():
    # the repr of a 100,000-sample batch costs milliseconds: it is made only on failure
    from robodyn._validate import check_array

    class Loud(np.ndarray):
        def __repr__(self):
            raise AssertionError("repr taken of a valid array")

    assert check_array(np.zeros((5, 2)).view(Loud), "q", "numbers").shape == (5, 2)


def test_forward_dynamics_names_a_singular_mass_matrix_and_where():
    a, b = rd.dynamicsymbols("a b")
    # T = (ȧ + ḃ)²/2: M = [[1, 1], [1, 1]] is singular everywhere
    two = rd.LagrangianSystem([a, b], (a.diff(t) + b.diff(t)) ** 2 / 2, 0, name="the pair")
    num = two.numeric({})
    with pytest.raises(ValueError, match=r"^the mass matrix M\(q\) of the pair is singular at "
                                         r"q = \[0\.5, 0\.0\]: q̈ is not determined"):
        num.forward_dynamics([0.5, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match=r"is singular at sample 0, q = \[0\.0, 0\.0\]"):
        num.forward_dynamics(np.zeros((3, 2)), np.zeros((3, 2)))
