"""The ready-made systems of the course, each returned as a `LagrangianSystem`.

Defaults are the simplest system of each kind; keyword options add damping,
a rigid body's inertia or an applied force.

Example:
    >>> import robodyn as rd
    >>> rd.models.pendulum().equations_of_motion
    Matrix([[l*m*(g*sin(theta(t)) + l*Derivative(theta(t), (t, 2)))]])
"""

from __future__ import annotations

import numbers

import sympy as sp
from sympy.core.function import AppliedUndef

from . import newton_euler
from ._validate import check_expression
from .lagrange import LagrangianSystem, dynamicsymbols, t

__all__ = ["spring_mass", "pendulum", "planar_arm", "arm_tip", "arm_jacobian", "tip_payload",
           "cartesian_pendulum", "four_bar_linkage", "knife_edge", "rolling_disk"]


def _flag(value, name):
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return value


def _tagged(system, kind, **options):
    """Mark `system` as made by models.<kind> with these options (rd.plotting.diagram reads it).

    The tag is two plain attributes: ``model_kind`` (the function's name) and
    ``model_options`` (the options that change which symbols the system has)."""
    system.model_kind, system.model_options = kind, options
    return system


def _link_count(n):
    """n as a plain int; any integer type (np.int64 from a numpy loop too), not bool.

    A wrong type ('2', None) is a ValueError too, not a TypeError: one error and one
    message for every bad n, as the existing tests expect."""
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ValueError(f"n must be a positive integer (the number of links), got {n!r}")
    return int(n)


def spring_mass(damping=False, forcing=False):
    """A mass m on a spring of stiffness k; coordinate x from the rest position.

    Args:
        damping: add a viscous damper, generalized force -c ẋ.
        forcing: add an applied harmonic force F0 cos(ω t), the driving frequency ω the
            parameter ``omega``.

    Example:
        >>> import robodyn as rd
        >>> rd.models.spring_mass(damping=True).equations_of_motion[0]
        c*Derivative(x(t), t) + k*x(t) + m*Derivative(x(t), (t, 2))
    """
    _flag(damping, "damping")
    _flag(forcing, "forcing")
    x = dynamicsymbols("x")
    m, k = sp.symbols("m k", positive=True)
    params = [m, k]
    force = sp.S.Zero
    if damping:
        c = sp.Symbol("c", nonnegative=True)
        params.append(c)
        force -= c * x.diff(t)
    if forcing:
        F0, w = sp.Symbol("F0", real=True), sp.Symbol("omega", positive=True)  # ω
        params += [F0, w]
        force += F0 * sp.cos(w * t)
    name = "the damped spring-mass system" if damping else "the spring-mass system"
    return _tagged(LagrangianSystem([x], m * x.diff(t) ** 2 / 2, k * x ** 2 / 2,
                                    forces=[force], parameters=params, name=name),
                   "spring_mass", damping=damping, forcing=forcing)


def pendulum(rigid_body=False, damping=False, support=None):
    """A pendulum swinging in a vertical plane; theta from the downward vertical.

    The potential energy is zero at the bottom, V = m g r (1 - cos θ).

    Args:
        rigid_body: False (default) for a point mass m at distance l from the
            pivot; True for a rigid body of mass m with its centre of mass at
            distance r from the pivot and inertia I about its centre of mass
            (the pivot then sees I + m r², the parallel-axis theorem).
        damping: add viscous friction at the pivot, generalized force -c θ̇.
        support: None (a fixed pivot), or a pair (x_s, y_s) of expressions in
            time t (rd.t) and parameters: the pivot then moves along
            (x_s(t), y_s(t)), horizontal and vertical (y up). T and V hold t: T is
            the bob's kinetic energy in the fixed frame, V = m g (y_s + r (1 - cos θ)),
            and the equation of motion gains the pivot's acceleration,
            J θ̈ + m r (ẍ_s cos θ + ÿ_s sin θ) + m g r sin θ = τ (J = I + m r²).
            The symbols of x_s, y_s become parameters, after the others.

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> rd.models.pendulum(rigid_body=True).mass_matrix
        Matrix([[I + m*r**2]])
        >>> a, W = sp.symbols('a Omega', positive=True)   # Kapitza's pendulum
        >>> kap = rd.models.pendulum(support=(0, a * sp.cos(W * rd.t)))
        >>> kap.equations_of_motion[0]   # gravity g becomes g + ÿ_s
        l*m*(-Omega**2*a*sin(theta(t))*cos(Omega*t) + g*sin(theta(t))
             + l*Derivative(theta(t), (t, 2)))
    """
    _flag(rigid_body, "rigid_body")
    _flag(damping, "damping")
    moving = _support(support)
    th = dynamicsymbols("theta")
    m, g = sp.symbols("m g", positive=True)
    if rigid_body:
        r, inertia = sp.symbols("r I", positive=True)
        params = [m, r, inertia, g]
        J = inertia + m * r ** 2
        arm = r
        name = "the rigid-body pendulum"
    else:
        l = sp.Symbol("l", positive=True)
        params = [m, l, g]
        J = m * l ** 2
        arm = l
        name = "the pendulum"
    force = sp.S.Zero
    if damping:
        c = sp.Symbol("c", nonnegative=True)
        params.append(c)
        force = -c * th.diff(t)
        name = "the damped " + name.removeprefix("the ")
    T, V = J * th.diff(t) ** 2 / 2, m * g * arm * (1 - sp.cos(th))
    if moving is not None:
        # the centre of mass at (x_s + r sin θ, y_s - r cos θ): T = ½ m v² + ½ I θ̇²
        xs, ys = moving
        vx, vy = xs.diff(t), ys.diff(t)
        T += m * arm * th.diff(t) * (vx * sp.cos(th) + vy * sp.sin(th)) \
            + m * (vx ** 2 + vy ** 2) / 2
        V += m * g * ys
        taken = {p.name for p in params}
        params += sorted((s for s in xs.free_symbols | ys.free_symbols
                          if s != t and s.name not in taken), key=lambda s: s.name)
        name += " on a moving support"
    # (the tag leaves the support out: the diagram draws the pendulum, its pivot fixed)
    return _tagged(LagrangianSystem([th], T, V, forces=[force], parameters=params, name=name),
                   "pendulum", rigid_body=rigid_body, damping=damping)


