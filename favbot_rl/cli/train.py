"""``favbot-rl train``: train a policy on a FAVbot env (JAX PPO inside ``jit``, or SB3 PPO / DQN).

    favbot-rl train --algo ppo-jax --env favbot/FAVbot-v0 --timesteps 2000000 --seed 0 --out runs/f0
    favbot-rl train --resume runs/f0            # continue a killed run from its last checkpoint
    favbot-rl train --algo ppo-sb3 --env favbot/FAVbot-v0 --out runs/s0   # SB3 PPO (favbot_rl.agents.sb3_train)
    favbot-rl train --algo dqn-sb3 --env favbot/FAVbotDurationFlat-v0 --out runs/d0

The run directory receives ``config.yaml`` (the resolved ``PPOConfig``), ``env_config.yaml``
(the resolved ``EnvConfig``), ``checkpoints/`` (params, optimiser state, env state, PRNG key,
update count), ``metrics.json`` (one row per update: the learning curve) and ``tb/``
(TensorBoard scalars: episode return, success rate, mission time, losses, steps/s).
"""

from __future__ import annotations

from pathlib import Path

#: --algo choices (ppo-sb3 / dqn-sb3: favbot_rl.agents.sb3_train).
ALGOS = ("ppo-jax", "ppo-sb3", "dqn-sb3")
#: default train config per env id for --algo ppo-jax
DEFAULT_CONFIGS = {"favbot/FAVbot-v0": "ppo_jax", "favbot/FAVbotDuration-v0": "ppo_jax_duration",
                   "favbot/FAVbotDurationFlat-v0": "ppo_jax", "favbot/FAVbotModes-v0": "ppo_jax",
                   # benchmark tasks: MultiDiscrete([100, 50]) frequency + duration actions
                   **{f"favbot/Bench-{t}-v0": "ppo_jax_duration"
                      for t in ("Static", "Far", "OtherSide", "InView", "Moving", "Train")}}


def _epilog() -> str:
    """Env ids, train config names and the defaults, for ``--help`` (no JAX import)."""
    from favbot_rl.config import CONFIG_ROOT

    names = sorted(p.stem for p in (CONFIG_ROOT / "train").glob("*.yaml"))
    envs = "\n".join(f"  {e:30s} default --config {c} (ppo-jax)" for e, c in DEFAULT_CONFIGS.items())
    return (f"env ids (--env):\n{envs}\n"
            f"train configs (--config NAME, configs/train/NAME.yaml, or a YAML path):\n  {', '.join(names)}\n"
            "defaults: --algo ppo-jax; --env favbot/FAVbot-v0; --config per env as above\n"
            "  (ppo-sb3: ppo_sb3, dqn-sb3: dqn_sb3); --timesteps / --seed: the config's")


