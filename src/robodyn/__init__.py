"""robodyn: robot dynamics by the Lagrange-Euler method, the helper library of a course.

Data flows one way: model -> equations -> numbers -> motion -> pictures, and
answers -> checks -> feedback. Plotting and widgets are imported on first use,
so ``import robodyn`` stays light. Importing it also freezes the objects loaded so far
(``gc.freeze``): see below.

Example:
    >>> import robodyn as rd
    >>> pend = rd.models.pendulum()
    >>> traj = rd.simulate(pend, [0.2], [0.0], (0, 1), params={'m': 1, 'l': 1, 'g': 9.81})
"""

import gc

from . import actuators, checking, constraints, control, models, newton_euler, trajectory
from .lagrange import Derivation, LagrangianSystem, dynamicsymbols, t
from .linearize import normal_modes
from .loads import body_torque, point_force
from .numeric import NumericModel
from .printing import init_printing
from .simulate import TorqueBreakdown, Trajectory, simulate, torque_breakdown

__all__ = ["LagrangianSystem", "Derivation", "NumericModel", "Trajectory", "simulate",
           "TorqueBreakdown", "torque_breakdown", "dynamicsymbols", "t",
           "models", "checking", "constraints", "newton_euler", "trajectory",
           "actuators", "control", "plotting", "animation", "widgets",
           "point_force", "body_torque", "normal_modes", "init_printing"]

__version__ = "0.1.0"

# The modules loaded by now (sympy's above all; in a kernel, IPython's too: some 10⁵
# objects) live as long as the kernel. Frozen, they are left out of the garbage collector's
# full collections, each of which would otherwise walk them all again: a lecture spends a
# fifth to half a second less collecting. What is made later is collected as before.
gc.freeze()


def __getattr__(name):
    # matplotlib and ipywidgets are heavy: load plotting and widgets only when asked for.
    if name in ("plotting", "widgets", "animation"):
        import importlib
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'robodyn' has no attribute {name!r}")
