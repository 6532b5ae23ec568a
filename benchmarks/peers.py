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


def pinocchio_serial_arm(arm, num):
    """A SerialArm (spatial.py) as a Pinocchio model and its data, from its DH table and the
    numbers the ArmModel `num` binds: revolute and prismatic z joints, each link's mass,
    centre of mass and inertia about it (in link frame i), gravity g along the arm's
    gravity_direction.

    Standard DH: frame i = frame i-1 Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i), joint i about z_{i-1};
    Pinocchio's joint i sits at frame i-1 turned by θ_i (its placement is B_{i-1} Rz(θ_i),
    B = Tz(d) Tx(a) Rx(α) the rest of the parent's row) and link i hangs from it at B_i.
    Modified DH (Craig): frame i = frame i-1 Rx(α_i) Tx(a_i) Rz(θ_i) Tz(d_i), joint i about
    z_i: the joint sits at frame i (placement Rx Tx Rz(θ) Tz(d), which Rz(q) and Tz(q)
    commute with), its link at the joint frame itself.
    """
    values = {arm.parameters[k]: v for k, v in num.params.items()}

    def number(x):
        return float(sp.sympify(x).xreplace(values))

    def rot(axis, angle):
        c, s = np.cos(angle), np.sin(angle)
        return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
                "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]

    def Rx(angle):
        return pin.SE3(rot("x", angle), np.zeros(3))

    def Rz(angle):
        return pin.SE3(rot("z", angle), np.zeros(3))

    def T(x=0.0, z=0.0):
        return pin.SE3(np.eye(3), np.array([x, 0.0, z]))

    model = pin.Model()
    parent, rest = 0, pin.SE3.Identity()
    for i, ((a, alpha, d, theta), kind, (m, c, I)) in enumerate(
            zip(arm.dh, arm.joints, arm.inertial, strict=True), start=1):
        a, alpha, d, theta = map(number, (a, alpha, d, theta))
        if arm.convention == "standard":
            placement, body = rest * Rz(theta), T(z=d) * T(x=a) * Rx(alpha)
            rest = body
        else:
            placement, body = Rx(alpha) * T(x=a) * Rz(theta) * T(z=d), pin.SE3.Identity()
        joint_model = pin.JointModelRZ() if kind == "R" else pin.JointModelPZ()
        joint = model.addJoint(parent, joint_model, placement, f"joint{i}")
        inertia = pin.Inertia(number(m), np.array([number(x) for x in c]),
                              np.array([[number(I[r, k]) for k in range(3)] for r in range(3)]))
        model.appendBodyToJoint(joint, inertia, body)
        parent = joint
    g = number(arm.parameters["g"])
    model.gravity.linear = g * np.array([float(x) for x in arm.gravity_direction])
    return model, model.createData()


def check_pinocchio_arm(num, model, data, states=20, seed=0):
    """Assert that Pinocchio's rnea, aba and crba give robodyn's inverse_dynamics,
    forward_dynamics and mass_matrix at random states (rtol 1e-9): a peer that computes
    another arm must not pass for a fast one."""
    rng = np.random.default_rng(seed)
    for _ in range(states):
        q, qd, x = rng.uniform(-2, 2, (3, num.n))
        for name, theirs, ours in [
                ("rnea", pin.rnea(model, data, q, qd, x), num.inverse_dynamics(q, qd, x)),
                ("aba", pin.aba(model, data, q, qd, x), num.forward_dynamics(q, qd, x)),
                ("crba", np.triu(pin.crba(model, data, q)), np.triu(num.mass_matrix(q)))]:
            scale = max(1.0, float(np.max(np.abs(ours))))
            assert np.allclose(theirs, ours, rtol=1e-9, atol=1e-9 * scale), \
                f"pinocchio.{name} differs from robodyn on {num.system.name}"
