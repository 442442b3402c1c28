"""Batched closed-loop evaluation of a class-based controller, and its metrics.

``evaluate(controller, table, episodes, seed, scenario, env_cfg)`` runs ``episodes`` episodes
of ``FavbotEnv`` (``action_mode="duration"``) side by side: the batch is one vmapped env,
the cycles one ``lax.while_loop`` that stops when every episode is done (or at a cycle cap
derived from the time limit). Each episode runs once (no auto-reset); a finished episode is
frozen by its done mask. Episode ``i`` draws its world from ``split(PRNGKey(seed), N)[i]``,
so two tables evaluated with the same seed and scenario meet the very same worlds (paired
comparisons).

Confidence intervals (``ci_method`` in the output): Student-t intervals of the mean for
per-episode quantities, Wilson score interval for the success rate.

Named scenarios live in ``configs/scenario/<name>.yaml`` (``ScenarioConfig``): ``static``
(experiment 1, star out of view on the clockwise side) and ``moving`` (Fig. 10c).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.actuation import DURATION_UNIT_S, ActuationTable, Mode, ModeSetting, load_table
from favbot_rl.analysis.stats import mean_ci, wilson_ci
from favbot_rl.config import CONFIG_ROOT, load, to_dict
from favbot_rl.control.registry import make_controller
from favbot_rl.control.table import Controller, modes_of_classes, table_actions, turn_reversals
from favbot_rl.envs.batch import select_envs
from favbot_rl.envs.config import EnvConfig, ScenarioConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.physics.dynamics import model_version

SCENARIO_GROUP = "scenario"


def scenario_names() -> list[str]:
    """Names of the scenario configs under ``configs/scenario/``."""
    return sorted(p.stem for p in (CONFIG_ROOT / SCENARIO_GROUP).glob("*.yaml"))


def load_scenario(name_or_path: str | ScenarioConfig) -> ScenarioConfig:
    """A ``ScenarioConfig`` by name (``configs/scenario/<name>.yaml``) or YAML path."""
    if isinstance(name_or_path, ScenarioConfig):
        return name_or_path
    return load(ScenarioConfig, name_or_path, SCENARIO_GROUP)


class Rollout(NamedTuple):
    """Per-episode records of a batched evaluation (numpy once returned). N episodes,
    T = cycle cap; index t of a per-cycle field is the decision taken at cycle t, index t
    of a per-state field (T + 1) the state before cycle t (after the last one at the end)."""
    pose: Any          # (N, T + 1, 3) x, y (cm), theta (rad)
    target: Any        # (N, T + 1, 3) the active star placement
    time_s: Any        # (N, T + 1) mission time
    distance_cm: Any   # (N, T + 1) to the active star
    classes: Any       # (N, T) int32 class acted on; -1 once the episode is done
    freq_khz: Any      # (N, T) drive frequency; 0 once done
    duration_s: Any    # (N, T) actuation duration; 0 once done
    touched: Any       # (N, T) bool: the drive passed within the success radius of the active star
    success: Any       # (N,) bool reached (the last placement of) the star
    done: Any          # (N,) bool terminated or truncated before the cycle cap
    cycles: Any        # (N,) int32 control cycles run
    energy_j: Any      # (N,) battery energy drawn
    move_times: Any    # (N, M + 1) when each star placement became active
    frames: Any = None  # (N, T + 1, 30, 40) uint8 camera frames, if recorded

    @property
    def modes(self):
        """(N, T) ``Mode`` values, -1 once done."""
        return np.asarray(modes_of_classes(self.classes))


class LoopState(NamedTuple):
    """The carry of the batched closed loop (N episodes)."""
    t: Any          # () int32 cycle index
    state: Any      # the vmapped env ``State``
    active: Any     # (N,) bool: not done yet
    success: Any    # (N,) bool: reached the star
    cycles: Any     # (N,) int32 cycles run
    bufs: dict      # the ``Rollout`` records being filled
    memory: Any = None  # a controller with memory: its state for each episode (``Controller.init_memory``)


def default_max_cycles(env_cfg: EnvConfig, table: ActuationTable) -> int:
    """Enough cycles for the time limit at the table's shortest cycle (vision - 6 sigma)."""
    _, dur = table.as_arrays()
    cycle = float(dur.min()) + max(env_cfg.vision_s - 6.0 * env_cfg.vision_std_s, 0.0)
    return int(math.ceil(env_cfg.max_time_s / cycle)) + 1


