"""compare: every correct rewrite passes, every wrong answer fails, nothing raises."""

import decimal
import fractions
import importlib
import time

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn.checking import NOT_ATTEMPTED, Feedback, compare

t = rd.t
th, q1, q2 = rd.dynamicsymbols("theta q1 q2")
m, g, l, k, c = sp.symbols("m g l k c", positive=True)
F0 = sp.Symbol("F0", real=True)
PEND_EOM = m * l ** 2 * th.diff(t, 2) + m * g * l * sp.sin(th)
ARM_M = sp.Matrix([[m * l ** 2 * (3 + 2 * sp.cos(q2)), m * l ** 2 * (1 + sp.cos(q2))],
                   [m * l ** 2 * (1 + sp.cos(q2)), m * l ** 2]])
G_VEC = sp.Matrix([m * g * l * (2 * sp.cos(q1) + sp.cos(q1 + q2)), m * g * l * sp.cos(q1 + q2)])


def passes(answer, expected, **kw):
    fb = compare(answer, expected, **kw)
    assert isinstance(fb, Feedback)
    assert fb.passed is True, fb.message
    assert fb.status == "correct" and fb.score == 1.0 and bool(fb)
    return fb


def fails(answer, expected, **kw):
    fb = compare(answer, expected, **kw)
    assert isinstance(fb, Feedback)
    assert fb.passed is False, f"{answer!r} passed against {expected!r}"
    assert fb.status in ("incorrect", "invalid", "not attempted") and 0.0 <= fb.score < 1.0
    if not isinstance(expected, sp.MatrixBase) or fb.status != "incorrect":
        assert fb.score == 0.0
    assert not bool(fb)
    assert_no_leak(fb.message, expected)
    return fb


def assert_no_leak(message, expected):
    """The feedback must not print the right answer, whole or entry by entry."""
    assert isinstance(message, str) and message
    entries = list(expected) if isinstance(expected, sp.MatrixBase) else [expected]
    for text in [str(expected), *map(str, entries), sp.latex(expected)]:
        if len(text) > 3:  # single symbols may be named in a hint, formulas never
            assert text not in message, message


# -- correct answers, however written ---------------------------------------------------
@pytest.mark.parametrize("answer, expected", [
    (m * (sp.sin(th) ** 2 + sp.cos(th) ** 2) * th.diff(t), m * th.diff(t)),
    (2 * sp.sin(th) * sp.cos(th), sp.sin(2 * th)),
    (sp.cos(q1) * sp.cos(q2) - sp.sin(q1) * sp.sin(q2), sp.cos(q1 + q2)),
    (m * g * l * (1 - sp.cos(th)), 2 * m * g * l * sp.sin(th / 2) ** 2),
    (sp.expand(m * (l + g) ** 2), m * (l + g) ** 2),
    (m * l * l * th.diff(t).diff(t) + sp.sin(th) * g * l * m, PEND_EOM),
    (sp.Rational(1, 2) * m * l ** 2 * th.diff(t) ** 2, 0.5 * m * l ** 2 * th.diff(t) ** 2),
    (sp.sqrt(m ** 2), m),  # m is a positive parameter
    (sp.Integer(3), 3.0),
    (0.1 + 0.2, sp.Rational(3, 10)),
    (np.float64(2.5), sp.Rational(5, 2)),
    (fractions.Fraction(1, 3), sp.Rational(1, 3)),
    (sp.exp(sp.I * th) + sp.exp(-sp.I * th), 2 * sp.cos(th)),
])
def test_equivalent_rewrites_pass(answer, expected):
    passes(answer, expected)


def test_matrix_list_array_forms_pass():
    passes([[e for e in ARM_M.row(i)] for i in range(2)], ARM_M)
    passes(np.array(ARM_M.tolist(), dtype=object), ARM_M)
    passes(sp.ImmutableMatrix(sp.expand(ARM_M)), ARM_M)
    passes(list(G_VEC), G_VEC)
    passes(tuple(sp.expand_trig(e) for e in G_VEC), G_VEC)
    passes(sp.Matrix([[1, 0], [0, 1]]), sp.eye(2))


