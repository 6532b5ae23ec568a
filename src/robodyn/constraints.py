"""Constraints on the coordinates: holonomic η(q, t) = 0 and Pfaffian Ψ(q, t) q̇ + ψ₀(q, t) = 0.

A system described by more coordinates than it has degrees of freedom (a
pendulum in x and y, a closed linkage described by all its joint angles) moves
under m constraints. Lagrange's method keeps every coordinate and adds one
unknown force per constraint, the multiplier λ_j:

    M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + Q + Ψᵀ λ,

where Ψ is the m × n constraint Jacobian: row j is ∂η_j/∂q for a holonomic
constraint and the coefficient row a_j(q, t) for a Pfaffian one a_j · q̇ + b_j = 0.
Every admissible motion has Ψ q̇ + ψ₀ = 0, where ψ₀ is ∂η/∂t for a holonomic
row and b_j for a Pfaffian one (zero when nothing moves with time: a
scleronomic constraint); differentiating once more gives Ψ q̈ + γ = 0 with
γ = Ψ̇ q̇ + ψ̇₀ (total time derivatives), and with q̈ from the equation above
the multipliers follow in closed form,

    λ = -(Ψ M⁻¹ Ψᵀ)⁻¹ (Ψ M⁻¹ (τ + Q - C q̇ - G) + γ).

(With energies that hold t, the terms of ``LagrangianSystem.rheonomic_terms``
join C q̇ + G.) Ψᵀ λ is the generalized force the constraints exert. Its power
is (Ψᵀ λ) · q̇ = λ · (Ψ q̇) = -λ · ψ₀: constraints that do not move do no work;
a moving one (a rod pulled in, a shaken support) does, and that work is the
change of the energy T + V.

Where M alone is singular (a redundant coordinate that T does not see, a unit
quaternion) but the saddle-point matrix [M Ψᵀ; Ψ 0] is regular, q̈ and λ solve
that system instead.

Example:
    >>> import robodyn as rd
    >>> pend = rd.models.cartesian_pendulum()
    >>> pend.constraint_jacobian
    Matrix([[2*x(t), 2*y(t)]])
"""

from __future__ import annotations

import sympy as sp
from sympy.core.function import AppliedUndef

from ._validate import check_expression

# the time symbol of lagrange.py and sympy.physics.mechanics (dynamicsymbols._t); made here
# rather than imported, so that import robodyn does not load sympy.physics
t = sp.Symbol("t")

__all__ = ["ConstraintSet", "ConstraintWarning", "multipliers", "constraint_forces", "partial_t",
           "constrained_equations"]


class ConstraintWarning(UserWarning):
    """An initial state slightly off the constraints was projected onto them."""


def _as_expression(value, label):
    """A constraint as an expression that must vanish; an equation a = b becomes a - b."""
    if isinstance(value, sp.Equality):
        value = value.lhs - value.rhs
    return check_expression(value, label)


def partial_t(expr, coordinates):
    """∂expr/∂t with the coordinates q(t) and their rates q̇(t) held fixed (explicit time only).

    sympy's ``diff(t)`` is the total derivative d/dt, which also differentiates
    q(t); this one sees only the t written into the expression.

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> x = rd.dynamicsymbols('x')
        >>> partial_t(x * sp.sin(rd.t) + x.diff(rd.t) ** 2, [x])
        x(t)*cos(t)
    """
    expr = sp.sympify(expr)
    if t not in expr.free_symbols:
        return sp.S.Zero
    rates = {q.diff(t): sp.Dummy() for q in coordinates}
    values = {q: sp.Dummy() for q in coordinates}
    frozen = expr.xreplace(rates).xreplace(values)
    if t not in frozen.free_symbols:  # t only inside q(t): no explicit time
        return sp.S.Zero
    back = {v: k for k, v in values.items()} | {v: k for k, v in rates.items()}
    return frozen.diff(t).xreplace(back)


