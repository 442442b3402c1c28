"""The usage examples in the docstrings run, and say what they print."""

import doctest
import importlib

import pytest

MODULES = ("favbot_rl.actuation", "favbot_rl.envs.core", "favbot_rl.envs.adapters.gymnasium_env",
           "favbot_rl.control.table", "favbot_rl.bridge.firmware", "favbot_rl.analysis.replay",
           "favbot_rl.agents.ppo")


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