def _support(support):
    """pendulum's `support`: None, or a pair of expressions in t and parameters."""
    if support is None:
        return None
    if not isinstance(support, (tuple, list)) or len(support) != 2:
        raise TypeError("support must be None or a pair (x_s, y_s) of expressions in t, the "
                        f"pivot's horizontal and vertical position, got {support!r}")
    pair = []
    for i, expr in enumerate(support):
        expr = check_expression(expr, f"support[{i}]")
        bad = sorted(map(str, expr.atoms(AppliedUndef, sp.Derivative)))
        if bad:
            raise ValueError(f"support[{i}] = {expr} uses {bad[0]}: the support's motion must "
                             "be given, an expression in time t (rd.t) and parameters, such as "
                             "a*cos(W*t)")
        pair.append(expr)
    return pair


FRICTION_KINDS = (None, "viscous", "coulomb", "both")


def planar_arm(n=2, friction=None, epsilon=0.01, tip_force=False):
    """An n-link planar arm of revolute joints in a vertical plane.

    Link i has mass m_i, length l_i, its centre of mass at r_i from joint i
    along the link, and inertia I_i about its centre of mass; gravity g acts
    along -y. The joint angles θ_i are relative, θ₁ measured from the +x axis.

    The default, ``planar_arm(n)``, is the ideal arm: no generalized forces.
    The options add the generalized force ψ = Jᵀ F - (joint friction), so that
    M q̈ + C q̇ + G = τ + Q with Q = Jᵀ F - c q̇ - τ_C s(q̇) (the course's notation):

    Args:
        n: the number of links.
        friction: None (default), "viscous" (Q_i = -c_i θ̇_i, parameters c1..cn),
            "coulomb" (Q_i = -τ_C,i s(θ̇_i), parameters tau_C1..tau_Cn) or "both".
            Each joint's friction acts on its own, relative, rate θ̇_i.
        epsilon: the smoothing of Coulomb friction, a rate in rad/s:
            s(θ̇) = tanh(θ̇/ε). The true Coulomb law is τ_C sign(θ̇), a jump at
            θ̇ = 0 that an ODE solver can only step across with tiny steps (and
            that chatters around zero speed); tanh is smooth and, like sign,
            never adds energy (τ_C θ̇ tanh(θ̇/ε) ≥ 0). The price: below about ε
            the friction is weaker than τ_C, so the model cannot hold a joint
            truly still (stiction); it creeps at a rate of order ε. A smaller
            ε is more faithful and makes the equations stiffer (the slope τ_C/ε
            at zero speed): an explicit solver then needs tiny steps, so pass
            ``method="LSODA"`` (or "Radau") to rd.simulate. ``epsilon=0`` gives
            the exact sign(θ̇), for the equations on paper rather than for
            simulation.
        tip_force: add a constant force F = (Fx, Fy) that the environment
            applies to the tip (the end of the last link), in base-frame
            components, parameters Fx and Fy; its
            generalized force is Jᵀ F with J the tip Jacobian (`arm_jacobian`),
            by virtual work: δW = Fᵀ δp = Fᵀ J δq.

    The parameters are those of the ideal arm (m_i, l_i, r_i, I_i per link,
    then g), followed by c_i, then tau_C_i, then Fx, Fy, as the options add them.

    M(q), C(q, q̇) and G(q) are built in closed form, with sums of angles kept
    together (cos(θ₂ + θ₃), never expanded): M from the centre-of-mass Jacobians,
    C from the Christoffel symbols of that M differentiated term by term, G from
    the heights of the centres of mass. No general simplification is needed, so
    even n = 6 takes a fraction of a second.

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.planar_arm(2)
        >>> arm.mass_matrix[1, 1]
        I2 + m2*r2**2
        >>> arm.coriolis_matrix[0, 1]
        -l1*m2*r2*(Derivative(theta1(t), t) + Derivative(theta2(t), t))*sin(theta2(t))
        >>> rd.models.planar_arm(2, friction="both", epsilon=0.01).forces[1]
        -c2*Derivative(theta2(t), t) - tau_C2*tanh(100*Derivative(theta2(t), t))
    """
    n = _link_count(n)
    if friction not in FRICTION_KINDS:
        raise ValueError(f"friction must be one of None, 'viscous', 'coulomb', 'both', "
                         f"got {friction!r}")
    _flag(tip_force, "tip_force")
    if isinstance(epsilon, bool) or not isinstance(epsilon, (int, float, sp.Rational)):
        raise TypeError(f"epsilon must be a number (a rate in rad/s), got {epsilon!r}")
    if not epsilon >= 0 or epsilon == float("inf"):
        raise ValueError(f"epsilon must be zero or a positive finite rate, got {epsilon!r}")
    th = dynamicsymbols(f"theta1:{n + 1}")
    m = sp.symbols(f"m1:{n + 1}", positive=True)
    l = sp.symbols(f"l1:{n + 1}", positive=True)
    r = sp.symbols(f"r1:{n + 1}", positive=True)
    inertia = sp.symbols(f"I1:{n + 1}", positive=True)
    g = sp.Symbol("g", positive=True)
    M, h, multiplicity = _arm_mass_matrix(th, m, l, r, inertia)
    C = _arm_coriolis_matrix(th, h, multiplicity)
    # V = Σ_i m_i g y_ci, so G_a = ∂V/∂θ_a = Σ_{j ≥ a} g cos φ_j Σ_{i ≥ j} m_i arm(i, j),
    # and Σ_{i ≥ j} m_i arm(i, j) = m_j r_j + l_j S_j, the first moment beyond joint j
    phi = [sum(th[:j + 1]) for j in range(n)]
    tail = _tail_masses(m)
    G = sp.Matrix([sum(g * (m[j] * r[j] + l[j] * tail[j]) * sp.cos(phi[j]) for j in range(a, n))
                   for a in range(n)])
    V = sum(m[i] * g * (sum(l[j] * sp.sin(phi[j]) for j in range(i)) + r[i] * sp.sin(phi[i]))
            for i in range(n))
    qd = sp.Matrix([q.diff(t) for q in th])
    T = (qd.T * M * qd)[0] / 2
    params = [s for i in range(n) for s in (m[i], l[i], r[i], inertia[i])] + [g]
    name = "the planar 1-link arm" if n == 1 else f"the planar {n}-link arm"
    # the same torques by Newton–Euler, nested: the numeric layer evaluates this form when
    # it is the cheaper one (for n >= 3 it is: O(n) operations against O(n³))
    recursive = newton_euler.inverse_dynamics_symbolic(th, {s.name: s for s in params},
                                                       expand=False)
    closed = dict(mass_matrix=M, coriolis_matrix=C, gravity_vector=G,
                  rigid_body_torques=recursive)
    if friction is None and not tip_force:
        return _tagged(LagrangianSystem(th, T, V, parameters=params, name=name, **closed),
                       "planar_arm", n=n, friction=None, tip_force=False)
    Q = sp.zeros(n, 1)
    if friction in ("viscous", "both"):
        c = sp.symbols(f"c1:{n + 1}", nonnegative=True)
        params += list(c)
        Q -= sp.Matrix([c[i] * qd[i] for i in range(n)])
    if friction in ("coulomb", "both"):
        tau_C = sp.symbols(f"tau_C1:{n + 1}", nonnegative=True)
        params += list(tau_C)
        eps = sp.nsimplify(epsilon)
        s = [sp.sign(v) if eps == 0 else sp.tanh(v / eps) for v in qd]
        Q -= sp.Matrix([tau_C[i] * s[i] for i in range(n)])
    if tip_force:
        F = sp.Matrix(sp.symbols("Fx Fy", real=True))
        params += list(F)
        Q += _tip_jacobian(th, l).T * F
    extras = {None: [], "viscous": ["viscous friction"], "coulomb": ["Coulomb friction"],
              "both": ["viscous and Coulomb friction"]}[friction]
    name += " with " + " and ".join(extras + ["a tip force"] * tip_force)
    return _tagged(LagrangianSystem(th, T, V, forces=list(Q), parameters=params, name=name,
                                    **closed),
                   "planar_arm", n=n, friction=friction, tip_force=tip_force)


