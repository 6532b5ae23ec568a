"""sympy output as the course writes it: θ̇ for dθ/dt, θ for θ(t).

`init_printing` turns on the mechanics printing of sympy's ``init_vprinting``
(sympy.physics.vector) with printers of this module that print the same: importing
sympy.physics.vector to get its printers takes a fifth of a second, which a lecture
that uses no vectors should not pay. ``vlatex(expr)`` is the LaTeX of that printing.

Example:
    >>> import robodyn as rd
    >>> q1 = rd.dynamicsymbols("q1")
    >>> rd.printing.vlatex(q1.diff(rd.t, 2) + q1**2)
    'q_{1}^{2} + \\ddot{q}_{1}'
"""

import builtins
import sys

import sympy as sp
from sympy.core.function import AppliedUndef, Derivative, UndefinedFunction
from sympy.printing.latex import LatexPrinter
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pretty.pretty import PrettyPrinter
from sympy.printing.pretty.pretty_symbology import center_accent, pretty_use_unicode
from sympy.printing.str import StrPrinter

_T = sp.Symbol("t")  # the time of rd.dynamicsymbols (and of sympy's)
_DOTS_LATEX = {1: r"\dot", 2: r"\ddot", 3: r"\dddot", 4: r"\ddddot"}
_DOTS_UNICODE = {0: "", 1: "\N{COMBINING DOT ABOVE}", 2: "\N{COMBINING DIAERESIS}",
                 3: "\N{COMBINING THREE DOTS ABOVE}", 4: "\N{COMBINING FOUR DOTS ABOVE}"}


def _of_time(expr):
    """q(t): an undefined function of the time alone, which prints as q."""
    return isinstance(expr, AppliedUndef) and expr.args == (_T,)


class _LatexPrinter(LatexPrinter):
    """q for q(t), and dots for its time derivatives up to the fourth."""

    def _print_Function(self, expr, exp=None):
        if not _of_time(expr):
            special = getattr(self, "_print_" + expr.func.__name__, None)
            if special is not None and not isinstance(type(expr), UndefinedFunction):
                return special(expr, exp)  # Γ(x), say, called here from a derivative
            return super()._print_Function(expr, exp)
        name = sp.Symbol(expr.func.__name__)
        if exp is None:
            return self._print(name)
        base = self.parenthesize_super(self.parenthesize(name, PRECEDENCE["Pow"]))
        return f"{base}^{{{exp}}}"

    def _print_Derivative(self, expr):
        expr = expr.doit()  # an unevaluated d/dt of a product prints as its value
        if not isinstance(expr, Derivative):
            return rf"\left({self.doprint(expr)}\right)"
        order = len(expr.variables)
        if any(v != _T for v in expr.variables) or order not in _DOTS_LATEX:
            return super()._print_Derivative(expr)
        # the dots go on the letter, a subscript stays below: \dot{q}_{1}
        letter, _, index = self._print_Function(expr.expr).partition("_")
        return f"{_DOTS_LATEX[order]}{{{letter}}}" + (f"_{index}" if index else "")


class _PrettyPrinter(PrettyPrinter):
    """The unicode picture: q for q(t), a combining dot per time derivative."""

    def _print_Function(self, e, *args, **kwargs):
        if not _of_time(e):
            return super()._print_Function(e, *args, **kwargs)
        return self._print_Symbol(sp.Symbol(e.func.__name__))

    def _print_Derivative(self, deriv):
        order = len(deriv.variables)
        if any(v != _T for v in deriv.variables) or not _of_time(deriv.expr) or order > 4:
            return super()._print_Derivative(deriv)
        form = self._print_Function(deriv.expr)
        if len(form.picture) > 1:  # a name drawn on several lines: the general form
            return super()._print_Derivative(deriv)
        if self._use_unicode:
            form.picture = [center_accent(form.picture[0], _DOTS_UNICODE[order])]
        else:
            form.picture[0] += "'" * order + "(t)"
        return form


class _StrReprPrinter(StrPrinter):
    """The plain text: q for q(t), q' for its rate (strings as their repr)."""

    def _print_Derivative(self, e):
        if isinstance(type(e.expr), UndefinedFunction) and _T in e.variables:
            return str(e.expr.func) + "'" * len(e.variables)
        return StrPrinter().doprint(e)

    def _print_Function(self, e):
        if isinstance(type(e), UndefinedFunction):
            return StrPrinter().doprint(e).replace(f"({_T})", "")
        return e.func.__name__ + f"({self.stringify(e.args, ', ')})"

    def _print_str(self, s):
        return repr(s)


def vlatex(expr, **settings):
    """The LaTeX of expr with q for q(t) and dots for its rates (sympy's vlatex).

    Example:
        >>> import robodyn as rd
        >>> rd.printing.vlatex(rd.dynamicsymbols("theta").diff(rd.t))
        '\\dot{\\theta}'
    """
    return _LatexPrinter(settings).doprint(expr)


def _vpprint(expr, **settings):
    printer = _PrettyPrinter(settings)
    unicode = pretty_use_unicode(printer._settings["use_unicode"])
    try:
        return printer.doprint(expr)
    finally:
        pretty_use_unicode(unicode)


def _vsstrrepr(expr, **settings):
    return _StrReprPrinter(settings).doprint(expr)


def init_printing(use_latex="mathjax", **options):
    r"""Print sympy results with dots for time derivatives, as sympy's ``init_vprinting``.

    The same output as ``sympy.physics.mechanics.init_vprinting(use_latex=..., **options)``,
    from this module's printers; the options are those of ``sympy.init_printing``. Call it
    once, in a notebook's first cell.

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
