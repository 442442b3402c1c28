"""favbot_rl: simulate FAVbot, evaluate the paper's controller, train policies.

Importing the package registers the gymnasium environments ``favbot/FAVbot-v0``,
``favbot/FAVbotDuration-v0``, ``favbot/FAVbotDurationFlat-v0``, ``favbot/FAVbotModes-v0`` and
the benchmark tasks ``favbot/Bench-*-v0`` (gymnasium only; JAX and torch are imported when
an env is made).
"""

from favbot_rl.envs.registration import register_envs

__version__ = "0.1.0"

register_envs()
