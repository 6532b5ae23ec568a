"""The exercise API of robodyn.checking: the four kinds, numbers to a stated precision,
fingerprints, and clear messages (never a traceback) for every broken file."""

import json
import math

import numpy as np
import pytest
import sympy as sp

import robodyn as rd
from robodyn.checking import Choice, ExerciseError, Formula, Function, Number
from robodyn.checking.exercise import (
    exercises,
    find_exercise_file,
    fingerprint,
    load_exercises,
    load_fingerprint,
)

m, g, l = sp.symbols("m g l", positive=True)
th = rd.dynamicsymbols("theta")
t = rd.t


def _file(folder, text, lecture="09"):
    (folder / "exercises").mkdir(exist_ok=True)
    path = folder / "exercises" / f"lecture{lecture}.py"
    path.write_text(text, encoding="utf-8")
    return path


HEADER = ("import numpy as np\nimport sympy as sp\nimport robodyn as rd\n"
          "from robodyn.checking import Choice, Formula, Function, Number\n"
          "m, g, l = sp.symbols('m g l', positive=True)\n")


# -- numbers, to their stated precision -----------------------------------------------------

def test_a_number_is_accepted_to_its_stated_precision():
    ex = Number(name="hold", title="hold", expected=10.6189, precision=3, unit="N·m")
    for right in (10.6189, 10.62, 10.6, 10.61, 10.649, 10.6189 * (1 + 1e-12),
                  np.float64(10.62), sp.Float(10.62), [10.62], np.array([10.62])):
        fb = ex.check(right)
        assert fb.passed and fb.message == "Correct (to 3 significant figures, in N·m).", right
    for wrong in (10.7, 10.5, 10.66, 1.06, 106.2):
        assert not ex.check(wrong).passed, wrong
    coarse = ex.check(11)
    assert coarse.diagnosis == "too coarse" and "give 3 significant figures" in coarse.message
    assert ex.check(10.7).diagnosis == "close"
    assert "right, but in N·mm" in ex.check(10618.9).message
    assert ex.check(-10.62).diagnosis == "sign"
    assert "twice" in ex.check(21.24).message


def test_rounding_boundaries_and_more_figures_than_asked():
    # 10.6499999: three figures give 10.6; 10.65 (four figures, rightly rounded) passes too
    ex = Number(name="b", title="b", expected=10.6499999, precision=3)
    for right in (10.6, 10.65, 10.6499999, 10.64999990000001):
        assert ex.check(right).passed, right
    assert not ex.check(10.7).passed
    # a value on the boundary, computed anew with the noise of floating point
    edge = Number(name="e", title="e", expected=2.45, precision=2)
    assert edge.check(2.45 * (1 - 1e-15)).passed and edge.check(2.45 * (1 + 1e-15)).passed
    assert edge.check(2.4).passed and edge.check(2.5).passed  # both roundings of 2.45


def test_units_that_fit_are_diagnosed():
    rad = Number(name="a", title="a", expected=0.5236, precision=3, unit="rad")
    assert "right, but in degrees" in rad.check(30.0).message
    speed = Number(name="w", title="w", expected=12.5, precision=3, unit="rad/s")
    assert "right, but in rpm" in speed.check(12.5 * 60 / (2 * math.pi)).message
    assert "right, but in Hz" in speed.check(12.5 / (2 * math.pi)).message
    length = Number(name="x", title="x", expected=0.0125, precision=3, unit="m")
    assert "right, but in mm" in length.check(12.5).message


def test_a_number_exercise_refuses_what_is_not_a_number():
    ex = Number(name="n", title="n", expected=3.21, precision=3, mistakes={"forgot g": 0.327})
    assert ex.check(0.327).message == "Not yet: forgot g"
    assert ex.check(None).status == "not attempted"
    for bad, says in [("3.21", "string"), (True, "True/False"), (m * g, "still holds g, m"),
                      ([1.0, 2.0], "holds 2 values"), (float("nan"), "NaN"), ({}, "dict"),
                      (3 + 1j, "complex")]:
        fb = ex.check(bad)
        assert fb.status == "invalid" and says in fb.message, (bad, fb.message)
    with pytest.raises(ExerciseError, match="precision must be a whole number"):
        Number(name="n", title="n", expected=1.0, precision=0)
    with pytest.raises(ExerciseError, match="unit must be one of"):
        Number(name="n", title="n", expected=1.0, precision=3, unit="furlongs")


# -- formulas, functions, choices -------------------------------------------------------------

