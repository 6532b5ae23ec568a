"""From symbolic equations to fast numpy functions, with the parameters bound by name.

`NumericModel` lambdifies M(q), C(q, q̇), G(q), the generalized forces Q and the
energy once, with common-subexpression elimination and the parameter values
substituted before code generation (so the generated code holds plain numbers).
Every method takes one state, shape ``(n,)``, or a batch with a leading sample
axis, shape ``(samples, n)``, and answers in kind.

Example:
    >>> import robodyn as rd
    >>> num = rd.models.pendulum().numeric({'m': 1.0, 'l': 2.0, 'g': 9.81})
    >>> num.mass_matrix([0.3])
    array([[4.]])
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ._validate import check_real, check_state
from .lagrange import t

__all__ = ["NumericModel", "bind_parameters"]


def bind_parameters(system, params):
    """Check `params` against the system's parameters; return {name: float} in its order.

    A missing or unknown name, a value that is not a finite real number, or a
    non-positive value for a symbol declared positive is a ValueError naming it.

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
        if symbol.is_positive and value <= 0:
            raise ValueError(f"params[{name!r}] must be positive, got {value}")
        if symbol.is_nonnegative and value < 0:
            raise ValueError(f"params[{name!r}] must not be negative, got {value}")
        bound[name] = value
    return bound