def make_rollout(env: FavbotEnv, controller: Controller, episodes: int, max_cycles: int,
                 record_frames: bool = False):
    """Jitted ``rollout(key, actions (4, 2), params, env_params) -> Rollout`` of ``episodes``
    episodes (``env_params``: one ``EnvParams`` for every episode)."""
    n, t_max = episodes, max_cycles
    classify = controller.classify
    # one env per episode, vmapped: the swept-path test on every drive. ``transition_batch``'s
    # compaction (the training batches) saved ~8 % of a 1,000-episode Set 1 rollout here but cost
    # ~3 s more compile time (11.0 -> 14.2 s), and an evaluation compiles for about one run
    step = jax.vmap(env.step)

    def frames_of(state):   # the camera frames, whatever the observation
        return state.obs if env.cfg.observation == "pixels" else jax.vmap(env.frame)(state.pipeline_state)

    def rollout(key, actions, params, env_params):
        k_reset, k_pol = jax.random.split(key)
        state = jax.vmap(env.reset, in_axes=(0, None))(jax.random.split(k_reset, n), env_params)

        def snapshot(s):
            sim = s.pipeline_state
            return sim.pose, jax.vmap(env.target)(sim), sim.time, s.metrics["distance_cm"]

        pose0, tgt0, time0, dist0 = snapshot(state)
        bufs = {"pose": jnp.zeros((n, t_max + 1, 3)).at[:, 0].set(pose0),
                "target": jnp.zeros((n, t_max + 1, 3)).at[:, 0].set(tgt0),
                "time_s": jnp.zeros((n, t_max + 1)).at[:, 0].set(time0),
                "distance_cm": jnp.zeros((n, t_max + 1)).at[:, 0].set(dist0),
                "classes": jnp.full((n, t_max), -1, jnp.int32),
                "freq_khz": jnp.zeros((n, t_max)), "duration_s": jnp.zeros((n, t_max)),
                "touched": jnp.zeros((n, t_max), bool)}
        if record_frames:
            bufs["frames"] = jnp.zeros((n, t_max + 1, env.cam_static.rows, env.cam_static.cols),
                                       jnp.uint8).at[:, 0].set(frames_of(state))
        # a controller with memory starts every episode from init_memory and carries it
        # through the episode's cycles (one episode per slot: no reset inside the loop)
        memory0 = None if controller.init_memory is None else controller.init_memory(n)
        carry0 = LoopState(jnp.int32(0), state, jnp.ones((n,), bool), jnp.zeros((n,), bool),
                           jnp.zeros((n,), jnp.int32), bufs, memory0)

        def cond(carry: LoopState):
            return (carry.t < t_max) & jnp.any(carry.active)

        def body(carry: LoopState) -> LoopState:
            t, active = carry.t, carry.active
            k_t = jax.random.fold_in(k_pol, t)
            cls = classify(env, carry.state, params, k_t)
            memory = carry.memory
            if controller.act is None:
                act = actions[cls]
            elif controller.init_memory is None:
                act = controller.act(env, carry.state, params, k_t)
            else:
                act, memory = controller.act(env, carry.state, params, k_t, memory)
            new = step(carry.state, act)
            state = select_envs(active, new, carry.state)
            pose, tgt, time, dist = snapshot(state)
            bufs = dict(carry.bufs)
            bufs["classes"] = bufs["classes"].at[:, t].set(jnp.where(active, cls, -1))
            bufs["freq_khz"] = bufs["freq_khz"].at[:, t].set(jnp.where(active, new.metrics["freq_khz"], 0.0))
            bufs["duration_s"] = bufs["duration_s"].at[:, t].set(
                jnp.where(active, new.metrics["duration_s"], 0.0))
            bufs["touched"] = bufs["touched"].at[:, t].set(active & (new.metrics["touched"] > 0))
            for name, val in (("pose", pose), ("target", tgt), ("time_s", time), ("distance_cm", dist)):
                bufs[name] = bufs[name].at[:, t + 1].set(val)
            if record_frames:
                bufs["frames"] = bufs["frames"].at[:, t + 1].set(frames_of(state))
            return LoopState(t=t + 1, state=state, active=active & (new.done == 0),
                             success=carry.success | (active & (new.metrics["success"] > 0)),
                             cycles=carry.cycles + active.astype(jnp.int32), bufs=bufs, memory=memory)

        end = jax.lax.while_loop(cond, body, carry0)
        sim = end.state.pipeline_state
        return Rollout(success=end.success, done=~end.active, cycles=end.cycles, energy_j=sim.energy,
                       move_times=sim.move_times, **end.bufs)
    return jax.jit(rollout)


