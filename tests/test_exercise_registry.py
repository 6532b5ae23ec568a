"""The contract every checked exercise keeps, in every lecture.

One table lists, per lecture, the exercises that lecture must register and, per exercise,
the strings that would give its answer away. From it, for every exercise of every lecture:

1. the lecture registers exactly the listed exercises, each with its lecture number, name,
   title, hint and solution (and ``solution()`` is the solution text);
2. a missing answer (None, NOT_ATTEMPTED, ...) is "not attempted", not passed;
3. neither the hint nor the diagnoses of the known mistakes contain a giveaway;
4. plainly wrong answers of the wrong kind get feedback, never an exception (the checker
   turns its own exceptions into a "could not check" message, so that is looked for too).

What each lecture's exercises accept and reject is tested in tests/test_exercises_lectureNN.py.
"""

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn.checking import NOT_ATTEMPTED, Exercise, Feedback, compare

# lecture -> exercise name -> strings that must not appear in its hint or its diagnoses (the
# sympy string of the expected answer is added to each). The strings are those of the former
# per-lecture tests; lecture 2 and exercise 1.3 had none, theirs are taken from the solutions.
GIVEAWAYS = {
    "01": {
        "holding_torque": ["r sin θ", "sin(θ)"],
        "torque_for_acceleration": ["I + m r²", "I + m*r**2"],
        "forward_or_inverse": ["forward, inverse, inverse, forward, inverse",
                               "inverse (actuator sizing)",
                               "forward (the motion under zero torque)"],
    },
    "02": {
        "spring_mass_eom": ["m ẍ + k x", "m*Derivative(x(t), (t, 2))"],
        "damped_eom": ["m ẍ + c ẋ + k x", "c*Derivative(x(t), t)"],
        "natural_frequency": ["√(k/m)", "sqrt(k/m)"],
        "steady_state_amplitude": ["√((k - m w²)² + (c w)²)", "sqrt((k - m*w**2)**2"],
    },
    "03": {
        "pendulum_eom": ["m l² θ̈ + m g l sin θ", "l**2*m*Derivative"],
        "pivot_inertia": ["I + m r²", "I + m*r**2"],
        "natural_frequency": ["√(m g r", "sqrt(g*m*r"],
        "holding_torque": ["10.6", "8.49"],
    },
    "04": {
        "mass_matrix": ["2 l1 r2", "l1 r2 c2", "l1*r2*cos"],
        "coriolis_matrix": ["b s2", "sin(theta2", "sin θ2 θ̇"],
        "gravity_vector": ["m1 r1 + m2 l1", "cos(theta1"],
        "rod_arm_misprints": ["m2 l2²/3", "m2 l1 l2 s2 θ̇1 θ̇2", "l2**2*m2/3"],
    },
    "05": {
        "constraint_jacobian": ["[2x, 2y]", "2*x"],
        "tension_at_bottom": ["3 - 2 cos", "3 - 2*cos"],
        "multiplier_value": ["10.63", "17.01"],
    },
    "06": {
        "viscous_friction": ["-d1", "-d2 θ̇₂"],
        "pressing_torques": ["τ = Jᵀ F"],
        "reflected_inertia": ["N² J_m", "N**2"],
        "holding_motor_torque": ["0.152", "15.2"],
    },
}

LECTURES = sorted(GIVEAWAYS)
CASES = [(lecture, name) for lecture in LECTURES for name in GIVEAWAYS[lecture]]
IDS = [f"{lecture}-{name}" for lecture, name in CASES]

# the wrapper's words when a check raised inside (Exercise.check, then compare)
SWALLOWED = ("could not check this answer", "could not be checked (")

ZETA = sp.Symbol("zeta")  # no exercise knows it

# answers that are no formula at all: "invalid" for every exercise
NOT_FORMULAS = {
    "banana": "banana",
    "a formula in quotes": "m*x'' + k*x",
    "a dict": {"a": 1},
    "a dict of values": {"m": 1},
    "a function": lambda x: x,
    "a function of nothing": lambda: 0,
    "an object": object(),
    "a bool": True,
    "a ragged list": [[1, 2], [3]],
    "an inequality": sp.Symbol("x") > 1,
}

