"""From symbolic equations to fast numpy functions, with the parameters bound by name.

`NumericModel` evaluates M(q), C(q, q̇), G(q), the generalized forces Q, the
inverse dynamics and the energy with code generated once per system (sympy's
lambdify with common-subexpression elimination), the parameters passed in as
numbers: a new set of parameter values (a slider moved) costs no code
generation. Every method takes one state, shape ``(n,)``, or a batch with a
leading sample axis, shape ``(samples, n)``, and answers in kind; batches are
worked through in blocks, so that the temporaries stay small and in cache.
Where a system gives an equivalent form of M q̈ + C q̇ + G (planar_arm gives
its Newton–Euler recursion) the cheaper form is evaluated, and in numpy code
each sine and cosine comes from one tangent of the half angle.
The ODE right-hand side is a generated plain-Python function (the `math`
module, q̈ solved in closed form or by an unrolled Cholesky factorization),
the fastest way to evaluate a single state from Python. `forward_dynamics`,
`inverse_dynamics`, `mass_matrix` and `energy` called with one state of plain
floats (lists, tuples or 1-D arrays) run such generated code too, which checks the
state as it reads it; anything else (a batch, a bad value) takes the numpy path,
whose checks say what is wrong, so that one state costs microseconds.

Example:
    >>> import robodyn as rd
    >>> num = rd.models.pendulum().numeric({'m': 1.0, 'l': 2.0, 'g': 9.81})
    >>> num.mass_matrix([0.3])
    array([[4.]])
"""

from __future__ import annotations

import functools
import math

import numpy as np
import sympy as sp

from ._evaluation import Unsupported, evaluate
from ._validate import check_array, check_real, check_state
from .lagrange import t

__all__ = ["NumericModel", "NumericConstraints", "bind_parameters"]


def bind_parameters(system, params):
    """Check `params` against the system's parameters; return {name: float} in its order.

    A missing or unknown name, a value that is not a finite real number, or a
    negative value for a symbol declared positive or non-negative is a ValueError
    naming it. Zero is accepted where the physics allows it (g = 0, a point mass's
    inertia, a massless link): a symbol declared positive may be 0 unless the
    system divides by it; a singular M that results is refused where it is used
    (simulate checks that M(q0) is positive definite).

    Example:
        >>> import robodyn as rd
        >>> bind_parameters(rd.models.spring_mass(), {'k': 4, 'm': 1})
        {'m': 1.0, 'k': 4.0}
    """
    wanted = system.parameters
    if params is None:
        params = {}
    if not isinstance(params, dict):
        raise TypeError(f"params must be a dict name -> number, got {type(params).__name__}")
    given = {}
    for key, value in params.items():
        name = key.name if isinstance(key, sp.Symbol) else key
        if not isinstance(name, str):
            raise TypeError(f"params keys must be parameter names (str), got {key!r}")
        given[name] = value
    unknown = [k for k in given if k not in wanted]
    if unknown:
        raise ValueError(
            f"params has unknown name{'s' if len(unknown) > 1 else ''} "
            f"{', '.join(map(repr, unknown))}; the parameters of {system.name} are "
            f"{', '.join(wanted) or '(none)'}")
    missing = [k for k in wanted if k not in given]
    if missing:
        raise ValueError(
            f"params is missing {', '.join(map(repr, missing))}; {system.name} needs "
            f"{', '.join(wanted)}")
    bound = {}
    for name, symbol in wanted.items():
        value = check_real(given[name], f"params[{name!r}]")
        if (symbol.is_positive or symbol.is_nonnegative) and value < 0:
            raise ValueError(f"params[{name!r}] must not be negative, got {value}")
        if symbol.is_positive and value == 0:
            where = system._cached("divisors", lambda: _divisors(system)).get(symbol)
            if where:
                raise ValueError(f"params[{name!r}] must be positive: {system.name} divides "
                                 f"by it (in {where}), got {value}")
        bound[name] = value
    return bound


def _divisors(system):
    """{symbol: where} for the symbols the system's expressions divide by or take the
    logarithm of ('the potential', say): those may not be 0. One walk over every
    distinct subexpression, made once per system."""
    named = [("the kinetic energy", system.kinetic), ("the potential", system.potential),
             *((f"forces[{i}]", f) for i, f in enumerate(system.forces))]
    if system.constraints is not None:
        named += [(f"constraints[{i}]", c) for i, c in enumerate(system.constraints.expressions)]
    named += [("M, C or G", entry) for key in ("M", "C", "G") if key in system._cache
              for entry in system._cache[key]]
    found, seen = {}, set()
    for label, expr in named:
        stack = [sp.sympify(expr)]
        while stack:
            node = stack.pop()
            if node in seen or not isinstance(node, sp.Basic):
                continue
            seen.add(node)
            if (isinstance(node, sp.Pow) and node.exp.is_negative) or isinstance(node, sp.log):
                for symbol in node.args[0].free_symbols:
                    found.setdefault(symbol, label)
            stack.extend(node.args)
    return found


