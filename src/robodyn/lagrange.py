"""The Lagrangian system: energies in, equations of motion out.

A `LagrangianSystem` holds generalized coordinates q(t), the kinetic energy
T(q, q̇), the potential energy V(q) and the generalized non-conservative forces
Q (damping, applied forces). From them it derives, lazily and once:

* the Lagrangian L = T - V and the Euler-Lagrange equations
  d/dt ∂L/∂q̇ - ∂L/∂q - Q = 0,
* the split  M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + Q  with M the Hessian of T in q̇,
  C built from Christoffel symbols (so that Ṁ - 2C is skew-symmetric) and
  G = ∂V/∂q,
* the energy T + V and a step-by-step derivation for display in a notebook.

Example:
    >>> import sympy as sp, robodyn as rd
    >>> x = rd.dynamicsymbols('x'); m, k = sp.symbols('m k', positive=True)
    >>> sys = rd.LagrangianSystem([x], sp.Rational(1, 2)*m*x.diff()**2, k*x**2/2)
    >>> sys.equations_of_motion
    Matrix([[k*x(t) + m*Derivative(x(t), (t, 2))]])
"""

from __future__ import annotations

import random

import sympy as sp
from sympy.core.function import AppliedUndef

from . import constraints as _constraints
from ._evaluation import Unsupported, evaluate
from ._validate import check_expression
from .constraints import ConstraintSet

t = sp.Symbol("t")  # the time symbol, the same as sympy.physics.mechanics.dynamicsymbols._t


def dynamicsymbols(names, level=0, **assumptions):
    """Functions of time t, as sympy.physics.mechanics.dynamicsymbols makes them (the
    same objects: undefined functions applied to t, differentiated `level` times).

    Made here rather than by sympy.physics.vector, which takes a third of a second to
    import: a student's first model should not wait for it.

    Example:
        >>> dynamicsymbols('q1 q2')
        [q1(t), q2(t)]
        >>> from sympy.physics.vector import dynamicsymbols as theirs
        >>> dynamicsymbols('x', 1) == theirs('x', 1)
        True
    """
    functions = sp.symbols(names, cls=sp.Function, **assumptions)
    if isinstance(functions, sp.core.function.UndefinedFunction):
        return functions(t).diff(t, level) if level else functions(t)
    return [f(t).diff(t, level) if level else f(t) for f in functions]

__all__ = ["LagrangianSystem", "dynamicsymbols", "t"]


def _tidy(expr, n=1):
    """A cheap tidy-up for display: expand, then collect trigonometric identities.

    `trigsimp` only runs for systems of one or two coordinates and small
    expressions: its cost grows fast and varies run to run, so larger systems
    keep the expanded form (models.planar_arm builds its compact form directly).
    It runs only where an identity can apply, a product or power of sines and
    cosines: most entries have none, and trigsimp costs tens of milliseconds each.
    It never changes the value.
    """
    expr = sp.expand(expr)
    if n > 2 or sp.count_ops(expr) > 200:
        return expr
    if not _trig_identity_may_apply(expr):
        return sp.factor_terms(expr)
    return sp.factor_terms(sp.trigsimp(expr))


_TRIG = sp.functions.elementary.trigonometric.TrigonometricFunction


def _trig_identity_may_apply(expr):
    """Whether a trigonometric identity may apply to expr: some product has two trigonometric
    factors, or some power of one is not its first (sin(q)**2, sin(a)*cos(b), 1/cos(q));
    one has a compound angle (cos(2 q), sin(q1 + q2): sums and multiples of angles have
    identities of their own); two functions of one angle appear (a sin(q) + a cos(q) is
    √2 a sin(q + π/4)), or a hyperbolic one. Without any, trigsimp leaves expr as it is
    (a sin(q) + b cos(p)), and its tens of milliseconds can be saved."""
    angles = set()
    for node in sp.preorder_traversal(expr):
        if isinstance(node, sp.functions.elementary.hyperbolic.HyperbolicFunction):
            return True
        if isinstance(node, _TRIG):
            angle = node.args[0]
            if not isinstance(angle, (sp.Symbol, AppliedUndef)) or angle in angles:
                return True
            angles.add(angle)
        elif isinstance(node, sp.Pow) and isinstance(node.base, _TRIG) and node.exp != 1:
            return True
        elif isinstance(node, sp.Mul):
            factors = 0
            for factor in node.args:
                base, exp = factor.as_base_exp()
                if isinstance(base, _TRIG):
                    factors += exp if exp.is_Integer and exp > 0 else 2
            if factors > 1:
                return True
    return False


