"""The planar arm as the peers of benchmarks/numeric.py compute it.

- Pinocchio (``pip install pin``) and the Robotics Toolbox for Python
  (``pip install roboticstoolbox-python``): optional, None where missing;
- plain sympy: robodyn's own M, C and G handed to ``sympy.lambdify`` with
  ``cse=True``, as a student would, with no other work on them.

Each is checked against robodyn where it is used, so that a peer that computes
another arm cannot pass for a fast one.
"""

import numpy as np
import sympy as sp

try:
    import pinocchio as pin
except ImportError:
    pin = None

try:
    import roboticstoolbox as rtb
except ImportError:
    rtb = None


def pinocchio_arm(n, p):
    """The planar arm as a Pinocchio model and its data: revolute z joints, gravity -y."""
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for i in range(1, n + 1):
        joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i}")
        inertia = np.diag([1e-6, 1e-6, p[f"I{i}"]])  # about the centre of mass
        model.appendBodyToJoint(joint, pin.Inertia(p[f"m{i}"], np.array([p[f"r{i}"], 0, 0]),
                                                   inertia), pin.SE3.Identity())
        parent = joint
        placement = pin.SE3(np.eye(3), np.array([p[f"l{i}"], 0.0, 0.0]))
    model.gravity.linear = np.array([0.0, -p["g"], 0.0])
    return model, model.createData()


def toolbox_arm(n, p):
    """The planar arm as a Robotics Toolbox DHRobot (standard DH: a_i = l_i, the frame
    of link i at its far end, so its centre of mass sits at -(l_i - r_i) along x)."""
    links = [rtb.RevoluteDH(a=p[f"l{i}"], m=p[f"m{i}"], r=[p[f"r{i}"] - p[f"l{i}"], 0, 0],
                            I=[0, 0, p[f"I{i}"], 0, 0, 0], G=1, Jm=0, B=0, Tc=[0, 0])
             for i in range(1, n + 1)]
    return rtb.DHRobot(links, gravity=[0, -p["g"], 0])


class SympyBaseline:
    """Inverse and forward dynamics by sympy.lambdify(cse=True) of M, C and G.

    >>> base = SympyBaseline(rd.models.planar_arm(2), params)
    >>> base.inverse_dynamics(q, qd, qdd)        # numpy, one vectorized call
    """

    def __init__(self, system, params):
        n = system.n
        self.q = sp.symbols(f"q0:{n}")
        self.v = sp.symbols(f"v0:{n}")
        self.a = sp.symbols(f"a0:{n}")
        numbers = {system.parameters[name]: value for name, value in params.items()
                   if name in system.parameters}

        def plain(matrix):  # rates before coordinates: q̇(t) contains q(t)
            return sp.Matrix(matrix).xreplace(dict(zip(system.velocities, self.v))) \
                .xreplace(dict(zip(system.coordinates, self.q))).xreplace(numbers)
        self.M = plain(system.mass_matrix)
        self.h = plain(system.coriolis_matrix) * sp.Matrix(self.v) \
            + plain(system.gravity_vector)
        tau = self.M * sp.Matrix(self.a) + self.h
        self._tau = sp.lambdify([*self.q, *self.v, *self.a], list(tau), "numpy", cse=True)
        self._M = sp.lambdify(self.q, self.M, "numpy", cse=True)
        self._h = sp.lambdify([*self.q, *self.v], list(self.h), "numpy", cse=True)

    def inverse_dynamics(self, q, qd, qdd):
        """τ for samples along the first axis, in one call of the generated function."""
        return np.stack(np.broadcast_arrays(*self._tau(*q.T, *qd.T, *qdd.T)), axis=-1)

    def numpy_rhs(self):
        """f(t, y) = (q̇, q̈) with q̈ from numpy.linalg.solve(M, -h)."""
        n = len(self.q)

        def rhs(time, y):
            return np.concatenate([y[n:], np.linalg.solve(self._M(*y[:n]),
                                                          np.negative(self._h(*y)))])
        return rhs

    def symbolic_rhs(self):
        """f(t, y) = (q̇, q̈) on the math module, q̈ = M⁻¹(-h) solved symbolically (small n:
        the solved expressions grow fast with n)."""
        qdd = self.M.LUsolve(-self.h)
        accelerations = sp.lambdify([*self.q, *self.v], list(qdd), "math", cse=True)
        n = len(self.q)

        def rhs(time, y):
            state = y.tolist()  # plain floats: the math module's pace
            return state[n:] + accelerations(*state)
        return rhs
