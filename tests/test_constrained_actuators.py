"""Actuators on constrained systems: geared motors keep a closed loop closed, and the
torque breakdown and motor sizing, whose torques a constraint leaves undetermined, say so."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import robodyn as rd
from robodyn.actuators import Motor, sizing_report, with_rotor_inertia

FOUR_BAR = {"l0": 1.0, "l1": 0.35, "l2": 1.0, "l3": 0.8, "m1": 1.0, "m2": 1.0, "m3": 1.0,
            "g": 9.81}
N, JM = [100, 1, 1], [1e-5, 0.0, 0.0]  # a geared motor at the crank, the other joints passive


@pytest.fixture(scope="module")
def four_bar():
    fb = rd.models.four_bar_linkage()
    q0 = fb.numeric(FOUR_BAR).constraints.project([1.0, 0.5, 1.5], keep=[0])
    return fb, q0


def test_geared_four_bar_keeps_its_loop_closed(four_bar):
    fb, q0 = four_bar
    geared = with_rotor_inertia(fb, N, JM)
    assert geared.constraints is not None
    assert geared.constraints.expressions == fb.constraints.expressions
    tr = rd.simulate(geared, q0, [0.0, 0.0, 0.0], (0, 1), params=FOUR_BAR)
    loop = fb.numeric(FOUR_BAR).constraints
    assert np.max(np.abs(loop.residual(tr.q))) < 1e-6
    assert np.max(np.abs(tr.energy - tr.energy[0])) < 1e-6  # the rotor's energy included
    # the rotor's reflected inertia (0.1 kg m² at the crank) slows the linkage down
    bare = rd.simulate(fb, q0, [0.0, 0.0, 0.0], (0, 1), params=FOUR_BAR)
    assert abs(tr.q[-1, 0] - bare.q[-1, 0]) > 0.01
    # the same motion from the energies written out, the rotor ½ N² J θ̇² added by hand
    theta = fb.coordinates[0]
    by_hand = rd.LagrangianSystem(fb.coordinates, fb.kinetic + 0.1 * theta.diff(rd.t) ** 2 / 2,
                                  fb.potential, constraints=fb.constraints.expressions,
                                  parameters=fb.parameters)
    ref = rd.simulate(by_hand, q0, [0.0, 0.0, 0.0], (0, 1), params=FOUR_BAR)
    assert_allclose(tr.q, ref.q, atol=1e-8)


def test_torque_breakdown_refuses_a_constrained_system():
    pend = rd.models.cartesian_pendulum()
    p = {"m": 1.0, "l": 1.0, "g": 9.81}
    tr = rd.simulate(pend, [np.sin(0.3), -np.cos(0.3)], [0.0, 0.0], (0, 0.5), params=p)
    message = (r"^torque_breakdown splits the torques of an unconstrained system, but the "
               r"Cartesian pendulum has constraints: .* traj.constraint_forces")
    with pytest.raises(ValueError, match=message):
        rd.torque_breakdown(pend.numeric(p), tr)
    with pytest.raises(ValueError, match=message):
        rd.torque_breakdown(pend, rd.trajectory.quintic([0, -1], [0, -1], 1.0),
                            np.linspace(0, 1, 5), params=p)


def test_sizing_report_refuses_a_constrained_system(four_bar):
    fb, q0 = four_bar
    motor = Motor("M", 1e-5, 0.2, 0.6, 400.0, 100.0)
    move = rd.trajectory.quintic(q0, q0, 1.0)
    with pytest.raises(ValueError, match=r"^sizing_report needs an unconstrained system, but "
                                         r"the four-bar linkage has constraints"):
        sizing_report(fb, move, N, motor, t=np.linspace(0, 1, 11), params=FOUR_BAR)