def test_one_by_one_matrix_and_scalar_are_the_same():
    passes(sp.Matrix([PEND_EOM]), PEND_EOM)
    passes([PEND_EOM], PEND_EOM)
    passes(PEND_EOM, sp.Matrix([PEND_EOM]))
    passes(sp.Matrix([[PEND_EOM]]), sp.Matrix([PEND_EOM]))


def test_an_equation_is_read_as_lhs_minus_rhs():
    passes(sp.Eq(m * l ** 2 * th.diff(t, 2), -m * g * l * sp.sin(th)), PEND_EOM)
    passes(sp.Eq(PEND_EOM, 0), PEND_EOM)
    # the sides swapped is the same equation with the opposite sign
    swapped = sp.Eq(-m * g * l * sp.sin(th), m * l ** 2 * th.diff(t, 2))
    fails(swapped, PEND_EOM)
    passes(swapped, PEND_EOM, up_to_sign=True)


def test_symbols_made_without_assumptions_pass():
    m_, g_, l_ = sp.symbols("m g l")
    passes(m_ * g_ * l_ * sp.sin(th) + m_ * l_ ** 2 * th.diff(t, 2), PEND_EOM)
    theta = sp.Function("theta")(sp.Symbol("t"))
    passes(m_ * g_ * l_ * sp.sin(theta) + m_ * l_ ** 2 * theta.diff(sp.Symbol("t"), 2),
           PEND_EOM)
    passes(sp.Matrix(2, 1, [e.subs({m: m_, g: g_, l: l_}) for e in G_VEC]), G_VEC)


def test_up_to_sign():
    fails(-PEND_EOM, PEND_EOM)
    fb = passes(-PEND_EOM, PEND_EOM, up_to_sign=True)
    assert "opposite" in fb.message
    fails(2 * PEND_EOM, PEND_EOM, up_to_sign=True)


# -- wrong answers --------------------------------------------------------------------
def test_sign_of_the_whole_answer():
    fb = fails(-PEND_EOM, PEND_EOM)
    assert fb.diagnosis == "sign" and "sign" in fb.message


def test_sign_of_one_term():
    fb = fails(m * l ** 2 * th.diff(t, 2) - m * g * l * sp.sin(th), PEND_EOM)
    assert fb.status == "incorrect"


@pytest.mark.parametrize("factor, word", [(2, "twice"), (sp.Rational(1, 2), "half")])
def test_factor_two(factor, word):
    fb = fails(factor * m * l ** 2 * th.diff(t) ** 2 / 2, m * l ** 2 * th.diff(t) ** 2 / 2)
    assert fb.diagnosis == "factor 2" and word in fb.message


def test_wrong_entry_is_located():
    wrong = ARM_M.copy()
    wrong[1, 0] = m * l ** 2 * (1 - sp.cos(q2))
    fb = fails(wrong, ARM_M)
    assert fb.diagnosis == "term" and "one term of entry (2, 1) has the wrong sign" in fb.message
    wrong[1, 0] = m * l ** 2 * (1 + sp.sin(q2))
    fb = fails(wrong, ARM_M)
    assert fb.diagnosis == "entries" and "(2, 1)" in fb.message
    assert "1 of 4 entries differ" in fb.message
    assert fb.score == 0.75 and "Score: 3/4" in fb.message
    wrong_g = sp.Matrix([G_VEC[0], m * g * l * sp.sin(q1 + q2)])
    fb = fails(wrong_g, G_VEC)
    assert "row 2" in fb.message and "row 1" not in fb.message


def test_wrong_shape():
    fb = fails(G_VEC.T, G_VEC)
    assert fb.diagnosis == "transposed shape" and "transpose" in fb.message
    fb = fails(G_VEC[0], G_VEC)
    assert fb.diagnosis == "wrong shape"
    assert "a single formula" in fb.message and "a column of 2" in fb.message
    fails(ARM_M[:, 0], ARM_M)
    fails(sp.Matrix([PEND_EOM, 0]), PEND_EOM)
    fails(sp.zeros(3, 3), ARM_M)
    fails([], G_VEC)