def register(sub) -> None:
    import argparse

    p = sub.add_parser("train", help="train a policy (JAX PPO) with checkpoints and TensorBoard logs",
                       description=__doc__.split("\n\n")[0], epilog=_epilog(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", default=None,
                   help=f"one of {list(ALGOS)} (default ppo-jax; with --resume, the run's)")
    p.add_argument("--env", default=None, help="env id (default: the config's env_id, favbot/FAVbot-v0)")
    p.add_argument("--timesteps", type=int, default=None, help="total env steps (default: the config's)")
    p.add_argument("--seed", type=int, default=None, help="run seed (default: the config's)")
    p.add_argument("--out", type=Path, default=None, help="run directory (new)")
    p.add_argument("--config", default=None,
                   help="train config name in configs/train/ or a YAML path (default: per env)")
    p.add_argument("--resume", type=Path, default=None, metavar="DIR",
                   help="continue the run in DIR from its latest checkpoint (its saved config)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                   help="override of the training env (repeatable, ppo-jax; as evaluate --set): env.<field>, "
                        "env.scenario.<field>, robot.<field>, robot.f0_scale, camera.<field>; kept in "
                        "config.yaml (sets), so a resumed run keeps them")
    p.add_argument("--init-from", default=None, metavar="NAME|RUN",
                   help="ppo-jax: start from this JAX PPO policy's params (a shipped name or a run directory), "
                        "not a random init: fine-tuning; the network must be the same (kept in config.yaml)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-tensorboard", action="store_true", help="no TensorBoard event files")
    p.set_defaults(func=run)


def _common_overrides(args, env_configs) -> dict:
    """Checks shared by every trainer; the --timesteps / --seed overrides of the config."""
    if args.env is not None and args.env not in env_configs:
        raise ValueError(f"--env {args.env!r} is not one of {sorted(env_configs)}")
    if args.timesteps is not None and args.timesteps < 1:
        raise ValueError(f"--timesteps must be >= 1, got {args.timesteps}")
    overrides = {}
    if args.timesteps is not None:
        overrides["total_timesteps"] = args.timesteps
    if args.seed is not None:
        overrides["seed"] = args.seed
    return overrides


def resolve(args):
    """(PPOConfig, run directory, resume?) from the parsed arguments; ValueError on bad input."""
    from favbot_rl.agents.config import PPOConfig, load_ppo_config
    from favbot_rl.envs.registration import ENV_CONFIGS

    if args.algo is None:
        args.algo = "ppo-jax"
    if args.algo not in ALGOS:
        raise ValueError(f"--algo {args.algo!r} is not one of {list(ALGOS)}")
    if args.algo != "ppo-jax":
        raise ValueError(f"--algo {args.algo!r} is not handled by the JAX trainer")
    overrides = _common_overrides(args, ENV_CONFIGS)

    if args.resume is not None:
        out = args.resume
        if args.out is not None and args.out.resolve() != out.resolve():
            raise ValueError(f"--out {args.out} differs from --resume {out}; give only --resume")
        if args.sets:
            raise ValueError(f"--set {args.sets[0]} with --resume: a resumed run keeps its saved "
                             "config.yaml (its sets)")
        if not (out / "config.yaml").exists() or not list((out / "checkpoints").glob("ckpt_*.npz")):
            raise ValueError(f"--resume {out}: no run there (needs config.yaml and checkpoints/ckpt_*.npz)")
        if args.config is not None:
            raise ValueError("--config with --resume: a resumed run keeps its saved config.yaml")
        if args.init_from is not None:
            raise ValueError("--init-from with --resume: a resumed run continues from its own checkpoint")
        saved = load_ppo_config(out / "config.yaml")
        if args.env is not None and args.env != saved.env_id:
            raise ValueError(f"--env {args.env!r} differs from the resumed run's {saved.env_id!r}")
        if args.seed is not None and args.seed != saved.seed:
            raise ValueError(f"--seed {args.seed} differs from the resumed run's {saved.seed}")
        if (args.timesteps is not None and args.timesteps != saved.total_timesteps and saved.anneal_lr):
            raise ValueError("--timesteps cannot change on resume with anneal_lr: true "
                             "(the learning-rate schedule depends on it)")
        return saved.replace(**overrides) if overrides else saved, out, True

    if args.out is None:
        raise ValueError("--out DIR is required (or --resume DIR)")
    if (args.out / "checkpoints" / "latest.json").exists():
        raise ValueError(f"--out {args.out} already holds a run; use --resume {args.out} or a new --out")
    env_id = args.env
    name = args.config or DEFAULT_CONFIGS[env_id or PPOConfig.env_id]
    if env_id is not None:
        overrides["env_id"] = env_id
    cfg = load_ppo_config(name, **overrides)
    if args.sets:
        cfg = cfg.replace(sets=tuple(cfg.sets) + tuple(args.sets))   # keys checked by PPOConfig
    if args.init_from is not None:
        init_params(args.init_from)   # before the folder is claimed: a ValueError lists the shipped policies
        cfg = cfg.replace(init_from=str(args.init_from))
    return cfg, args.out, False


def init_params(name: str):
    """The params a run with ``init_from=name`` starts from: that JAX PPO policy's (a shipped name
    or a run directory); ``ValueError`` for an SB3 policy or an unknown name (listing the shipped ones)."""
    from favbot_rl.control.learned import is_sb3, load_policy

    pol = load_policy(name)
    if is_sb3(pol):
        raise ValueError(f"--init-from {name!r} is a Stable-Baselines3 policy; the JAX PPO warm-starts from "
                         "a JAX PPO policy")
    return pol.params


def resolve_sb3(args):
    """(SB3Config, run directory, resume?) for --algo ppo-sb3|dqn-sb3; ValueError on bad input."""
    from favbot_rl.agents import sb3_train
    from favbot_rl.envs.registration import ENV_CONFIGS

    overrides = _common_overrides(args, ENV_CONFIGS)
    if getattr(args, "init_from", None) is not None:
        raise ValueError(f"--init-from is for --algo ppo-jax, not {args.algo!r}")
    if getattr(args, "sets", None):
        raise ValueError(f"--set is for --algo ppo-jax, not {args.algo!r} (an SB3 run takes its env "
                         "from the env id and its config)")
    if args.resume is not None:
        out = args.resume
        if args.out is not None and args.out.resolve() != out.resolve():
            raise ValueError(f"--out {args.out} differs from --resume {out}; give only --resume")
        saved = sb3_train.saved_config(out)
        if saved is None:
            raise ValueError(f"--resume {out}: no SB3 run there (needs config.yaml and {sb3_train.MODEL_FILE})")
        if args.config is not None:
            raise ValueError("--config with --resume: a resumed run keeps its saved config.yaml")
        sb3_train.verify_run(out)   # every file against the manifest, before anything is written
        if args.algo is not None and args.algo != saved.algo:
            raise ValueError(f"--algo {args.algo!r} differs from the resumed run's {saved.algo!r}")
        if args.env is not None and args.env != saved.env_id:
            raise ValueError(f"--env {args.env!r} differs from the resumed run's {saved.env_id!r}")
        if args.seed is not None and args.seed != saved.seed:
            raise ValueError(f"--seed {args.seed} differs from the resumed run's {saved.seed}")
        return saved.replace(**overrides) if overrides else saved, out, True
    if args.out is None:
        raise ValueError("--out DIR is required (or --resume DIR)")
    if any((args.out / n).exists() for n in (sb3_train.MODEL_FILE, *sb3_train.PICKLED_FILES,
                                             "checkpoints/latest.json")):
        raise ValueError(f"--out {args.out} already holds a run; use --resume {args.out} or a new --out")
    if args.env is not None:
        sb3_train.check_env(args.algo, args.env)
        overrides["env_id"] = args.env
    cfg = sb3_train.load_sb3_config(args.config or sb3_train.DEFAULT_SB3_CONFIGS[args.algo], **overrides)
    if cfg.algo != args.algo:
        raise ValueError(f"--config {args.config} is for algo {cfg.algo!r}, not --algo {args.algo!r}")
    return cfg, args.out, False


def run_sb3(args) -> int:
    import time

    from favbot_rl.agents import sb3_train

    cfg, out, resume = resolve_sb3(args)
    sb3_train.resolve_env_config(cfg)   # refuses a bad env setting before the folder is claimed
    claim(out, resume)
    print(f"favbot-rl train: {cfg.algo} on {cfg.env_id}, {cfg.total_timesteps:,} env steps, "
          f"{cfg.num_envs} envs, seed {cfg.seed} -> {out}" + (" (resumed)" if resume else ""))
    t0 = time.perf_counter()
    model = sb3_train.train(cfg, out, resume=resume, tensorboard=not args.no_tensorboard,
                            progress=not args.no_progress)
    dt = time.perf_counter() - t0
    print(f"done: {model.num_timesteps:,} env steps; {dt:.1f} s wall -> {out / sb3_train.MODEL_FILE}")
    return 0


def claim(out: Path, resume: bool) -> None:
    """The run folder, checked and marked before any work (``favbot_rl.io.claim_out_dir``)."""
    from favbot_rl.io import claim_out_dir
    claim_out_dir(out, "train", flag="--resume" if resume else "--out", resume=resume, fresh=not resume)


def _is_sb3(args) -> bool:
    from favbot_rl.agents import sb3_train

    if args.algo in sb3_train.SB3_ALGOS:
        return True
    return args.algo is None and args.resume is not None and any(
        (args.resume / n).exists() for n in (sb3_train.MODEL_FILE, *sb3_train.PICKLED_FILES))


def run(args) -> int:
    import time

    if _is_sb3(args):
        return run_sb3(args)

    from favbot_rl.agents import ppo
    from favbot_rl.agents.config import resolve_env_config
    from favbot_rl.config import save

    cfg, out, resume = resolve(args)
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:   # a bad override value is refused before the folder is claimed
        resolve_env_config(cfg, tmp)
    claim(out, resume)
    env_cfg = resolve_env_config(cfg, out / "derived")
    save(cfg, out / "config.yaml")
    save(env_cfg, out / "env_config.yaml")
    writer = None
    if not args.no_tensorboard:
        from torch.utils.tensorboard import SummaryWriter
        purge = None
        if resume:
            from favbot_rl.agents import checkpoint
            purge = int(checkpoint.find_intact(out / "checkpoints")[1]["meta"]["env_steps"]) + 1
        writer = SummaryWriter(str(out / "tb"), purge_step=purge)
    print(f"favbot-rl train: ppo-jax on {cfg.env_id}, {cfg.num_updates} updates x {cfg.batch_size} "
          f"env steps, seed {cfg.seed} -> {out}" + (" (resumed)" if resume else ""))
    t0 = time.perf_counter()
    try:
        start = init_params(cfg.init_from) if cfg.init_from is not None and not resume else None
        runner, rows = ppo.train_loop(cfg, env_cfg, out, resume=resume, writer=writer,
                                      progress=not args.no_progress, init_params=start)
    finally:
        if writer is not None:
            writer.close()
    dt = time.perf_counter() - t0
    if rows:
        last = rows[-1]
        tail = rows[-min(len(rows), 10):]
        sps = sorted(r["perf/steps_per_s"] for r in rows)[len(rows) // 2]
        print(f"done: {last['env_steps']:,} env steps, update {last['update']}; last {len(tail)} updates: "
              f"return {sum(r['episode/return'] for r in tail) / len(tail):.2f}, success "
              f"{sum(r['episode/success'] for r in tail) / len(tail):.3f}, mission time "
              f"{sum(r['episode/time_s'] for r in tail) / len(tail):.1f} s; median {sps:,.0f} env steps/s; "
              f"{dt:.1f} s wall (incl. compile)")
    return 0