class _Compiled:
    """The generated functions of one system, parameters as trailing arguments.

    Built once per LagrangianSystem (and kept on it); every NumericModel of that
    system shares them.
    """

    def __init__(self, system):
        n = self.n = system.n
        q = sp.symbols(f"q0:{n}", real=True)
        v = sp.symbols(f"v0:{n}", real=True)
        a = sp.symbols(f"a0:{n}", real=True)
        time = sp.Symbol("time", real=True)
        p = self._params = sp.symbols(f"p0:{len(system.parameters)}", real=True)
        plain_of = {**dict(zip(system.velocities, v, strict=True)),
                    **dict(zip(system.accelerations, a, strict=True))}
        coords = dict(zip(system.coordinates, q, strict=True))
        params = dict(zip(system.parameters.values(), p, strict=True))

        def plain(expr):  # q(t), q̇(t) -> plain symbols, t -> time, parameters -> p_k
            expr = sp.sympify(expr).xreplace(plain_of).xreplace(coords)
            return expr.xreplace(params).xreplace({t: time})

        M = [plain(e) for e in system.mass_matrix]
        C = [plain(e) for e in system.coriolis_matrix]
        G = [plain(e) for e in system.gravity_vector]
        Q = [plain(e) for e in system.forces]
        # what explicit time in T adds (a moving support): zero for the energies without t
        H = [plain(e) for e in system.rheonomic_terms]
        h = list(sp.Matrix(n, n, C) * sp.Matrix(v) + sp.Matrix(G) + sp.Matrix(H) - sp.Matrix(Q))
        tau = list(sp.Matrix(n, n, M) * sp.Matrix(a) + sp.Matrix(h))
        E = [plain(system.energy)]
        allowed = set(q) | set(v) | set(a) | {time} | set(p)
        for label, exprs in [("M", M), ("h", h), ("energy", E)]:
            bad = set().union(*(e.free_symbols for e in exprs)) - allowed
            if bad:
                raise ValueError(f"{system.name}: {label} contains {sorted(map(str, bad))}, "
                                 "which are neither coordinates nor parameters")
        # a closed form of M q̈ + C q̇ + G that the system gives (a Newton–Euler recursion,
        # say) is another way to the same inverse dynamics and, at q̈ = 0, to h
        taus, hs = [tau], [h]
        if system.rigid_body_torques is not None:
            R = [plain(e) for e in system.rigid_body_torques]
            bad = set().union(*(e.free_symbols for e in R)) - allowed
            if bad:
                raise ValueError(f"{system.name}: rigid_body_torques contains "
                                 f"{sorted(map(str, bad))}, which are neither coordinates, "
                                 "their rates nor parameters")
            taus.append([r + e - f for r, e, f in zip(R, H, Q, strict=True)])
            _check_same_torques(system.name, taus[1], tau, [*q, *v, *a, *p, time])
            hs.append([r.xreplace(dict.fromkeys(a, 0)) + e - f
                       for r, e, f in zip(R, H, Q, strict=True)])
        # M as given and expanded: expanded, each term is (parameters) x (a cosine), all
        # folded into one number; the given form may share more. The energy likewise: T
        # without t is ½ q̇ᵀ M q̇ exactly (LagrangianSystem checks that T is that quadratic
        # form), which may be cheaper than T as written
        upper = [(i, j) for i in range(n) for j in range(i, n)]
        Ms, energies = [M, [sp.expand(e) for e in M]], [E]
        if time not in E[0].free_symbols:
            V = plain(system.potential)
            for form in Ms:
                T = sum(((form[i * n + j] if i == j else 2 * form[i * n + j]) * v[i] * v[j]
                         for i, j in upper), sp.S.Zero) / 2
                energies.append([T + V])
        # M and G take the time too: with energies that hold t they change with it
        qv, qvt = [*q, time], [*q, *v, time]
        self.batch = _Batches(
            M=_cheapest(qv, Ms, p), C=_Batch(qvt, C, p), G=_Batch(qv, G, p),
            Q=_Batch(qvt, Q, p), h=_cheapest(qvt, hs, p), E=_cheapest(qvt, energies, p),
            # the whole inverse dynamics as one expression list: no (N, n, n) M
            tau=_cheapest([*q, *v, *a, time], taus, p))
        # the right-hand side takes the form of h that is cheaper in the batch code too;
        # its source also defines accelerations(time, q, v, tau), forward_dynamics' fast path
        self.rhs_source = _rhs_source(n, M, hs[self.batch["h"].chosen], q, v, time, p)
        self.rhs_code = compile(self.rhs_source, f"<right-hand side of {system.name}>", "exec")
        # one state of plain floats: plain-Python functions, generated on first use from
        # the same equivalent forms (plain Python has its own costs: each form is weighed)
        self._single_specs = {
            "M": ([("q", q)], Ms),
            # the form of the inverse dynamics the batch code found cheaper (the closed
            # forms of a long arm are too long to take out their common parts for nothing)
            "tau": ([("q", q), ("v", v), ("a", a)], lambda: [taus[self.batch["tau"].chosen]]),
            "E": ([("q", q), ("v", v)], energies)}
        self._single_codes = {}
        self._name = system.name

    def single_code(self, name):
        """The compiled source of the one-state function `name` ("M", "tau" or "E"), made on
        first use; None where the expressions hold a function plain Python cannot print."""
        if name not in self._single_codes:
            inputs, variants = self._single_specs[name]
            if callable(variants):
                variants = variants()
            try:
                source = _single_source(name, inputs, variants, self._params)
                code = compile(source, f"<{name} of {self._name}, one state>", "exec")
            except Exception:  # noqa: BLE001 - the general (numpy) path evaluates it instead
                source = code = None
            self._single_codes[name] = code
        return self._single_codes[name]


class _Batch:
    """A numpy function of the state for batches, its parameter-only parts hoisted out.

    ``constants(*params)`` gives the numbers the parameters fold into, computed once
    per parameter set; ``function(*state, *constants)`` evaluates the expressions.
    Both are generated on first use (a NumericModel needs only some of them, and of
    equivalent forms only the cheapest), ``cost`` at once.
    """

    def __init__(self, args, exprs, params):
        self._args, self._exprs, self._params = list(args), list(exprs), list(params)

    @functools.cached_property
    def _program(self):
        """The hoisted expressions, their constants and their program: made on first use
        (a NumericModel needs only some of its functions)."""
        hoisted, constants = _hoist_constants(self._exprs, set(self._params))
        self._arguments = [*self._args, *(sp.Symbol(k, real=True) for k in constants)]
        self._hoisted, self._constant_exprs = hoisted, list(constants.values())
        return _trig_cse(hoisted)

    @functools.cached_property
    def cost(self):
        """Operations per sample (sympy's count), to choose between equivalent forms."""
        program, reduced = self._program
        return sp.count_ops([e for _, e in program] + list(reduced))

    @functools.cached_property
    def function(self):
        program = self._program
        return sp.lambdify(self._arguments, self._hoisted, modules="numpy",
                           cse=lambda _: program)

    @functools.cached_property
    def constants(self):
        _ = self._program  # the constants are found with it
        return sp.lambdify(self._params, self._constant_exprs, modules="math")

    @functools.cached_property
    def scalar(self):
        """The same function for one state of plain floats (the `math` module): a
        controller calls it at every step of the integrator."""
        _ = self._program
        return sp.lambdify(self._arguments, self._hoisted, modules="math", cse=True)


class _Choice:
    """Equivalent expression lists, of which the cheapest becomes the _Batch: chosen on
    first use (each variant's program made and counted then), see _Batches."""

    def __init__(self, args, variants, params):
        self.args, self.variants, self.params = args, variants, params

    def resolve(self):
        batches = [_Batch(self.args, exprs, self.params) for exprs in self.variants]
        chosen = min(range(len(batches)), key=lambda k: batches[k].cost)
        best = batches[chosen]
        best.costs = [b.cost for b in batches]  # of every variant, in order, for the record
        best.chosen = chosen  # which variant it is
        return best


class _Batches(dict):
    """name -> _Batch, a _Choice among equivalent forms resolved on its first look-up
    (by __missing__: a plain dict look-up once it is there, as a controller's calls want)."""

    def __init__(self, **entries):
        super().__init__((k, v) for k, v in entries.items() if not isinstance(v, _Choice))
        self._choices = {k: v for k, v in entries.items() if isinstance(v, _Choice)}

    def __missing__(self, name):
        value = self[name] = self._choices.pop(name).resolve()  # KeyError for no such name
        return value


def _cheapest(args, variants, params):
    """The _Batch of whichever of the equivalent expression lists costs least (in a
    _Batches dict: chosen on first use)."""
    return _Choice(args, variants, params)


def _check_same_torques(name, given, derived, symbols):
    """Refuse a rigid_body_torques that is not M q̈ + C q̇ + G (both given here less Q):
    compared at one random point (parameters included), which two different
    expressions do not share."""
    rng = np.random.default_rng(12345)
    point = {s: complex(rng.uniform(0.5, 1.5)) for s in symbols}
    memo = {}  # the two forms share subexpressions: each is evaluated once

    def value(expr):  # the tree walker; xreplace where it knows no function
        try:
            return evaluate(expr, point, memo)
        except Unsupported:
            return complex(expr.xreplace({s: sp.Float(v.real) for s, v in point.items()}))
    for i, (a, b) in enumerate(zip(given, derived, strict=True)):
        x, y = value(a), value(b)
        if abs(x - y) > 1e-9 * (1 + abs(y)):
            raise ValueError(f"{name}: rigid_body_torques[{i}] is not (M q̈ + C q̇ + G)[{i}]: "
                             f"at a random state they differ by {(x - y).real:.6g}. "
                             "It must be the same torques in another form.")


class _TWO_OVER(sp.Function):
    """2/x, printed as such: sympy would print (x)**(-1.0), which numpy evaluates as a
    general power, at twice the cost of a division."""

    def _numpycode(self, printer):
        return f"2.0/({printer.doprint(self.args[0])})"


def _half(u):
    """u/2 as one multiplication: sympy would spread the 1/2 over the terms of a sum."""
    return sp.Mul(sp.Rational(1, 2), u, evaluate=False)