_ROLLOUTS: dict = {}


def _cached_rollout(env: FavbotEnv, generator, controller, episodes, max_cycles, record_frames):
    """One compiled rollout per (env shapes, generator, classifier, sizes): tables, CNN
    weights and every env number (``EnvParams``) are traced arguments, so Set 1 and Set 2, or
    cells of a vision-latency ablation, share a compile."""
    key = (env.static, id(generator) if generator is not None else None, controller.classify,
           controller.act, episodes, max_cycles, record_frames, controller.init_memory)
    if key not in _ROLLOUTS:
        _ROLLOUTS[key] = (generator, make_rollout(env, controller, episodes, max_cycles, record_frames))
    return _ROLLOUTS[key][1]


def episode_stats(ro: Rollout) -> dict[str, np.ndarray]:
    """Per-episode quantities (numpy (N,) arrays) from a rollout."""
    modes = ro.modes
    n = modes.shape[0]
    idx = np.arange(n)
    cycles = np.asarray(ro.cycles)
    searching = modes == Mode.SEARCH
    # SEARCH cycles before the first other mode (the initial search of experiment 1)
    first_other = np.where((modes >= 0) & ~searching, 1, 0).argmax(axis=1)
    never = ~((modes >= 0) & ~searching).any(axis=1)
    initial = np.where(never, searching.sum(axis=1), first_other)
    # star placements reached: a drive passed within the radius while that placement was active
    mt = np.asarray(ro.move_times)
    t = np.asarray(ro.time_s)
    placement = (t[:, :-1, None] >= mt[:, None, :]).sum(-1) - 1           # (N, T) at each cycle's start
    touched = np.asarray(ro.touched)
    reached = np.zeros(mt.shape, bool)
    for k in range(mt.shape[1]):
        reached[:, k] = (touched & (placement == k)).any(axis=1)
    return {"success": np.asarray(ro.success), "done": np.asarray(ro.done), "cycles": cycles,
            "time_s": t[idx, cycles], "energy_j": np.asarray(ro.energy_j),
            "final_distance_cm": np.asarray(ro.distance_cm)[idx, cycles],
            "search_cycles": searching.sum(axis=1), "initial_search_cycles": initial,
            "turn_reversals": np.asarray(turn_reversals(modes)),
            "placements_reached": reached.mean(axis=1)}


def time_with_failures(ep: dict[str, np.ndarray], max_time_s: float) -> np.ndarray:
    """Per-episode mission time with every failed episode (time limit, battery, cycle cap)
    counted at the time limit ``max_time_s``: a failure-aware mission time."""
    return np.where(ep["success"], ep["time_s"], float(max_time_s))