def test_a_formula_with_ranges_and_no_bare_numbers():
    ex = Formula(name="f", title="f", expected=sp.sqrt(1 - m), symbols=[m],
                 ranges={"m": (0.1, 0.9)})
    assert ex.check(sp.sqrt(1 - m)).passed  # real only where m < 1: the range says so
    bare = Formula(name="b", title="b", expected=sp.Integer(6))
    fb = bare.check(6)
    assert fb.diagnosis == "misconfigured" and "bare number" in fb.message
    with pytest.raises(ExerciseError, match="make it a Number"):
        bare.key()
    bad_range = Formula(name="r", title="r", expected=m, ranges={"m": (2, 1)})
    assert "ranges['m'] must be (low, high)" in bad_range.check(m).message


def test_an_expected_answer_that_does_not_evaluate_at_its_points_says_so(tmp_path):
    path = _file(tmp_path, HEADER + "EXERCISES = [Formula(name='log', title='log', "
                                    "expected=sp.log(-m) * sp.zoo)]\n")
    ex = load_exercises(path)["log"]
    fb = ex.check(m)
    assert fb.status == "invalid" and fb.diagnosis == "misconfigured"
    assert "lecture09.py, exercise 'log'" in fb.message and "not finite" in fb.message
    assert "please tell the instructor" in fb.message.lower()


def test_a_function_answer():
    ex = Function(name="x", title="x(t)", expected=lambda t, x0: x0 * np.cos(2 * t),
                  arguments={"t": (0, 5), "x0": (-1, 1)},
                  mistakes={"the frequency is 1/2, not 2": lambda t, x0: x0 * np.cos(t / 2)})
    assert ex.check(lambda t, x0: x0 * math.cos(2 * t)).passed
    assert ex.check(lambda t, x0: x0 * np.cos(t / 2)).message == \
        "Not yet: the frequency is 1/2, not 2"
    assert "sign" in ex.check(lambda t, x0: -x0 * np.cos(2 * t)).message
    assert "arguments (t, x0)" in ex.check(lambda t: t).message
    assert "raised ZeroDivisionError" in ex.check(lambda t, x0: 1 / 0).message
    assert "returns 2 value(s), but 1 is expected" in ex.check(lambda t, x0: [t, x0]).message
    assert ex.check(m * g).status == "invalid"
    assert ex.check(None).status == "not attempted"


def test_a_choice_answer():
    ex = Choice(name="c", title="c", options=("forward", "inverse"),
                expected=["forward", "inverse", "inverse"])
    assert ex.check(["Forward ", "inverse", "INVERSE"]).passed
    assert ex.check(["inverse", "forward", "forward"]).diagnosis == "all wrong"
    assert ex.check(["inverse"] * 3).diagnosis == "all the same"
    assert "1 of the 3 items is answered wrongly" in ex.check(
        ["forward", "forward", "inverse"]).message
    assert "has 2 entries, but there are 3" in ex.check(["forward", "inverse"]).message
    assert "Entry 2 of your answer is 'sideways'" in ex.check(
        ["forward", "sideways", "inverse"]).message
    assert ex.check("forward").status == "invalid"


# -- fingerprints: same verdicts, no key --------------------------------------------------------

def test_a_fingerprint_gives_the_same_verdicts_and_holds_no_key(tmp_path):
    path = _file(tmp_path, HEADER + (
        "th = rd.dynamicsymbols('theta')\nt = rd.t\n"
        "EXERCISES = [\n"
        "  Formula(name='eom', title='eom', expected=m*l**2*th.diff(t, 2) + m*g*l*sp.sin(th),\n"
        "          mistakes={'the sign of V': m*l**2*th.diff(t, 2) - m*g*l*sp.sin(th)},\n"
        "          symbols=[m, g, l, th], up_to_sign=True, solution='THE WORKED SOLUTION'),\n"
        "  Number(name='n', title='n', expected=10.6189, precision=3, unit='rad/s'),\n"
        "  Function(name='f', title='f', expected=lambda x: x**3, arguments={'x': (-2, 2)}),\n"
        "  Choice(name='c', title='c', options=('yes', 'no'), expected=['no', 'yes']),\n"
        "]\n"))
    data = fingerprint(path)
    text = json.dumps(data)
    for secret in ("THE WORKED SOLUTION", "10.6189", "10.62", "sin(theta", "\"no\", \"yes\""):
        assert secret not in text
    (tmp_path / "lecture09.json").write_text(text)
    full, mine = load_exercises(path), load_fingerprint(tmp_path / "lecture09.json")
    answers = {
        "eom": [m * l**2 * th.diff(t, 2) + m * g * l * sp.sin(th), m * g * l * sp.sin(th),
                m * l**2 * th.diff(t, 2) - m * g * l * sp.sin(th), "x", sp.Matrix([m, g])],
        "n": [10.62, 10.7, 11, 101.4, -10.6, "a"],
        "f": [lambda x: x * x * x, lambda x: x**2, lambda x, y: x, 3],
        "c": [["no", "yes"], ["yes", "no"], ["no", "no"], ["maybe", "no"]],
    }
    for name, items in answers.items():
        for answer in items:
            a, b = full[name].check(answer), mine[name].check(answer)
            assert (a.passed, a.status, a.message) == (b.passed, b.status, b.message)