def _arm_symbols(n):
    n = _link_count(n)
    return dynamicsymbols(f"theta1:{n + 1}"), sp.symbols(f"l1:{n + 1}", positive=True)


def _tip_position(th, l):
    phi = [sum(th[:j + 1]) for j in range(len(th))]
    return sp.Matrix([sum(l[j] * sp.cos(phi[j]) for j in range(len(th))),
                      sum(l[j] * sp.sin(phi[j]) for j in range(len(th)))])


def _tip_jacobian(th, l):
    # ∂p/∂θ_a: every link j ≥ a turns with θ_a (the angles are relative)
    n = len(th)
    phi = [sum(th[:j + 1]) for j in range(n)]
    return sp.Matrix(2, n, lambda row, a: sum(
        (-l[j] * sp.sin(phi[j]) if row == 0 else l[j] * sp.cos(phi[j])) for j in range(a, n)))


def arm_tip(n=2):
    """The tip (end-effector) position p = (x, y) of the planar n-link arm, a 2x1 Matrix.

    The tip is the end of the last link; the symbols are those of `planar_arm(n)`.

    Example:
        >>> import robodyn as rd
        >>> rd.models.arm_tip(2)
        Matrix([
        [l1*cos(theta1(t)) + l2*cos(theta1(t) + theta2(t))],
        [l1*sin(theta1(t)) + l2*sin(theta1(t) + theta2(t))]])
    """
    return _tip_position(*_arm_symbols(n))


def arm_jacobian(n=2):
    """The tip Jacobian J(q) = ∂p/∂q of the planar n-link arm, a 2 x n Matrix (ṗ = J q̇).

    A tip force F does the virtual work Fᵀ δp = Fᵀ J δq = (Jᵀ F)ᵀ δq, so its
    generalized force is Jᵀ F (what ``planar_arm(n, tip_force=True)`` adds).

    Example:
        >>> import robodyn as rd
        >>> J = rd.models.arm_jacobian(2)
        >>> J[:, 1].T
        Matrix([[-l2*sin(theta1(t) + theta2(t)), l2*cos(theta1(t) + theta2(t))]])
        >>> (J - rd.models.arm_tip(2).jacobian(rd.dynamicsymbols('theta1:3'))).expand()
        Matrix([
        [0, 0],
        [0, 0]])
    """
    return _tip_jacobian(*_arm_symbols(n))


def tip_payload(params, mass, n=2):
    """The parameters of the planar arm with a point mass fixed at its tip.

    The payload merges into the last link: its mass m_n grows by `mass`, the
    centre of mass moves towards the tip and the inertia about the new
    centre of mass follows from the parallel-axis theorem. Returns a new
    dict; the other entries are copied.

    Example:
        >>> p = {'m2': 1.0, 'l2': 0.5, 'r2': 0.25, 'I2': 0.02}
        >>> {k: round(v, 6) for k, v in tip_payload(p, 1.0).items()}
        {'m2': 2.0, 'l2': 0.5, 'r2': 0.375, 'I2': 0.05125}
    """
    if not isinstance(params, dict):
        raise TypeError(f"params must be a dict name -> number, got {type(params).__name__}")
    if isinstance(mass, bool) or not isinstance(mass, (int, float)) or not mass >= 0:
        raise ValueError(f"mass must be a non-negative number (kg), got {mass!r}")
    keys = [f"{k}{n}" for k in ("m", "l", "r", "I")]
    missing = [k for k in keys if k not in params]
    if missing:
        raise ValueError(f"params must hold {', '.join(keys)} (link {n}); it lacks "
                         f"{', '.join(missing)}")
    m, length, r, inertia = (float(params[k]) for k in keys)
    total = m + mass
    centre = (m * r + mass * length) / total
    out = dict(params)
    out[keys[0]], out[keys[2]] = total, centre
    out[keys[3]] = inertia + m * (centre - r) ** 2 + mass * (length - centre) ** 2
    return out


