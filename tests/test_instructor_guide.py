"""The instructor guide's worked example runs and does what the guide says."""

import re
from pathlib import Path

import sympy as sp

import robodyn as rd
from robodyn.checking.exercise import fingerprint, load_exercises, load_fingerprint

GUIDE = Path(__file__).resolve().parents[1] / "book" / "instructor.md"


def test_the_guides_exercise_works_as_the_guide_says(tmp_path, monkeypatch):
    text = GUIDE.read_text(encoding="utf-8")
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    (tmp_path / "exercises").mkdir()
    (tmp_path / "exercises" / "lecture09.py").write_text(code, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    ex = rd.checking.exercises("09")
    t, r = rd.t, rd.dynamicsymbols("r")
    m, Omega = sp.symbols("m Omega", positive=True)
    assert ex.bead_energy.check(m * (r.diff(t)**2 + Omega**2 * r**2) / 2).passed
    assert ex.bead_energy.check(m * r.diff(t)**2 / 2 + m * (Omega * r)**2 / 2).passed
    forgot = ex.bead_energy.check(m * r.diff(t)**2 / 2)
    assert forgot.message.startswith("Not yet: the rod turns, so the bead also moves across")
    assert "&#10008;</b> <b>Not yet:</b> the rod turns" in forgot._repr_html_()
    sign = ex.bead_energy.check(m * (r.diff(t)**2 - Omega**2 * r**2) / 2)
    assert "it looks as if one term has the wrong sign" in sign.message
    assert ex.bead_energy.hint().startswith("Write the bead's position")
    assert ex.bead_energy.solution().startswith("v² = ṙ² + (Ω r)²")
    # the student edition: the same verdicts from the fingerprint, no solution
    import json

    (tmp_path / "lecture09.json").write_text(json.dumps(fingerprint(
        tmp_path / "exercises" / "lecture09.py")))
    student = load_fingerprint(tmp_path / "lecture09.json")["bead_energy"]
    assert student.check(m * r.diff(t)**2 / 2).message == forgot.message
    assert "kept by the instructor" in student.solution()
    assert list(load_exercises(tmp_path / "exercises" / "lecture09.py")) == ["bead_energy"]
