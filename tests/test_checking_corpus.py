"""A corpus of answers: equivalent rewrites that must pass, near misses that must fail.

The expected answers are those of the course (pendulum, rigid body, spring-mass, the 2R arm's
M, C and G); rewrites change the form only, near misses change the value a little.
"""

import time

import pytest
import sympy as sp

import robodyn as rd
from robodyn.checking import compare

t = rd.t
th, x, q1, q2 = rd.dynamicsymbols("theta x q1 q2")
m, l, g, r, I, k, c, F0, w = sp.symbols("m l g r I k c F0 w", positive=True)
m1, m2, l1, r1, r2, I1, I2 = sp.symbols("m1 m2 l1 r1 r2 I1 I2", positive=True)
l2 = sp.Symbol("l2", positive=True)
ALL = [m, l, g, r, I, k, c, F0, w, m1, m2, l1, l2, r1, r2, I1, I2]  # what the notebooks define
thd, thdd = th.diff(t), th.diff(t, 2)
xd, xdd = x.diff(t), x.diff(t, 2)
q1d, q2d = q1.diff(t), q2.diff(t)

PEND = m * l**2 * thdd + m * g * l * sp.sin(th)
BODY = (I + m * r**2) * thdd + m * g * r * sp.sin(th)
DAMPED = m * xdd + c * xd + k * x
AMPL = F0 / sp.sqrt((k - m * w**2)**2 + (c * w)**2)
OMEGA = sp.sqrt(m * g * r / (I + m * r**2))
ENERGY = m * l**2 * thd**2 / 2 + m * g * l * (1 - sp.cos(th))
H = m2 * l1 * r2 * sp.sin(q2)
ARM_M = sp.Matrix([
    [I1 + I2 + m1 * r1**2 + m2 * (l1**2 + r2**2 + 2 * l1 * r2 * sp.cos(q2)),
     I2 + m2 * (r2**2 + l1 * r2 * sp.cos(q2))],
    [I2 + m2 * (r2**2 + l1 * r2 * sp.cos(q2)), I2 + m2 * r2**2]])
ARM_C = sp.Matrix([[-H * q2d, -H * (q1d + q2d)], [H * q1d, 0]])
ARM_G = sp.Matrix([(m1 * r1 + m2 * l1) * g * sp.cos(q1) + m2 * r2 * g * sp.cos(q1 + q2),
                   m2 * r2 * g * sp.cos(q1 + q2)])

EQUIVALENT = [
    (PEND, l * m * (l * thdd + g * sp.sin(th))),
    (PEND, sp.expand(m * l * (l * thdd + g * sp.sin(th)))),
    (PEND, m * l**2 * thdd + 2 * m * g * l * sp.sin(th / 2) * sp.cos(th / 2)),
    (PEND, m * l**2 * thdd + m * g * l * sp.cos(th - sp.pi / 2)),
    (PEND, m * l**2 * thdd - m * g * l * sp.sin(-th)),
    (PEND, sp.diff(m * l**2 * thd, t) + sp.diff(m * g * l * (1 - sp.cos(th)), th)),
    (PEND, m * l**2 * thdd + m * g * l * (sp.exp(sp.I * th) - sp.exp(-sp.I * th)) / (2 * sp.I)),
    (PEND, sp.Eq(m * l**2 * thdd, -m * g * l * sp.sin(th))),
    (PEND, sp.Matrix([PEND])),
    (PEND, m * l * l * thdd + m * g * l * sp.sin(th) * (sp.sin(t)**2 + sp.cos(t)**2)),
    (BODY, I * thdd + m * r * (r * thdd + g * sp.sin(th))),
    (BODY, sp.expand(BODY)),
    (BODY, (2 * I + 2 * m * r**2) * thdd / 2 + m * g * r * sp.sin(th)),
    (DAMPED, m * xdd + k * x + c * xd),
    (DAMPED, sp.Eq(m * xdd, -c * xd - k * x)),
    (DAMPED, m * (xdd + c / m * xd + k / m * x)),
    (AMPL, F0 / sp.sqrt(k**2 - 2 * k * m * w**2 + m**2 * w**4 + c**2 * w**2)),
    (AMPL, F0 * ((k - m * w**2)**2 + c**2 * w**2)**sp.Rational(-1, 2)),
    (AMPL, 1 / sp.sqrt(((k - m * w**2) / F0)**2 + (c * w / F0)**2)),
    (OMEGA, sp.sqrt(g * r * m) / sp.sqrt(I + m * r**2)),
    (OMEGA, (m * g * r / (I + m * r**2))**0.5),
    (OMEGA, 1 / sp.sqrt((I + m * r**2) / (m * g * r))),
    (OMEGA, sp.sqrt(g / (r + I / (m * r)))),
    (ENERGY, m * l**2 * thd**2 / 2 + 2 * m * g * l * sp.sin(th / 2)**2),
    (ENERGY, sp.Rational(1, 2) * m * (l * thd)**2 - m * g * l * sp.cos(th) + m * g * l),
    (ARM_M, sp.expand(ARM_M)),
    (ARM_M, ARM_M.T),
    (ARM_M, ARM_M.applyfunc(lambda e: sp.expand_trig(e.subs(sp.cos(q2),
                                                            1 - 2 * sp.sin(q2 / 2)**2)))),
    (ARM_M, [[e for e in ARM_M.row(i)] for i in range(2)]),
    (ARM_C, ARM_C.applyfunc(sp.expand)),
    (ARM_C, sp.Matrix([[-H * q2d, -H * q1d - H * q2d], [H * q1d, 0 * q1d]])),
    (ARM_G, sp.Matrix([e.expand(trig=True) for e in ARM_G])),
    (ARM_G, [(m1 * r1 + m2 * l1) * g * sp.sin(q1 + sp.pi / 2) + m2 * r2 * g * sp.cos(q1 + q2),
             m2 * r2 * g * (sp.cos(q1) * sp.cos(q2) - sp.sin(q1) * sp.sin(q2))]),
    (ARM_C * sp.Matrix([q1d, q2d]), sp.Matrix([-H * (2 * q1d * q2d + q2d**2), H * q1d**2])),
    (sp.Rational(1, 3), 1 / sp.Integer(3)),
    (sp.Float(10.619566), 10.619566),
]