def _arm(l, r, i, j):
    """Segment j of the path from the base to link i's centre of mass: l_j, or r_i for j = i."""
    return l[j] if j < i else r[i]


def _angle(th, key):
    """The angle between links lo and hi of a planar chain, θ_{lo+1} + ... + θ_hi."""
    lo, hi = key
    return sum(th[lo + 1:hi + 1])


def _tail_masses(m):
    """S_k = m_{k+1} + ... + m_n: the mass carried beyond link k (0 for the last link)."""
    return [sp.Add(*m[k + 1:]) for k in range(len(m))]


def _arm_mass_matrix(th, m, l, r, inertia):
    """M of the planar arm, and the structure of its cosine terms.

    With φ_j the absolute angle of link j, S_k = m_{k+1} + ... + m_n and
    h_jk = l_j (m_k r_k + l_k S_k) (j < k), every entry is (a ≤ b)

        M_ab = Σ_{i ≥ b} (I_i + m_i r_i² + l_i² S_i) + Σ_{j < k, k ≥ b} μ_jk h_jk cos(φ_k - φ_j)

    where μ_jk = [j ≥ a] + [j ≥ b] counts the ways the pair (j, k) enters from the
    centre-of-mass Jacobians. Returns M, {(j, k): h_jk} and {(a, b): {(j, k): μ_jk}}.
    Small entries are written per link mass instead, m_i (...), when that is shorter; for
    three and four links, also nested (`_nested`) when that is shorter still: M of the 3R
    arm then has 152 operations, against 163 for both the plain forms and sympy's
    simplify of KanesMethod's M.
    """
    n = len(th)
    tail = _tail_masses(m)
    h = {(j, k): l[j] * (m[k] * r[k] + l[k] * tail[k]) for k in range(n) for j in range(k)}
    M, multiplicity = sp.zeros(n, n), {}
    for a in range(n):
        for b in range(a, n):
            mu = {(j, k): int(j >= a) + int(j >= b) for k in range(b, n) for j in range(k)}
            mu = {key: v for key, v in mu.items() if v}
            multiplicity[a, b] = multiplicity[b, a] = mu
            by_cos = sp.Add(*(inertia[i] + m[i] * r[i] ** 2 + l[i] ** 2 * tail[i]
                              for i in range(b, n)),
                            *(v * h[key] * sp.cos(_angle(th, key)) for key, v in mu.items()))
            by_mass = sp.Add(*(inertia[i] + m[i] * _link_share(th, l, r, a, b, i)
                               for i in range(b, n)))
            forms = (by_cos, by_mass, _nested(by_cos)) if 3 <= n <= 4 else (by_cos, by_mass)
            M[a, b] = M[b, a] = min(forms, key=sp.count_ops)
    return M, h, multiplicity


