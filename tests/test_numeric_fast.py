"""One state through NumericModel's public methods: the plain-Python fast path.

forward_dynamics, inverse_dynamics, mass_matrix and energy, given one state of plain
floats, run generated plain-Python code that checks the state as it reads it; anything
else takes the general (numpy) path, which checks it and says what is wrong. Here: the
fast path is taken (the general path is switched off to show it), it gives the batched
results (the same numbers to rounding: the batch code takes its sines and cosines from
tangents of half angles and solves with LAPACK), and bad single states get the general
path's errors, naming the argument. No timings: speed lives in benchmarks/numeric.py.
"""

import ast
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import robodyn as rd
from robodyn.numeric import NumericModel

SRC = Path(rd.__file__).resolve().parent


def arm_params(n, rng):
    p = {k: float(rng.uniform(0.3, 1.5)) for k in rd.models.planar_arm(n).parameters}
    return p | {"g": 9.81}


def systems():
    """(id, NumericModel, t) of systems of every kind the fast path meets."""
    rng = np.random.default_rng(0)
    out = [(f"planar_arm({n})", rd.models.planar_arm(n).numeric(arm_params(n, rng)), 0.0)
           for n in (1, 2, 3, 6)]
    rough = rd.models.planar_arm(3, friction="both", tip_force=True)
    out.append(("arm with friction and a tip force", rough.numeric(
        {k: float(rng.uniform(0.3, 1.5)) for k in rough.parameters} | {"Fx": 0.4, "Fy": -0.9}),
        0.0))
    out.append(("damped pendulum", rd.models.pendulum(damping=True).numeric(
        {"m": 0.8, "l": 1.3, "g": 9.81, "c": 0.25}), 0.0))
    out.append(("forced spring (Q holds t)", rd.models.spring_mass(forcing=True).numeric(
        {"m": 1.5, "k": 2.0, "F0": 0.7, "omega": 3.0}), 0.9))
    a, w = sp.symbols("a Omega", positive=True)
    shaken = rd.models.pendulum(support=(a * sp.cos(w * rd.t), a * sp.sin(w * rd.t)))
    out.append(("pendulum on a moving support (T and V hold t)", shaken.numeric(
        {"m": 1.0, "l": 0.8, "g": 9.81, "a": 0.1, "Omega": 7.0}), 1.3))
    out.append(("cartesian pendulum (constraints ignored, as documented)",
                rd.models.cartesian_pendulum().numeric({"m": 1.0, "l": 1.0, "g": 9.81}), 0.0))
    return out


SYSTEMS = systems()


@pytest.fixture(params=SYSTEMS, ids=[s[0] for s in SYSTEMS])
def case(request):
    return request.param[1:]


def batch_of(num, rng, size=3):
    n = num.n
    return (rng.uniform(-2, 2, (size, n)), rng.uniform(-2, 2, (size, n)),
            rng.uniform(-3, 3, (size, n)))


def no_general_path(monkeypatch):
    """Make the general path fail loudly: what still works went the fast way."""
    def refuse(self, **arrays):
        raise AssertionError("the general path was taken")
    monkeypatch.setattr(NumericModel, "_states", refuse)


def close(single, batched):
    scale = 1.0 + np.max(np.abs(batched))
    assert_allclose(single, batched, rtol=1e-12, atol=1e-12 * scale)


def test_one_state_gives_the_batched_results(case, rng, monkeypatch):
    num, t = case
    q, qd, x = batch_of(num, rng)
    tau_b, qdd_b = num.inverse_dynamics(q, qd, x, t=t), num.forward_dynamics(q, qd, x, t=t)
    free_b, M_b, E_b = num.forward_dynamics(q, qd, t=t), num.mass_matrix(q, t=t), \
        num.energy(q, qd, t=t)
    no_general_path(monkeypatch)
    for s in range(len(q)):
        one = [a[s].tolist() for a in (q, qd, x)]  # lists of plain floats
        for state in (one, [np.array(a) for a in one], [tuple(a) for a in one]):
            tau = num.inverse_dynamics(*state, t=t)
            qdd = num.forward_dynamics(*state, t=t)
            free = num.forward_dynamics(*state[:2], t=t)
            M, E = num.mass_matrix(state[0], t=t), num.energy(*state[:2], t=t)
            assert isinstance(tau, np.ndarray) and tau.shape == (num.n,) and tau.dtype == float
            assert qdd.shape == free.shape == (num.n,) and M.shape == (num.n, num.n)
            assert type(E) is float
            close(tau, tau_b[s])
            close(qdd, qdd_b[s])
            close(free, free_b[s])
            close(M, M_b[s])
            close(E, E_b[s])