def summarize(ep: dict[str, np.ndarray], max_time_s: float | None = None) -> dict:
    """The metrics dict of per-episode quantities (``episode_stats``); with ``max_time_s``
    also ``time_with_failures_s`` (failures counted at that time limit)."""
    n = int(ep["success"].size)
    k = int(ep["success"].sum())
    twf = {} if max_time_s is None else {"time_with_failures_s": {
        **mean_ci(time_with_failures(ep, max_time_s), positive=True),
        "over": f"every episode, failures counted at the time limit ({float(max_time_s):g} s)"}}
    return {
        "episodes": n,
        "success_rate": {"mean": k / n, "ci95": wilson_ci(k, n), "n": n, "successes": k},
        "mission_time_s": {**mean_ci(ep["time_s"][ep["success"]], positive=True), "over": "successful episodes"},
        **twf,
        "energy_j": mean_ci(ep["energy_j"], positive=True),
        "cycles": mean_ci(ep["cycles"], positive=True),
        "search_cycles": mean_ci(ep["search_cycles"], positive=True),
        "initial_search_cycles": mean_ci(ep["initial_search_cycles"], positive=True),
        "turn_reversals_per_episode": mean_ci(ep["turn_reversals"], positive=True),
        "final_distance_cm": {**mean_ci(ep["final_distance_cm"], positive=True),
                              "median": float(np.median(ep["final_distance_cm"]))},
        "placements_reached": mean_ci(ep["placements_reached"], positive=True),
        "truncated": int((ep["done"] & ~ep["success"]).sum()),
        "cycle_cap_hit": int((~ep["done"]).sum()),
        "ci_method": "success_rate: Wilson score 95 %; others: Student-t 95 % CI of the mean "
                     "over episodes, on the log scale (never negative: favbot_rl.analysis.stats) "
                     "(mission_time_s over successful episodes only; "
                     "time_with_failures_s over every episode, failures at the time limit)",
    }


# ---------------------------------------------------------------- EVALUATE

def _check_int(value, name: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def evaluate(controller: Controller | str, table: ActuationTable | str, episodes: int, seed: int = 0,
             scenario: str | ScenarioConfig = "static", env_cfg: EnvConfig | None = None, *,
             generator=None, max_cycles: int | None = None, return_rollout: bool = False,
             record_frames: bool = False):
    """Run ``episodes`` closed-loop episodes batched; the metrics dict (see ``summarize``).

    ``controller``: a ``Controller`` or ``"table"`` / ``"oracle"``; ``table``: a table or
    ``"set1"`` / ``"set2"`` / a YAML path; ``scenario``: a name under
    ``configs/scenario/``, a YAML path or a ``ScenarioConfig`` (ignored if ``generator``, a
    hand-built ``(key) -> Scenario``, is given); ``env_cfg``: defaults to ``EnvConfig()``,
    its ``action_mode`` is set to ``"duration"`` and its scenario to ``scenario`` (and, for
    the table / oracle controllers, its ``observation`` to ``"pixels"``; a learned policy
    keeps the observation it was trained on). With
    ``return_rollout`` also returns the ``Rollout`` (numpy) for plots.
    """
    episodes = _check_int(episodes, "episodes", 1)
    seed = _check_int(seed, "seed", 0)
    if isinstance(controller, str):
        controller = make_controller(controller)
    table = load_table(table)
    actions = table_actions(table)
    sc = load_scenario(scenario)
    env_cfg = dataclasses.replace(env_cfg or EnvConfig(), action_mode="duration", scenario=sc)
    if controller.act is None:   # the table controllers read the camera frame
        env_cfg = env_cfg.replace(observation="pixels")
    if controller.act is not None:   # a learned policy: any duration down to 0.1 s
        short = ModeSetting(1, DURATION_UNIT_S)
        cap_table = type(table)(straight=short, left=short, right=short, search=short)
    else:
        cap_table = table
    t_max = default_max_cycles(env_cfg, cap_table) if max_cycles is None else \
        _check_int(max_cycles, "max_cycles", 1)
    env = FavbotEnv(env_cfg, generator)
    fn = _cached_rollout(env, generator, controller, episodes, t_max, record_frames)
    ro = fn(jax.random.PRNGKey(seed), jnp.asarray(actions), controller.params, env.default_params)
    ro = Rollout(*[None if x is None else np.asarray(x) for x in ro])
    metrics = {"controller": controller.name, "seed": seed, "model": model_version(*env.robot_cfgs),
               "actuation": table.to_dict() if controller.act is None else "policy (no table)",
               "scenario": to_dict(sc) if generator is None else "custom generator",
               "max_cycles": t_max, **summarize(episode_stats(ro), env_cfg.max_time_s)}
    return (metrics, ro) if return_rollout else metrics