def _tweak(matrix, i, j, value):
    out = sp.Matrix(matrix)
    out[i, j] = value
    return out


NEAR_MISSES = [
    # a coefficient off by a little
    (PEND, 1.000001 * m * l**2 * thdd + m * g * l * sp.sin(th)),
    (PEND, m * l**2 * thdd + 0.9999 * m * g * l * sp.sin(th)),
    (PEND, PEND + sp.Float(1e-6) * m),
    (BODY, (I + 0.99 * m * r**2) * thdd + m * g * r * sp.sin(th)),
    (OMEGA, OMEGA * 1.0001),
    (AMPL, 1.001 * AMPL),
    (sp.Rational(1, 3), 0.3333333),
    (sp.Float(10.619566), 10.62),
    # a wrong exponent
    (PEND, m * l**3 * thdd + m * g * l * sp.sin(th)),
    (PEND, m * l**2 * thdd + m * g * l * sp.sin(th)**2),
    (BODY, (I + m * r**3) * thdd + m * g * r * sp.sin(th)),
    (OMEGA, (m * g * r / (I + m * r**2))**sp.Rational(1, 3)),
    (AMPL, F0 / ((k - m * w**2)**2 + (c * w)**2)),
    (AMPL, F0 / sp.sqrt((k - m * w)**2 + (c * w)**2)),
    (ENERGY, m * l**2 * thd / 2 + m * g * l * (1 - sp.cos(th))),
    # a sign inside a trig argument or of one term
    (ARM_G, sp.Matrix([ARM_G[0], m2 * r2 * g * sp.cos(q1 - q2)])),
    (ARM_M, ARM_M.subs(sp.cos(q2), sp.cos(-q2 + sp.pi))),
    (PEND, m * l**2 * thdd + m * g * l * sp.sin(th + sp.pi)),
    (DAMPED, m * xdd - c * xd + k * x),
    (DAMPED, m * xdd + c * xd - k * x),
    (ENERGY, m * l**2 * thd**2 / 2 + m * g * l * (1 + sp.cos(th))),
    (AMPL, F0 / sp.sqrt((k + m * w**2)**2 + (c * w)**2)),
    # l where r belongs, and other symbol swaps
    (BODY, (I + m * l**2) * thdd + m * g * r * sp.sin(th)),
    (OMEGA, sp.sqrt(m * g * l / (I + m * r**2))),
    (ARM_M, ARM_M.subs(r2, l1)),
    (ARM_G, ARM_G.subs(r1, l1)),
    (ARM_M, ARM_M.subs(I2, I1)),
    (ARM_C, ARM_C.subs(l1, r1)),
    (ARM_G, ARM_G.subs(m1, m2)),
    # a dropped term
    (PEND, m * l**2 * thdd),
    (BODY, I * thdd + m * g * r * sp.sin(th)),
    (DAMPED, m * xdd + k * x),
    (DAMPED, m * xdd + c * xd),
    (AMPL, F0 / (k - m * w**2)),
    (ARM_M, _tweak(ARM_M, 0, 0, ARM_M[0, 0] - I1)),
    (ARM_M, _tweak(ARM_M, 1, 1, m2 * r2**2)),
    (ARM_G, sp.Matrix([m1 * r1 * g * sp.cos(q1) + m2 * r2 * g * sp.cos(q1 + q2), ARM_G[1]])),
    (ARM_C, _tweak(ARM_C, 0, 1, -H * q1d)),
    (ARM_C, sp.zeros(2, 2)),
    # a wrong factor
    (ARM_C, ARM_C / 2),
    (ARM_C, ARM_C.T),
    (ARM_M, _tweak(ARM_M, 0, 1, I2 + m2 * (r2**2 + 2 * l1 * r2 * sp.cos(q2)))),
    (ENERGY, m * l**2 * thd**2 + m * g * l * (1 - sp.cos(th))),
    (PEND, m * l**2 * thdd / 2 + m * g * l * sp.sin(th)),
    # sin for cos, small angles, velocity for acceleration
    (PEND, m * l**2 * thdd + m * g * l * sp.cos(th)),
    (PEND, m * l**2 * thdd + m * g * l * th),
    (ENERGY, m * l**2 * thd**2 / 2 + m * g * l * th**2 / 2),
    (ARM_G, ARM_G.applyfunc(lambda e: e.replace(sp.cos, sp.sin))),
    (PEND, m * l**2 * thd + m * g * l * sp.sin(th)),
    (DAMPED, m * xdd + c * xdd + k * x),
    (BODY, (I + m * r**2) * thdd + m * g * r * sp.tan(th)),
    (OMEGA, sp.sqrt(g / r)),
]