def test_unknown_symbol():
    lam = sp.Symbol("lambda")
    fb = fails(PEND_EOM + lam, PEND_EOM)
    assert fb.status == "invalid" and fb.diagnosis == "unknown symbol" and "lambda" in fb.message
    fb = fails(PEND_EOM.subs(th, q1), PEND_EOM)
    assert fb.diagnosis == "unknown symbol" and "q1" in fb.message
    # a plain Symbol theta where theta(t) is meant
    fb = fails(PEND_EOM.subs(th, sp.Symbol("theta")).subs(sp.Derivative(sp.Symbol("theta"),
                                                                         (t, 2)), 0), PEND_EOM)
    assert fb.status == "invalid"


@pytest.mark.parametrize("answer, status", [
    ("m*g*l*sin(theta)", "invalid"),
    (None, "not attempted"),
    (..., "not attempted"),
    (NOT_ATTEMPTED, "not attempted"),
    ({"M": 1}, "invalid"),
    (lambda th: th, "invalid"),
    (sp.sin, "invalid"),
    (True, "invalid"),
    (object(), "invalid"),
    (float("nan"), "incorrect"),
    (sp.nan, "incorrect"),
    (sp.oo, "incorrect"),
    (PEND_EOM / (m - m), "incorrect"),
])
def test_things_that_are_not_answers_fail(answer, status):
    fb = fails(answer, PEND_EOM)
    assert fb.status == status


def test_near_misses_fail():
    fails(PEND_EOM * (1 + sp.Float(1e-6)), PEND_EOM)
    fails(PEND_EOM + sp.Float(1e-5) * m, PEND_EOM)
    fails(m * l ** 2 * th.diff(t, 2) + m * g * l * th, PEND_EOM)  # small-angle form
    fails(m * l ** 2 * th.diff(t, 2) + m * g * l * sp.cos(th), PEND_EOM)
    fails(m * l ** 2 * th.diff(t, 2), PEND_EOM)  # a dropped term
    fails(m * l ** 2 * th.diff(t) + m * g * l * sp.sin(th), PEND_EOM)  # velocity for accel.
    fails(sp.Abs(F0), F0)  # F0 may be negative
    fails(sp.Matrix([[1, 0], [0, 1 + 1e-7]]), sp.eye(2))


def test_listed_mistakes_give_their_hint():
    hint = "the potential energy has the wrong sign"
    wrong = m * l ** 2 * th.diff(t, 2) - m * g * l * sp.sin(th)
    fb = fails(wrong, PEND_EOM, mistakes={hint: wrong})
    assert fb.diagnosis == hint and hint in fb.message
    fb = fails(-wrong, PEND_EOM, mistakes={hint: wrong}, up_to_sign=True)
    assert fb.diagnosis == hint
    # a mistake of another shape is ignored, not an error
    fails(wrong, PEND_EOM, mistakes={"shape": sp.Matrix([1, 2])})
    passes(PEND_EOM, PEND_EOM, mistakes={hint: wrong})


# -- robustness -----------------------------------------------------------------------
class Hostile:
    def __repr__(self):
        raise RuntimeError("repr")

    def _sympy_(self):
        raise RuntimeError("sympify")


GARBAGE = [None, ..., "", "1", b"x", {}, {"a": 1}, set(), frozenset({1}), print, sp.Symbol,
           np.array([]), [[1, 2], [3]], [], [[]], (), [None], [[PEND_EOM], [1, 2]], 1 + 2j,
           float("inf"), -float("inf"), 10 ** 400, sp.zoo, sp.I, False, sp.true,
           sp.Eq(m, g), sp.Lt(m, g), Hostile(), object(), type, np.float64("nan"),
           sp.Matrix([sp.nan]), sp.Integral(m, (m, 0, 1)), sp.Sum(m, (m, 0, 3)),
           sp.Piecewise((m, m > 1), (g, True)), sp.Function("f")(m), sp.log(-m),
           sp.sqrt(-m), sp.exp(10 ** 5 * m), sp.Interval(0, 1), sp.Poly(m * g),
           sp.zeros(0, 0), decimal.Decimal("1.5"), np.int64(3), range(3), iter([1]),
           (x for x in [1]), sp.Array([PEND_EOM]), np.zeros((2, 2, 2)), sp.Tuple(1, 2),
           Exception("x"), sp.UnevaluatedExpr(PEND_EOM), th.diff(t, 3), sp.Symbol("theta"),
           np.array(["a", "b"]), [sp.Symbol("x")] * 2]