class NumericModel:
    """Numeric M, C, G, inverse and forward dynamics and energy of a LagrangianSystem.

    Made by ``system.numeric(params)``. Methods accept a single state or a batch
    (leading sample axis) and return arrays of matching shape.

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
        n = self.n
        self._q = sp.symbols(f"q0:{n}", real=True)
        self._qd = sp.symbols(f"qd0:{n}", real=True)
        values = {system.parameters[k]: sp.Float(v) for k, v in self.params.items()}

        def plain(expr):
            # q(t), q̇(t) -> plain symbols; parameters -> numbers.
            to_q = dict(zip(system.coordinates, self._q, strict=True))
            expr = sp.sympify(expr).xreplace(dict(zip(system.velocities, self._qd, strict=True)))
            return expr.xreplace(to_q).xreplace(values)

        M = [plain(e) for e in system.mass_matrix]
        C = [plain(e) for e in system.coriolis_matrix]
        G = [plain(e) for e in system.gravity_vector]
        Q = [plain(e) for e in system.forces]
        qd_vec = sp.Matrix(self._qd)
        h = list(sp.Matrix(n, n, C) * qd_vec + sp.Matrix(G) - sp.Matrix(Q))
        E = [plain(system.energy)]
        for name, exprs in [("M", M), ("h", h)]:
            bad = set().union(*(e.free_symbols for e in exprs)) - set(self._q) - \
                set(self._qd) - {t}
            if bad:
                raise ValueError(f"{system.name}: {name} still contains {sorted(map(str, bad))}"
                                 " after binding the parameters")
        args_q, args_s = list(self._q), [*self._q, *self._qd, t]
        # numpy versions for batches, math versions for the single-state ODE right-hand side
        self._M = sp.lambdify(args_q, M, modules="numpy", cse=True)
        self._C = sp.lambdify(args_s, C, modules="numpy", cse=True)
        self._G = sp.lambdify(args_q, G, modules="numpy", cse=True)
        self._Q = sp.lambdify(args_s, Q, modules="numpy", cse=True)
        self._h = sp.lambdify(args_s, h, modules="numpy", cse=True)
        self._E = sp.lambdify(args_s, E, modules="numpy", cse=True)
        self._M_math = sp.lambdify(args_q, M, modules="math", cse=True)
        self._h_math = sp.lambdify(args_s, h, modules="math", cse=True)

    def __repr__(self):
        values = ", ".join(f"{k}={v:g}" for k, v in self.params.items())
        return f"<NumericModel of {self.system.name}: {values}>"

    # -- helpers ---------------------------------------------------------------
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
        time = np.asarray(time, dtype=float)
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
    def mass_matrix(self, q):
        """M(q): (n, n), or (samples, n, n) for a batch.

        Example:
            >>> import robodyn as rd
            >>> rd.models.spring_mass().numeric({'m': 2, 'k': 1}).mass_matrix([0.0])
            array([[2.]])
        """
        (q,), batch, N = self._states(q=q)
        M = self._fill(self._M(*q.T), N, (self.n, self.n))
        return M if batch else M[0]

    def coriolis_matrix(self, q, qd):
        """C(q, q̇): (n, n), or (samples, n, n)."""
        (q, qd), batch, N = self._states(q=q, qd=qd)
        C = self._fill(self._C(*q.T, *qd.T, 0.0), N, (self.n, self.n))
        return C if batch else C[0]

    def gravity_vector(self, q):
        """G(q) = ∂V/∂q: (n,), or (samples, n)."""
        (q,), batch, N = self._states(q=q)
        G = self._fill(self._G(*q.T), N, (self.n,))
        return G if batch else G[0]

    def generalized_forces(self, q, qd, t=0.0):
        """The non-conservative generalized forces Q(q, q̇, t): (n,), or (samples, n)."""
        (q, qd), batch, N = self._states(q=q, qd=qd)
        Q = self._fill(self._Q(*q.T, *qd.T, self._time(t, N)), N, (self.n,))
        return Q if batch else Q[0]

    def bias(self, q, qd, t=0.0):
        """h = C(q, q̇) q̇ + G(q) - Q(q, q̇, t), the torque needed at zero acceleration."""
        (q, qd), batch, N = self._states(q=q, qd=qd)
        h = self._fill(self._h(*q.T, *qd.T, self._time(t, N)), N, (self.n,))
        return h if batch else h[0]

    def inverse_dynamics(self, q, qd, qdd, t=0.0):
        """τ = M(q) q̈ + C(q, q̇) q̇ + G(q) - Q: the actuator forces that produce q̈.

        Example:
            >>> import robodyn as rd
            >>> num = rd.models.spring_mass().numeric({'m': 2.0, 'k': 3.0})
            >>> num.inverse_dynamics([1.0], [0.0], [0.5])
            array([4.])
        """
        (q, qd, qdd), batch, N = self._states(q=q, qd=qd, qdd=qdd)
        M = self._fill(self._M(*q.T), N, (self.n, self.n))
        h = self._fill(self._h(*q.T, *qd.T, self._time(t, N)), N, (self.n,))
        tau = np.einsum("sij,sj->si", M, qdd) + h
        return tau if batch else tau[0]

    def forward_dynamics(self, q, qd, tau=None, t=0.0):
        """q̈ = M⁻¹ (τ + Q - C q̇ - G): the accelerations that the forces τ produce.

        Example:
            >>> import robodyn as rd
            >>> num = rd.models.spring_mass().numeric({'m': 2.0, 'k': 3.0})
            >>> num.forward_dynamics([1.0], [0.0], [4.0])
            array([0.5])
        """
        if tau is None:
            tau = np.zeros(self.n)
        (q, qd, tau), batch, N = self._states(q=q, qd=qd, tau=tau)
        M = self._fill(self._M(*q.T), N, (self.n, self.n))
        h = self._fill(self._h(*q.T, *qd.T, self._time(t, N)), N, (self.n,))
        qdd = np.linalg.solve(M, (tau - h)[..., None])[..., 0]
        return qdd if batch else qdd[0]

    def energy(self, q, qd):
        """T + V: a float, or (samples,) for a batch.

        Example:
            >>> import robodyn as rd
            >>> rd.models.spring_mass().numeric({'m': 1.0, 'k': 2.0}).energy([1.0], [0.0])
            1.0
        """
        (q, qd), batch, N = self._states(q=q, qd=qd)
        E = self._fill(self._E(*q.T, *qd.T, 0.0), N, (1,))[:, 0]
        return E if batch else float(E[0])

    def ode_rhs(self, tau_fn=None):
        """The first-order right-hand side f(t, y), y = (q, q̇), for scipy's solve_ivp.

        `tau_fn(t, q, qd)` gives the actuator forces (None: no actuator). Single
        states only, evaluated with the `math` module: this is the hot loop of
        simulation.
        """
        n, Mf, hf = self.n, self._M_math, self._h_math

        def rhs(time, y):
            args = y.tolist()
            b = hf(*args, time)
            if tau_fn is not None:
                tau = tau_fn(time, y[:n], y[n:])
                b = [tau[i] - b[i] for i in range(n)]
            else:
                b = [-v for v in b]
            M = Mf(*args[:n])
            if n == 1:
                acc = [b[0] / M[0]]
            elif n == 2:
                a, bb, c, d = M
                det = a * d - bb * c
                acc = [(d * b[0] - bb * b[1]) / det, (a * b[1] - c * b[0]) / det]
            else:
                acc = np.linalg.solve(np.reshape(M, (n, n)), b).tolist()
            return args[n:] + acc

        return rhs