# plainly wrong values: refused, as "incorrect" or "invalid" depending on the exercise
WRONG_VALUES = {
    "42": lambda expected: 42,
    "0": lambda expected: 0,
    "1j": lambda expected: 1j,
    "np.ones(3)": lambda expected: np.ones(3),
    "a list one too long": lambda expected: [1] * (_size(expected) + 1),
    "zeta": lambda expected: ZETA,
    "zeta + 1": lambda expected: ZETA + 1,
}
UNKNOWN_SYMBOL_KINDS = ("zeta", "zeta + 1")

# exercise, wrong answer kind -> reason, for checks that raise (a library bug to fix)
RAISES = {}


def _exercise(lecture, name):
    return getattr(rd.checking.exercises(lecture), name)


def _size(expected):
    if isinstance(expected, sp.MatrixBase):
        return expected.rows * expected.cols
    if isinstance(expected, (list, tuple)):
        return len(expected)
    return 1


def _is_one_formula(expected):
    return not isinstance(expected, (sp.MatrixBase, list, tuple))


def _diagnoses(exercise):
    return list(exercise.mistakes()) if exercise.mistakes else []


def _swallowed(feedback):
    return any(words in feedback.message for words in SWALLOWED)


def _cases(kinds):
    """(lecture, name, kind) for every exercise and kind, known raisers marked xfail."""
    params = []
    for lecture, name in CASES:
        for kind in kinds:
            reason = RAISES.get((lecture, name, kind))
            marks = [pytest.mark.xfail(reason=reason, strict=True)] if reason else []
            params.append(pytest.param(lecture, name, kind, marks=marks,
                                       id=f"{lecture}-{name}-{kind}"))
    return params


def assert_refused(feedback, statuses=("incorrect", "invalid")):
    assert isinstance(feedback, Feedback)
    assert not feedback.passed and not feedback
    assert isinstance(feedback.message, str) and feedback.message.strip()
    assert not _swallowed(feedback), f"the check raised inside: {feedback.message}"
    assert feedback.status in statuses, (feedback.status, feedback.message)


# -- 1. the registry ---------------------------------------------------------------------------

def test_the_table_lists_every_registered_exercise():
    registered = {(exercise.lecture, exercise.name) for exercise in rd.checking.all_exercises()}
    assert registered == set(CASES)


@pytest.mark.parametrize("lecture", LECTURES)
def test_the_lecture_registers_exactly_its_exercises(lecture):
    ex = rd.checking.exercises(lecture)
    assert sorted(vars(ex)) == sorted(GIVEAWAYS[lecture])
    by_number = rd.checking.exercises(int(lecture))          # 3 and "03" are the same lecture
    assert all(getattr(by_number, name) is exercise for name, exercise in vars(ex).items())


@pytest.mark.parametrize("lecture, name", CASES, ids=IDS)
def test_the_exercise_has_its_lecture_title_hint_and_solution(lecture, name):
    exercise = _exercise(lecture, name)
    assert isinstance(exercise, Exercise)
    assert exercise.lecture == lecture and exercise.name == name
    for text in (exercise.title, exercise.hint_text, exercise.solution_text):
        assert isinstance(text, str) and text.strip()
    assert exercise.hint() == exercise.hint_text
    assert exercise.solution() == exercise.solution_text


# -- 2. a missing answer -----------------------------------------------------------------------

@pytest.mark.parametrize("blank", [None, NOT_ATTEMPTED, ...], ids=["None", "NOT_ATTEMPTED", "..."])
@pytest.mark.parametrize("lecture, name", CASES, ids=IDS)
def test_a_missing_answer_is_not_attempted(lecture, name, blank):
    fb = _exercise(lecture, name).check(blank)
    assert isinstance(fb, Feedback)
    assert fb.status == "not attempted"
    assert not fb.passed and fb.score == 0.0