def _trig_cse(exprs):
    """Common subexpressions, with each sine and cosine taken from one tangent.

    numpy evaluates float64 sin and cos element by element (about 10 ns each
    here), but tan vectorized (about 3 ns). With t = tan(u/2), cos u = (1 - t²)/(1 + t²)
    and sin u = 2t/(1 + t²): one tan gives both, within 2⁻⁵² of np.cos and np.sin
    (tested; an absolute error, so near a zero of cos its relative error is larger).
    Returns (assignments, reduced expressions) as sympy's cse does.
    """
    found = [f for e in exprs for f in sp.preorder_traversal(e) if isinstance(f, (sp.sin, sp.cos))]
    angles = list(dict.fromkeys(f.args[0] for f in found))
    of_cos = {f.args[0] for f in found if isinstance(f, sp.cos)}
    of_sin = {f.args[0] for f in found if isinstance(f, sp.sin)}
    # the angles first (they share sums such as q0 + q1), then their sines and cosines,
    # then everything else, in which the sines and cosines are plain symbols
    program, reduced = sp.cse(angles, symbols=sp.numbered_symbols("w"))
    program = list(program)
    trig = {}
    for j, (angle, u) in enumerate(zip(angles, reduced)):
        tan, scale = sp.symbols(f"tn{j} dn{j}", real=True)
        # dn = 2/(1 + t²): then cos u = dn - 1 and sin u = dn t, two operations
        program += [(tan, sp.tan(_half(u))), (scale, _TWO_OVER(1 + tan ** 2))]
        if angle in of_cos:
            trig[sp.cos(angle)] = sp.Symbol(f"cs{j}", real=True)
            program.append((trig[sp.cos(angle)], scale - 1))
        if angle in of_sin:
            trig[sp.sin(angle)] = sp.Symbol(f"sn{j}", real=True)
            program.append((trig[sp.sin(angle)], scale * tan))
    rest, reduced = sp.cse([e.xreplace(trig) for e in exprs], symbols=sp.numbered_symbols("x"))
    return program + list(rest), list(reduced)


def _rhs_source(n, M, h, q, v, time, p):
    """Python source of f(time, y, tau) = (q̇, M⁻¹ (τ - h)) for plain floats.

    M⁻¹ is applied in closed form for n ≤ 2 and by an unrolled Cholesky
    factorization (M is symmetric positive definite) above.
    """
    printer = _printer()
    upper = [(i, j) for i in range(n) for j in range(i, n)]
    names = {s: s.name for s in (*q, *v, *p)} | {time: "time"}
    # with M expanded each of its terms is (parameters) x (a cosine), all folded into one
    # number, but the factored form can share more: keep whichever needs fewer operations
    variants = []
    forms_of_M = ([M[i * n + j] for i, j in upper], [sp.expand(M[i * n + j]) for i, j in upper])
    for entries in forms_of_M:
        exprs, constants = _hoist_constants(entries + h, set(p))
        replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"))
        cost = sp.count_ops([e for _, e in replacements] + list(reduced))
        variants.append((cost, len(variants), constants, replacements, reduced))
    _, _, constants, replacements, reduced = min(variants)
    # the parameter-only parts run once, when the definition is executed (the parameters
    # bound); the function itself does only the work that depends on the state
    head = [f"{k} = {printer.doprint(e)}" for k, e in constants.items()]
    evaluate = [f"    {printer.doprint(sym)} = {printer.doprint(e)}" for sym, e in replacements]
    for (i, j), e in zip(upper, reduced):
        evaluate.append(f"    m{i}{j} = {printer.doprint(e)}")
    for i, e in enumerate(reduced[len(upper):]):
        evaluate.append(f"    b{i} = -({printer.doprint(e)})")
    torques = [f"tau{i}" for i in range(n)]
    # rhs takes tau from the integrator as it comes; accelerations checks it as it reads it
    forced = ["    if tau is not None:", *(f"        b{i} += tau[{i}]" for i in range(n))]
    forced_checked = ["    if tau is not None:", *_read_state("tau", torques, " " * 8),
                      *_check_plain(torques, " " * 8),
                      *(f"        b{i} += tau{i}" for i in range(n))]
    # q̈ from M and b = τ - h
    solve = _solve_lines(n, lambda i, j: f"m{min(i, j)}{max(i, j)}", lambda i: f"b{i}", "a")
    coordinates, rates = [names[s] for s in q], [names[s] for s in v]
    accelerations = [f"a{i}" for i in range(n)]
    # the same body twice: for the integrator (y an array, the rates returned too) and for
    # forward_dynamics on one state (q, v and tau read and checked as one state of plain
    # floats): no call between them
    lines = head + ["def rhs(time, y, tau=None):",
                    f"    {', '.join(coordinates + rates)}, = y.tolist()",
                    *evaluate, *forced, *solve,
                    f"    return [{', '.join(rates + accelerations)}]"]
    lines += ["def accelerations(time, q, v, tau=None):",
              *_read_state("q", coordinates), *_read_state("v", rates),
              *_check_plain(coordinates + rates),
              *evaluate, *forced_checked, *solve, f"    return [{', '.join(accelerations)}]"]
    return "\n".join(lines) + "\n"


class _NotPlain(Exception):
    """Raised by generated one-state code given something other than one state of plain
    floats: the caller then takes its general path, which checks the input and says what
    is wrong."""


def _solve_lines(n, m, b, out, indent="    "):
    """Lines of plain Python that solve M x = b for x = out0, out1, ...: m(i, j) and b(i)
    are the expressions of the entries. In closed form for n <= 2, else by an unrolled
    Cholesky factorization M = L Lᵀ, then L z = b and Lᵀ x = z (M is symmetric positive
    definite; a singular M fails with ZeroDivisionError or ValueError, and the caller's
    general path says so)."""
    if n == 1:
        return [f"{indent}{out}0 = {b(0)} / {m(0, 0)}"]
    if n == 2:
        return [f"{indent}det = {m(0, 0)} * {m(1, 1)} - {m(0, 1)} * {m(0, 1)}",
                f"{indent}{out}0 = ({m(1, 1)} * {b(0)} - {m(0, 1)} * {b(1)}) / det",
                f"{indent}{out}1 = ({m(0, 0)} * {b(1)} - {m(0, 1)} * {b(0)}) / det"]
    lines = []
    for j in range(n):
        square = " - ".join([m(j, j)] + [f"L{j}_{k} * L{j}_{k}" for k in range(j)])
        lines.append(f"{indent}d{j} = 1.0 / sqrt({square})")
        for i in range(j + 1, n):
            rest = "".join(f" - L{i}_{k} * L{j}_{k}" for k in range(j))
            lines.append(f"{indent}L{i}_{j} = ({m(i, j)}{rest}) * d{j}")
    for i in range(n):
        rest = "".join(f" - L{i}_{k} * z{k}" for k in range(i))
        lines.append(f"{indent}z{i} = ({b(i)}{rest}) * d{i}")
    for i in reversed(range(n)):
        rest = "".join(f" - L{k}_{i} * {out}{k}" for k in range(i + 1, n))
        lines.append(f"{indent}{out}{i} = (z{i}{rest}) * d{i}")
    return lines


def _read_state(arg, names, indent="    "):
    """Lines of generated code that unpack `arg`, a list or tuple of floats or a 1-D array,
    into the variables `names` (a wrong length raises ValueError as it is unpacked)."""
    return [f"{indent}if {arg}.__class__ is not list:",
            f"{indent}    if {arg}.__class__ is ndarray and {arg}.ndim == 1:",
            f"{indent}        {arg} = {arg}.tolist()",
            f"{indent}    elif {arg}.__class__ is not tuple:",
            f"{indent}        raise NotPlain",
            f"{indent}{', '.join(names)}, = {arg}"]