@pytest.mark.parametrize("expected", [PEND_EOM, G_VEC, ARM_M, 0, m * g * l],
                         ids=["eom", "vector", "matrix", "zero", "product"])
def test_never_raises_on_garbage(expected):
    for answer in GARBAGE:
        for kw in [{}, {"up_to_sign": True, "mistakes": {"a hint": -expected}}]:
            fb = compare(answer, expected, **kw)
            assert isinstance(fb, Feedback)
            assert isinstance(fb.passed, bool) and isinstance(fb.message, str)
            assert fb.passed is False, answer
            assert_no_leak(fb.message, expected)
            str(fb)
            fb._repr_html_()


def test_bad_expected_or_options_do_not_raise_either():
    for expected in ["x", None, {}, Hostile()]:
        fb = compare(PEND_EOM, expected)
        assert isinstance(fb, Feedback) and fb.passed is False
    assert compare(-PEND_EOM, PEND_EOM, what=3).passed is False


@pytest.mark.parametrize("options, words", [
    ({"samples": "many"}, "samples must be an integer of at least 1, got 'many'"),
    ({"samples": 0}, "samples must be an integer of at least 1, got 0"),
    ({"samples": 1.5}, "samples must be"), ({"samples": True}, "samples must be"),
    ({"seed": -1}, "seed must be an integer of at least 0"),
    ({"rtol": -1}, "rtol must be a number between 0 and 0.01, got -1"),
    ({"rtol": float("nan")}, "rtol must be"), ({"rtol": 10}, "rtol must be"),
    ({"rtol": "a"}, "rtol must be"),
    ({"mistakes": ["no"]}, "mistakes must be a dict"),
    ({"symbols": 5}, "symbols must be a list"), ({"others": "m"}, "others must be a list"),
])
def test_a_check_set_up_wrongly_fails_every_answer_and_says_whose_error_it_is(options, words):
    # the right answer too: the author's error must not look like the student's
    fb = compare(PEND_EOM, PEND_EOM, **options)
    assert fb.passed is False and fb.status == "invalid"
    assert fb.message.startswith("This check is set up wrongly (") and words in fb.message
    assert "tell the instructor" in fb.message
    expected_none = compare(PEND_EOM, None)
    assert expected_none.message.startswith("This check is set up wrongly (")


def test_text_inside_a_list_is_not_parsed():
    for answer in [["m*g*l"], [[m, "g"]], np.array(["m*g*l"])]:
        fb = fails(answer, sp.Matrix([m * g * l]) if len(np.shape(answer)) == 1
                   else sp.Matrix([[m, g]]))
        assert fb.status == "invalid" and "string" in fb.message


def test_feedback_is_reproducible_and_fast():
    start = time.process_time()  # CPU time: other processes on the machine do not count
    a = compare(ARM_M + sp.eye(2) * g, ARM_M)
    b = compare(ARM_M + sp.eye(2) * g, ARM_M)
    assert a == b
    assert time.process_time() - start < 1.0


def test_feedback_display():
    ok, bad = compare(m, m), compare("m", m)
    assert str(ok) == "✔ Correct." and str(bad).startswith("✘ Not yet: ")
    assert str(compare(None, m)).startswith("… Not attempted yet")
    assert str(compare("m", m)).startswith("✘ Not yet: your answer is a string")
    assert "Correct" in ok._repr_html_() and "Not yet" in bad._repr_html_()
    wrong = compare(-m * g, m * g, mistakes={"<b>bold</b> & co": -m * g})
    assert "&lt;b&gt;" in wrong._repr_html_()
    assert compare(2 * m, m, what="the mass").message.startswith("Not yet: the mass")