# -- 3. no giveaways ---------------------------------------------------------------------------

@pytest.mark.parametrize("lecture, name", CASES, ids=IDS)
def test_hints_and_diagnoses_do_not_give_the_answer_away(lecture, name):
    exercise = _exercise(lecture, name)
    giveaways = [*GIVEAWAYS[lecture][name], str(exercise.expected())]
    for text in [exercise.hint(), *_diagnoses(exercise)]:
        for giveaway in giveaways:
            assert giveaway not in text, (giveaway, text)


@pytest.mark.parametrize("lecture, name", CASES, ids=IDS)
def test_the_giveaways_are_the_answer_as_the_solution_writes_it(lecture, name):
    # a giveaway that matches nothing would let the test above pass whatever the hints say
    solution = _exercise(lecture, name).solution_text
    assert any(giveaway in solution for giveaway in GIVEAWAYS[lecture][name])


# -- 4. wrong kinds of answer ------------------------------------------------------------------

@pytest.mark.parametrize("lecture, name, kind", _cases(NOT_FORMULAS))
def test_an_answer_that_is_no_formula_is_invalid(lecture, name, kind):
    assert_refused(_exercise(lecture, name).check(NOT_FORMULAS[kind]), statuses=("invalid",))


@pytest.mark.parametrize("lecture, name, kind", _cases(WRONG_VALUES))
def test_a_plainly_wrong_value_is_refused_with_feedback(lecture, name, kind):
    exercise = _exercise(lecture, name)
    expected = exercise.expected()
    fb = exercise.check(WRONG_VALUES[kind](expected))
    if kind in UNKNOWN_SYMBOL_KINDS and _is_one_formula(expected):
        # a matrix answer is told its shape first; a single formula, its unknown symbol
        assert_refused(fb, statuses=("invalid",))
        assert fb.diagnosis == "unknown symbol" and "zeta" in fb.message
    else:
        assert_refused(fb)


def _answer_is_words(lecture, name):
    # an exercise missing from the registry is kept, to fail in the test, not at collection
    exercise = getattr(rd.checking.exercises(lecture), name, None)
    return exercise is not None and isinstance(exercise.expected(), (list, tuple))


# the exercises whose answer is a formula, a matrix or a number (not 1.3's list of words)
SYMBOLIC = [case for case in CASES if not _answer_is_words(*case)]


@pytest.mark.parametrize("lecture, name", SYMBOLIC, ids=[f"{lec}-{name}" for lec, name in SYMBOLIC])
def test_the_answer_with_an_unknown_symbol_names_it(lecture, name):
    exercise = _exercise(lecture, name)
    expected = exercise.expected()
    if isinstance(expected, sp.MatrixBase):
        answer = expected + ZETA * sp.ones(*expected.shape)
    else:
        answer = expected + ZETA
    fb = exercise.check(answer)
    assert_refused(fb, statuses=("invalid",))
    assert fb.diagnosis == "unknown symbol" and "zeta" in fb.message


def test_the_swallowed_exception_is_recognised():
    # if the checker's fallback words change, the test above could no longer see a raise
    boom = Exercise("99", "boom", "Raises", check_fn=lambda answer: 1 / 0)
    assert _swallowed(boom.check(1))

    class Broken(sp.Function):
        def _eval_evalf(self, prec):
            raise ValueError("broken")

        def _eval_is_finite(self):
            raise ValueError("broken")

    x = sp.Symbol("x")
    assert _swallowed(compare(Broken(x), x))


@pytest.mark.parametrize("lecture, name", CASES, ids=IDS)
def test_the_repr_of_an_exercise_shows_no_answer_hint_or_solution(lecture, name):
    exercise = getattr(rd.checking.exercises(lecture), name)
    shown = repr(exercise) + repr(rd.checking.exercises(lecture))
    for secret in (exercise.hint_text, exercise.solution_text):
        assert not secret or secret not in shown
    assert "expected=" not in shown and "mistakes=" not in shown