def test_forward_dynamics_is_the_integrators_right_hand_side(case, rng):
    # one generated body: forward_dynamics of one state is exactly what simulate integrates
    num, t = case
    q, qd, tau = (a[0] for a in batch_of(num, rng))
    rhs = num.ode_rhs()
    assert num.forward_dynamics(q, qd, t=t).tolist() == rhs(t, np.r_[q, qd])[num.n:]
    forced = num.ode_rhs(lambda time, q_, v_: tau)
    assert num.forward_dynamics(q, qd, tau, t=t).tolist() == forced(t, np.r_[q, qd])[num.n:]


def test_ints_and_numpy_numbers_take_a_second_chance(rng, monkeypatch):
    num = SYSTEMS[2][1]  # planar_arm(3)
    q = [0, 1, -1]
    expected = num.forward_dynamics(np.array([q], dtype=float), np.zeros((1, 3)))[0]
    no_general_path(monkeypatch)
    close(num.forward_dynamics(q, [0, 0, 0]), expected)
    close(num.forward_dynamics(q, [0.0, 0, 0.0], t=0), expected)  # t an int too
    close(num.mass_matrix(np.array(q)), num.mass_matrix([0.0, 1.0, -1.0]))


def test_one_coordinate_takes_a_number(monkeypatch):
    num = SYSTEMS[5][1]  # the damped pendulum
    no_general_path(monkeypatch)
    assert num.mass_matrix(0.3).tolist() == [[0.8 * 1.3 ** 2]]
    assert num.energy(0.0, 2.0) == pytest.approx(0.8 * 1.3 ** 2 * 2.0)
    assert num.inverse_dynamics(0.0, 0.0, 1.0) == pytest.approx([0.8 * 1.3 ** 2])


def test_time_matters_where_the_system_holds_it(monkeypatch):
    num = SYSTEMS[6][1]  # the forced spring: τ = m ẍ + k x - F0 cos(w t)
    no_general_path(monkeypatch)
    for time in (0.0, 0.4, 2.5):
        assert num.inverse_dynamics([0.5], [0.0], [0.2], t=time)[0] == pytest.approx(
            1.5 * 0.2 + 2.0 * 0.5 - 0.7 * np.cos(3.0 * time), rel=1e-14)


def test_results_are_new_arrays(rng):
    num = SYSTEMS[1][1]
    q, qd = [0.1, 0.2], [0.3, 0.4]
    first = num.forward_dynamics(q, qd)
    first[:] = 0.0
    assert np.all(num.forward_dynamics(q, qd) != 0.0)
    assert num.mass_matrix(q) is not num.mass_matrix(q)


# -- bad single states: the general path's errors, naming the argument ----------------------
@pytest.fixture(scope="module")
def arm3():
    return SYSTEMS[2][1]


CALLS = {
    "forward_dynamics": lambda num, q, qd, x, t: num.forward_dynamics(q, qd, x, t=t),
    "inverse_dynamics": lambda num, q, qd, x, t: num.inverse_dynamics(q, qd, x, t=t),
    "mass_matrix": lambda num, q, qd, x, t: num.mass_matrix(q, t=t),
    "energy": lambda num, q, qd, x, t: num.energy(q, qd, t=t),
}
ARGS = {"forward_dynamics": ("q", "qd", "tau"), "inverse_dynamics": ("q", "qd", "qdd"),
        "mass_matrix": ("q",), "energy": ("q", "qd")}
BAD = [  # (value, error, message for the argument called `name`)
    ([0.1, 0.2], ValueError, r"{name} has 2 entries but the planar 3-link arm has 3 "
                             r"coordinates"),
    ([0.1, 0.2, 0.3, 0.4], ValueError, r"{name} has 4 entries"),
    ([0.1, float("nan"), 0.3], ValueError, r"{name} contains a NaN or infinite value: "
                                           r"{name}\[1\] = nan"),
    ([0.1, 0.2, float("inf")], ValueError, r"{name} contains a NaN or infinite value"),
    (["a", "b", "c"], TypeError, r"{name} must be a list of 3 real numbers, got \['a'"),
    ("abc", TypeError, r"{name} must be a list of 3 real numbers, got 'abc'"),
    (None, TypeError, r"{name} must be a list of 3 real numbers, got None"),
    ([None, 0.0, 0.0], TypeError, r"{name} must be a list of 3 real numbers"),
    ([1j, 0.0, 0.0], TypeError, r"{name} must be a list of 3 real numbers"),
    ([[0.1, 0.2], [0.3]], TypeError, r"{name} must be a list of 3 real numbers"),
    (np.zeros((1, 2, 3)), ValueError, r"{name} must have shape \(3,\) or \(samples, 3\)"),
]