def _check_plain(names, indent="    "):
    """Lines of generated code that raise NotPlain unless every variable in `names` is a
    finite float: bool, int, complex, numpy and sympy numbers go to the general path."""
    kinds = " or ".join(f"{x}.__class__ is not float" for x in names)
    return [f"{indent}if {kinds}:", f"{indent}    raise NotPlain",
            f"{indent}total = {' + '.join(names)}",
            f"{indent}if total - total != 0.0:  # a NaN or an infinity: inf - inf is NaN",
            f"{indent}    raise NotPlain"]


def _printer():
    """sympy's Python printer for generated code, squares of names as products: x*x is
    a third of the cost of x**2 in CPython."""
    from sympy.printing.pycode import PythonCodePrinter

    class Printer(PythonCodePrinter):
        def _print_Pow(self, expr, rational=False):
            if expr.exp == 2 and expr.base.is_Symbol:
                name = self._print(expr.base)
                return f"({name}*{name})"  # whole: it may be the base of a power
            return super()._print_Pow(expr, rational)

    return Printer({"fully_qualified_modules": False, "standard": "python3"})


def _single_source(name, inputs, variants, p):
    """Python source of ``def name(time, *inputs)`` returning the list of expressions at one
    state of plain floats, for whichever of the equivalent expression lists `variants`
    needs the fewest operations once common subexpressions are taken out.

    `inputs` is [(argument name, its symbols)], each argument a list unpacked into its
    symbols; the parameter-only parts are computed once, when the source is executed
    with the parameters p0, p1, ... as globals (a NumericModel binding them).
    """
    printer = _printer()
    best = None
    for exprs in variants:
        exprs, constants = _hoist_constants(exprs, set(p))
        replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"))
        cost = sp.count_ops([e for _, e in replacements] + list(reduced))
        if best is None or cost < best[0]:
            best = (cost, constants, replacements, reduced)
    _, constants, replacements, reduced = best

    def value(e):  # a number as a float: the answer is a float array whatever it holds
        return repr(float(e)) if e.is_Number else printer.doprint(e)
    lines = [f"{k} = {printer.doprint(e)}" for k, e in constants.items()]
    lines.append(f"def {name}(time, {', '.join(arg for arg, _ in inputs)}):")
    for arg, symbols in inputs:
        lines += _read_state(arg, [x.name for x in symbols])
    lines += _check_plain([x.name for _, symbols in inputs for x in symbols])
    lines += [f"    {printer.doprint(sym)} = {printer.doprint(e)}" for sym, e in replacements]
    lines.append(f"    return [{', '.join(value(e) for e in reduced)}]")
    return "\n".join(lines) + "\n"


def _hoist_constants(exprs, params):
    """Replace every largest parameter-only part of `exprs` by a symbol k0, k1, ...

    Returns the new expressions and {name: parameter-only expression}, in order.
    In ``2*p1*p4*cos(q1) + p3`` the product 2*p1*p4 becomes k0: computed once per
    parameter set instead of at every call.
    """
    constants, names = {}, {}

    def constant(e):
        if e.is_Number:
            return e
        if e not in names:  # a lone parameter too: the code then reads only k's
            names[e] = sp.Symbol(f"k{len(names)}", real=True)
            constants[names[e].name] = e
        return names[e]

    # each distinct subexpression once: a recursion's nested form shares most of its parts
    only_params, done = {}, {}

    def pure(e):  # bottom up: each node looked at once
        if e not in only_params:
            only_params[e] = e.free_symbols <= params if e.is_Atom else \
                all(pure(a) for a in e.args)
        return only_params[e]

    def hoist(e):
        if e in done:
            return done[e]
        if pure(e):
            out = constant(e)
        elif e.is_Atom:
            out = e
        elif isinstance(e, (sp.Add, sp.Mul)):
            fixed = [a for a in e.args if pure(a)]
            rest = [hoist(a) for a in e.args if not pure(a)]
            if fixed:
                rest.insert(0, constant(e.func(*fixed)) if len(fixed) > 1 else constant(fixed[0]))
            out = e.func(*rest)
        else:
            out = e.func(*[hoist(a) for a in e.args])
        done[e] = out
        return out

    return [hoist(e) for e in exprs], constants


# the functions generated code may call, by their plain names (and what it checks with)
_MATH_NAMES = {name: getattr(math, name) for name in dir(math) if not name.startswith("_")}
_MATH_NAMES |= {"ndarray": np.ndarray, "NotPlain": _NotPlain}

_BIG = 1e300  # a time t with -_BIG < t < _BIG is finite (and an int in it converts to float)
_array = np.array  # looked up once: the one-state paths are counted in nanoseconds
_TIMES = frozenset({float, int, np.float64})  # a time t the one-state code takes as it is
# what generated one-state code raises where it is not given one state of plain floats, or
# where the numbers leave a function's domain: then the general path answers
_NOT_FAST = (_NotPlain, TypeError, ValueError, ArithmeticError)


def _one(x, n):
    """x as a list of n finite floats when it is one state given plainly: a list or tuple
    of floats or ints (not bools), a 1-D array of them, or for n = 1 a number. Else None:
    then the general path checks x and says what is wrong. (The generated one-state code
    takes lists of floats and float arrays itself; this is its second chance, for ints.)"""
    cls = x.__class__
    if cls is list or cls is tuple:
        pass
    elif cls is np.ndarray:
        if x.ndim != 1 or x.dtype.kind not in "fiu":
            return None
        x = x.tolist()  # Python floats or ints
    elif n == 1 and (cls is float or cls is int):
        x = [x]
    else:
        return None
    if len(x) != n:
        return None
    ints = False
    for value in x:
        if value.__class__ is not float:
            if value.__class__ is not int:
                return None  # bool, str, None, complex, numpy or sympy numbers, ...
            ints = True
    if ints:
        try:
            x = [float(v) for v in x]
        except OverflowError:
            return None
    total = sum(x)
    return x if total - total == 0.0 else None  # NaN or inf somewhere: inf - inf is NaN


_BLOCK = 4096  # samples per block of a batch: the temporaries stay in cache