# -- the evaluation paths, symbols the exercise knows, scores -----------------------------
def test_functions_numpy_does_not_know_go_through_evalf():
    passes(PEND_EOM + sp.erf(m) + sp.erfc(m) - 1, PEND_EOM)
    passes(sp.Piecewise((m, g > l), (m, True)) * g, m * g)
    passes(sp.Max(m, g) + sp.Min(m, g), m + g)
    fails(PEND_EOM + sp.erf(m) - 1, PEND_EOM)


def test_slow_functions_are_stopped_by_the_time_budget(monkeypatch):
    cmp = importlib.import_module("robodyn.checking.compare")
    monkeypatch.setattr(cmp, "TIME_BUDGET", 0.0)
    fb = compare(PEND_EOM + sp.erf(m) + sp.erfc(m) - 1, PEND_EOM)
    assert fb.status == "invalid" and fb.diagnosis == "too slow"
    assert "too long" in fb.message


def test_symbols_the_exercise_knows_are_listed_not_the_answer():
    tau = sp.Symbol("tau")
    fb = fails(PEND_EOM + tau, PEND_EOM, symbols=[m, g, l, sp.Symbol("r"), sp.Symbol("I")])
    assert fb.diagnosis == "unknown symbol"
    assert fb.message.startswith("Your answer uses tau, which this exercise does not know.")
    assert "I, g, l, m, r and theta(t)" in fb.message
    # a known symbol that does not belong is an ordinary wrong answer
    fb = fails(PEND_EOM + sp.Symbol("r") * m, PEND_EOM, symbols=[sp.Symbol("r")])
    assert fb.status == "incorrect"


def test_a_symbol_that_cancels_is_not_unknown():
    s = sp.Symbol("s")
    passes(PEND_EOM * (sp.sin(t) ** 2 + sp.cos(t) ** 2), PEND_EOM)
    passes(m * g * l * (sp.sin(s) ** 2 + sp.cos(s) ** 2), m * g * l)
    passes(m * g * l + s - s * (sp.cosh(s) ** 2 - sp.sinh(s) ** 2), m * g * l)
    fb = fails(m * g * l * (1 + s - s), m * g * l * s)  # s is known here: evaluates to wrong
    assert fb.status == "incorrect"


def test_score_of_a_vector_or_matrix_is_the_fraction_of_right_entries():
    fb = compare(sp.Matrix([G_VEC[0], 0]), G_VEC)
    assert fb.score == 0.5 and "Score: 1/2" in fb.message and "row 2: zero" in fb.message
    fb = compare(ARM_M.applyfunc(lambda e: -e), ARM_M)
    assert fb.score == 0.0 and fb.diagnosis == "sign"
    assert compare(ARM_M, ARM_M).score == 1.0


def test_entries_of_an_equation_written_with_the_sides_swapped():
    wrong = -G_VEC.copy()
    wrong[1] = 2 * wrong[1]
    fb = compare(wrong, G_VEC, up_to_sign=True)
    assert not fb.passed and fb.score == 0.5
    assert "row 2: twice the right value" in fb.message and "row 1" not in fb.message


