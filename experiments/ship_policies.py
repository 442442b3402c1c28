"""Train, select and ship the learned policies (``favbot_rl/data/policies/``).

    JAX_PLATFORMS=cpu python experiments/ship_policies.py [--kinds ppo-freq ppo-freq-duration
        ppo-gru-duration ppo-adaptive ppo-randomised-duration ppo-wide-duration ppo-sb3]
        [--seeds 0 1 2] [--runs runs/ship] [--last 5]

For each kind and training seed: ``favbot-rl train`` with the kind's config (``KINDS``);
of the run's last ``--last`` checkpoints, the one kept is the best on 300 validation
episodes (seed 5000, static scenario; for the kinds trained over robots, ``ppo-adaptive`` and
its memoryless baseline ``ppo-randomised-duration``, their own training distribution of robots
and scenario): success >= 0.995 (else the highest success), then the shortest mission time. It is written with ``control.learned.export_policy`` as
``KIND`` (seed 0) or ``KIND-seedS``, with ``info.json`` holding how it was trained and
chosen, the model version, and a held-out evaluation (1000 episodes, seed 1000) beside
Set 1 on the same episodes. A run directory that already finished is not retrained, if it
trained on today's model (else the script stops: give another ``--runs``).
``ppo-sb3`` (``SB3_KINDS``) is Stable-Baselines3's PPO on the benchmark's in-distribution task,
shipped as its final model (``control.sb3_policy.export_sb3_policy``) with the same info.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from favbot_rl.analysis.evaluate import evaluate
from favbot_rl.cli import main as cli
from favbot_rl.control.learned import POLICY_ROOT, export_policy, load_policy, policy_controller

#: kind -> (description, train config, extra train arguments)
KINDS = {
    "ppo-adaptive": ("Recurrent PPO (GRU 64), frequency + duration heads (favbot/FAVbotDuration-v0), trained "
                     "over robots: resonances x U(0.85, 1.15), glass or Teflon, the build tolerances "
                     "(configs/train/adaptive_duration.yaml); greedy", "adaptive_duration", []),
    "ppo-randomised-duration": ("PPO without memory, frequency + duration heads, trained with the same robot "
                                "randomisation as ppo-adaptive (configs/train/randomised_duration.yaml): "
                                "the baseline that tells memory from randomisation; greedy",
                                "randomised_duration", []),
    "ppo-freq": ("PPO, frequency-only head (favbot/FAVbot-v0, fixed 1.0 s actuation), trained on the "
                 "static scenario; greedy", "static_freq_fast", ["--timesteps", "1638400"]),
    "ppo-freq-duration": ("PPO, frequency + duration heads (favbot/FAVbotDuration-v0), trained on the "
                          "static scenario; greedy", "static_duration_fast", []),
    "ppo-gru-duration": ("Recurrent PPO (GRU 64 reading the previous action), frequency + duration heads "
                         "(favbot/FAVbotDuration-v0), trained on the static scenario of the nominal robot "
                         "(configs/train/static_duration_gru.yaml): ppo-freq-duration with memory; greedy",
                         "static_duration_gru", []),
    "ppo-wide-duration": ("PPO, frequency + duration heads, trained on the benchmark's training task "
                          "favbot/Bench-Train-v0 (the star at any bearing, 20-90 cm: static, far, other side "
                          "and in view; configs/train/wide_duration.yaml); greedy", "wide_duration", []),
}
#: SB3 kinds: kind -> (description, train arguments); trained with favbot-rl train --algo ...,
#: shipped as the run's final model (an SB3 run keeps only its latest save, so no selection)
SB3_KINDS = {
    "ppo-sb3": ("Stable-Baselines3 PPO (CnnPolicy with SmallImageCNN, 32 envs), frequency + duration "
                "(favbot/Bench-Static-v0: the leaderboard's in-distribution task), 1 M env steps; greedy, "
                "its network run in JAX (favbot_rl.control.sb3_policy)",
                ["--algo", "ppo-sb3", "--env", "favbot/Bench-Static-v0", "--timesteps", "1000000"]),
}
VALIDATION = dict(episodes=300, seed=5000, scenario="static")
#: kinds validated on their training distribution (the policy's own env and scenario: for the
#: adaptive kinds shifted resonances, both floors, the tolerances; for ppo-wide-duration the star
#: at any bearing, 20-90 cm), not on the nominal robot's static scenario
VALIDATE_ON_TRAINING = ("ppo-adaptive", "ppo-randomised-duration", "ppo-wide-duration")
HELD_OUT = dict(episodes=1000, seed=1000, scenario="static")


def _brief(m: dict) -> dict:
    return {"success_rate": m["success_rate"]["mean"], "success_ci95": m["success_rate"]["ci95"],
            "mission_time_s": m["mission_time_s"]["mean"], "mission_time_ci95": m["mission_time_s"]["ci95"],
            "energy_j": m["energy_j"]["mean"], "cycles": m["cycles"]["mean"], "model": m["model"]}


def select(run: Path, last: int, on_training: bool = False) -> tuple[Path, list[dict]]:
    """The run's checkpoint to ship, and every candidate's validation numbers (``on_training``:
    on the run's own training distribution of robots and scenario)."""
    ckpts = sorted((run / "checkpoints").glob("ckpt_*.npz"))[-last:]
    ctrl, _ = policy_controller(ckpts[0])        # one compile: later checkpoints swap params only
    rows = []
    for ck in ckpts:
        c = ctrl._replace(params=load_policy(ck).params, name=f"policy:{ck.stem}")
        env = load_policy(ck).env_cfg
        m = evaluate(c, "set1", VALIDATION["episodes"], VALIDATION["seed"],
                     env.scenario if on_training else VALIDATION["scenario"], env)
        rows.append({"checkpoint": ck.stem, "success": m["success_rate"]["mean"],
                     "mission_time_s": m["mission_time_s"]["mean"]})
        print(f"  {ck.stem}: success {rows[-1]['success']:.3f}, time {rows[-1]['mission_time_s']:.1f} s", flush=True)
    return run / "checkpoints" / f"{pick(rows)['checkpoint']}.npz", rows


def pick(rows: list[dict], floor: float = 0.995) -> dict:
    """The rule of ``select``: of the rows with success >= ``floor`` (else of every row with
    the highest success), the one with the shortest mission time; the earliest on a tie."""
    top = max(r["success"] for r in rows)
    ok = [r for r in rows if r["success"] >= min(floor, top)]
    return min(ok, key=lambda r: r["mission_time_s"])


def sb3_learning_curve(run: Path) -> list[dict]:
    """The run's TensorBoard scalars (episode success, time; SB3's rollout means) by env step,
    about 100 rows evenly spaced, and the last."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    rows: dict[int, dict] = {}
    for f in sorted((run / "tb").rglob("events.out.tfevents.*")):
        acc = EventAccumulator(str(f))
        acc.Reload()
        for tag in ("episode/success", "episode/time_s", "rollout/ep_rew_mean", "time/fps"):
            if tag in acc.Tags()["scalars"]:
                for e in acc.Scalars(tag):
                    rows.setdefault(int(e.step), {"env_steps": int(e.step)})[tag] = float(e.value)
    out = [rows[k] for k in sorted(rows)]
    thin = out[::max(1, len(out) // 100)]
    if out and thin[-1] is not out[-1]:
        thin.append(out[-1])
    return thin


def ship_sb3(kind: str, seed: int, runs: Path) -> dict:
    from favbot_rl.agents.sb3_train import saved_config, verify_run
    from favbot_rl.control.sb3_policy import export_sb3_policy
    from favbot_rl.io import atomic_write_json

    description, extra = SB3_KINDS[kind]
    run = runs / f"{kind}-seed{seed}"
    target = int(extra[extra.index("--timesteps") + 1])
    done = saved_config(run) is not None and (run / "sb3" / "manifest.json").exists() \
        and verify_run(run)["step"] >= target
    if done:
        check_run_model(run, sb3=True)
    if not done:
        t0 = time.perf_counter()
        if cli(["train", *extra, "--seed", str(seed), "--out", str(run)]) != 0:
            raise SystemExit(f"training {run} failed")
        print(f"{kind} seed {seed}: trained in {time.perf_counter() - t0:.0f} s", flush=True)
    name = kind if seed == 0 else f"{kind}-seed{seed}"
    ctrl, pol = policy_controller(run)
    val = evaluate(ctrl, "set1", VALIDATION["episodes"], VALIDATION["seed"], VALIDATION["scenario"], pol.env_cfg)
    held = evaluate(ctrl, "set1", HELD_OUT["episodes"], HELD_OUT["seed"], HELD_OUT["scenario"], pol.env_cfg)
    set1 = evaluate("table", "set1", HELD_OUT["episodes"], HELD_OUT["seed"], HELD_OUT["scenario"])
    info = {"description": description, "kind": kind, "train_seed": seed, "model": held["model"],
            "trained_with": " ".join(["favbot-rl train", *extra, "--seed", str(seed), "--out RUN"]),
            "checkpoint": f"final ({pol.info['step']} env steps)",
            "checkpoint_selection": "none: the run's final model (an SB3 run keeps only its latest save)",
            "validation": [{"checkpoint": "final", "success": val["success_rate"]["mean"],
                            "mission_time_s": val["mission_time_s"]["mean"]}],
            "held_out_evaluation": {
                "command": f"favbot-rl evaluate --controller policy --policy {name} --episodes "
                           f"{HELD_OUT['episodes']} --seed {HELD_OUT['seed']} --scenario static --out OUT",
                **HELD_OUT, "policy": _brief(held), "set1_same_episodes": _brief(set1)}}
    out = export_sb3_policy(run, POLICY_ROOT / name, info)
    atomic_write_json(out / "learning_curve.json", {"rows": sb3_learning_curve(run)})
    print(f"shipped {name} ({pol.info['step']} steps): success {held['success_rate']['mean']:.3f}, "
          f"{held['mission_time_s']['mean']:.1f} s vs Set 1 {set1['mission_time_s']['mean']:.1f} s", flush=True)
    return info


def check_run_model(run: Path, sb3: bool = False) -> None:
    """A finished run is reused only if it trained on today's model (its ``metrics.json``, or
    for an SB3 run its ``model.json``, names it): otherwise the shipped policy would be one
    trained on another robot."""
    import json

    from favbot_rl.agents.sb3_train import run_model
    from favbot_rl.envs.config import load_env_config
    from favbot_rl.envs.core import robot_configs
    from favbot_rl.physics.dynamics import model_version

    trained = run_model(run) if sb3 else json.loads((run / "metrics.json").read_text()).get("model")
    today = model_version(*robot_configs(load_env_config(run / "env_config.yaml")))
    if trained != today:
        raise SystemExit(f"{run}: trained on the model {trained or '(none recorded)'}, today's is {today}: "
                         f"give another --runs to train afresh")


def ship(kind: str, seed: int, runs: Path, last: int) -> dict:
    if kind in SB3_KINDS:
        return ship_sb3(kind, seed, runs)
    description, config, extra = KINDS[kind]
    run = runs / f"{kind}-seed{seed}"
    train_cmd = ["train", "--config", config, "--seed", str(seed), "--out", str(run), *extra]
    if (run / "metrics.json").exists():
        check_run_model(run)
    else:
        t0 = time.perf_counter()
        if cli(train_cmd) != 0:
            raise SystemExit(f"training {run} failed")
        print(f"{kind} seed {seed}: trained in {time.perf_counter() - t0:.0f} s", flush=True)
    ckpt, candidates = select(run, last, kind in VALIDATE_ON_TRAINING)
    name = kind if seed == 0 else f"{kind}-seed{seed}"
    ctrl, pol = policy_controller(ckpt)
    held = evaluate(ctrl, "set1", HELD_OUT["episodes"], HELD_OUT["seed"], HELD_OUT["scenario"], pol.env_cfg)
    set1 = evaluate("table", "set1", HELD_OUT["episodes"], HELD_OUT["seed"], HELD_OUT["scenario"])
    info = {"description": description, "kind": kind, "train_seed": seed, "model": held["model"],
            "trained_with": " ".join(["favbot-rl train --config", config, "--seed", str(seed), "--out RUN", *extra]),
            "checkpoint": ckpt.stem,
            "checkpoint_selection": f"of the last {last} checkpoints, on {VALIDATION['episodes']} validation "
                                    f"episodes (seed {VALIDATION['seed']}"
                                    + (", the run's training distribution of robots and scenario"
                                       if kind in VALIDATE_ON_TRAINING else "")
                                    + "): success >= 0.995 (else the highest), "
                                    "then the shortest mission time",
            "validation": candidates,
            "held_out_evaluation": {
                "command": f"favbot-rl evaluate --controller policy --policy {name} --episodes "
                           f"{HELD_OUT['episodes']} --seed {HELD_OUT['seed']} --scenario static --out OUT",
                **HELD_OUT, "policy": _brief(held), "set1_same_episodes": _brief(set1)}}
    export_policy(ckpt, POLICY_ROOT / name, info)
    print(f"shipped {name} ({ckpt.stem}): success {held['success_rate']['mean']:.3f}, "
          f"{held['mission_time_s']['mean']:.1f} s vs Set 1 {set1['mission_time_s']['mean']:.1f} s", flush=True)
    return info


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    # the adaptive kinds are trained and shipped only when asked for: none meets issue 14's
    # targets yet (experiments/results/adaptive/results.md)
    ap.add_argument("--kinds", nargs="+", default=["ppo-freq", "ppo-freq-duration"],
                    choices=list(KINDS) + list(SB3_KINDS))
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--runs", default="runs/ship")
    ap.add_argument("--last", type=int, default=5)
    args = ap.parse_args(argv)
    for kind in args.kinds:
        for seed in args.seeds:
            ship(kind, seed, Path(args.runs), args.last)


if __name__ == "__main__":
    main()