@pytest.mark.parametrize("expected, answer", EQUIVALENT)
def test_equivalent_rewrites_pass(expected, answer):
    fb = compare(answer, expected, symbols=ALL)
    assert fb.passed, fb.message


@pytest.mark.parametrize("expected, answer", NEAR_MISSES)
def test_near_misses_fail(expected, answer):
    fb = compare(answer, expected, symbols=ALL)
    assert not fb.passed, answer
    assert fb.status == "incorrect", fb.message
    for text in [str(expected), sp.latex(expected)]:
        assert text not in fb.message


def test_corpus_sizes():
    assert len(EQUIVALENT) >= 30 and len(NEAR_MISSES) >= 50


# -- the mistakes that lecture 4 will list, told apart by compare itself -----------------------

@pytest.mark.parametrize("answer, expected, diagnosis, words", [
    (ARM_C.T, ARM_C, "transposed", "transpose of the right one"),
    (ARM_C / 2, ARM_C, "factor 2", "half the right value"),
    (ARM_C.subs(r2, l1), ARM_C, "swapped symbols",
     "link length l1 appears where the centre-of-mass distance r2 belongs"),
    (ARM_M.subs({r1: l1, r2: l2}), ARM_M, "swapped symbols", "likewise for the other links"),
    (ARM_M.subs(I1, I1 - m1 * r1**2), ARM_M, "inertia point", "wrong point"),
    (-ARM_G, ARM_G, "sign", "sign of your whole answer"),
    (ARM_G.subs(g, -g), ARM_G, "sign", "sign"),
    (ARM_M * sp.Matrix([q1.diff(t, 2), q2.diff(t, 2)]) - ARM_G,
     ARM_M * sp.Matrix([q1.diff(t, 2), q2.diff(t, 2)]) + ARM_G, "gravity sign", "gravity"),
    (ARM_G.applyfunc(lambda e: e.replace(sp.cos, sp.sin)), ARM_G, "sin for cos", "sin and cos"),
    (_tweak(ARM_C, 0, 1, -H * q1d), ARM_C, "term", "one term of entry (1, 2) is missing"),
    (_tweak(ARM_C, 0, 1, -H * q1d * q2d), ARM_C, "entries",
     "1 of 4 entries differ from the right answer: (1, 2)."),
    (_tweak(ARM_C, 1, 0, -H * q1d), ARM_C, "entries", "(2, 1): the wrong sign"),
    (_tweak(ARM_C, 0, 1, -H * (q1d + q2d) / 2), ARM_C, "entries", "(1, 2): half"),
    (_tweak(ARM_M, 0, 0, ARM_M[0, 0] + m2 * l1**2), ARM_M, "term",
     "one term of entry (1, 1) is twice"),
    (ARM_G.subs(g, 9.81), ARM_G, "number for g", "keep g as the symbol"),
])
def test_matrix_mistakes_are_named(answer, expected, diagnosis, words):
    fb = compare(answer, expected, symbols=ALL)
    assert not fb.passed
    assert fb.diagnosis == diagnosis, fb.message
    assert words in fb.message, fb.message
    assert "Score:" in fb.message and 0 <= fb.score < 1


