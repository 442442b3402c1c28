"""gymnasium registration of the FAVbot envs (``register_envs``; imports neither JAX nor torch).

| id                            | env config (``configs/env/``) | action space            |
|-------------------------------|-------------------------------|-------------------------|
| ``favbot/FAVbot-v0``          | ``default``                   | ``Discrete(100)``       |
| ``favbot/FAVbotDuration-v0``  | ``duration``                  | ``MultiDiscrete([100, 50])`` |
| ``favbot/FAVbotDurationFlat-v0`` | ``duration_flat``          | ``Discrete(5000)`` (for DQN) |
| ``favbot/FAVbotModes-v0``     | ``modes``                     | ``Discrete(4)`` (table modes) |

``gymnasium.make(id, render_mode=None | "rgb_array", **overrides)`` builds
``favbot_rl.envs.adapters.gymnasium_env.FavbotGymEnv``; ``gymnasium.make_vec(id, num_envs=n,
vectorization_mode="vector_entry_point", **overrides)`` the JAX-batched
``FavbotVectorEnv``. ``overrides`` are ``EnvConfig`` fields (``max_time_s=60.0``,
``scenario={"moves": 2}``, ``observation="bearing"``, ``modes_table="set2"``) or
``config=`` another config name, path or ``EnvConfig``. The observation is a field, not an
id: ``observation="pixels"`` (default, ``uint8 (30, 40, 1)``), ``"class"`` or ``"bearing"``
(``float32 (4,)``).
"""

from __future__ import annotations

import gymnasium

#: Registered id -> env config name.
ENV_CONFIGS = {
    "favbot/FAVbot-v0": "default",
    "favbot/FAVbotDuration-v0": "duration",
    "favbot/FAVbotDurationFlat-v0": "duration_flat",
    "favbot/FAVbotModes-v0": "modes",
}
ENTRY_POINT = "favbot_rl.envs.adapters.gymnasium_env:FavbotGymEnv"
VECTOR_ENTRY_POINT = "favbot_rl.envs.adapters.gymnasium_env:FavbotVectorEnv"


def register_envs() -> list[str]:
    """Register the ids above with gymnasium (idempotent); returns them."""
    for env_id, config in ENV_CONFIGS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT,
                           kwargs={"config": config}, nondeterministic=False)
    return list(ENV_CONFIGS)