def test_each_kind_of_non_answer_gets_its_own_plain_message():
    class Raises:
        def _sympy_(self):
            raise ZeroDivisionError("boom")

    class Bad(sp.Function):  # a function of the student's that raises when evaluated
        @classmethod
        def eval(cls, x):
            if x.is_Number:
                raise ZeroDivisionError("boom")

    kinds = {"none": None, "placeholder": NOT_ATTEMPTED, "string": "m*g*l",
             "function": lambda: PEND_EOM, "dict": {"eom": PEND_EOM}, "nan": float("nan"),
             "shape": sp.Matrix([PEND_EOM, PEND_EOM]), "unknown": PEND_EOM + sp.Symbol("tau"),
             "raises": Raises(), "evaluation raises": PEND_EOM + Bad(th),
             "huge": sp.Add(*[m**j for j in range(1, 8000)], evaluate=False)}
    messages = {kind: compare(answer, PEND_EOM).message for kind, answer in kinds.items()}
    assert messages["none"] == messages["placeholder"]  # both: not attempted yet
    del messages["placeholder"]
    assert len(set(messages.values())) == len(messages), messages
    assert "Not attempted yet" in messages["none"] and "string" in messages["string"]
    assert "function" in messages["function"] and "dict" in messages["dict"]
    assert "NaN" in messages["nan"] and "a column of 2" in messages["shape"]
    assert "tau" in messages["unknown"] and "is a Raises" in messages["raises"]
    assert "could not be checked (ZeroDivisionError)" in messages["evaluation raises"]
    assert "very large" in messages["huge"]
    for message in messages.values():
        assert "Traceback" not in message and "\n" not in message


# -- constant multiples, numbers, τ = ... (the student review) --------------------------------
def test_a_constant_multiple_of_an_equation_passes_only_where_the_equation_is_asked():
    divided = th.diff(t, 2) + g / l * sp.sin(th)                  # PEND_EOM / (m l²)
    fb = passes(divided, PEND_EOM, up_to_sign=True, up_to_factor=True)
    assert "divided by l**2*m" in fb.message
    fb = fails(divided, PEND_EOM, up_to_sign=True)
    assert fb.diagnosis == "constant factor" and "you divided by l**2*m" in fb.message
    # a factor that depends on the coordinates, or on one term only, is no constant multiple
    fails(PEND_EOM * th, PEND_EOM, up_to_factor=True)
    fails(th.diff(t, 2) + 2 * g / l * sp.sin(th), PEND_EOM, up_to_factor=True)
    fails(PEND_EOM / m + sp.Float(1e-6) * g, PEND_EOM, up_to_factor=True)


def test_a_column_of_equations_may_flip_each_row_on_its_own():
    one = sp.Matrix([G_VEC[0], -G_VEC[1]])
    assert "row 2" in passes(one, G_VEC, up_to_sign=True).message
    fails(one, G_VEC)


def test_a_lone_unknown_symbol_on_one_side_of_an_equation_is_read_as_the_answer():
    tau = sp.Symbol("tau")
    passes(sp.Eq(PEND_EOM, tau), PEND_EOM)
    passes(sp.Eq(tau, PEND_EOM), PEND_EOM)
    passes([sp.Eq(sp.Symbol("tau1"), G_VEC[0]), sp.Eq(G_VEC[1], sp.Symbol("tau2"))], G_VEC)
    fb = fails(sp.Eq(tau, 2 * PEND_EOM), PEND_EOM)
    assert "twice" in fb.message
    # a known symbol is not read away: m = ... is an ordinary equation
    fails(sp.Eq(m, PEND_EOM), PEND_EOM)


def test_numbers_get_messages_about_numbers():
    right = 10.619636513906679
    fb = fails(10.62, right, rtol=1e-6)
    assert fb.diagnosis == "rounded" and "close (0.0034 % off) but not exact" in fb.message
    fb = fails(5.0, right, rtol=1e-6)
    assert "symbols" not in fb.message and "not the right number" in fb.message
    fb = fails(m * g, right)
    assert fb.status == "invalid" and "wants a number: put in the given values" in fb.message
    fb = fails(9.81, PEND_EOM, symbols=[m, g, l])
    assert fb.diagnosis == "number for a formula"
    assert "your answer is a number; the exercise asks for a formula in g, l, m and theta(t)" \
        in fb.message
    # a matrix of numbers: said in words that read, and no partial score for entries that
    # happen to match (here the zero one)
    fb = fails(sp.Matrix([1.0, 0.0]), sp.Matrix([m * g * l, 0]), symbols=[m, g, l])
    assert "your answer holds numbers only; the exercise asks for a formula" in fb.message
    assert fb.score == 0.0 and "Score" not in fb.message
