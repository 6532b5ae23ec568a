"""sympy output as the course writes it: θ̇ for dθ/dt, θ for θ(t).

`init_printing` turns on sympy's mechanics printing (``init_vprinting`` of
sympy.physics.vector) with its printers loaded when the first expression is shown:
importing sympy.physics.vector takes a fifth to a third of a second, a notebook's
first cell is quicker without it, and a page that shows no formula never pays it.
"""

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
    sp.init_printing(use_latex=use_latex, str_printer=_vsstrrepr, pretty_printer=_vpprint,
                     latex_printer=vlatex, **options)
