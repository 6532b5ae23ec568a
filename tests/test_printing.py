"""rd.init_printing and rd.printing.vlatex: sympy's mechanics printing, from printers that
need no sympy.physics.vector."""

import json

from tests.fresh_python import run_fresh

# a notebook's display of a few expressions, in an IPython shell of its own
SHOW = """
import json, sys
import sympy as sp
from IPython.core.interactiveshell import InteractiveShell
import robodyn as rd
ip = InteractiveShell.instance()
{setup}
before = 'sympy.physics.vector' in sys.modules
terminal = 'IPython.terminal.interactiveshell' in sys.modules
theta = rd.dynamicsymbols('theta')
l, g = sp.symbols('l g', positive=True)
shown = [ip.display_formatter.format(e)[0] for e in
         (theta.diff(rd.t, 2) + g / l * sp.sin(theta), sp.Matrix([theta.diff(rd.t), theta]))]
after = 'sympy.physics.vector' in sys.modules
print(json.dumps({{'before': before, 'after': after, 'terminal': terminal, 'shown': shown}}))
"""


def show(setup):
    return json.loads(run_fresh(SHOW.format(setup=setup)).strip().splitlines()[-1])


def test_init_printing_shows_what_init_vprinting_shows_and_imports_it_late():
    ours = show("rd.init_printing(ip=ip)")
    theirs = show("from sympy.physics.mechanics import init_vprinting\n"
                  "init_vprinting(use_latex='mathjax', ip=ip)")
    # a notebook pays neither for sympy.physics.vector nor for IPython's terminal
    assert ours["before"] is False and ours["after"] is False and ours["terminal"] is False
    assert theirs["terminal"] is True  # what sympy's own init_printing imports to decide
    assert ours["shown"] == theirs["shown"]
    latex = ours["shown"][0]["text/latex"]
    assert r"\ddot{\theta}" in latex and r"\sin{\left(\theta \right)}" in latex
    assert "θ̈" in ours["shown"][0]["text/plain"]


def test_without_it_a_derivative_prints_as_sympy_prints_it():
    plain = show("sp.init_printing(use_latex='mathjax', ip=ip)")
    assert r"\ddot{\theta}" not in plain["shown"][0]["text/latex"]


def test_outside_a_notebook_sympy_decides():
    probe = ("import sys, sympy as sp, robodyn as rd\n"
             "rd.init_printing()\n"
             "theta = rd.dynamicsymbols('theta')\n"
             "sys.displayhook(theta.diff(rd.t))\n")
    assert run_fresh(probe).strip() == "θ̇"  # sympy's own plain-Python printing, with the dot


def test_each_printer_prints_what_sympys_mechanics_printer_prints():
    import sympy as sp
    from sympy.physics.vector import printing as theirs

    import robodyn as rd
    from robodyn import printing as ours

    t = rd.t
    q1, q2, th = rd.dynamicsymbols("q1 q2 theta")
    a, m, l = sp.symbols("a m l", positive=True)
    f, tau_C = sp.Function("f"), sp.Function("tau_C")(t)
    exprs = [q1, th.diff(t), q1.diff(t, 2), q1.diff(t, 3), q1.diff(t, 4), q1.diff(t, 5),
             th.diff(t) ** 2, sp.sin(q1 + q2) ** 2 * q2.diff(t), q1.diff(t) / q1.diff(t, 2),
             sp.sqrt(th.diff(t)), th.diff(t) ** sp.Rational(3, 2), 1 / q1 ** 3,
             sp.Matrix([[q1, th.diff(t)], [m * l ** 2, sp.cos(th)]]),
             sp.Derivative(q1 * q2, t), f(t, a), sp.Derivative(f(t, a), t),
             sp.Derivative(f(t, a), a), sp.Derivative(q1, q2), tau_C, tau_C.diff(t),
             sp.Eq(m * th.diff(t, 2), -a * sp.sin(th)), sp.Symbol("t"), sp.Abs(q1.diff(t)),
             sp.exp(-a * t) * sp.cos(th), sp.Min(q1, q2), "text"]
    for e in exprs:
        assert ours.vlatex(e) == theirs.vlatex(e), e
        assert ours._vsstrrepr(e) == theirs.vsstrrepr(e), e
        for unicode in (True, False):
            assert ours._vpprint(e, use_unicode=unicode) == theirs.vpprint(
                e, use_unicode=unicode), (e, unicode)
    # what the dots look like, so that the comparison above cannot pass on two blanks
    assert ours.vlatex(q1.diff(t, 2)) == r"\ddot{q}_{1}"
    assert ours._vpprint(th.diff(t)) == "θ̇"
    assert ours._vsstrrepr(q1.diff(t)) == "q1'"
    # where sympy's pretty printer fails (a function of its own printer), this one prints
    assert ours._vpprint(sp.gamma(th)) == "Γ(θ)"