class NumericModel:
    """Numeric M, C, G, inverse and forward dynamics and energy of a LagrangianSystem.

    Made by ``system.numeric(params)``. Methods accept a single state or a batch
    (leading sample axis) and return arrays of matching shape. Where the
    energies, forces or constraints hold time t, the keyword ``t`` (a number, or
    one time per sample) says when; it defaults to 0.

    Example:
        >>> import robodyn as rd, numpy as np
        >>> num = rd.models.spring_mass().numeric({'m': 1.0, 'k': 4.0})
        >>> num.inverse_dynamics(np.ones((3, 1)), np.zeros((3, 1)), np.zeros((3, 1))).shape
        (3, 1)
    """

    def __init__(self, system, params=None):
        self.system = system
        self.n = system.n
        self.params = bind_parameters(system, params)
        self._code = system._cached("compiled", lambda: _Compiled(system))
        self._p = tuple(self.params.values())
        self._k = {}  # name -> the numbers the parameters fold into, made on first use
        # the right-hand side reads the parameters as globals p0, p1, ...: binding new
        # values runs the compiled definition again, which takes microseconds
        scope = dict(_MATH_NAMES)
        scope.update({f"p{k}": value for k, value in enumerate(self._p)})
        exec(self._code.rhs_code, scope)
        self._rhs = scope["rhs"]
        self._accelerations = scope["accelerations"]  # the same, for one state as lists
        self._singles = {}  # name -> the one-state function with these parameters

    def __repr__(self):
        values = ", ".join(f"{k}={v:g}" for k, v in self.params.items())
        return f"<NumericModel of {self.system.name}: {values}>"

    # -- helpers ---------------------------------------------------------------
    def _constants(self, name):
        if name not in self._k:
            self._k[name] = tuple(self._code.batch[name].constants(*self._p))
        return self._k[name]

    def _eval(self, name, *state):
        """One generated batch function at the given state arrays, this model's constants."""
        return self._code.batch[name].function(*state, *self._constants(name))

    def _eval_scalar(self, name, *state):
        """The same for one state given as plain floats: a list of floats back."""
        return self._code.batch[name].scalar(*state, *self._constants(name))

    def _single(self, name):
        """The one-state function `name` ("M", "tau" or "E") with this model's parameters
        bound: plain Python on floats, made on first use; None where it cannot be made
        (then the general path evaluates it)."""
        if name not in self._singles:
            code, function = self._code.single_code(name), None
            if code is not None:
                scope = dict(_MATH_NAMES)
                scope.update({f"p{k}": value for k, value in enumerate(self._p)})
                try:  # the parameter-only parts are computed here
                    exec(code, scope)
                    function = scope[name]
                except (ArithmeticError, ValueError):
                    pass
            self._singles[name] = function
        return self._singles[name]

    def _retry(self, function, t, states):
        """The one-state function again, with the states as lists of floats where they are
        one state given plainly in another way (ints, say); None where they are not (or it
        fails again): then the general path answers."""
        listed = [x if x is None else _one(x, self.n) for x in states]
        if any(y is None and x is not None for x, y in zip(states, listed, strict=True)):
            return None
        try:
            return function(float(t), *listed)
        except _NOT_FAST:
            return None

    def _states(self, **arrays):
        """Check and broadcast states to a common (samples, n); say if it was a batch."""
        what = self.system.name
        checked = {k: check_state(v, k, self.n, what) for k, v in arrays.items()}
        batch = any(a.ndim == 2 for a in checked.values())
        sizes = {a.shape[0] for a in checked.values() if a.ndim == 2}
        if len(sizes) > 1:
            shapes = ", ".join(f"{k} {a.shape}" for k, a in checked.items())
            raise ValueError(f"the sample axes differ: {shapes}")
        N = sizes.pop() if sizes else 1
        out = [np.broadcast_to(np.atleast_2d(a), (N, self.n)) for a in checked.values()]
        return out, batch, N

    def _time(self, time, N):
        time = check_array(time, "t", f"a number, or one time per sample ({N})")
        if time.ndim == 0:
            return float(time)
        if time.shape != (N,):
            raise ValueError(f"t must be a number or have one entry per sample ({N}), "
                             f"got shape {time.shape}")
        return time

    @staticmethod
    def _fill(values, N, shape):
        """Stack lambdify's list of entries (arrays or constants) into (N, *shape)."""
        out = np.empty((N, int(np.prod(shape))))
        for k, v in enumerate(values):
            out[:, k] = v  # a constant entry broadcasts here
        return out.reshape((N, *shape))

    # -- the public methods ------------------------------------------------------
    def mass_matrix(self, q, t=0.0):
        """M(q): (n, n), or (samples, n, n) for a batch (at time t, if T holds t).

        Example:
            >>> import robodyn as rd
            >>> rd.models.spring_mass().numeric({'m': 2, 'k': 1}).mass_matrix([0.0])
            array([[2.]])
        """
        n = self.n
        # one state of plain floats goes straight to generated plain-Python code, which
        # checks it as it reads it; anything else (a batch, ints, a bad value) takes the
        # general path below, which checks it and says what is wrong
        if t.__class__ in _TIMES and -_BIG < t < _BIG:
            function = self._singles.get("M") or self._single("M")
            if function is not None:
                try:
                    return _array(function(t, q)).reshape(n, n)
                except _NOT_FAST:
                    out = self._retry(function, t, (q,))
                    if out is not None:
                        return _array(out).reshape(n, n)
        (q,), batch, N = self._states(q=q)
        M = self._fill(self._eval("M", *q.T, self._time(t, N)), N, (self.n, self.n))
        return M if batch else M[0]

    def coriolis_matrix(self, q, qd, t=0.0):
        """C(q, q̇): (n, n), or (samples, n, n) (at time t, if T holds t)."""
        (q, qd), batch, N = self._states(q=q, qd=qd)
        C = self._fill(self._eval("C", *q.T, *qd.T, self._time(t, N)), N, (self.n, self.n))
        return C if batch else C[0]

    def gravity_vector(self, q, t=0.0):
        """G(q) = ∂V/∂q: (n,), or (samples, n) (at time t, if V holds t)."""
        (q,), batch, N = self._states(q=q)
        G = self._fill(self._eval("G", *q.T, self._time(t, N)), N, (self.n,))
        return G if batch else G[0]

    def generalized_forces(self, q, qd, t=0.0):
        """The non-conservative generalized forces Q(q, q̇, t): (n,), or (samples, n)."""
        (q, qd), batch, N = self._states(q=q, qd=qd)
        Q = self._fill(self._eval("Q", *q.T, *qd.T, self._time(t, N)), N, (self.n,))
        return Q if batch else Q[0]

    def bias(self, q, qd, t=0.0):
        """h = C(q, q̇) q̇ + G(q) + h_t - Q(q, q̇, t), the torque needed at zero acceleration
        (h_t: the system's rheonomic_terms, zero unless T holds t)."""
        (q, qd), batch, N = self._states(q=q, qd=qd)
        h = self._fill(self._eval("h", *q.T, *qd.T, self._time(t, N)), N, (self.n,))
        return h if batch else h[0]

    def inverse_dynamics(self, q, qd, qdd, t=0.0):
        """τ = M(q) q̈ + C(q, q̇) q̇ + G(q) - Q: the actuator forces that produce q̈.

        The unconstrained dynamics: any constraints of the system are ignored (for
        a constrained system see ``constraints.accelerations`` and
        ``constraints.multipliers``).

        Example:
            >>> import robodyn as rd
            >>> num = rd.models.spring_mass().numeric({'m': 2.0, 'k': 3.0})
            >>> num.inverse_dynamics([1.0], [0.0], [0.5])
            array([4.])
        """
        if t.__class__ in _TIMES and -_BIG < t < _BIG:  # one state: as in mass_matrix
            function = self._singles.get("tau") or self._single("tau")
            if function is not None:
                try:
                    return _array(function(t, q, qd, qdd))
                except _NOT_FAST:
                    out = self._retry(function, t, (q, qd, qdd))
                    if out is not None:
                        return _array(out)
        (q, qd, qdd), batch, N = self._states(q=q, qd=qd, qdd=qdd)
        time = self._time(t, N)
        n = self.n
        tau = np.empty((N, n))
        # one contiguous row per coordinate, reused block after block: numpy's loops run
        # fastest on unit strides, and the block stays in cache
        rows = np.empty((3 * n, min(N, _BLOCK)))
        for start in range(0, N, _BLOCK):
            block = slice(start, start + _BLOCK)
            width = min(N - start, _BLOCK)
            for k, array in enumerate((q, qd, qdd)):
                rows[k * n:(k + 1) * n, :width] = array[block].T
            at = time if np.ndim(time) == 0 else time[block]
            values = self._eval("tau", *rows[:, :width], at)
            for k, value in enumerate(values):
                tau[block, k] = value  # a constant entry broadcasts here
        return tau if batch else tau[0]

    def forward_dynamics(self, q, qd, tau=None, t=0.0):
        """q̈ = M⁻¹ (τ + Q - C q̇ - G): the accelerations that the forces τ produce.

        The unconstrained dynamics: any constraints of the system are ignored (a
        constrained system's q̈ and multipliers λ come from
        ``constraints.accelerations``; ``constraints.multipliers`` gives λ alone).

        Example:
            >>> import robodyn as rd
            >>> num = rd.models.spring_mass().numeric({'m': 2.0, 'k': 3.0})
            >>> num.forward_dynamics([1.0], [0.0], [4.0])
            array([0.5])
        """
        if t.__class__ in _TIMES and -_BIG < t < _BIG:  # one state: as in mass_matrix
            # the right-hand side's own code: q̈ as the integrator sees it; a singular M
            # (or one not positive definite, for n > 2) fails there, and the general path
            # answers or says so
            try:
                return _array(self._accelerations(t, q, qd, tau))
            except _NOT_FAST:
                out = self._retry(self._accelerations, t, (q, qd, tau))
                if out is not None:
                    return _array(out)
        if tau is None:
            tau = np.zeros(self.n)
        (q, qd, tau), batch, N = self._states(q=q, qd=qd, tau=tau)
        time = self._time(t, N)
        M = self._fill(self._eval("M", *q.T, time), N, (self.n, self.n))
        h = self._fill(self._eval("h", *q.T, *qd.T, time), N, (self.n,))
        try:
            qdd = np.linalg.solve(M, (tau - h)[..., None])[..., 0]
        except np.linalg.LinAlgError:  # numpy does not say where
            det = np.linalg.det(M)
            k = int(np.argmin(np.abs(det)))
            where = f" at sample {k}, q = {q[k].tolist()}" if batch else f" at q = {q[0].tolist()}"
            raise ValueError(f"the mass matrix M(q) of {self.system.name} is singular{where}: "
                             "q̈ is not determined there (check the kinetic energy and the "
                             "parameters)") from None
        return qdd if batch else qdd[0]

    def energy(self, q, qd, t=0.0):
        """T + V: a float, or (samples,) for a batch (at time t, if T or V holds t).

        Example:
            >>> import robodyn as rd
            >>> rd.models.spring_mass().numeric({'m': 1.0, 'k': 2.0}).energy([1.0], [0.0])
            1.0
        """
        if t.__class__ in _TIMES and -_BIG < t < _BIG:  # one state: as in mass_matrix
            function = self._singles.get("E") or self._single("E")
            if function is not None:
                try:
                    return function(t, q, qd)[0]
                except _NOT_FAST:
                    out = self._retry(function, t, (q, qd))
                    if out is not None:
                        return out[0]
        (q, qd), batch, N = self._states(q=q, qd=qd)
        E = self._fill(self._eval("E", *q.T, *qd.T, self._time(t, N)), N, (1,))[:, 0]
        return E if batch else float(E[0])

    @property
    def constraints(self):
        """The numeric constraint functions (a NumericConstraints), or None if unconstrained.

        Example:
            >>> import robodyn as rd
            >>> num = rd.models.cartesian_pendulum().numeric({'m': 1, 'l': 1, 'g': 9.81})
            >>> num.constraints.residual([0.0, -1.0])
            array([0.])
        """
        if self.system.constraints is None:
            return None
        if getattr(self, "_numeric_constraints", None) is None:
            self._numeric_constraints = NumericConstraints(self)
        return self._numeric_constraints

    def ode_rhs(self, tau_fn=None):
        """The first-order right-hand side f(t, y), y = (q, q̇), for scipy's solve_ivp.

        `tau_fn(t, q, qd)` gives the actuator forces (None: no actuator). Single
        states only: this is the hot loop of simulation, a generated plain-Python
        function of floats.

        Example:
            >>> import numpy as np, robodyn as rd
            >>> f = rd.models.spring_mass().numeric({'m': 2.0, 'k': 8.0}).ode_rhs()
            >>> f(0.0, np.array([1.0, 0.5]))
            [0.5, -4.0]
        """
        rhs, n = self._rhs, self.n
        if tau_fn is None:
            return rhs

        def forced(time, y):
            # a copy: a tau_fn that changes q or qd in place must not change the solver's
            # y (one copy, viewed twice, costs half of two)
            state = y.copy()
            return rhs(time, y, tau_fn(time, state[:n], state[n:]))

        return forced


