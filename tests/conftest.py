"""Shared fixtures: a hand-built 2R arm, its parameters, and a quiet, headless matplotlib."""

import os

os.environ["MPLBACKEND"] = "Agg"  # before anything imports matplotlib

from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import sympy as sp  # noqa: E402
import sympy.core.random  # noqa: E402

import robodyn as rd  # noqa: E402

sympy.core.random.seed(20240611)  # trigsimp's run time depends on sympy's internal RNG
t = rd.t

ARM_PARAMS = {"m1": 1.3, "m2": 0.7, "l1": 0.9, "r1": 0.4, "r2": 0.35, "I1": 0.05, "I2": 0.02,
              "g": 9.81, "c1": 0.3, "c2": 0.15}


def build_arm(damping):
    """A planar 2R arm written from its link energies (not from robodyn.models).

    Links are rigid bodies of mass m_i with the centre of mass at r_i from the joint and
    inertia I_i about it; theta_1 from +x, theta_2 relative; gravity along -y.
    """
    q1, q2 = rd.dynamicsymbols("q1 q2")
    m1, m2, l1, r1, r2, I1, I2, g = sp.symbols("m1 m2 l1 r1 r2 I1 I2 g", positive=True)
    c1, c2 = sp.symbols("c1 c2", nonnegative=True)
    x1, y1 = r1 * sp.cos(q1), r1 * sp.sin(q1)
    x2 = l1 * sp.cos(q1) + r2 * sp.cos(q1 + q2)
    y2 = l1 * sp.sin(q1) + r2 * sp.sin(q1 + q2)
    T = (m1 * (x1.diff(t) ** 2 + y1.diff(t) ** 2) / 2 + I1 * q1.diff(t) ** 2 / 2
         + m2 * (x2.diff(t) ** 2 + y2.diff(t) ** 2) / 2 + I2 * (q1.diff(t) + q2.diff(t)) ** 2 / 2)
    V = m1 * g * y1 + m2 * g * y2
    forces = [-c1 * q1.diff(t), -c2 * q2.diff(t)] if damping else None
    system = rd.LagrangianSystem([q1, q2], T, V, forces=forces, name="the 2R arm")
    symbols = dict(q1=q1, q2=q2, m1=m1, m2=m2, l1=l1, r1=r1, r2=r2, I1=I1, I2=I2, g=g,
                   c1=c1, c2=c2)
    return SimpleNamespace(system=system, T=T, V=V, **symbols)


@pytest.fixture(scope="session")
def arm():
    """The damped 2R arm (c1, c2 viscous friction at the joints), derived once."""
    return build_arm(damping=True)


@pytest.fixture(scope="session")
def arm_params():
    return dict(ARM_PARAMS)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