def _nested(expr):
    """expr, a polynomial in the parameters and cosines, as a nested sum: the common
    integer factor and then the symbol (or cosine) that divides the most terms are taken
    out, recursively (a greedy multivariate Horner scheme; no simplify, a few milliseconds
    an entry). The sums of angles inside the cosines stay whole."""
    expr = sp.expand(expr)
    gens = sorted(expr.free_symbols, key=lambda s: s.name) + \
        sorted(expr.atoms(sp.cos), key=sp.default_sort_key)
    terms = dict(sp.Poly(expr, *gens).terms())
    if not all(c.is_Integer for c in terms.values()):
        return expr  # (the planar arm's coefficients are 1 and 2)
    terms = {e: int(c) for e, c in terms.items()}

    def nest(terms):
        if len(terms) == 1:
            (e, c), = terms.items()
            return c * sp.Mul(*(g ** k for g, k in zip(gens, e, strict=True) if k))
        common = sp.igcd(*terms.values())
        if common > 1:
            return common * nest({e: c // common for e, c in terms.items()})
        counts = [sum(1 for e in terms if e[i]) for i in range(len(gens))]
        best = max(range(len(gens)), key=counts.__getitem__)
        if counts[best] < 2:
            return sp.Add(*(nest({e: c}) for e, c in terms.items()))
        inside = {tuple(k - (j == best) for j, k in enumerate(e)): c
                  for e, c in terms.items() if e[best]}
        outside = {e: c for e, c in terms.items() if not e[best]}
        return gens[best] * nest(inside) + (nest(outside) if outside else 0)

    return nest(terms)


def _link_share(th, l, r, a, b, i):
    """Σ_{j ≥ a, k ≥ b} arm(i, j) arm(i, k) cos(φ_j - φ_k): link i's part of M_ab over m_i."""
    if i == b:  # only k = i: the common factor r_i comes out
        return r[i] * (r[i] + sp.Add(*(l[j] * sp.cos(_angle(th, (j, i))) for j in range(a, i))))
    square = sp.Add(*(_arm(l, r, i, j) ** 2 for j in range(b, i + 1)))
    cross = sp.Add(*((int(j >= a) + int(j >= b)) * _arm(l, r, i, j) * _arm(l, r, i, k)
                     * sp.cos(_angle(th, (j, k))) for k in range(b, i + 1) for j in range(k)))
    return square + cross


def _arm_coriolis_matrix(th, h, multiplicity):
    """C of the planar arm from the cosine terms of M, differentiated term by term.

    C_kj = Σ_i Γ_ijk q̇_i with Γ_ijk = ½ (∂M_kj/∂θ_i + ∂M_ki/∂θ_j - ∂M_ij/∂θ_k), and
    ∂/∂θ_p cos(φ_hi - φ_lo) = -sin(φ_hi - φ_lo) when lo < p ≤ hi, else 0. Each sine's
    term is then -h sin(...) times a sum of rates: -h sin θ₂ (θ̇₁ + θ̇₂) for the 2R arm.
    """
    n = len(th)
    qd = [q.diff(t) for q in th]

    def slope(x, y, p):  # {key: μ} of the cosines of M_xy that depend on θ_p
        return {key: v for key, v in multiplicity[x, y].items() if key[0] < p <= key[1]}

    C = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            weights = {}  # key -> {i: the rational weight of q̇_i}
            for i in range(n):
                for part, sign in ((slope(k, j, i), 1), (slope(k, i, j), 1), (slope(i, j, k), -1)):
                    for key, v in part.items():
                        w = weights.setdefault(key, {})
                        w[i] = w.get(i, 0) + sp.Rational(sign * v, 2)
            terms = []
            for key, w in weights.items():
                rates = sp.Add(*(wi * qd[i] for i, wi in w.items()))
                if rates != 0:
                    terms.append(-h[key] * sp.sin(_angle(th, key)) * sp.factor_terms(rates))
            C[k, j] = sp.Add(*terms)
    return C


# -- constrained systems (lecture 5) ---------------------------------------------------


def cartesian_pendulum():
    """The point-mass pendulum in Cartesian coordinates x, y with the rod as a constraint.

    The bob (mass m) moves in the vertical plane, pivot at the origin, y up,
    gravity g along -y; the massless rod of length l is the holonomic
    constraint x² + y² - l² = 0. The potential energy is zero at the bottom,
    V = m g (y + l), as for ``pendulum()``; x = l sin θ, y = -l cos θ relate the two.

    Example:
        >>> import robodyn as rd
        >>> rd.models.cartesian_pendulum().constraints.expressions
        [-l**2 + x(t)**2 + y(t)**2]
    """
    x, y = dynamicsymbols("x y")
    m, l, g = sp.symbols("m l g", positive=True)
    T = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2
    V = m * g * (y + l)
    return _tagged(LagrangianSystem([x, y], T, V, constraints=[x ** 2 + y ** 2 - l ** 2],
                                    parameters=[m, l, g], name="the Cartesian pendulum"),
                   "cartesian_pendulum")


def four_bar_linkage():
    """A planar four-bar linkage: three moving links closed into a loop by the ground.

    The ground link joins the pivots O = (0, 0) and B = (l0, 0). The crank (link
    1, length l1) turns about O, the coupler (link 2, l2) joins the crank's end A
    to the rocker's end D, and the rocker (link 3, l3) turns about B. The
    coordinates are the absolute angles of the three links from the +x axis:
    θ of the crank (the joint a motor would drive) and φ1, φ2 of the coupler and
    the rocker (passive joints). Closing the loop, A + l2 e(φ1) = B + l3 e(φ2),
    gives two holonomic constraints, so one degree of freedom is left. Each link
    is a uniform rod of mass m_i (inertia m_i l_i²/12 about its middle); gravity
    g acts along -y.

    Example:
        >>> import robodyn as rd
        >>> fb = rd.models.four_bar_linkage()
        >>> fb.constraint_jacobian.shape
        (2, 3)
    """
    th = dynamicsymbols("theta phi1 phi2")
    l0, l1, l2, l3 = sp.symbols("l0:4", positive=True)
    m = sp.symbols("m1:4", positive=True)
    g = sp.Symbol("g", positive=True)
    c = [sp.cos(a) for a in th]
    s = [sp.sin(a) for a in th]
    # closed forms (angle differences kept whole) from the link centre velocities:
    # crank ½(m1 l1²/3) θ̇1², rocker ½(m3 l3²/3) θ̇3², coupler centre A + (l2/2) e(θ2)
    M = sp.Matrix([
        [(m[0] / 3 + m[1]) * l1 ** 2, m[1] * l1 * l2 * sp.cos(th[0] - th[1]) / 2, 0],
        [m[1] * l1 * l2 * sp.cos(th[0] - th[1]) / 2, m[1] * l2 ** 2 / 3, 0],
        [0, 0, m[2] * l3 ** 2 / 3]])
    V = g * ((m[0] / 2 + m[1]) * l1 * s[0] + m[1] * l2 / 2 * s[1] + m[2] * l3 / 2 * s[2])
    G = sp.Matrix([V.diff(a) for a in th])
    qd = sp.Matrix([a.diff(t) for a in th])
    T = (qd.T * M * qd)[0] / 2
    loop = [l1 * c[0] + l2 * c[1] - l0 - l3 * c[2],
            l1 * s[0] + l2 * s[1] - l3 * s[2]]
    return _tagged(LagrangianSystem(list(th), T, V, constraints=loop,
                                    parameters=[l0, l1, l2, l3, *m, g],
                                    name="the four-bar linkage", mass_matrix=M, gravity_vector=G),
                   "four_bar_linkage")


def knife_edge():
    """A knife edge (a skate) on a horizontal plane: a nonholonomic system.

    The contact point is at (x, y), the blade points along the angle φ from the
    +x axis; mass m, inertia I about the vertical axis through the contact
    point, no gravity in the plane. The blade can roll forward and turn but not
    slide sideways: the Pfaffian constraint -sin φ ẋ + cos φ ẏ = 0, which no
    function η(x, y, φ) integrates.

    Example:
        >>> import robodyn as rd
        >>> rd.models.knife_edge().constraints.kinds
        ['pfaffian']
    """
    x, y, phi = dynamicsymbols("x y phi")
    m, inertia = sp.symbols("m I", positive=True)
    T = m * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2 + inertia * phi.diff(t) ** 2 / 2
    sideways = -sp.sin(phi) * x.diff(t) + sp.cos(phi) * y.diff(t)
    return _tagged(LagrangianSystem([x, y, phi], T, sp.S.Zero, constraints=[sideways],
                                    parameters=[m, inertia], name="the knife edge"),
                   "knife_edge")


def rolling_disk():
    """A thin disk rolling without slipping on a horizontal plane: two Pfaffian constraints.

    Coordinates: x, y, the contact point on the plane; φ, the heading (the
    direction the disk rolls in, (cos φ, sin φ), from the +x axis); θ, the lean
    from the vertical (θ > 0 tips the disk to the right of its heading); ψ, the
    spin about the disk's axis. The orientation is the rotation φ about the
    vertical, then θ about the heading, then ψ about the axis; the centre is at
    (x + R sin θ sin φ, y - R sin θ cos φ, R cos θ). Parameters: mass m, radius
    R, gravity g (along -z); a uniform thin disk, inertia ½ m R² about its
    axis and ¼ m R² about a diameter.

    Rolling means the disk's material point at the contact has no velocity; its
    vertical part holds by construction (the centre's height is R cos θ), the
    horizontal parts are the Pfaffian constraints ẋ - R ψ̇ cos φ = 0 and
    ẏ - R ψ̇ sin φ = 0, which no function of the coordinates integrates: 5
    coordinates, 3 degrees of freedom. V = m g R cos θ.

    Example:
        >>> import robodyn as rd
        >>> disk = rd.models.rolling_disk()
        >>> disk.constraints.kinds, disk.constraint_jacobian.shape
        (['pfaffian', 'pfaffian'], (2, 5))
    """
    x, y, phi, th, psi = q = dynamicsymbols("x y phi theta psi")
    m, R, g = sp.symbols("m R g", positive=True)
    xd, yd, phid, thd, psid = (c.diff(t) for c in q)
    s, c = sp.sin(th), sp.cos(th)
    # the centre's velocity: (ẋ, ẏ, 0) + d/dt (R sin θ sin φ, -R sin θ cos φ, R cos θ)
    v = [xd + R * (c * sp.sin(phi) * thd + s * sp.cos(phi) * phid),
         yd + R * (s * sp.sin(phi) * phid - c * sp.cos(phi) * thd),
         -R * s * thd]
    # the angular velocity in the lean frame (heading, axis, their normal)
    w = [thd, phid * s + psid, phid * c]
    T = m * sum(vi ** 2 for vi in v) / 2 \
        + m * R ** 2 * (w[0] ** 2 + w[2] ** 2) / 8 + m * R ** 2 * w[1] ** 2 / 4
    rolling = [xd - R * psid * sp.cos(phi), yd - R * psid * sp.sin(phi)]
    return _tagged(LagrangianSystem(q, T, m * g * R * c, constraints=rolling,
                                    parameters=[m, R, g], name="the rolling disk"),
                   "rolling_disk")


# -- arms in space (lecture 7): spatial.SerialArm from a Denavit–Hartenberg table ------------

import functools  # noqa: E402  (the arms in space are a section of their own)

__all__ += ["serial_arm", "puma560", "stanford_arm", "panda", "scara", "polar_arm", "elbow_arm"]


def serial_arm(dh, joints, convention="standard", gravity=(0, 0, -1)):
    """A serial arm of revolute (R) and prismatic (P) joints in space, from its DH table.

    Args:
        dh: one row (a, alpha, d, theta) per link; each entry a number or a sympy
            expression, whose symbols become parameters. A float within 1e-12 of a
            multiple of π/2 in alpha or theta counts as that multiple (exact zeros and ones
            keep the equations short).
        joints: a string of R and P, one letter per row: the joint coordinate q_i is
            added to theta_i (R) or to d_i (P).
        convention: "standard" (Spong, Corke: frame i = Rz(θ) Tz(d) Tx(a) Rx(α) of
            frame i-1; joint i about z_{i-1}) or "modified" (Craig: Rx(α) Tx(a) Rz(θ)
            Tz(d); joint i about z_i).
        gravity: the direction of gravity in the base frame, any nonzero 3-vector; its
            size is the parameter g.

    Link i has the parameters m{i}, its centre of mass cx{i} cy{i} cz{i} and the entries
    Ixx{i} Iyy{i} Izz{i} Ixy{i} Ixz{i} Iyz{i} of its inertia matrix about the centre of
    mass (Ixy the (x, y) entry, sign as an entry), all in link frame i. Masses and
    inertias may be 0 as long as M stays positive definite; every one of the 10 n + 1
    names (and g) is a parameter, even where it drops out. The coordinates are q1..qn.

    Returns a `spatial.SerialArm`: a LagrangianSystem (M, C from Christoffel symbols, G,
    equations of motion, energy, derivation, numeric, simulate) with forward kinematics
    (``frames``, ``tool_point``), the geometric ``jacobian`` and ``draw``. M, C and G are
    closed forms from velocity propagation, collected by parameter.

    Example:
        >>> import sympy as sp, robodyn as rd
        >>> arm = rd.models.serial_arm([(0, sp.pi/2, 0, 0), (0, 0, 0, 0)], "RP")
        >>> arm.coordinates
        [q1(t), q2(t)]
        >>> arm.mass_matrix[1, 1]
        m2
        >>> rd.models.serial_arm([(0, 0, 0, 0)], "X")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: joints has the letter 'X' at position 1 ...; each joint is R (revolute) or ...
    """
    import copy

    from .spatial import SerialArm

    try:  # the same table again (a re-run cell): the arm built before, as a fresh copy
        key = (tuple(tuple((type(x), x) for x in row) for row in dh), joints, convention,
               tuple((type(x), x) for x in gravity))
        hash(key)
    except TypeError:  # unhashable entries, or a malformed table: SerialArm says what is wrong
        return SerialArm(dh, joints, convention=convention, gravity=gravity)
    return copy.copy(_serial_arm(*key))


@functools.lru_cache(maxsize=32)
def _serial_arm(dh, joints, convention, gravity):
    from .spatial import SerialArm

    return SerialArm([[x for _, x in row] for row in dh], joints, convention=convention,
                     gravity=[x for _, x in gravity])


def _published(links, g=9.81):
    """Every parameter of an arm by name, from per-link (m, (cx, cy, cz), (Ixx, Iyy, Izz,
    Ixy, Iyz, Ixz)) in the Robotics Toolbox's order of the inertia entries."""
    values = {}
    for i, (m, c, inertia) in enumerate(links, start=1):
        Ixx, Iyy, Izz, Ixy, Iyz, Ixz = inertia
        values.update({f"m{i}": m, f"cx{i}": c[0], f"cy{i}": c[1], f"cz{i}": c[2],
                       f"Ixx{i}": Ixx, f"Iyy{i}": Iyy, f"Izz{i}": Izz, f"Ixy{i}": Ixy,
                       f"Ixz{i}": Ixz, f"Iyz{i}": Iyz})
    values["g"] = g
    return {k: float(v) for k, v in values.items()}


_PI = sp.pi
_INCH = 0.0254

PUMA560_DH = [(0, _PI / 2, 26.45 * _INCH, 0), (0.4318, 0, 0, 0), (0.0203, -_PI / 2, 0.15005, 0),
              (0, _PI / 2, 0.4318, 0), (0, -_PI / 2, 0, 0), (0, 0, 0, 0)]
PUMA560_PARAMETERS = _published([
    (0.0, (0, 0, 0), (0, 0.35, 0, 0, 0, 0)),
    (17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539, 0, 0, 0)),
    (4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.0125, 0, 0, 0)),
    (0.82, (0, 0.019, 0), (1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0)),
    (0.34, (0, 0, 0), (0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0)),
    (0.09, (0, 0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0))])