def _collect_trig(expr):
    """Expand (sums inside sin/cos stay whole) and group the terms by their sines and cosines."""
    expr = sp.expand(expr)
    trig = sorted(expr.atoms(sp.sin, sp.cos), key=sp.default_sort_key)
    return sp.collect(expr, trig, func=sp.factor_terms) if trig else sp.factor_terms(expr)


def _uses_of_time(expr, coordinates):
    """The undefined functions of t in expr other than the coordinates (u(t); V(x(t))
    is a function of a coordinate and allowed), and whether t appears outside them.
    One walk over the tree, each shared subexpression once."""
    others, timed, seen, stack = set(), False, set(), [expr]
    while stack:
        node = stack.pop()
        if node in seen or node in coordinates:
            continue
        seen.add(node)
        if node == t:
            timed = True
        elif isinstance(node, sp.Derivative):  # q̇: t is its variable, not explicit time
            stack.append(node.expr)
        elif isinstance(node, AppliedUndef) and t in node.args:
            others.add(node)
        else:
            stack.extend(node.args)
    return others, timed


class LagrangianSystem:
    """A mechanical system described by its energies.

    Args:
        coordinates: the generalized coordinates, sympy functions of time
            (``dynamicsymbols``), one per degree of freedom.
        kinetic: the kinetic energy T, an expression in q, q̇ and parameters,
            quadratic in q̇; it may hold time t (coordinates measured from a
            support that moves), and then have terms of order 0 and 1 in q̇
            (``rheonomic_terms`` carries what they add to the equations).
        potential: the potential energy V, an expression in q, parameters and
            possibly t.
        forces: the generalized non-conservative forces Q, one per coordinate
            (e.g. ``[-c*x.diff()]`` for viscous damping, or an applied force
            ``F0*cos(omega*t)``); ``None`` means none. The actuator torque τ is not
            part of Q: it is the input of simulation and the output of inverse
            dynamics.
        constraints: ``None``, or a list of constraints, each an expression that
            vanishes: holonomic η(q, t) (e.g. ``x**2 + y**2 - l**2``) or Pfaffian
            a(q, t)·q̇ + b(q, t), linear in the velocities (see
            ``constraints.ConstraintSet``); t makes a constraint that moves.
            The equations of motion then gain the constraint forces Ψᵀλ:
            M q̈ + C q̇ + G = τ + Q + Ψᵀλ (``constraint_jacobian``,
            ``multipliers``, ``constraint_forces``, ``constrained_equations``).
        parameters: the constant symbols, as a list of Symbols or a dict
            name -> Symbol; by default every free symbol except t, sorted by
            name.
        name: a short human-readable name used in messages.
        mass_matrix, gravity_vector, coriolis_matrix: optional closed forms of
            M(q), G(q) and C(q, q̇) that the caller has derived (models.planar_arm
            does, to keep sums of angles together); they are used instead of
            differentiating T and V, and with M given the equations of motion are
            assembled as M q̈ + C q̇ + G - Q. They must agree with T and V (C with
            the Christoffel symbols of M): the tests of every model check this.
        rigid_body_torques: optional closed form of M q̈ + C q̇ + G, one entry per
            coordinate, in a shape that is cheap to evaluate (e.g. a Newton–Euler
            recursion, not expanded: models.planar_arm gives one). The numeric
            layer evaluates whichever of it and M q̈ + C q̇ + G costs fewer
            operations; it must equal them (tested for every model that gives it).

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> th = rd.dynamicsymbols('theta'); m, l, g = sp.symbols('m l g', positive=True)
        >>> pend = rd.LagrangianSystem([th], m*l**2*th.diff()**2/2, m*g*l*(1 - sp.cos(th)))
        >>> pend.mass_matrix
        Matrix([[l**2*m]])
    """

    def __init__(self, coordinates, kinetic, potential, forces=None, constraints=None,
                 parameters=None, name=None, mass_matrix=None, gravity_vector=None,
                 coriolis_matrix=None, rigid_body_torques=None):
        self.name = str(name) if name is not None else "the system"
        self.coordinates = self._check_coordinates(coordinates)
        n = len(self.coordinates)
        self.velocities = [q.diff(t) for q in self.coordinates]
        self.accelerations = [q.diff(t, 2) for q in self.coordinates]
        self.kinetic = check_expression(kinetic, "kinetic")
        self.potential = check_expression(potential, "potential")
        if forces is None:
            self.forces = sp.zeros(n, 1)
        else:
            if isinstance(forces, (sp.Expr, int, float)) and n == 1:
                forces = [forces]
            if not isinstance(forces, (list, tuple, sp.MatrixBase)):
                raise TypeError(
                    f"forces must be a list with one generalized force per coordinate, "
                    f"got {type(forces).__name__}")
            forces = list(sp.Matrix(forces)) if isinstance(forces, sp.MatrixBase) else list(forces)
            if len(forces) != n:
                raise ValueError(
                    f"forces has {len(forces)} entries but {self.name} has {n} coordinates")
            self.forces = sp.Matrix([check_expression(f, f"forces[{i}]")
                                     for i, f in enumerate(forces)])
            for i, f in enumerate(self.forces):
                if any(f.has(a) for a in self.accelerations):
                    raise ValueError(
                        f"forces[{i}] depends on an acceleration ({f}): a generalized force "
                        "may depend on q, q̇ and t; inertia belongs in the kinetic energy")
        self._check_functions_of_time()
        # holonomic η(q) = 0 and Pfaffian a(q)·q̇ = 0, checked and differentiated in constraints.py
        self.constraints = None if constraints is None else \
            ConstraintSet(self.coordinates, constraints, self.name)
        self._check_potential_is_positional()
        self.parameters = self._collect_parameters(parameters)
        if self.constraints is not None:
            self.constraints.check_independent(self.parameters)
        self._cache = {}
        self._structured = mass_matrix is not None
        closed_forms = (("M", "mass_matrix", mass_matrix, (n, n)),
                        ("C", "coriolis_matrix", coriolis_matrix, (n, n)),
                        ("G", "gravity_vector", gravity_vector, (n, 1)))
        for key, arg, given, shape in closed_forms:
            if given is not None:
                self._cache[key] = self._check_closed_form(arg, given, shape)
        if any(given is not None for _, _, given, _ in closed_forms):
            self._check_closed_forms_agree(mass_matrix is not None, coriolis_matrix is not None,
                                           gravity_vector is not None)
        self.rigid_body_torques = None
        if rigid_body_torques is not None:
            given = sp.Matrix(rigid_body_torques)
            if given.shape != (n, 1):
                raise ValueError(f"rigid_body_torques must have one entry per coordinate "
                                 f"({n}), got shape {given.shape}")
            self.rigid_body_torques = given

    # -- input checks -------------------------------------------------------
    @staticmethod
    def _check_coordinates(coordinates):
        if isinstance(coordinates, sp.Basic):
            coordinates = [coordinates]
        if not isinstance(coordinates, (list, tuple)) or len(coordinates) == 0:
            raise TypeError(
                "coordinates must be a non-empty list of functions of time such as "
                f"dynamicsymbols('q1 q2'), got {coordinates!r}")
        for i, q in enumerate(coordinates):
            # an undefined function of t only: sin(t) is a Function of t too, but not a coordinate
            ok = isinstance(q, sp.core.function.AppliedUndef) and q.args == (t,)
            if not ok:
                raise TypeError(
                    f"coordinates[{i}] must be a function of time t made with "
                    f"dynamicsymbols, got {q!r} ({type(q).__name__})")
        if len(set(coordinates)) != len(coordinates):
            raise ValueError(f"coordinates has a repeated entry: {list(coordinates)}")
        return list(coordinates)

    def _check_functions_of_time(self):
        """Refuse functions of t other than the coordinates; note where t itself appears.

        An undefined u(t) would otherwise pass as a given function: the derivation
        then misleads and the numeric layer fails deep inside (it cannot print u).
        Explicit time in T or V (a support that moves, a rod whose length changes)
        is allowed: ``rheonomic_terms`` carries what it adds to M q̈ + C q̇ + G.
        """
        self._timed = set()  # the labels of T, V and Q that hold t explicitly
        coords = ", ".join(map(str, self.coordinates))
        named = [("kinetic", self.kinetic), ("potential", self.potential),
                 *((f"forces[{i}]", f) for i, f in enumerate(self.forces))]
        for label, expr in named:
            others, timed = _uses_of_time(expr, set(self.coordinates))
            if others:
                bad = sorted(others, key=sp.default_sort_key)[0]
                instead = "a symbol (a parameter)" if label in ("kinetic", "potential") \
                    else "a symbol or an expression in t such as sin(t)"
                raise ValueError(
                    f"{label} uses {bad}, which is not among the coordinates [{coords}] of "
                    f"{self.name}: add it to the coordinates, or replace it by {instead}")
            if timed:
                self._timed.add(label)

    def _check_potential_is_positional(self):
        rates = [d for d in self.potential.atoms(sp.Derivative)]
        if rates:
            raise ValueError(
                f"potential must depend on the coordinates only, but it contains {rates[0]}: "
                "velocity-dependent terms belong in the kinetic energy or the forces")

    def _collect_parameters(self, parameters):
        exprs = [self.kinetic, self.potential, *self.forces]
        if self.constraints is not None:  # e.g. the rod length l appears only in the constraint
            exprs += self.constraints.expressions
        found = set().union(*(e.free_symbols for e in exprs)) - {t}
        names = sorted(s.name for s in found)
        twins = sorted({n for n in names if names.count(n) > 1})
        if twins:  # e.g. Symbol('m') in T and Symbol('m', positive=True) in V
            raise ValueError(
                f"the energies or forces use two different symbols named {twins[0]!r} (made "
                "with different assumptions, e.g. Symbol('m') and Symbol('m', positive=True)); "
                "make each parameter once and use it everywhere")
        if parameters is None:
            symbols = sorted(found, key=lambda s: s.name)
        else:
            if isinstance(parameters, dict):
                for key, s in parameters.items():
                    # sys.parameters and params= go by the symbol's name: another key
                    # would be silently replaced by it
                    if isinstance(s, sp.Symbol) and key != s.name:
                        raise ValueError(
                            f"parameters has the key {key!r} for the symbol {s.name}: each key "
                            f"must be its symbol's name ({s.name!r})")
                symbols = list(parameters.values())
            elif isinstance(parameters, (list, tuple)):
                symbols = list(parameters)
            else:
                raise TypeError(
                    f"parameters must be a list of sympy Symbols or a dict name -> Symbol, "
                    f"got {type(parameters).__name__}")
            for s in symbols:
                if not isinstance(s, sp.Symbol):
                    raise TypeError(f"parameters must hold sympy Symbols, got {s!r}")
            given = [s.name for s in symbols]
            twice = sorted({name for name in given if given.count(name) > 1})
            if twice:
                raise ValueError(f"parameters lists the name {twice[0]!r} twice: each parameter "
                                 "must appear once")
            missing = found - set(symbols)
            if missing:
                names = ", ".join(sorted(s.name for s in missing))
                raise ValueError(
                    f"parameters does not list {names}, which the energies or forces use")
        return {s.name: s for s in symbols}

    def _check_closed_form(self, arg, given, shape):
        """A given M, C or G as a sympy Matrix of the right shape and content."""
        if not isinstance(given, (list, tuple, sp.MatrixBase)) and not hasattr(given, "__array__"):
            raise TypeError(f"{arg} must be a sympy Matrix or a nested list of shape {shape}, "
                            f"got {type(given).__name__}")
        try:
            given = sp.Matrix(given)
        except (TypeError, ValueError, sp.SympifyError):
            raise TypeError(f"{arg} must be a sympy Matrix or a nested list of shape {shape} "
                            f"holding expressions, got {given!r}") from None
        if given.shape != shape:
            raise ValueError(f"{arg} must have shape {shape}, got {given.shape}")
        given = given.applyfunc(lambda e: check_expression(e, arg))
        known = set(self.parameters.values()) | {t}
        for (i, j), e in zip(((i, j) for i in range(shape[0]) for j in range(shape[1])), given,
                             strict=True):
            others = [f for f in e.atoms(AppliedUndef) if f not in self.coordinates]
            stray = sorted(map(str, others)) or sorted(map(str, e.free_symbols - known))
            if stray:
                raise ValueError(f"{arg}[{i}, {j}] uses {stray[0]}, which is neither a "
                                 f"coordinate nor a parameter of {self.name}")
        return given

    def _check_closed_forms_agree(self, has_m, has_c, has_g, seed=0):
        """Refuse a given M, C or G that the energies do not give: M the Hessian of T
        in q̇, C q̇ the velocity terms d/dt ∂T/∂q̇ - ∂T/∂q (q̈ = 0), G = ∂V/∂q.

        Compared at a random state (which two different expressions do not share),
        numerically: symbolic derivatives of T alone would cost several times more than
        building planar_arm(6). T is quadratic in q̇, so its Hessian is exact from
        values (polarization), and derivatives in q are complex steps.
        """
        n, q, v = self.n, self.coordinates, self.velocities
        rng = random.Random(seed)
        params = {p: rng.uniform(0.5, 1.5) for p in self.parameters.values()}
        q0 = [rng.uniform(-1.5, 1.5) for _ in q]
        v0 = [rng.uniform(-1.5, 1.5) for _ in v]
        unit = [[float(i == j) for j in range(n)] for i in range(n)]

        def value(expr, qs, vs):
            point = {**params, t: 0.0, **dict(zip(v, vs)), **dict(zip(q, qs))}
            return evaluate(expr, point, {})

        def energy(qs, vs):
            return value(self.kinetic, qs, vs)

        def step(i, h=1e-30):  # q0 + i h e_i: Im f / h is ∂f/∂q_i to rounding
            return [x + 1j * h * (j == i) for j, x in enumerate(q0)]

        def plus(a, b):
            return [x + y for x, y in zip(a, b, strict=True)]

        checks = []  # (label, what it must equal, given, derived)
        try:
            if has_m or has_c:
                T0 = energy(q0, v0)
                if abs(energy(q0, [2 * x for x in v0]) - 4 * T0) > 1e-9 * (1 + abs(T0)):
                    raise ValueError(
                        "kinetic must be a quadratic form ½ q̇ᵀ M q̇ in the velocities (a "
                        "natural system); it has terms of order 0, 1 or above 2")
            if has_m:
                M = self._cache["M"]
                half = [energy(q0, e) for e in unit]
                hess = {}  # one value per pair: the Hessian is symmetric, M must be too
                for i in range(n):
                    for j in range(n):
                        if (j, i) not in hess:
                            hess[i, j] = 2 * half[i] if i == j else \
                                energy(q0, plus(unit[i], unit[j])) - half[i] - half[j]
                        checks.append((f"mass_matrix[{i}, {j}]", f"∂²T/∂q̇{i}∂q̇{j}",
                                       value(M[i, j], q0, v0), hess.get((i, j), hess.get((j, i)))))
            if has_c:
                C = self._cache["C"]  # C q̇ in numbers: the symbolic product costs more
                h, along = 1e-30, [x + 1e-30j * y for x, y in zip(q0, v0, strict=True)]
                T_along = energy(along, v0)
                for i in range(n):
                    # ∂T/∂q̇_i = T(u + e_i) - T(u) - T(e_i), differentiated along q̇
                    rate = energy(along, plus(v0, unit[i])) - T_along - energy(along, unit[i])
                    derived = (rate.imag - energy(step(i, h), v0).imag) / h
                    checks.append((f"(coriolis_matrix q̇)[{i}]",
                                   f"d/dt ∂T/∂q̇{i} - ∂T/∂q{i} at q̈ = 0",
                                   sum(value(C[i, j], q0, v0) * v0[j] for j in range(n)),
                                   derived))
            if has_g:
                G = self._cache["G"]
                checks += [(f"gravity_vector[{i}]", f"∂V/∂q{i}", value(G[i], q0, v0),
                            value(self.potential, step(i), v0).imag / 1e-30) for i in range(n)]
        except (Unsupported, ZeroDivisionError, ValueError, OverflowError) as error:
            if isinstance(error, ValueError) and str(error).startswith("kinetic"):
                raise
            return  # a function we cannot evaluate, or a pole: nothing to conclude
        names = ", ".join(str(c.func) for c in q)
        for label, what, given, derived in checks:
            if abs(given - derived) > 1e-9 * (1 + abs(given) + abs(derived)):
                raise ValueError(
                    f"{label} does not agree with the energies of {self.name}: it must equal "
                    f"{what} (the coordinates {names} counted from 0), but at a random state it is "
                    f"{given.real:.6g} against {derived.real:.6g}")

    # -- the derivation -------------------------------------------------------
    def _tidy_entry(self, expr):
        """Tidy a derived entry: group by sines/cosines for closed-form (structured)
        systems, whose angle sums must stay whole; else the cheap general tidy-up."""
        return _collect_trig(expr) if self._structured else _tidy(expr, self.n)

    def _cached(self, key, build):
        if key not in self._cache:
            self._cache[key] = build()
        return self._cache[key]

    @property
    def n(self):
        """The number of coordinates (degrees of freedom)."""
        return len(self.coordinates)

    @property
    def lagrangian(self):
        """L = T - V."""
        return self.kinetic - self.potential

    @property
    def dL_dqdot(self):
        """∂L/∂q̇, one row per coordinate (the generalized momenta)."""
        return self._cached("dL_dqdot", lambda: sp.Matrix(
            [_tidy(self.lagrangian.diff(v), self.n) for v in self.velocities]))

    @property
    def ddt_dL_dqdot(self):
        """d/dt ∂L/∂q̇, one row per coordinate."""
        return self._cached("ddt", lambda: sp.Matrix(
            [_tidy(p.diff(t), self.n) for p in self.dL_dqdot]))

    @property
    def dL_dq(self):
        """∂L/∂q, one row per coordinate."""
        return self._cached("dL_dq", lambda: sp.Matrix(
            [_tidy(self.lagrangian.diff(q), self.n) for q in self.coordinates]))

    @property
    def equations_of_motion(self):
        """d/dt ∂L/∂q̇ - ∂L/∂q - Q, one row per coordinate; each row equals τ_i."""
        def build():
            if self._structured:  # M q̈ + C q̇ + G - Q, from the closed forms
                M, C, G = self.mass_matrix, self.coriolis_matrix, self.gravity_vector
                qdd, qd = sp.Matrix(self.accelerations), sp.Matrix(self.velocities)
                return M * qdd + C * qd + G + self.rheonomic_terms - self.forces
            rows = [_tidy(a - b - f, self.n) for a, b, f in zip(self.ddt_dL_dqdot, self.dL_dq,
                                                          self.forces, strict=True)]
            # group by accelerations: (I + m r²) θ̈ reads better than I θ̈ + m r² θ̈
            return sp.Matrix([sp.collect(r, self.accelerations) for r in rows])
        return self._cached("eom", build)

    @property
    def mass_matrix(self):
        """M(q) = ∂²T/∂q̇∂q̇, symmetric (T must be quadratic in the velocities)."""
        return self._cached("M", self._build_mass_matrix)

    def _build_mass_matrix(self):
        n, v = self.n, self.velocities
        M = sp.zeros(n, n)
        for i in range(n):
            dTi = self.kinetic.diff(v[i])
            for j in range(i, n):
                M[i, j] = M[j, i] = _tidy(dTi.diff(v[j]), self.n)
        for entry in M:
            if any(entry.has(d) for d in v):
                raise ValueError(
                    f"kinetic must be quadratic in the velocities, but its Hessian in q̇ still "
                    f"depends on them: {entry}")
        # With a constant Hessian in q̇, T is quadratic iff its constant and linear parts
        # in q̇ vanish; both are exact, cheap substitutions (no simplification needed).
        # Coordinates that move with time (a shaken support: T holds t) make such parts
        # (rheonomic_terms carries them); without t they are a mistake.
        if "kinetic" in self._timed:
            return M
        at_rest = {d: 0 for d in v}
        extra = [sp.expand(self.kinetic.xreplace(at_rest))] + \
            [sp.expand(self.kinetic.diff(d).xreplace(at_rest)) for d in v]
        if any(e != 0 for e in extra):
            raise ValueError(
                "kinetic must be a quadratic form ½ q̇ᵀ M q̇ in the velocities (a natural "
                "system); it has terms of order 0 or 1 in the velocities (such terms come "
                "from coordinates measured from something that moves with time, and are "
                "accepted when kinetic holds that motion as an expression in t)")
        return M

    @property
    def gravity_vector(self):
        """G(q) = ∂V/∂q."""
        return self._cached("G", lambda: sp.Matrix(
            [_tidy(self.potential.diff(q), self.n) for q in self.coordinates]))

    @property
    def christoffel_symbols(self):
        """Γ[k][i][j] = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j - ∂M_ij/∂q_k) (first kind)."""
        return self._cached("christoffel", self._build_christoffel)

    def _build_christoffel(self):
        n, q, M = self.n, self.coordinates, self.mass_matrix
        dM = [M.diff(qi) for qi in q]  # dM[i][k, j] = ∂M_kj/∂q_i
        tidy = self._tidy_entry
        return [[[tidy((dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) / 2) for j in range(n)]
                 for i in range(n)] for k in range(n)]

    @property
    def coriolis_matrix(self):
        """C(q, q̇) with C_kj = Σ_i Γ_kij q̇_i, so that Ṁ - 2C is skew-symmetric."""
        def build():
            n, v, gam = self.n, self.velocities, self.christoffel_symbols
            tidy = self._tidy_entry
            return sp.Matrix(n, n, lambda k, j: tidy(sum(gam[k][i][j] * v[i]
                                                         for i in range(n))))
        return self._cached("C", build)

    @property
    def rheonomic_terms(self):
        """h_t(q, q̇, t), one row per coordinate: what explicit time in T adds to the
        equations, M q̈ + C q̇ + G + h_t = τ + Q (zero for energies without t).

        With T = ½ q̇ᵀ M(q, t) q̇ + b(q, t)ᵀ q̇ + T₀(q, t) (b, T₀ from a moving
        support or frame), h_t = ∂M/∂t q̇ + (∂b/∂q - ∂b/∂qᵀ) q̇ + ∂b/∂t - ∂T₀/∂q;
        C comes from M's derivatives in q alone and G = ∂V/∂q(q, t).

        Example:
            >>> import sympy as sp, robodyn as rd
            >>> th = rd.dynamicsymbols('theta'); m, l, a, W = sp.symbols('m l a W')
            >>> r = l + a * sp.sin(W * rd.t)          # a rod whose length changes
            >>> T = m * (r.diff(rd.t) ** 2 + r ** 2 * th.diff() ** 2) / 2
            >>> rd.LagrangianSystem([th], T, 0).rheonomic_terms   # 2 m r ṙ θ̇
            Matrix([[2*W*a*m*(a*sin(W*t) + l)*cos(W*t)*Derivative(theta(t), t)]])
        """
        return self._cached("rheonomic", self._build_rheonomic_terms)

    def _build_rheonomic_terms(self):
        n, q, v = self.n, self.coordinates, self.velocities
        if "kinetic" not in self._timed:  # then T is a quadratic form in q̇ with M(q)
            return sp.zeros(n, 1)
        partial_t = _constraints.partial_t
        qd = sp.Matrix(v)
        at_rest = {d: 0 for d in v}
        b = sp.Matrix([self.kinetic.diff(d).xreplace(at_rest) for d in v])
        T0 = self.kinetic.xreplace(at_rest)
        db = sp.Matrix(n, n, lambda i, j: b[i].diff(q[j]))  # ∂b_i/∂q_j
        dM = self.mass_matrix.applyfunc(lambda e: partial_t(e, q))
        h = dM * qd + (db - db.T) * qd + b.applyfunc(lambda e: partial_t(e, q)) \
            - sp.Matrix([T0.diff(c) for c in q])
        return h.applyfunc(lambda e: _tidy(e, n))

    @property
    def energy(self):
        """The total mechanical energy T + V."""
        return self.kinetic + self.potential

    # -- constraints (the algebra lives in constraints.py) ------------------------
    @property
    def constraint_jacobian(self):
        """Ψ(q), shape (m, n): ∂η/∂q for holonomic rows, a(q) for Pfaffian ones."""
        return _constraints._require(self).jacobian

    @property
    def multipliers(self):
        """λ in closed form with no actuator (τ = 0), shape (m, 1); see constraints.multipliers
        for a given τ."""
        return self._cached("lambda", lambda: _constraints.multipliers(self))

    @property
    def constraint_forces(self):
        """Ψᵀ λ with τ = 0, shape (n, 1): the generalized force the constraints exert."""
        return self._cached("PsiT_lambda", lambda: _constraints.constraint_forces(self))

    @property
    def constrained_equations(self):
        """M q̈ + C q̇ + G - Q - Ψᵀ λ with symbols λ_j, one row per coordinate (= τ_i)."""
        return self._cached("eom_lambda", lambda: _constraints.constrained_equations(self))

    def derivation(self):
        """The Euler-Lagrange steps, for display: ∂L/∂q̇, d/dt ∂L/∂q̇, ∂L/∂q, the result.

        Example:
            >>> import robodyn as rd
            >>> steps = rd.models.spring_mass().derivation()
            >>> [name for name, _ in steps.steps][:2]
            ['L', 'dL/dqdot']
        """
        return Derivation(self)

    def numeric(self, params=None):
        """A fast numeric model with the parameters bound by name.

        Example:
            >>> import robodyn as rd
            >>> num = rd.models.spring_mass().numeric({'m': 2.0, 'k': 8.0})
            >>> float(num.forward_dynamics([1.0], [0.0])[0])
            -4.0
        """
        from .numeric import NumericModel
        return NumericModel(self, params)

    def linearize(self, q_eq, params=None, tau=None):
        """(A, B) of δẋ = A δx + B δτ, x = (q, q̇), about the equilibrium (q_eq, q̇ = 0)
        held by the constant input `tau` (None: zero); see ``robodyn.linearize.linearize``.
        A q_eq that is not an equilibrium is a ValueError giving the residual force.

        Example:
            >>> import robodyn as rd
            >>> A, B = rd.models.spring_mass().linearize([0.0], {'m': 2.0, 'k': 8.0})
            >>> A.tolist(), B.tolist()
            ([[0.0, 1.0], [-4.0, 0.0]], [[0.0], [0.5]])
        """
        from .linearize import linearize
        return linearize(self, q_eq, params, tau)

    def __repr__(self):
        names = ", ".join(str(q.func) for q in self.coordinates)
        return f"<LagrangianSystem {self.name}: coordinates ({names}), parameters " \
               f"({', '.join(self.parameters)})>"


