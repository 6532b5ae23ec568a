"""rd.init_printing: sympy's mechanics printing, its printers loaded when first used."""

import json
import subprocess
import sys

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
print(json.dumps({{'before': before, 'terminal': terminal, 'shown': shown}}))
"""


def show(setup):
    done = subprocess.run([sys.executable, "-c", SHOW.format(setup=setup)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_init_printing_shows_what_init_vprinting_shows_and_imports_it_late():
    ours = show("rd.init_printing(ip=ip)")
    theirs = show("from sympy.physics.mechanics import init_vprinting\n"
                  "init_vprinting(use_latex='mathjax', ip=ip)")
    # the first cell pays neither for sympy.physics.vector nor for IPython's terminal
    assert ours["before"] is False and ours["terminal"] is False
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
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr

    assert done.stdout.strip() == "θ̇"  # sympy's own plain-Python printing, with the dot