"""The Puma 560's rigid-body parameters (SI units), as the Robotics Toolbox has them."""

STANFORD_DH = [(0, -_PI / 2, 0.412, 0), (0, _PI / 2, 0.154, 0), (0.0203, 0, 0, -_PI / 2),
               (0, -_PI / 2, 0, 0), (0, _PI / 2, 0, 0), (0, 0, 0, 0)]
STANFORD_PARAMETERS = _published([
    (9.29, (0, 0.0175, -0.1105), (0.276, 0.255, 0.071, 0, 0, 0)),
    (5.01, (0, -1.054, 0), (0.108, 0.018, 0.100, 0, 0, 0)),
    (4.25, (0, 0, -6.447), (2.51, 2.51, 0.006, 0, 0, 0)),
    (1.08, (0, 0.092, -0.054), (0.002, 0.001, 0.001, 0, 0, 0)),
    (0.630, (0, 0.566, 0.003), (0.003, 0.0004, 0, 0, 0, 0)),
    (0.51, (0, 0, 1.554), (0.013, 0.013, 0.0003, 0, 0, 0))])
"""The Stanford arm's rigid-body parameters, as the Robotics Toolbox has them."""

PANDA_DH = [(0, 0, 0.333, 0), (0, -_PI / 2, 0, 0), (0, _PI / 2, 0.316, 0),
            (0.0825, _PI / 2, 0, 0), (-0.0825, -_PI / 2, 0.384, 0), (0, _PI / 2, 0, 0),
            (0.088, _PI / 2, 0.107, 0)]
