"""sympy output as the course writes it: θ̇ for dθ/dt, θ for θ(t).

`init_printing` turns on sympy's mechanics printing (``init_vprinting`` of
sympy.physics.vector) with its printers loaded when the first expression is shown:
importing sympy.physics.vector takes a fifth to a third of a second, a notebook's
first cell is quicker without it, and a page that shows no formula never pays it.
"""

import builtins
import sys

import sympy as sp


def _printer(name):
    """sympy.physics.vector.printing's `name` (vlatex, vpprint, vsstrrepr), imported on
    its first call."""
    def printer(expr, **settings):
        from sympy.physics.vector import printing

        return getattr(printing, name)(expr, **settings)

    printer.__name__ = name
    return printer


# vlatex is public: a cell that writes a formula into a text (a Latex display) uses it
vlatex, _vpprint, _vsstrrepr = (_printer(name) for name in ("vlatex", "vpprint", "vsstrrepr"))


def init_printing(use_latex="mathjax", **options):
    r"""Print sympy results with dots for time derivatives, as sympy's ``init_vprinting``.

    The same printers and the same output as
    ``sympy.physics.mechanics.init_vprinting(use_latex=..., **options)``; the options are
    those of ``sympy.init_printing``. Call it once, in a notebook's first cell.

    Example:
        >>> import robodyn as rd
        >>> rd.init_printing()          # doctest: +SKIP
        >>> theta = rd.dynamicsymbols("theta")
        >>> print(rd.printing.vlatex(theta.diff(rd.t)))   # what a notebook then shows
        \dot{\theta}
    """
    if set(options) <= {"ip"} and _notebook(options.get("ip"), use_latex):
        return
    sp.init_printing(use_latex=use_latex, str_printer=_vsstrrepr, pretty_printer=_vpprint,
                     latex_printer=vlatex, **options)


def _notebook(ip, use_latex):
    """In a notebook's kernel, what sympy.init_printing(use_latex=..., str_printer=...,
    pretty_printer=..., latex_printer=...) does there, done; True if done.

    sympy's init_printing imports IPython.terminal (and prompt_toolkit, a fifth of a second)
    only to learn that the shell is not a terminal. Where that module is not loaded, no
    shell can be one of its terminals: the answer is known without it. Anywhere else
    (a terminal, plain Python, other options) this returns False and sympy decides.
    """
    from sympy.interactive import printing
    from sympy.printing.printer import Printer

    ip = ip if ip is not None else getattr(builtins, "get_ipython", lambda: None)()
    if (ip is None or "IPython.terminal.interactiveshell" in sys.modules or printing.NO_GLOBAL
            or "ipython-console" in "".join(sys.argv) or not printing._is_ipython(ip)):
        return False
    # what sympy does for a shell that is not a terminal: unicode (and LaTeX) on, then the
    # formatters
    use_latex = True if use_latex is None else use_latex
    Printer.set_global_settings(order=None, use_unicode=True, wrap_line=None, num_columns=None)
    printing._init_ipython_printing(ip, _vpprint, use_latex, False, None, "Transparent",
                                    "10pt", "plain", True, vlatex, 1.0)
    return True