class Derivation:
    """The steps of an Euler-Lagrange derivation; shows as aligned equations in a notebook.

    ``steps`` is a list of (name, sympy object): ``L``, ``dL/dqdot``,
    ``d/dt dL/dqdot``, ``dL/dq``, ``Q`` and ``result`` (the equations of motion).

    Example:
        >>> import robodyn as rd
        >>> d = rd.models.pendulum().derivation()
        >>> d['result'][0] == rd.models.pendulum().equations_of_motion[0]
        True
    """

    def __init__(self, system):
        self.system = system
        self.steps = [
            ("L", system.lagrangian),
            ("dL/dqdot", system.dL_dqdot),
            ("d/dt dL/dqdot", system.ddt_dL_dqdot),
            ("dL/dq", system.dL_dq),
            ("Q", system.forces),
            ("result", system.equations_of_motion),
        ]

    def __getitem__(self, name):
        for key, value in self.steps:
            if key == name:
                return value
        raise KeyError(f"no step {name!r}; the steps are {[k for k, _ in self.steps]}")

    def _lines(self):
        """One (left side, right side) pair of LaTeX per displayed equation."""
        from .printing import vlatex as lx

        sys = self.system
        rows = [(r"L = T - V", lx(sys.lagrangian))]
        for i, (q, v) in enumerate(zip(sys.coordinates, sys.velocities, strict=True)):
            qs, vs = lx(q), lx(v)
            rows.append((rf"\frac{{\partial L}}{{\partial {vs}}}", lx(sys.dL_dqdot[i])))
            rows.append((rf"\frac{{d}}{{dt}}\frac{{\partial L}}{{\partial {vs}}}",
                         lx(sys.ddt_dL_dqdot[i])))
            rows.append((rf"\frac{{\partial L}}{{\partial {qs}}}", lx(sys.dL_dq[i])))
            if sys.forces[i] != 0:
                rows.append((rf"Q_{{{qs}}}", lx(sys.forces[i])))
        for i, q in enumerate(sys.coordinates):
            rows.append((rf"\tau_{{{lx(q)}}}", lx(sys.equations_of_motion[i])))
        return rows

    def _repr_latex_(self):
        body = r" \\ ".join(f"{lhs} &= {rhs}" for lhs, rhs in self._lines())
        return rf"$$\begin{{aligned}} {body} \end{{aligned}}$$"

    def __repr__(self):
        return "\n".join(f"{name}: {value}" for name, value in self.steps)