class ConstraintSet:
    """The constraints of a system, checked, with their Jacobian Ψ and the term Ψ̇ q̇.

    Made by ``LagrangianSystem(..., constraints=[...])``; each entry is either

    * a holonomic constraint η(q, t) (an expression in the coordinates,
      parameters and possibly time t, meaning η = 0), e.g. a rod whose length
      changes, ``x**2 + y**2 - (l + a*sin(W*t))**2``, or
    * a Pfaffian velocity constraint a(q, t) · q̇ + b(q, t) (linear in the
      velocities, meaning a · q̇ + b = 0), e.g. a knife edge that cannot slide
      sideways, ``-sin(phi)*x.diff(t) + cos(phi)*y.diff(t)``; b ≠ 0 is a
      constraint that moves (a belt that carries the contact point along).

    An equation ``sp.Eq(a, b)`` is read as a - b. Constraints may not depend on
    accelerations.

    Attributes:
        expressions: the constraints as given (expressions that vanish).
        kinds: "holonomic" or "pfaffian", one per constraint.
        jacobian: Ψ(q, t), shape (m, n).
        offsets: ψ₀(q, t), shape (m, 1): ∂η/∂t for holonomic rows, b for
            Pfaffian ones, so that every admissible motion has Ψ q̇ + ψ₀ = 0
            (zero for constraints that do not move: scleronomic).
        rate_term: γ = Ψ̇ q̇ + ψ̇₀, shape (m, 1), the part of the acceleration
            constraint Ψ q̈ + γ = 0 that does not involve q̈.
        multiplier_symbols: the symbols λ_1 … λ_m.

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> x, y = rd.dynamicsymbols('x y'); l = sp.Symbol('l', positive=True)
        >>> cs = ConstraintSet([x, y], [x**2 + y**2 - l**2])
        >>> cs.kinds, cs.rate_term
        (['holonomic'], Matrix([[2*Derivative(x(t), t)**2 + 2*Derivative(y(t), t)**2]]))
    """

    def __init__(self, coordinates, constraints, name="the system"):
        self.coordinates = list(coordinates)
        self.velocities = [q.diff(t) for q in self.coordinates]
        self.name = name
        n = len(self.coordinates)
        if isinstance(constraints, (sp.Expr, sp.Equality)):
            constraints = [constraints]
        if isinstance(constraints, sp.MatrixBase):
            constraints = list(constraints)
        if not isinstance(constraints, (list, tuple)):
            raise TypeError(
                "constraints must be a list of expressions that vanish, such as "
                f"[x**2 + y**2 - l**2], got {type(constraints).__name__}")
        if len(constraints) == 0:
            raise ValueError("constraints is an empty list: pass None for an unconstrained "
                             "system, or at least one constraint")
        if len(constraints) >= n:
            raise ValueError(
                f"constraints has {len(constraints)} entries but {name} has {n} coordinates: "
                "with as many constraints as coordinates nothing is left to move")
        self.expressions, self.kinds, rows, offsets = [], [], [], []
        for i, c in enumerate(constraints):
            label = f"constraints[{i}]"
            expr = _as_expression(c, label)
            kind, row, offset = self._classify(expr, label)
            self.expressions.append(expr)
            self.kinds.append(kind)
            rows.append(row)
            offsets.append(offset)
        self.jacobian = sp.Matrix(rows)
        self.offsets = sp.Matrix(offsets)
        self.multiplier_symbols = list(sp.symbols(f"lambda1:{self.m + 1}", real=True))
        self._rate = None

    @property
    def m(self):
        """The number of constraints."""
        return len(self.expressions)

    @property
    def scleronomic(self):
        """True if no constraint changes with time (no explicit t, every ψ₀ zero)."""
        return all(o == 0 for o in self.offsets) and all(
            partial_t(e, self.coordinates) == 0 for e in self.jacobian)

    @property
    def holonomic(self):
        """The holonomic constraints η(q), in order (Pfaffian ones left out)."""
        return [e for e, k in zip(self.expressions, self.kinds, strict=True) if k == "holonomic"]

    def _classify(self, expr, label):
        """'holonomic' or 'pfaffian', the row of Ψ and ψ₀; a clear error for anything else."""
        q, v = self.coordinates, self.velocities
        names = ", ".join(str(c.func) for c in q)
        others = {f for f in expr.atoms(AppliedUndef) if f not in q}
        if others:
            raise ValueError(
                f"{label} = {expr} involves {sorted(str(f.func) for f in others)[0]}, which "
                f"is not one "
                f"of the coordinates ({names}) of {self.name}")
        derivatives = expr.atoms(sp.Derivative)
        if any(d not in v for d in derivatives):
            bad = sorted((d for d in derivatives if d not in v), key=str)[0]
            raise ValueError(
                f"{label} contains {bad}: a constraint may involve the coordinates (holonomic, "
                "η(q) = 0) or their first derivatives linearly (Pfaffian, Ψ(q) q̇ = 0), "
                "not accelerations")
        if not any(expr.has(c) for c in q):
            raise ValueError(
                f"{label} = {expr} does not involve the coordinates ({names}) of {self.name}: "
                "a constraint must restrict how they can move (is a parameter equation "
                "in the list by mistake?)")
        if not derivatives:  # η(q, t): Ψ q̇ + ∂η/∂t = dη/dt = 0
            return "holonomic", [expr.diff(c) for c in q], partial_t(expr, q)
        coeffs = [expr.diff(d) for d in v]
        if any(a.has(d) for a in coeffs for d in v):
            raise ValueError(
                f"{label} = {expr} is not linear in the velocities: a velocity constraint "
                "must have the Pfaffian form a(q, t) · q̇ + b(q, t) = 0")
        # b(q, t): the part without velocities (a constraint that moves), free of q̇
        # because every coefficient is
        rest = sp.expand(expr - sum(a * d for a, d in zip(coeffs, v, strict=True)))
        return "pfaffian", coeffs, rest

    @property
    def rate_term(self):
        """γ = Ψ̇ q̇ + ψ̇₀, shape (m, 1): the acceleration constraint is Ψ q̈ + γ = 0.

        The dots are total time derivatives (through q(t) and explicit t alike).
        """
        if self._rate is None:
            qd = sp.Matrix(self.velocities)
            self._rate = sp.Matrix([sp.expand(sum(self.jacobian[j, k].diff(t) * qd[k]
                                                  for k in range(len(qd)))
                                              + self.offsets[j].diff(t))
                                    for j in range(self.m)])
        return self._rate

    @property
    def velocity_constraint(self):
        """Ψ q̇ + ψ₀, shape (m, 1), which vanishes along every admissible motion."""
        return self.jacobian * sp.Matrix(self.velocities) + self.offsets

    def check_independent(self, parameters, seed=0):
        """Raise a ValueError if the constraints are redundant or inconsistent.

        Ψ is evaluated at a few random configurations (positive parameters); if
        its rank is below m there, one constraint is a consequence of the others
        (redundant) or contradicts them (inconsistent): either way the
        multipliers are not determined.
        """
        import numpy as np

        rng = np.random.default_rng(seed)
        symbols = [*parameters.values(), t]  # at a random time too, if Ψ moves with it
        f = sp.lambdify([*self.coordinates, *symbols], list(self.jacobian), modules="numpy")
        n = len(self.coordinates)
        for _ in range(5):
            point = [*rng.uniform(-1.5, 1.5, n), *rng.uniform(0.5, 2.0, len(symbols))]
            with np.errstate(all="ignore"):
                try:
                    J = np.array([complex(v) for v in f(*point)]).reshape(self.m, n)
                except (ZeroDivisionError, ValueError, TypeError):
                    continue
            if not np.all(np.isfinite(J)) or np.max(np.abs(J.imag)) > 0:
                continue
            J = J.real
            scale = max(np.max(np.abs(J)), 1e-300)
            if np.linalg.matrix_rank(J, tol=1e-9 * scale) == self.m:
                return
            for j in range(1, self.m + 1):  # the first row that adds nothing new
                if np.linalg.matrix_rank(J[:j], tol=1e-9 * scale) < j:
                    break
            if np.max(np.abs(J[j - 1])) <= 1e-12 * scale:
                why = f"its Jacobian row ∂/∂q is zero ({self.expressions[j - 1]})"
            else:
                why = "its Jacobian row is a combination of the rows before it"
            raise ValueError(
                f"the constraints of {self.name} are redundant or inconsistent: "
                f"constraints[{j - 1}] adds no independent condition ({why}). Remove it, "
                "or fix it if it contradicts the others")
        # no admissible random point evaluated cleanly: nothing to conclude

    def __repr__(self):
        body = ", ".join(f"{e} = 0" if k == "holonomic" else f"{e} = 0 (Pfaffian)"
                         for e, k in zip(self.expressions, self.kinds, strict=True))
        return f"<ConstraintSet of {self.name}: {body}>"