class NumericConstraints:
    """Numeric Ψ(q, t), γ, η(q, t), the multipliers and the constrained accelerations.

    Made by ``NumericModel.constraints``. Like NumericModel, every method takes
    one state or a batch with a leading sample axis, and the time as the keyword
    ``t`` (a number, or one per sample; it matters for constraints that move with
    time). Baumgarte's stabilization replaces the acceleration constraint
    Ψ q̈ + γ = 0 by

        η̈ + 2 α η̇ + β² η = 0   (holonomic rows, η̇ = Ψ q̇ + ∂η/∂t),
        ċ + 2 α c = 0          (Pfaffian rows, c = Ψ q̇ + ψ₀),

    so that a drift away from the constraints decays at the rates α, β (1/s)
    instead of growing; α = β = 0 is the plain acceleration constraint. q̈ and λ
    solve the saddle-point system [M -Ψᵀ; Ψ 0] [q̈; λ] = [f; target], which is
    regular wherever M is positive definite on the motions the constraints allow
    (M itself may be singular: a redundant coordinate); where it is not, a
    ValueError says so.

    Example:
        >>> import robodyn as rd
        >>> num = rd.models.cartesian_pendulum().numeric({'m': 1, 'l': 1, 'g': 10})
        >>> qdd, lam = num.constraints.accelerations([0.0, -1.0], [0.0, 0.0])
        >>> (qdd.round(12) + 0).tolist(), lam.round(12).tolist()  # at rest: λ = -m g/(2 l)
        ([0.0, 0.0], [-5.0])
    """

    def __init__(self, model):
        self.model = model
        system = model.system
        cs = system.constraints
        self.m, self.n = cs.m, model.n
        self.kinds = list(cs.kinds)
        self._holonomic_rows = np.array([k == "holonomic" for k in cs.kinds])
        self._c = system._cached("compiled constraints", lambda: _CompiledConstraints(system))
        self._p = model._p
        p = self._p
        # single-state versions for the ODE right-hand side and the projection: (q, time)
        self._eta_math = lambda q, time: self._c.eta_math(*q, time, *p)
        self._J_math = lambda q, time: self._c.J_math(*q, time, *p)
        self._offset_math = lambda q, time: self._c.offset_math(*q, time, *p)

    def __repr__(self):
        return f"<NumericConstraints of {self.model.system.name}: {self.m} constraints>"

    # -- the constraint functions ------------------------------------------------------
    def residual(self, q, t=0.0):
        """η(q, t) for each constraint (0 for Pfaffian ones): (m,), or (samples, m).

        Example:
            >>> import robodyn as rd, sympy as sp
            >>> x, y = rd.dynamicsymbols('x y')
            >>> rod = rd.LagrangianSystem([x, y], (x.diff()**2 + y.diff()**2) / 2, 0,
            ...                           constraints=[x**2 + y**2 - (2 - rd.t)**2])
            >>> rod.numeric().constraints.residual([0.0, -1.5], t=0.5)   # rod 1.5 long then
            array([0.])
        """
        (q,), batch, N = self.model._states(q=q)
        out = NumericModel._fill(self._c.eta(*q.T, self.model._time(t, N), *self._p), N,
                                 (self.m,))
        return out if batch else out[0]

    def jacobian(self, q, t=0.0):
        """Ψ(q, t): (m, n), or (samples, m, n)."""
        (q,), batch, N = self.model._states(q=q)
        out = NumericModel._fill(self._c.J(*q.T, self.model._time(t, N), *self._p), N,
                                 (self.m, self.n))
        return out if batch else out[0]

    def offsets(self, q, t=0.0):
        """ψ₀(q, t) (∂η/∂t, or the Pfaffian b): (m,), or (samples, m); zero for
        constraints that do not move."""
        (q,), batch, N = self.model._states(q=q)
        out = NumericModel._fill(self._c.offset(*q.T, self.model._time(t, N), *self._p), N,
                                 (self.m,))
        return out if batch else out[0]

    def rate_term(self, q, qd, t=0.0):
        """γ = Ψ̇ q̇ + ψ̇₀ (Ψ q̈ + γ = 0): (m,), or (samples, m)."""
        (q, qd), batch, N = self.model._states(q=q, qd=qd)
        out = NumericModel._fill(self._c.R(*q.T, *qd.T, self.model._time(t, N), *self._p),
                                 N, (self.m,))
        return out if batch else out[0]

    def velocity_residual(self, q, qd, t=0.0):
        """Ψ(q, t) q̇ + ψ₀(q, t), zero along an admissible motion: (m,), or (samples, m)."""
        (q, qd), batch, N = self.model._states(q=q, qd=qd)
        time = self.model._time(t, N)
        J = NumericModel._fill(self._c.J(*q.T, time, *self._p), N, (self.m, self.n))
        offset = NumericModel._fill(self._c.offset(*q.T, time, *self._p), N, (self.m,))
        out = np.einsum("sij,sj->si", J, qd) + offset
        return out if batch else out[0]

    # -- dynamics ------------------------------------------------------------------------
    def accelerations(self, q, qd, tau=None, t=0.0, baumgarte=(0.0, 0.0)):
        """The constrained accelerations q̈ and the multipliers λ.

        λ = -(Ψ M⁻¹ Ψᵀ)⁻¹ (Ψ M⁻¹ f + γ + 2α c + β² η), f = τ + Q - C q̇ - G - h_t,
        c = Ψ q̇ + ψ₀, and q̈ = M⁻¹ (f + Ψᵀ λ), all at time t; computed from the
        saddle-point system, so that a singular M with regular [M Ψᵀ; Ψ 0] works
        too. Returns (q̈, λ): shapes (n,) and (m,), or with a leading sample axis.
        """
        model = self.model
        if tau is None:
            tau = np.zeros(self.n)
        alpha, beta = _check_baumgarte(baumgarte)
        (q, qd, tau), batch, N = model._states(q=q, qd=qd, tau=tau)
        p, time = self._p, model._time(t, N)
        M = NumericModel._fill(model._eval("M", *q.T, time), N, (self.n, self.n))
        h = NumericModel._fill(model._eval("h", *q.T, *qd.T, time), N, (self.n,))
        J = NumericModel._fill(self._c.J(*q.T, time, *p), N, (self.m, self.n))
        gamma = NumericModel._fill(self._c.R(*q.T, *qd.T, time, *p), N, (self.m,))
        eta = NumericModel._fill(self._c.eta(*q.T, time, *p), N, (self.m,))
        offset = NumericModel._fill(self._c.offset(*q.T, time, *p), N, (self.m,))
        c = np.einsum("sij,sj->si", J, qd) + offset
        target = -gamma - 2 * alpha * c - beta ** 2 * eta
        try:
            qdd, lam = _solve_constrained(M, tau - h, J, target)
        except np.linalg.LinAlgError:
            k = _first_singular(M, J)
            where = f" at sample {k}, q = {q[k].tolist()}" if batch else \
                f" at q = {q[0].tolist()}"
            raise ValueError(_saddle_point_message(model.system.name, where)) from None
        return (qdd, lam) if batch else (qdd[0], lam[0])

    def multipliers(self, q, qd, tau=None, t=0.0, baumgarte=(0.0, 0.0)):
        """λ in closed form at the given states: (m,), or (samples, m)."""
        return self.accelerations(q, qd, tau, t, baumgarte)[1]

    def constraint_forces(self, q, qd, tau=None, t=0.0, baumgarte=(0.0, 0.0)):
        """Ψᵀ λ, the generalized constraint force: (n,), or (samples, n)."""
        lam = self.multipliers(q, qd, tau, t, baumgarte)
        J = self.jacobian(q, t=t)
        return np.einsum("...ij,...i->...j", J, lam)

    def ode_rhs(self, tau_fn=None, baumgarte=(0.0, 0.0)):
        """f(t, y), y = (q, q̇), of the constrained motion with Baumgarte's stabilization."""
        n, m = self.n, self.m
        alpha, beta = _check_baumgarte(baumgarte)
        kkt, p = self._c.kkt_math, self._p
        nn, mn = n * n, m * n
        # The hot loop solves the equivalent saddle-point system
        #   [M  -Ψᵀ] [q̈]   [f     ]
        #   [Ψ   0 ] [λ] = [target]
        # in one call: the same q̈ and λ as the closed form, at a third of the cost.
        K = np.zeros((n + m, n + m))
        b = np.empty(n + m)

        def rhs(time, y):
            qd = y[n:]
            # one generated call gives M, h, Ψ, Ψ̇q̇ and η at this state
            values = np.array(kkt(*y.tolist(), time, *p), dtype=float)
            h = values[nn:nn + n]
            J = values[nn + n:nn + n + mn].reshape(m, n)
            end = nn + n + mn
            gamma, eta, offset = values[end:end + m], values[end + m:end + 2 * m], \
                values[end + 2 * m:]
            if tau_fn is None:
                b[:n] = -h
            else:  # a copy: a tau_fn that changes q or qd in place must not change y
                state = y.copy()
                b[:n] = tau_fn(time, state[:n], state[n:])
                b[:n] -= h
            K[:n, :n] = values[:nn].reshape(n, n)
            K[n:, :n] = J
            K[:n, n:] = -J.T
            b[n:] = -gamma - 2 * alpha * (J @ qd + offset) - beta ** 2 * eta
            return np.concatenate([qd, np.linalg.solve(K, b)[:n]])

        return rhs

    def project(self, q, qd=None, keep=(), tol=1e-13, max_iter=50, t=0.0):
        """The nearest state on the constraints at time t: η(q, t) = 0, Ψ q̇ + ψ₀ = 0.

        Newton's method with minimum-norm steps moves q onto the holonomic
        constraints; then q̇ is replaced by its nearest admissible velocity.
        The coordinates listed in `keep` (indices) are held at their given
        values (and their velocities too), e.g. the crank angle of a linkage.
        Returns q, or (q, q̇) when qd is given. A state that cannot be brought
        onto the constraints is a ValueError.

        Example:
            >>> import robodyn as rd
            >>> fb = rd.models.four_bar_linkage().numeric(
            ...     {'l0': 1, 'l1': 0.35, 'l2': 1, 'l3': 0.8, 'm1': 1, 'm2': 1, 'm3': 1, 'g': 9.81})
            >>> q = fb.constraints.project([1.0, 0.5, 1.5], keep=[0])
            >>> bool(abs(fb.constraints.residual(q)).max() < 1e-12), float(q[0])
            (True, 1.0)
        """
        name = self.model.system.name
        q = check_state(q, "q", self.n, name).astype(float).copy()
        if q.ndim != 1:
            raise ValueError("project takes a single state q, one number per coordinate")
        time = check_real(t, "t")
        keep = _check_keep(keep, self.n)
        free = np.array([i for i in range(self.n) if i not in keep])
        hol = self._holonomic_rows
        scale = 1.0 + np.max(np.abs(q))
        for _ in range(max_iter):
            eta = np.array(self._eta_math(q, time), dtype=float)[hol]
            if eta.size == 0 or np.max(np.abs(eta)) <= tol * scale ** 2:
                break
            J = np.array(self._J_math(q, time), dtype=float).reshape(self.m, self.n)[hol][:, free]
            step = np.linalg.lstsq(J, eta, rcond=None)[0]
            # damped: halve the step until the residual shrinks (a full step from a poor
            # guess can jump to a far worse configuration)
            for _ in range(20):
                trial = q.copy()
                trial[free] -= step
                new = np.array(self._eta_math(trial, time), dtype=float)[hol]
                if np.all(np.isfinite(new)) and np.linalg.norm(new) < np.linalg.norm(eta):
                    break
                step = step / 2
            q = trial
            if not np.all(np.isfinite(q)):
                break
        else:
            eta = np.array(self._eta_math(q, time), dtype=float)[hol]
        if eta.size and not (np.all(np.isfinite(q)) and np.max(np.abs(eta)) <= 1e-9 * scale ** 2):
            raise ValueError(f"q could not be brought onto the constraints of {name} "
                             f"(residual {np.max(np.abs(eta)):.3g} after {max_iter} Newton "
                             "steps): is the configuration reachable, are the constraints "
                             "consistent?")
        if qd is None:
            return q
        qd = check_state(qd, "qd", self.n, name).astype(float).copy()
        if qd.ndim != 1:
            raise ValueError("project takes a single velocity qd, one number per coordinate")
        J = np.array(self._J_math(q, time), dtype=float).reshape(self.m, self.n)
        offset = np.array(self._offset_math(q, time), dtype=float)
        c = J @ qd + offset
        qd[free] -= np.linalg.lstsq(J[:, free], c, rcond=None)[0]
        left = np.max(np.abs(J @ qd + offset)) if self.m else 0.0
        if left > 1e-9 * (1.0 + np.max(np.abs(qd))) * (1.0 + np.max(np.abs(J))):
            raise ValueError(f"qd could not be made admissible for {name} with the "
                             f"coordinates {sorted(keep)} kept (Ψ q̇ + ψ₀ = {left:.3g} is "
                             "left): keep fewer velocities fixed")
        return q, qd


