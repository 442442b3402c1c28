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

Benchmark tasks (``favbot-rl benchmark``; env cards in ``docs/benchmark.md``): each id's env
config is ``configs/benchmark/tasks/<task>.yaml``, the very file the leaderboard's test sets
are built from (``MultiDiscrete([100, 50])`` frequency + duration, 30x40 frames):

| id                            | task           | star                                      |
|-------------------------------|----------------|-------------------------------------------|
| ``favbot/Bench-Static-v0``    | ``static``     | out of view, clockwise side, 20-60 cm (in distribution) |
| ``favbot/Bench-Far-v0``       | ``far``        | the same side, 60-90 cm                   |
| ``favbot/Bench-OtherSide-v0`` | ``other_side`` | out of view, counter-clockwise side, 20-60 cm |
| ``favbot/Bench-InView-v0``    | ``in_view``    | in view, 20-60 cm                         |
| ``favbot/Bench-Moving-v0``    | ``moving``     | in view, re-placed twice (Fig. 10c)       |
| ``favbot/Bench-Train-v0``     | ``train``      | any bearing, 20-90 cm (a training distribution) |
"""

from __future__ import annotations

import gymnasium

from favbot_rl.config import CONFIG_ROOT

#: Registered benchmark id -> task (``configs/benchmark/tasks/<task>.yaml``).
BENCHMARK_TASKS = {
    "favbot/Bench-Static-v0": "static",
    "favbot/Bench-Far-v0": "far",
    "favbot/Bench-OtherSide-v0": "other_side",
    "favbot/Bench-InView-v0": "in_view",
    "favbot/Bench-Moving-v0": "moving",
    "favbot/Bench-Train-v0": "train",
}
#: where the benchmark tasks' env configs live (a config group under ``configs/``)
BENCHMARK_TASK_GROUP = "benchmark/tasks"


def task_config_path(task: str) -> str:
    """The env config file of a benchmark task (``configs/benchmark/tasks/<task>.yaml``)."""
    return str(CONFIG_ROOT / BENCHMARK_TASK_GROUP / f"{task}.yaml")


#: Registered id -> env config name (``configs/env/``) or, for a benchmark task, its file.
ENV_CONFIGS = {
    "favbot/FAVbot-v0": "default",
    "favbot/FAVbotDuration-v0": "duration",
    "favbot/FAVbotDurationFlat-v0": "duration_flat",
    "favbot/FAVbotModes-v0": "modes",
    **{env_id: task_config_path(task) for env_id, task in BENCHMARK_TASKS.items()},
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