def _require(system):
    cs = getattr(system, "constraints", None)
    if cs is None:
        raise ValueError(f"{system.name} has no constraints: make it with "
                         "LagrangianSystem(..., constraints=[...])")
    return cs


def _tau_vector(tau, n):
    if tau is None:
        return sp.zeros(n, 1)
    tau = sp.Matrix(tau) if isinstance(tau, (list, tuple, sp.MatrixBase)) else None
    if tau is None or tau.shape != (n, 1):
        raise ValueError(f"tau must be a list or column Matrix of {n} expressions, one per "
                         "coordinate")
    return tau


def multipliers(system, tau=None, simplify=True):
    """λ = -(Ψ M⁻¹ Ψᵀ)⁻¹ (Ψ M⁻¹ (τ + Q - C q̇ - G - h_t) + γ), a Matrix of shape (m, 1).

    `tau` is the actuator force, a list of n expressions (None: none); h_t is
    ``system.rheonomic_terms`` (zero unless the energies hold t) and γ the
    constraints' ``rate_term``. The size of λ depends on how the constraints
    are scaled (2η instead of η halves λ); the constraint force Ψᵀ λ does not.
    Where M is singular (a coordinate the kinetic energy does not see), λ and
    q̈ solve [M -Ψᵀ; Ψ 0] [q̈; λ] = [f; -γ] instead; a ValueError if that
    matrix is singular too.

    Example:
        >>> import robodyn as rd
        >>> lam = multipliers(rd.models.cartesian_pendulum())
        >>> lam.shape
        (1, 1)
    """
    cs = _require(system)
    M, C, G, Q = system.mass_matrix, system.coriolis_matrix, system.gravity_vector, \
        system.forces
    qd = sp.Matrix(system.velocities)
    f = _tau_vector(tau, system.n) + Q - C * qd - G - system.rheonomic_terms
    Psi = cs.jacobian
    try:
        # solves, not inverses: M⁻¹Ψᵀ and M⁻¹f by one LU factorization of M, then m × m
        X = M.LUsolve(Psi.T.row_join(f))
    except ValueError:  # sympy's NonInvertibleMatrixError: M itself is singular
        lam = _saddle_point_multipliers(system, M, Psi, f, cs)
    else:
        A = Psi * X[:, :cs.m]
        try:
            lam = -A.LUsolve(Psi * X[:, cs.m] + cs.rate_term)
        except ValueError:
            raise ValueError(
                f"the constraints of {system.name} are dependent everywhere (Ψ M⁻¹ Ψᵀ is "
                "singular): the multipliers are not determined; remove a redundant "
                "constraint") from None
    return lam.applyfunc(_tidy) if simplify else lam


