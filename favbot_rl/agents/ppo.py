"""PPO for discrete actions on the batched FAVbot env, trained inside ``jit`` end to end.

One readable file in the purejaxrl manner: ``make_train(cfg, env_cfg) -> train(key)`` runs a
whole run as nested ``lax.scan``s (rollout, GAE, epochs x minibatches). The ALL-CAPS
comments are the table of contents. ``make_trainer`` exposes the same pieces for the
host-side loop (``train_loop``): jitted chunks of ``cfg.updates_per_chunk`` updates, one host
sync per chunk, logs, checkpoints, resume. Losses and GAE are pure functions in
``favbot_rl.agents.losses``.

Everything the run carries is one ``RunnerState`` (params, optimiser state, the batched env
state, the PRNG key, the update count, and with ``cfg.recurrent`` the GRU state of every env):
a checkpoint saves all of it, so a resumed run is bit-identical to one that was never stopped.

With ``cfg.recurrent`` the network is ``networks.RecurrentActorCritic``: its GRU state is
carried from step to step in the rollout and zeroed after every done step (the auto-reset
env's next frame is a new episode's first). The update is truncated BPTT over the rollout:
the state at the rollout's start is kept, and the loss re-runs the GRU over each env's whole
rollout from it, zeroing at the same episode starts; minibatches are subsets of the envs
(whole sequences), never cuts in time.

>>> from favbot_rl.agents.config import load_ppo_config, resolve_env_config
>>> cfg = load_ppo_config("easy", total_timesteps=2048, num_envs=16, num_steps=8, minibatches=2)
>>> runner, metrics = jax.jit(make_train(cfg, resolve_env_config(cfg)))(jax.random.PRNGKey(0))
>>> int(runner.update), metrics["loss/total"].shape
(16, (16,))
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Callable, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

from favbot_rl.agents import checkpoint, losses
from favbot_rl.agents.config import PPOConfig
from favbot_rl.agents.networks import ActorCritic, make_network
from favbot_rl.config import to_dict
from favbot_rl.envs.brax_base import State
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv, robot_configs
from favbot_rl.envs.wrappers import AutoReset
from favbot_rl.io import atomic_write_json
from favbot_rl.physics.dynamics import model_version


class RunnerState(NamedTuple):
    """Everything a run carries from one update to the next."""
    params: Any            # network parameters (flax pytree)
    opt_state: Any         # optax state (Adam moments, step count)
    env_state: State       # batched AutoReset env state, leading axis num_envs
    key: jax.Array         # PRNG key of the run
    update: jnp.ndarray    # () int32 PPO updates done so far
    hidden: Any = None     # recurrent: (num_envs, gru_size) GRU state the next step starts from
                           # (zeros at an episode's start); None (no leaves) when memoryless
    prev_action: Any = None  # gru_prev_action: int32 (num_envs, n_components) the previous step's
                             # action (-1 at an episode's start); None (no leaves) otherwise


class Transition(NamedTuple):
    """One env step of the rollout; each field ``(num_envs, ...)`` (``(T, num_envs, ...)`` stacked)."""
    obs: jnp.ndarray         # (N, *obs_shape) observation the action was chosen on (uint8 frame)
    action: jnp.ndarray      # int32 (N, n_components)
    log_prob: jnp.ndarray    # (N,) under the rollout policy
    value: jnp.ndarray       # (N,) V(obs)
    reward: jnp.ndarray      # (N,)
    done: jnp.ndarray        # (N,) the episode ended at this step (terminated or truncated)
    truncated: jnp.ndarray   # (N,) ended by the mission-time limit or the battery
    episode: dict            # (N,) stats of the episode that ended here (read where done)
    hidden: Any = None       # recurrent: (N, gru_size) GRU state the step started from (zeros at an
                             # episode's first step); None when memoryless
    prev_action: Any = None  # gru_prev_action: int32 (N, n_components) the GRU's action input at this
                             # step (the previous step's action, -1 at an episode's first); else None


class Trainer(NamedTuple):
    """The jittable pieces of a run (``make_trainer``)."""
    init: Callable           # key -> RunnerState
    rollout: Callable        # RunnerState -> (env_state, hidden, prev_action, Transition (num_steps, num_envs)):
                             # the rollout of one update, under the runner's params and key (the
                             # carried GRU state and previous action: None where not used)
    update: Callable         # RunnerState -> (RunnerState, metrics): one PPO update
    run_chunk: Callable      # (RunnerState, limit) -> (RunnerState, metrics (updates_per_chunk,));
                             # jitted; updates once the count reaches `limit` are skipped (NaN rows)
    train: Callable          # key -> (RunnerState, metrics (num_updates,)): the whole run
    network: ActorCritic
    env: AutoReset


def _env_action(action: jnp.ndarray, nvec: tuple[int, ...]) -> jnp.ndarray:
    """Internal ``(N, n_components)`` actions -> what the env takes (``(N,)`` for one component)."""
    return action[..., 0] if len(nvec) == 1 else action


def _episode_stats(env_state: State) -> dict:
    return {"return": env_state.info["episode_return"], "length": env_state.info["episode_length"],
            "success": env_state.info["episode_success"], "time_s": env_state.metrics["time_s"],
            "energy_j": env_state.metrics["energy_j"]}


def _masked_mean(x, mask):
    return jnp.sum(x * mask) / jnp.maximum(jnp.sum(mask), 1.0)


def make_optimiser(cfg: PPOConfig) -> optax.GradientTransformation:
    if cfg.anneal_lr:
        steps = cfg.num_updates * cfg.epochs * cfg.minibatches
        lr = optax.linear_schedule(cfg.lr, 0.0, steps)
    else:
        lr = cfg.lr
    return optax.chain(optax.clip_by_global_norm(cfg.max_grad_norm), optax.adam(lr, eps=1e-5))


def policy_step(network, params, obs, hidden, prev_action=None):
    """``(logits, value, hidden')`` of one step on a batch ``obs (N, ...)``: the memoryless
    ``ActorCritic`` (``hidden`` None, returned as is) or the ``RecurrentActorCritic`` from
    ``hidden (N, H)`` (already zero where an episode starts) and, if it reads it, the previous
    action ``prev_action (N, n_components)`` (-1 where an episode starts)."""
    if hidden is None:
        logits, value = network.apply(params, obs)
        return logits, value, None
    reset = jnp.zeros((1, obs.shape[0]), bool)
    prev = None if prev_action is None else prev_action[None]
    logits, value, hidden = network.apply(params, obs[None], hidden, reset, prev)
    return tuple(lg[0] for lg in logits), value[0], hidden


def episode_starts(done: jnp.ndarray) -> jnp.ndarray:
    """``(T, N)`` bool: step t begins a new episode (the step before it was done); step 0 is
    False (the rollout's saved GRU state is already zero there if it starts an episode)."""
    return jnp.concatenate([jnp.zeros_like(done[:1]), done[:-1]], axis=0) > 0


def make_trainer(cfg: PPOConfig, env_cfg: EnvConfig, generator=None) -> Trainer:
    """The run's pieces for ``cfg`` on ``FavbotEnv(env_cfg, generator)``."""
    base = FavbotEnv(env_cfg, generator)
    nvec = tuple(base.action_nvec)
    env = AutoReset(base, cfg.num_envs)
    network = make_network(cfg, env_cfg)
    tx = make_optimiser(cfg)
    recurrent = cfg.recurrent
    reads_prev = recurrent and cfg.gru_prev_action

    def init(key: jax.Array) -> RunnerState:
        # INIT NETWORK, OPTIMISER AND ENV (and the GRU states: zeros, every env starts an episode)
        k_params, k_env, k_run = jax.random.split(key, 3)
        env_state = env.reset(k_env)
        prev = jnp.full((cfg.num_envs, len(nvec)), -1, jnp.int32) if reads_prev else None
        if recurrent:
            hidden = jnp.zeros((cfg.num_envs, cfg.gru_size), jnp.float32)
            params = network.init(k_params, env_state.obs[None, :1], hidden[:1], jnp.zeros((1, 1), bool),
                                  None if prev is None else prev[None, :1])
        else:
            hidden, params = None, network.init(k_params, env_state.obs[:1])
        return RunnerState(params=params, opt_state=tx.init(params), env_state=env_state,
                           key=k_run, update=jnp.int32(0), hidden=hidden, prev_action=prev)

    def rollout(runner: RunnerState, k_roll=None):
        # COLLECT TRAJECTORIES (the GRU state zeroed after each done step)
        if k_roll is None:
            k_roll = jax.random.split(runner.key, 3)[1]   # the update's own rollout key

        def env_step(carry, _):
            env_state, hidden, prev, key = carry
            key, k_act = jax.random.split(key)
            h_in = hidden
            logits, value, hidden = policy_step(network, runner.params, env_state.obs, hidden, prev)
            action = losses.multi_sample(k_act, logits)
            log_prob = losses.multi_log_prob(logits, action)
            nxt = env.step(env_state, _env_action(action, nvec))
            if recurrent:
                hidden = jnp.where((nxt.done > 0)[:, None], 0.0, hidden)
            tr = Transition(obs=env_state.obs, action=action, log_prob=log_prob, value=value,
                            reward=nxt.reward, done=nxt.done, truncated=nxt.info["truncation"],
                            episode=_episode_stats(nxt), hidden=h_in, prev_action=prev)
            if prev is not None:   # the next step reads this action, or none after an episode's end
                prev = jnp.where((nxt.done > 0)[:, None], -1, action)
            return (nxt, hidden, prev, key), tr

        (env_state, hidden, prev, _), traj = jax.lax.scan(
            env_step, (runner.env_state, runner.hidden, runner.prev_action, k_roll), None, cfg.num_steps)
        return env_state, hidden, prev, traj

    def update(runner: RunnerState, _=None):
        key, k_roll, k_perm = jax.random.split(runner.key, 3)
        env_state, hidden, prev, traj = rollout(runner, k_roll)

        # CALCULATE ADVANTAGE
        _, last_value, _ = policy_step(network, runner.params, env_state.obs, hidden, prev)
        terminated = traj.done * (1.0 - traj.truncated)
        next_vals = losses.next_values(traj.value, last_value, traj.truncated)
        advantages, targets = losses.gae(traj.reward, traj.value, next_vals, terminated, traj.done,
                                         cfg.gamma, cfg.gae_lambda)

        # UPDATE NETWORK: epochs x minibatches of the flattened rollout (recurrent: of the envs,
        # each minibatch whole (T, envs) sequences with their starting GRU states)
        batch = (traj.obs, traj.action, traj.log_prob, traj.value, advantages, targets)
        if recurrent:
            batch = batch + (episode_starts(traj.done),) + ((traj.prev_action,) if reads_prev else ())
        else:
            batch = jax.tree_util.tree_map(lambda x: x.reshape((cfg.batch_size,) + x.shape[2:]), batch)

        def loss_fn(params, mb):
            if recurrent:
                seq, h0 = mb
                obs, action, old_log_prob, old_value, adv, tgt, starts = seq[:7]
                logits, value, _ = network.apply(params, obs, h0, starts, seq[7] if reads_prev else None)
            else:
                obs, action, old_log_prob, old_value, adv, tgt = mb
                logits, value = network.apply(params, obs)
            return losses.ppo_loss(logits, value, action, old_log_prob, old_value, adv, tgt,
                                   clip=cfg.clip, clip_value=cfg.clip_value, vf_coef=cfg.vf_coef,
                                   ent_coef=cfg.ent_coef, normalize_advantages=cfg.normalize_advantages)

        def minibatch_step(carry, mb):
            params, opt_state = carry
            grads, stats = jax.grad(loss_fn, has_aux=True)(params, mb)
            updates, opt_state = tx.update(grads, opt_state, params)
            stats["loss/grad_norm"] = optax.tree.norm(grads)
            return (optax.apply_updates(params, updates), opt_state), stats

        def epoch(carry, k):
            if recurrent:   # a permutation of the envs; time stays whole
                perm = jax.random.permutation(k, cfg.num_envs)
                per = cfg.num_envs // cfg.minibatches
                seqs = jax.tree_util.tree_map(
                    lambda x: jnp.swapaxes(x[:, perm].reshape((cfg.num_steps, cfg.minibatches, per)
                                                              + x.shape[2:]), 0, 1), batch)
                h0 = runner.hidden[perm].reshape(cfg.minibatches, per, cfg.gru_size)
                return jax.lax.scan(minibatch_step, carry, (seqs, h0))
            perm = jax.random.permutation(k, cfg.batch_size)
            mbs = jax.tree_util.tree_map(
                lambda x: x[perm].reshape((cfg.minibatches, cfg.minibatch_size) + x.shape[1:]), batch)
            return jax.lax.scan(minibatch_step, carry, mbs)

        (params, opt_state), stats = jax.lax.scan(epoch, (runner.params, runner.opt_state),
                                                  jax.random.split(k_perm, cfg.epochs))

        # METRICS: losses averaged over the update; stats of the episodes that ended in it
        metrics = {k: v.mean() for k, v in stats.items()}
        done = traj.done
        metrics["episodes"] = done.sum()
        for k, v in traj.episode.items():
            metrics[f"episode/{k}"] = _masked_mean(v, done)
        metrics["rollout/reward"] = traj.reward.mean()
        metrics["rollout/value"] = traj.value.mean()
        metrics["rollout/advantage"] = advantages.mean()
        metrics["rollout/action0"] = traj.action[..., 0].astype(jnp.float32).mean()
        new = RunnerState(params=params, opt_state=opt_state, env_state=env_state, key=key,
                          update=runner.update + 1, hidden=hidden, prev_action=prev)
        return new, metrics

    def run_chunk(runner: RunnerState, limit):
        # A CHUNK: updates_per_chunk updates, those past `limit` skipped (one compile for all)
        def maybe_update(r, _):
            shapes = jax.eval_shape(update, r)[1]
            skip = lambda r: (r, jax.tree_util.tree_map(lambda s: jnp.full(s.shape, jnp.nan, s.dtype), shapes))
            return jax.lax.cond(r.update < limit, update, skip, r)
        return jax.lax.scan(maybe_update, runner, None, cfg.updates_per_chunk)

    def train(key: jax.Array):
        # THE WHOLE RUN
        return jax.lax.scan(update, init(key), None, cfg.num_updates)

    return Trainer(init=jax.jit(init), rollout=rollout, update=update, run_chunk=jax.jit(run_chunk), train=train,
                   network=network, env=env)


def make_train(cfg: PPOConfig, env_cfg: EnvConfig, generator=None) -> Callable:
    """``train(key) -> (RunnerState, metrics)``: the whole run, to be ``jax.jit``-ed."""
    return make_trainer(cfg, env_cfg, generator).train


# ----------------------------------------------------------------------------- host loop
def _jsonable(metrics: dict, i: int) -> dict:
    return {k: float(np.asarray(v)[i]) for k, v in metrics.items()}


def warm_start(runner: RunnerState, params: Any, name: str) -> RunnerState:
    """``runner`` with ``params`` (those of the JAX PPO policy ``name``, loaded by the caller:
    ``control.learned.load_policy``) in place of its random ones: fine-tuning. The network must
    be the same, leaf for leaf (a ``ValueError`` names the first leaf that differs). The optimiser
    state is kept: Adam's initial moments are zeros of the params' shapes whatever their values,
    so it is the state a fresh run of these params starts from."""
    want = jax.tree_util.tree_flatten_with_path(runner.params)[0]
    got = jax.tree_util.tree_flatten_with_path(params)[0]
    if [p for p, _ in want] != [p for p, _ in got]:
        raise ValueError(f"init_from {name!r}: its network's layers "
                         f"{[jax.tree_util.keystr(p) for p, _ in got]} are not this run's "
                         f"{[jax.tree_util.keystr(p) for p, _ in want]}")
    for (path, a), (_, b) in zip(want, got):
        if a.shape != b.shape or a.dtype != b.dtype:
            raise ValueError(f"init_from {name!r}: {jax.tree_util.keystr(path)} is {b.dtype}{list(b.shape)}, "
                             f"this run's network has {a.dtype}{list(a.shape)} (channels, hidden, recurrent or "
                             "the action space differ)")
    return runner._replace(params=jax.tree_util.tree_map(lambda a, b: jnp.asarray(b, a.dtype), runner.params, params))


def train_loop(cfg: PPOConfig, env_cfg: EnvConfig, out: str | Path, *, resume: bool = False,
               writer=None, progress: bool = True, max_chunks: int | None = None,
               trainer: Trainer | None = None, init_params: Any = None) -> tuple[RunnerState, list[dict]]:
    """Run (or continue) a training run in ``out``: jitted chunks, logs, checkpoints.

    ``out`` receives ``checkpoints/`` (see ``favbot_rl.agents.checkpoint``) and ``metrics.json``
    (``model``: the ``dynamics.model_version`` trained on; a resume on another model is refused;
    ``rows``, one per update: the learning curve; ``perf/wall_s`` is the
    training wall time so far, compile included), both rewritten atomically at each checkpoint.
    The curve is also stored in the checkpoint's own metadata, so state and curve are committed
    in one step: a resume takes its rows from there (``metrics.json`` may lag by a kill).
    With ``resume`` the run continues from the newest intact checkpoint in ``out`` (step count,
    optimiser state, env state, PRNG key), saying which one if it had to skip a damaged one. ``writer`` is anything with
    ``add_scalar(tag, value, step)`` (a TensorBoard ``SummaryWriter``). ``max_chunks`` stops
    after that many chunks (tests; a killed run). Returns the final ``RunnerState`` and the
    metric rows. A fresh run of a config with ``init_from`` starts from ``init_params``, that
    policy's params (``warm_start``; ``favbot-rl train`` loads them).
    """
    out = Path(out)
    if cfg.init_from is not None and init_params is None and not resume:
        raise ValueError(f"init_from {cfg.init_from!r}: pass its params as init_params "
                         "(control.learned.load_policy(name).params)")
    trainer = trainer or make_trainer(cfg, env_cfg)
    key = jax.random.PRNGKey(cfg.seed)
    model = model_version(*robot_configs(env_cfg))   # what the run trains on, recorded with it
    rows: list[dict] = []
    if resume:
        template = jax.eval_shape(trainer.init, key)
        runner, meta = checkpoint.restore(out / "checkpoints", template,
                                          report=lambda line: print(f"ppo-jax: {line}"))
        if meta.get("model", model) != model:   # (a checkpoint of an older version names none)
            raise checkpoint.CheckpointError(
                f"{out}: trained on the model {meta['model']}, today's is {model} (a robot refitted or "
                f"the dynamics revised since): resuming would train one policy on two robots; train "
                f"afresh into another --out")
        if "rows" in meta:   # the learning curve, committed with the checkpoint
            rows = list(meta["rows"])
        else:                # a checkpoint of an older version: the curve from metrics.json
            mpath = out / "metrics.json"
            if mpath.exists():
                try:
                    rows = [r for r in json.loads(mpath.read_text())["rows"] if r["update"] <= int(runner.update)]
                except (ValueError, KeyError, TypeError) as exc:
                    raise checkpoint.CheckpointError(f"{mpath}: not a learning curve ({type(exc).__name__}: "
                                                     f"{exc})") from None
        if [r["update"] for r in rows] != list(range(1, int(runner.update) + 1)):
            raise checkpoint.CheckpointError(f"{out / 'checkpoints'}: the learning curve saved with update "
                                             f"{int(runner.update)} is not contiguous")
    else:
        runner = trainer.init(key)
        if cfg.init_from is not None:
            runner = warm_start(runner, init_params, cfg.init_from)
    start = int(runner.update)
    total = cfg.num_updates

    saved = [start if resume else -1]   # update count of the last checkpoint written

    def save():
        saved[0] = int(runner.update)
        meta = {"update": int(runner.update), "env_steps": int(runner.update) * cfg.batch_size,
                "config": to_dict(cfg), "env_config": to_dict(env_cfg), "model": model, "rows": rows}
        # one commit: arrays and learning curve together; metrics.json is a copy for readers
        checkpoint.save(out / "checkpoints", runner, meta, keep=cfg.keep_checkpoints)
        atomic_write_json(out / "metrics.json", {"model": model, "rows": rows})

    limit = jnp.int32(total)
    # training wall time so far (compile included; a resumed run continues its clock)
    wall = [rows[-1].get("perf/wall_s", 0.0) if rows else 0.0]
    if start < total:  # compile once, apart from the timed chunks
        print("ppo-jax: compiling the update chunk (about a minute on CPU, seconds when cached)...", flush=True)
        t0 = time.perf_counter()
        run_chunk = trainer.run_chunk.lower(runner, limit).compile()
        compile_s = time.perf_counter() - t0
        wall[0] += compile_s
        print(f"ppo-jax: compiled the update chunk in {compile_s:.1f} s", flush=True)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=total * cfg.batch_size, initial=start * cfg.batch_size, unit="step",
                   unit_scale=True, dynamic_ncols=True, desc="ppo-jax")
    chunks = 0
    try:
        while int(runner.update) < total and (max_chunks is None or chunks < max_chunks):
            first = int(runner.update)
            t0 = time.perf_counter()
            runner, metrics = run_chunk(runner, limit)
            metrics = jax.device_get(metrics)
            dt = time.perf_counter() - t0
            n = int(runner.update) - first
            sps = n * cfg.batch_size / dt
            for i in range(n):
                wall[0] += dt / n
                row = {"update": first + i + 1, "env_steps": (first + i + 1) * cfg.batch_size,
                       **_jsonable(metrics, i), "perf/steps_per_s": sps, "perf/wall_s": wall[0]}
                rows.append(row)
                if writer is not None:
                    for k, v in row.items():
                        if k not in ("update", "env_steps") and np.isfinite(v):
                            writer.add_scalar(k, v, row["env_steps"])
            chunks += 1
            if bar is not None:
                last = rows[-1]
                bar.set_postfix(ret=f"{last['episode/return']:.2f}", succ=f"{last['episode/success']:.2f}",
                                sps=f"{sps:,.0f}")
                bar.update(n * cfg.batch_size)
            if cfg.checkpoint_every and chunks % cfg.checkpoint_every == 0:
                save()
        if saved[0] != int(runner.update):
            save()
    finally:
        if bar is not None:
            bar.close()
        if writer is not None and hasattr(writer, "flush"):
            writer.flush()
    return runner, rows