def test_missing_and_broken_files_give_messages_not_tracebacks(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("ROBODYN_EXERCISES", raising=False)
    assert find_exercise_file(9) is None
    fb = exercises(9).anything.check(1)
    assert fb.status == "invalid" and "no exercise file for lecture 09 was found" in fb.message
    _file(tmp_path, HEADER + "EXERCISES = [Formula(name='a', title='a', expected=m\n")
    fb = exercises("09").a.check(m)
    assert "lecture09.py, line" in fb.message and "SyntaxError" in fb.message
    _file(tmp_path, HEADER + "EXERCISES = [Formula(name='a', title='a', expected=m)]\n")
    assert exercises("09").a.check(m).passed
    fb = exercises("09").b.check(m)
    assert "lecture 09 has no exercise named 'b' (its exercises: a)" in fb.message
    _file(tmp_path, HEADER + "EXERCISES = {}\n")
    assert "must define a list EXERCISES" in exercises("09").a.check(m).message
    _file(tmp_path, HEADER + "EXERCISES = [Formula(name='a', title='a', expected=m)] * 2\n")
    assert "two exercises are named 'a'" in exercises("09").a.check(m).message
    # fingerprints: missing, corrupt, one exercise's key corrupt
    (tmp_path / "exercises" / "lecture09.py").unlink()
    (tmp_path / "exercises" / "lecture09.json").write_text("{ not json")
    fb = exercises("09").a.check(m)
    assert "lecture09.json: the fingerprint file is not readable JSON" in fb.message
    (tmp_path / "exercises" / "lecture09.json").write_text('{"format": "other"}')
    assert "not a robodyn fingerprint file" in exercises("09").a.check(m).message
    (tmp_path / "x").mkdir()
    good = fingerprint(_file(tmp_path / "x", HEADER + (
        "EXERCISES = [Formula(name='a', title='a', expected=m),"
        " Number(name='n', title='n', expected=2.0, precision=2)]\n")))
    good["exercises"][0]["key"]["expected"] = {"shape": [3], "re": "AAAA"}
    (tmp_path / "exercises" / "lecture09.json").write_text(json.dumps(good))
    ex = exercises("09")
    fb = ex.a.check(m)
    assert "lecture09.json, exercise 'a': its fingerprint is corrupt" in fb.message
    assert ex.n.check(2.0).passed  # the other exercise still works
    for bad in (True, 2.5, None):
        with pytest.raises(TypeError, match="lecture must be a number"):
            exercises(bad)
    with pytest.raises(ValueError, match="lecture must be a number from 1 to 99"):
        exercises("three")


def test_an_exercise_never_shows_its_answer_in_its_repr(tmp_path):
    path = _file(tmp_path, HEADER + "EXERCISES = [Formula(name='a', title='A title', "
                                    "expected=m*g*l, hint='H', solution='S')]\n")
    ex = load_exercises(path)["a"]
    assert repr(ex) == "<exercise 09.a: A title>"
    with pytest.raises(ExerciseError, match="Python identifier"):
        Formula(name="not valid", title="x", expected=m)


def test_a_mistake_that_could_never_be_recognised_is_an_error_of_the_exercise():
    wrong_shape = Formula(name="f", title="f", expected=m * g, mistakes={"a column": [m, g]})
    assert "is not a formula of the expected answer's shape" in wrong_shape.check(m).message
    blows_up = Function(name="f", title="f", expected=lambda x: x,
                        arguments={"x": (0.5, 1.0)}, mistakes={"never finite": lambda x: x / 0.0})
    fb = blows_up.check(lambda x: x)
    assert fb.diagnosis == "misconfigured" and "'never finite'" in fb.message