def _saddle_point_multipliers(system, M, Psi, f, cs):
    """λ from [M -Ψᵀ; Ψ 0] [q̈; λ] = [f; -γ], for a singular M."""
    n, m = system.n, cs.m
    K = M.row_join(-Psi.T).col_join(Psi.row_join(sp.zeros(m, m)))
    try:
        x = K.LUsolve(f.col_join(-cs.rate_term))
    except ValueError:
        raise ValueError(
            f"the mass matrix of {system.name} is singular and stays singular with its "
            "constraints ([M Ψᵀ; Ψ 0] is not invertible): some motion the constraints allow "
            "has no kinetic energy, so q̈ and λ are not determined; check the kinetic "
            "energy and the constraints") from None
    return x[n:, :]


def _tidy(expr):
    """Cancel and, for small trigonometric results, trigsimp (sin² + cos² = 1). Both are
    cheap for a pendulum's few terms and ruinous for a closed chain's thousands: large
    expressions are left as they are."""
    if sp.count_ops(expr) >= 400:
        return expr
    expr = sp.factor_terms(sp.cancel(sp.together(expr)))
    if expr.has(sp.sin, sp.cos) and sp.count_ops(expr) < 120:
        expr = sp.factor_terms(sp.trigsimp(expr))
    return expr


def constraint_forces(system, tau=None):
    """Ψᵀ λ, shape (n, 1): the generalized force the constraints exert on each coordinate.

    Example:
        >>> import robodyn as rd
        >>> constraint_forces(rd.models.cartesian_pendulum()).shape
        (2, 1)
    """
    cs = _require(system)
    lam = system.multipliers if tau is None else multipliers(system, tau)
    return (cs.jacobian.T * lam).applyfunc(_tidy)


def constrained_equations(system):
    """M q̈ + C q̇ + G + h_t - Q - Ψᵀ λ with λ as unknown symbols λ_j; row i equals τ_i.

    Together with the constraints these are the equations of motion of
    Lagrange's method with multipliers.

    Example:
        >>> import robodyn as rd
        >>> constrained_equations(rd.models.cartesian_pendulum())[0]
        -2*lambda1*x(t) + m*Derivative(x(t), (t, 2))
    """
    cs = _require(system)
    lam = sp.Matrix(cs.multiplier_symbols)
    qd, qdd = sp.Matrix(system.velocities), sp.Matrix(system.accelerations)
    lhs = system.mass_matrix * qdd + system.coriolis_matrix * qd + system.gravity_vector \
        + system.rheonomic_terms - system.forces - cs.jacobian.T * lam
    return lhs.applyfunc(sp.expand)
