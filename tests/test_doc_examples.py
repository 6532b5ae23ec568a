"""Every docstring example of the library runs and shows what it says."""

import doctest
import importlib

import pytest

MODULES = ["lagrange", "constraints", "models", "numeric", "newton_euler", "simulate", "trajectory",
           "actuators", "control", "loads", "linearize", "_evaluation",
           "plotting", "diagrams", "animation", "widgets", "checking.exercise", "checking.compare",
           "checking.release", "checking.grade", "checking.sandbox", "checking.worker",
           "checking.gradescope"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f"robodyn.{name}")
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"robodyn.{name} has no examples"
    assert result.failed == 0
