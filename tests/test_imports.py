"""`import robodyn` stays light: a notebook's first cell pays for nothing it does not use."""

import json

from tests.fresh_python import run_fresh


def test_import_robodyn_loads_nothing_heavy():
    probe = ("import json, sys, robodyn\n"
             "print(json.dumps(sorted(m for m in ('scipy', 'scipy.integrate', 'matplotlib', "
             "'ipywidgets', 'nbformat', 'nbclient', 'sympy.physics.mechanics') "
             "if m in sys.modules)))")
    assert json.loads(run_fresh(probe)) == []


def test_the_heavy_parts_load_when_used():
    probe = ("import sys, robodyn as rd\n"
             "traj = rd.simulate(rd.models.pendulum(), [0.1], [0.0], (0, 0.1),\n"
             "                   params={'m': 1, 'l': 1, 'g': 9.81})\n"
             "print('scipy.integrate' in sys.modules, len(traj.t) > 1)")
    assert run_fresh(probe).split() == ["True", "True"]


def test_import_robodyn_takes_what_is_loaded_out_of_full_collections():
    probe = ("import gc, sympy\n"
             "before = gc.get_freeze_count()\n"
             "import robodyn\n"
             "collected = [o for o in gc.get_objects() if type(o).__module__.startswith('sympy')]\n"
             "print(before, gc.get_freeze_count(), len(collected))")
    before, frozen, sympy_left = map(int, run_fresh(probe).split())
    # sympy's objects are frozen, so a full collection no longer walks them
    assert before == 0 and frozen > 20_000 and sympy_left < 100