def test_eom_vector_with_coriolis_terms_dropped_or_halved():
    qd = sp.Matrix([q1d, q2d])
    qdd = sp.Matrix([q1.diff(t, 2), q2.diff(t, 2)])
    tau = ARM_M * qdd + ARM_C * qd + ARM_G
    fb = compare(ARM_M * qdd + ARM_G, tau)
    assert fb.diagnosis == "coriolis" and "are missing" in fb.message
    fb = compare(ARM_M * qdd + ARM_C * qd / 2 + ARM_G, tau)
    assert fb.diagnosis == "coriolis" and "half" in fb.message
    damped = tau + sp.Matrix([c * q1d, c * q2d])
    fb = compare(tau - sp.Matrix([c * q1d, c * q2d]), damped)
    assert fb.diagnosis == "damping sign"
    fb = compare(tau, damped)
    assert fb.diagnosis == "damping missing"
    fb = compare(ARM_M * qdd + ARM_C * qd - ARM_G, tau)
    assert fb.diagnosis == "gravity sign"


class Timer:
    """CPU time of this process (what the checker controls; other processes on a shared
    machine inflate the wall time) and the wall time, with a generous bound on the latter."""

    def __enter__(self):
        self.cpu, self.wall = time.process_time(), time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.cpu = time.process_time() - self.cpu
        self.wall = time.perf_counter() - self.wall
        assert self.cpu < 1.0 and self.wall < 3.0, (self.cpu, self.wall)


def test_a_giant_answer_is_refused_or_checked_quickly():
    from robodyn.checking.compare import MAX_NODES, _count_nodes
    giant = sp.Add(*[sp.sin(j * th) * m**j / (j + l) for j in range(1, 3000)])
    with Timer():
        fb = compare(giant, PEND)
    assert fb.status == "invalid" and "very large" in fb.message
    big = sp.Add(*[sp.sin(j * th) * m / (j + l) for j in range(1, 300)])  # under the limit
    same = sp.Add(*[2 * sp.sin(j * th / 2) * sp.cos(j * th / 2) * m / (j + l)
                    for j in range(1, 300)])
    answer = PEND + big - same
    assert 5000 < _count_nodes(answer, MAX_NODES) <= MAX_NODES
    with Timer():
        fb = compare(answer, PEND)
    assert fb.passed, fb.message
    answer = PEND + big
    with Timer() as timer:
        fb = compare(answer, PEND, mistakes={"x": -PEND})
    assert not fb.passed
    print(f"\ncompare on a {_count_nodes(answer, MAX_NODES)}-node wrong answer: "
          f"{1e3 * timer.wall:.0f} ms")
    deep = th
    for _ in range(400):
        deep = sp.sin(deep) + m
    with Timer():
        fb = compare(deep, PEND)
    assert not fb.passed and "nested too deeply" in fb.message
    huge_list = [[m] * 1000] * 1000
    with Timer():
        assert compare(huge_list, ARM_M).diagnosis == "too large"


def test_unknown_symbols_that_cancel_are_fine_and_others_are_named():
    fb = compare(I + m * r**2 * (sp.sin(t)**2 + sp.cos(t)**2), I + m * r**2)
    assert fb.passed, fb.message
    z = sp.Symbol("z")
    fb = compare(I + m * r**2 + z - z * 1, I + m * r**2)
    assert fb.passed
    fb = compare(I + m * r**2 * z, I + m * r**2, symbols=[m, r, I, l, g])
    assert fb.diagnosis == "unknown symbol" and "uses z" in fb.message
    assert "I, g, l, m and r" in fb.message
    fb = compare(I + m * l**2, I + m * r**2, symbols=[m, r, I, l, g])
    assert fb.diagnosis == "swapped symbols" and "l appears where" in fb.message