def _check_baumgarte(baumgarte):
    """(α, β) as two non-negative floats."""
    try:
        alpha, beta = baumgarte
    except (TypeError, ValueError):
        raise ValueError(f"baumgarte must be a pair (alpha, beta) of rates in 1/s, "
                         f"got {baumgarte!r}") from None
    alpha, beta = check_real(alpha, "baumgarte[0]"), check_real(beta, "baumgarte[1]")
    if alpha < 0 or beta < 0:
        raise ValueError(f"baumgarte rates must not be negative, got ({alpha:g}, {beta:g})")
    return alpha, beta


def _check_keep(keep, n):
    if isinstance(keep, (int, np.integer)) and not isinstance(keep, bool):
        keep = [keep]
    try:
        keep = [int(k) for k in keep]
    except (TypeError, ValueError):
        raise TypeError(f"keep must be a list of coordinate indices, got {keep!r}") from None
    for k in keep:
        if not 0 <= k < n:
            raise ValueError(f"keep holds the index {k}, but there are {n} coordinates")
    return set(keep)


def _solve_constrained(M, f, J, target):
    """q̈ and λ from M q̈ = f + Jᵀ λ and J q̈ = target, batched over the first axis.

    One solve of the saddle-point system [M -Jᵀ; J 0] [q̈; λ] = [f; target]: the
    closed form of the lecture, λ = (J M⁻¹ Jᵀ)⁻¹ (target - J M⁻¹ f), where M is
    regular, and still the answer where M alone is singular but the system is not.
    A singular system raises numpy's LinAlgError.
    """
    N, m, n = J.shape
    K = np.zeros((N, n + m, n + m))
    K[:, :n, :n] = M
    K[:, :n, n:] = -np.swapaxes(J, 1, 2)
    K[:, n:, :n] = J
    x = np.linalg.solve(K, np.concatenate([f, target], axis=1)[..., None])[..., 0]
    if not np.all(np.isfinite(x)):  # an exactly singular K can slip through as inf
        raise np.linalg.LinAlgError("singular saddle-point system")
    return x[:, :n], x[:, n:]


