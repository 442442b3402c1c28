"""Controllers by name: the paper's table (CNN + table), the oracle (true class + table), the
random baseline (``favbot_rl.control.uniform``) and learned policies (``favbot_rl.control.learned``)."""

from __future__ import annotations

from typing import Any

from favbot_rl.control.learned import policy_controller, shipped_policies
from favbot_rl.control.table import Controller, cnn_classify, oracle_classify
from favbot_rl.control.uniform import random_controller
from favbot_rl.vision import cnn_jax

#: controller names the CLI and ``evaluate`` accept.
CONTROLLERS = ("table", "oracle", "policy", "random")


def make_controller(name: str, params: Any = None, policy: str | None = None) -> Controller:
    """``"table"`` (CNN; ``params`` default: the shipped weights), ``"oracle"``, ``"random"``
    (uniform frequency and duration every cycle), or
    ``"policy"`` with ``policy`` a shipped policy name or a run directory
    (``favbot_rl.control.learned``)."""
    if name == "table":
        if params is None:
            params = cnn_jax.load_shipped_params()
        return Controller("table", cnn_classify, params)
    if name == "oracle":
        return Controller("oracle", oracle_classify, None)
    if name == "random":
        return random_controller()
    if name == "policy":
        if policy is None:
            raise ValueError("controller 'policy' needs a policy (--policy NAME|PATH); shipped "
                             f"policies: {shipped_policies()}")
        return policy_controller(policy)[0]
    raise ValueError(f"unknown controller {name!r}; valid controllers: {list(CONTROLLERS)}")