@pytest.mark.parametrize("method", list(CALLS))
@pytest.mark.parametrize("value, error, message", BAD,
                         ids=["short", "long", "nan", "inf", "text", "string", "None",
                              "None entry", "complex", "ragged", "3-D"])
def test_a_bad_single_state_is_an_error_naming_it(arm3, method, value, error, message):
    good = [0.1, 0.2, 0.3]
    for position, name in enumerate(ARGS[method]):
        if name == "tau" and value is None:
            continue  # no actuator: forward_dynamics' default
        args = [good, good, good]
        args[position] = value
        with pytest.raises(error, match=message.format(name=name)):
            CALLS[method](arm3, *args, 0.0)


@pytest.mark.parametrize("method", list(CALLS))
@pytest.mark.parametrize("t, error, message", [
    (float("nan"), ValueError, r"t must be finite"),
    (float("inf"), ValueError, r"t must be finite"),
    ("now", TypeError, r"t must be a number"),
    (None, TypeError, r"t must be a number"),
])
def test_a_bad_time_is_an_error_naming_t(arm3, method, t, error, message):
    with pytest.raises(error, match=message):
        CALLS[method](arm3, [0.1, 0.2, 0.3], [0.0] * 3, [0.0] * 3, t)


@pytest.mark.parametrize("n", [2, 3])
def test_a_singular_mass_matrix_at_one_state_says_so(n):
    # no mass and no inertia: M = 0 (the fast code divides by det M, or by the square roots
    # of its Cholesky factors, and hands over to the general path, which explains)
    arm = rd.models.planar_arm(n)
    num = arm.numeric({k: (1.0 if k.startswith(("l", "r", "g")) else 0.0)
                       for k in arm.parameters})
    with pytest.raises(ValueError, match=r"the mass matrix M\(q\) of the planar .* is "
                                         r"singular at q = \["):
        num.forward_dynamics([0.1] * n, [0.0] * n)
    assert np.all(num.mass_matrix([0.1] * n) == 0.0)


# -- the symbolic side of the speed items ----------------------------------------------
def test_dynamicsymbols_are_sympys_own_without_importing_sympy_physics():
    from tests.fresh_python import run_fresh
    code = ("import sys, robodyn as rd; before = 'sympy.physics.vector' in sys.modules; "
            "rd.models.planar_arm(2); print(before, 'sympy.physics.vector' in sys.modules)")
    out = run_fresh(code).split()
    assert out[1] == out[0]  # building an arm does not import sympy.physics.vector
    from sympy.physics.vector import dynamicsymbols
    for args in [("q1 q2",), ("x",), ("x", 1), ("q", 2), ("a:c",)]:
        assert rd.dynamicsymbols(*args) == dynamicsymbols(*args)
    assert rd.dynamicsymbols("z", real=True).is_real


def test_three_link_mass_matrix_is_short_and_the_same():
    arm = rd.models.planar_arm(3)
    assert sp.count_ops(arm.mass_matrix) <= 152  # 163 for sympy's simplify of Kane's M
    # the same M as the plain closed form of every entry, expanded
    th = arm.coordinates
    m, l, r, inertia = ([sp.Symbol(f"{s}{i}", positive=True) for i in (1, 2, 3)]
                        for s in "mlrI")
    c2, c3, c23 = sp.cos(th[1]), sp.cos(th[2]), sp.cos(th[1] + th[2])
    m00 = (sum(inertia) + m[0] * r[0] ** 2 + m[1] * (l[0] ** 2 + r[1] ** 2 + 2 * l[0] * r[1] * c2)
           + m[2] * (l[0] ** 2 + l[1] ** 2 + r[2] ** 2 + 2 * l[0] * l[1] * c2
                     + 2 * l[0] * r[2] * c23 + 2 * l[1] * r[2] * c3))
    assert sp.expand(arm.mass_matrix[0, 0] - m00) == 0


def test_lagrange_and_numeric_use_no_private_name_of_each_other():
    for module, other in (("numeric", "lagrange"), ("lagrange", "numeric")):
        tree = ast.parse((SRC / f"{module}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module in (other, f"robodyn.{other}"):
                private = [a.name for a in node.names if a.name.startswith("_")]
                assert not private, f"{module}.py imports {private} from {other}.py"
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.value.id == other:
                assert not node.attr.startswith("_"), f"{module}.py uses {other}.{node.attr}"