def _first_singular(M, J):
    """The first sample whose saddle-point matrix [M -Jᵀ; J 0] is singular."""
    N, m, n = J.shape
    for k in range(N):
        K = np.block([[M[k], -J[k].T], [J[k], np.zeros((m, m))]])
        with np.errstate(all="ignore"):
            cond = np.linalg.cond(K)
        if not np.isfinite(cond) or cond > 1e14:
            return k
    return 0


def _saddle_point_message(name, where):
    return (f"the constrained accelerations of {name} are not determined{where}: the matrix "
            "[M Ψᵀ; Ψ 0] is singular there, because M is not positive definite on the "
            "motions the constraints allow (a coordinate, or a combination of them, that "
            "neither the kinetic energy nor a constraint pins down) or the constraints are "
            "dependent (a singular configuration)")


class _CompiledConstraints:
    """The generated constraint functions of one system, parameters as trailing arguments
    (the same convention as _Compiled), built once and kept on the system."""

    def __init__(self, system):
        n, cs = system.n, system.constraints
        q = sp.symbols(f"q0:{n}", real=True)
        v = sp.symbols(f"v0:{n}", real=True)
        time = sp.Symbol("time", real=True)
        p = sp.symbols(f"p0:{len(system.parameters)}", real=True)
        plain_of = dict(zip(system.velocities, v, strict=True))
        coords = dict(zip(system.coordinates, q, strict=True))
        params = dict(zip(system.parameters.values(), p, strict=True))

        def plain(expr):  # q(t), q̇(t) -> plain symbols, t -> time, parameters -> p_k
            expr = sp.sympify(expr).xreplace(plain_of).xreplace(coords)
            return expr.xreplace(params).xreplace({t: time})

        # η for holonomic rows; Pfaffian rows have no position-level residual (0)
        eta = [plain(e) if k == "holonomic" else sp.S.Zero
               for e, k in zip(cs.expressions, cs.kinds, strict=True)]
        J = [plain(e) for e in cs.jacobian]
        R = [plain(e) for e in cs.rate_term]
        offset = [plain(e) for e in cs.offsets]  # ψ₀: Ψ q̇ + ψ₀ = 0
        M = [plain(e) for e in system.mass_matrix]
        C = [plain(e) for e in system.coriolis_matrix]
        G = [plain(e) for e in system.gravity_vector]
        Q = [plain(e) for e in system.forces]
        H = [plain(e) for e in system.rheonomic_terms]
        h = list(sp.Matrix(n, n, C) * sp.Matrix(v) + sp.Matrix(G) + sp.Matrix(H) - sp.Matrix(Q))
        # every function takes the time after the state: constraints may move with it
        qp, qvp = [*q, time, *p], [*q, *v, time, *p]
        self.eta = sp.lambdify(qp, eta, modules="numpy", cse=True)
        self.J = sp.lambdify(qp, J, modules="numpy", cse=True)
        self.R = sp.lambdify(qvp, R, modules="numpy", cse=True)
        self.offset = sp.lambdify(qp, offset, modules="numpy", cse=True)
        self.eta_math = sp.lambdify(qp, eta, modules="math", cse=True)
        self.J_math = sp.lambdify(qp, J, modules="math", cse=True)
        self.offset_math = sp.lambdify(qp, offset, modules="math", cse=True)
        # everything the constrained right-hand side needs, in one call (floats, math module)
        self.kkt_math = sp.lambdify([*q, *v, time, *p], [*M, *h, *J, *R, *eta, *offset],
                                    modules="math", cse=True)