PANDA_PARAMETERS = _published([  # m, centre of mass, (Ixx Iyy Izz Ixy Iyz Ixz) as the toolbox
    (4.970684, (3.875e-03, 2.081e-03, 0),
     (7.03370e-01, 7.06610e-01, 9.11700e-03, -1.39000e-04, 1.91690e-02, 6.77200e-03)),
    (0.646926, (-3.141e-03, -2.872e-02, 3.495e-03),
     (7.96200e-03, 2.81100e-02, 2.59950e-02, -3.92500e-03, 7.04000e-04, 1.02540e-02)),
    (3.228604, (2.7518e-02, 3.9252e-02, -6.6502e-02),
     (3.72420e-02, 3.61550e-02, 1.08300e-02, -4.76100e-03, -1.28050e-02, -1.13960e-02)),
    (3.587895, (-5.317e-02, 1.04419e-01, 2.7454e-02),
     (2.58530e-02, 1.95520e-02, 2.83230e-02, 7.79600e-03, 8.64100e-03, -1.33200e-03)),
    (1.225946, (-1.1953e-02, 4.1065e-02, -3.8437e-02),
     (3.55490e-02, 2.94740e-02, 8.62700e-03, -2.11700e-03, 2.29000e-04, -4.03700e-03)),
    (1.666555, (6.0149e-02, -1.4117e-02, -1.0517e-02),
     (1.96400e-03, 4.35400e-03, 5.43300e-03, 1.09000e-04, 3.41000e-04, -1.15800e-03)),
    (7.35522e-01, (1.0517e-02, -4.252e-03, -4.5403e-02),
     (1.25160e-02, 1.00270e-02, 4.81500e-03, -4.28000e-04, -7.41000e-04, -1.19600e-03))])
"""The Franka Panda's masses, centres of mass and inertia matrices, as the Robotics
Toolbox's DH model (roboticstoolbox-python 1.5.0) has them, after Gaz et al. 2019."""


def _ready(dh, joints, name, published=None, convention="standard", gravity=(0, 0, -1)):
    """A SerialArm; with `published` values, those masses and inertias are numbers in its
    closed forms and g (9.81 by default) is its one parameter."""
    import copy

    # built once per process (the Panda's closed forms take seconds), handed out as copies:
    # each its own object, sharing the derived forms, which depend on nothing else
    return copy.copy(_ready_arm(name, tuple(map(tuple, dh)), joints, convention, tuple(gravity),
                                None if published is None else tuple(published.items())))


@functools.lru_cache(maxsize=16)
def _ready_arm(name, dh, joints, convention, gravity, published):
    from .spatial import SerialArm

    if published is None:
        return SerialArm(dh, joints, convention=convention, gravity=gravity, name=name)
    published = dict(published)
    return SerialArm(dh, joints, convention=convention, gravity=gravity, name=name,
                     inertia=published, defaults={"g": published["g"]})


def puma560():
    """The Unimation Puma 560 (6R, standard DH), with its published rigid-body parameters.

    Source: the kinematic and rigid-body parameters of the Robotics Toolbox for Python
    (P. Corke, ``models.DH.Puma560``), which follow B. Armstrong, O. Khatib and J. Burdick,
    "The explicit dynamic model and inertial parameters of the PUMA 560 arm", IEEE ICRA
    1986, and P. Corke and B. Armstrong-Hélouvry, "A search for consensus among model
    parameters reported for the PUMA 560 robot", IEEE ICRA 1994. The base frame is on the
    mounting surface (d1 = 26.45 inch to the shoulder). Link 1's mass is 0 (Armstrong found
    none; only its inertia about the vertical axis, Iyy1 = 0.35 kg m², matters). Motor
    (armature) inertia, gear ratios and friction are left out: this is the rigid body.

    The published masses and inertias (``PUMA560_PARAMETERS``) are numbers in M, C and G:
    g is the arm's one parameter, 9.81 unless ``numeric`` is told otherwise. For symbols
    in their place (a heavier payload, say), build ``serial_arm(PUMA560_DH, "RRRRRR")``.

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.puma560()
        >>> num = arm.numeric()
        >>> (num.gravity_vector([0, 0, 0, 0, 0, 0]).round(3) + 0.0).tolist()   # N m
        [0.0, 37.484, 0.249, 0.0, 0.0, 0.0]
    """
    return _ready(PUMA560_DH, "RRRRRR", "the Puma 560", PUMA560_PARAMETERS)


def stanford_arm():
    """The Stanford arm (RRPRRR, standard DH: joint 3 is prismatic), with published parameters.

    Source: the Robotics Toolbox for Python (P. Corke, ``models.DH.Stanford``): kinematics
    from Stanford AIM-177 (V. Scheinman), dynamics from R. P. Paul, "Robot Manipulators:
    Mathematics, Programming and Control", MIT Press 1981, Tables 6.5 and 6.6, taken over
    as the toolbox has them (its centres of mass for links 2, 3 and 6 lie well outside the
    links). Motor inertia and friction are left out. The masses and inertias are numbers
    in M, C and G (``STANFORD_PARAMETERS``); g is the parameter.

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.stanford_arm()
        >>> arm.joints
        'RRPRRR'
    """
    return _ready(STANFORD_DH, "RRPRRR", "the Stanford arm", STANFORD_PARAMETERS)


def panda():
    """The Franka Emika Panda (7R, modified DH), with full inertia matrices.

    Source: the DH model of the Robotics Toolbox for Python (``models.DH.Panda``, after the
    Franka Emika documentation) with the masses and inertia matrices identified by C. Gaz,
    M. Cognetti, A. Oliva, P. Robuffo Giordano and A. De Luca, "Dynamic identification of
    the Franka Emika Panda robot with retrieval of feasible parameters using penalty-based
    optimization", IEEE Robotics and Automation Letters 4(4), 2019, as the toolbox
    (roboticstoolbox-python 1.5.0) ships them: masses, centres of mass, and inertia
    matrices with all six entries. The flange (d7 = 0.107 m) is in the last row; the tool
    offset is not part of the dynamics. Motor inertia and friction are left out. The masses
    and inertias are numbers in M, C and G (``PANDA_PARAMETERS``); g is the parameter.

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.panda()
        >>> arm.convention, arm.n
        ('modified', 7)
    """
    return _ready(PANDA_DH, "RRRRRRR", "the Franka Panda", PANDA_PARAMETERS,
                  convention="modified")


def scara():
    """A SCARA arm (RRPR, standard DH): two revolute joints about vertical axes, a vertical
    slide, and a wrist rotation; lengths a1, a2 and heights d1, d4 as symbols.

    The DH table is that of M. W. Spong, S. Hutchinson and M. Vidyasagar, "Robot Modeling
    and Control", 2nd ed., Wiley 2020 (the SCARA example): (a1, 0, d1, θ1), (a2, π, 0, θ2),
    (0, 0, d3, 0), (0, 0, d4, θ4); gravity along -z. The Adept Cobra 600 of the Robotics
    Toolbox has a1 = 0.325 m, a2 = 0.275 m, d1 = 0.387 m, d4 = 0 (no inertial data is
    published with it).

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.scara()
        >>> arm.gravity_vector[2]   # q3 runs down: gravity helps it
        -g*(m3 + m4)
    """
    a1, a2, d1, d4 = sp.symbols("a1 a2 d1 d4", real=True)
    return _ready([(a1, 0, d1, 0), (a2, _PI, 0, 0), (0, 0, 0, 0), (0, 0, d4, 0)], "RRPR",
                  "the SCARA arm")


def polar_arm(gravity=(0, 0, -1)):
    """The RP polar arm: a revolute joint about the vertical z0, then a slider along the
    horizontal z1 (standard DH rows (0, π/2, 0, 0) R and (0, 0, 0, 0) P).

    Frame 1 turns with link 1; its y axis is the vertical z0, so link 1's inertia about the
    joint axis is Iyy1. The slider's frame 2 sits q2 along z1. With `gravity` along the
    base's -y the arm moves in a vertical plane instead. The DH rows are those of the first
    and third joints of the spherical (RRP) arm in Spong, Hutchinson and Vidyasagar, "Robot
    Modeling and Control", 2nd ed., Wiley 2020, without its shoulder.

    Example:
        >>> import robodyn as rd
        >>> rd.models.polar_arm().mass_matrix[1, 1]
        m2
    """
    return _ready([(0, _PI / 2, 0, 0), (0, 0, 0, 0)], "RP", "the RP polar arm",
                  gravity=gravity)


def elbow_arm():
    """The 3R elbow (articulated) arm: a vertical waist joint, then shoulder and elbow
    about parallel horizontal axes; d1, a2, a3 as symbols, gravity along -z.

    DH table (Spong, Hutchinson and Vidyasagar 2020, the elbow manipulator):
    (0, π/2, d1, θ1), (a2, 0, 0, θ2), (a3, 0, 0, θ3).

    Example:
        >>> import robodyn as rd
        >>> arm = rd.models.elbow_arm()
        >>> arm.mass_matrix[2, 2]
        Izz3 + a3**2*m3 + 2*a3*cx3*m3 + m3*(cx3**2 + cy3**2)
    """
    d1, a2, a3 = sp.symbols("d1 a2 a3", real=True)
    return _ready([(0, _PI / 2, d1, 0), (a2, 0, 0, 0), (a3, 0, 0, 0)], "RRR",
                  "the 3R elbow arm")
