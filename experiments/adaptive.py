"""Issue 14: what adaptation to an unknown robot is worth, on held-out robots.

    JAX_PLATFORMS=cpu python experiments/adaptive.py --out experiments/results/adaptive
        [--episodes 1000] [--seed 1000] [--trials 16] [--jobs N]
        [--adaptive NAME|RUN ...] [--memoryless NAME|RUN ...] [--nominal NAME|RUN ...]
    JAX_PLATFORMS=cpu python experiments/adaptive.py --out DIR --known-scale-only   # add that row

Held-out robots (``ROBOTS``): every resonance x0.90 and x1.10 on glass, and the nominal robot on
Teflon, with the nominal robot for reference. The adaptive kinds were trained on resonance scales
drawn from U(0.85, 1.15) and on glass or Teflon (``configs/train/adaptive_duration.yaml``): the
scales 0.90 and 1.10 are inside that range but a draw hits them exactly with probability 0, and
every episode here is a new seed (the static scenario, seed ``--seed``). Teflon is a training
floor; its held-out robot is the nominal build.

Rows on each robot, same episodes (``analysis.benchmark``):

* ``set1`` (the paper's table) and ``tuned`` (the nominal robot's tuned table): no adaptation;
* ``tuned-scaled`` (shifted robots): the nominal tuned table with every frequency x the robot's
  resonance scale (``ActuationTable.resonance_scaled``), i.e. the scale told, not found: what a
  controller that identified the scale exactly could reach with the nominal table, no sweep;
* ``ppo-freq-duration-scaled`` (shifted robots): the nominal ``ppo-freq-duration`` policies with
  every frequency x the robot's scale (``control.rescale``), the scale told, the same ceiling for
  the best learned kind;
* ``own-sweep``: the table ``make-table``'s rule picks from that robot's own sweep
  (``favbot-rl sweep --set ...``, ``--trials`` trials per frequency, seed 77): the paper's manual
  procedure. Its cost in robot time, 100 frequencies x trials x 6.67 s of driving, is reported
  beside the mission times;
* learned kinds, each its policies (one per training seed): ``--adaptive`` (memory, trained over
  robots), ``--memoryless`` (no memory, the same randomisation: is it memory or randomisation
  that helps?) and ``--nominal`` (the best kind trained on the nominal robot only).

Writes ``tables/<robot>.yaml`` and ``sweeps/<robot>/`` (the own-sweep tables and the sweeps they
came from), ``<robot>/leaderboard.*`` (``favbot-rl benchmark``'s files, one test set each),
``results.json`` and ``results.md`` (the rows and the issue's checks: success >= 0.95 on the
shifted robots and Teflon, mission time within 1.3x that of the own-sweep table, and on the
nominal robot mission time within 15 % of the best non-adaptive learned kind, success no lower).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from favbot_rl.analysis.benchmark import (BenchmarkConfig, ControllerSpec, LearnedSpec, TestSet,
                                          run_benchmark)
from favbot_rl.analysis.characterise import SweepSettings
from favbot_rl.cli.sweep import sweep_robot
from favbot_rl.physics.dynamics import model_version

#: held-out robot -> its ``KEY=VALUE`` overrides of the static task
ROBOTS = {"nominal": (), "f0_-10": ("robot.f0_scale=0.90",), "f0_+10": ("robot.f0_scale=1.10",),
          "teflon": ("robot.substrate=teflon",)}
SWEEP_SEED = 77


def sweep_is_current(sweep_dir: Path, sets: tuple[str, ...], trials: int) -> bool:
    """Whether ``sweep_dir`` holds a sweep of today's robot with these overrides: it names the
    model the same ``favbot-rl sweep --set`` would run on now (``dynamics.model_version``), with
    ``trials`` trials and the seed ``SWEEP_SEED``. One made on another model (a refit, a dynamics
    revision), or naming none, is not reused."""
    path = sweep_dir / "sweep.json"
    if not path.is_file():
        return False
    meta = json.loads(path.read_text())
    return (meta.get("model") == model_version(sweep_robot("favbot", list(sets)))
            and meta.get("trials") == trials and meta.get("seed") == SWEEP_SEED)


def own_sweep_table(name: str, sets: tuple[str, ...], out: Path, trials: int) -> Path:
    """The robot's own sweep (``favbot-rl sweep --set``) and the table ``make-table`` makes of it.
    Both are reused only while the sweep is current (``sweep_is_current``); otherwise the sweep
    is rerun and the table made afresh from it."""
    from favbot_rl.cli import main as cli

    sweep_dir, table = out / "sweeps" / name, out / "tables" / f"{name}.yaml"
    if not sweep_is_current(sweep_dir, sets, trials):
        table.unlink(missing_ok=True)   # made from the old sweep
        argv = ["sweep", "--out", str(sweep_dir), "--trials", str(trials), "--seed", str(SWEEP_SEED), "--no-plots"]
        for s in sets:
            argv += ["--set", s]
        if cli(argv) != 0:
            raise SystemExit(f"sweep of {name} failed")
    if not table.exists():
        if cli(["make-table", "--sweep", str(sweep_dir / "sweep.json"), "--out", str(table)]) != 0:
            raise SystemExit(f"make-table for {name} failed")
    return table


def robot_scale(sets: tuple[str, ...]) -> float | None:
    """The ``robot.f0_scale`` of a held-out robot's overrides (None: the nominal resonances)."""
    vals = [float(x.split("=", 1)[1]) for x in sets if x.startswith("robot.f0_scale=")]
    return vals[0] if vals else None


def known_scale_table(name: str, sets: tuple[str, ...], out: Path) -> Path | None:
    """``tables/<robot>-tuned-scaled.yaml``: the tuned table x the robot's resonance scale."""
    import yaml

    from favbot_rl.actuation import load_table
    from favbot_rl.io import atomic_write_text

    scale = robot_scale(sets)
    if scale is None:
        return None
    path = out / "tables" / f"{name}-tuned-scaled.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, f"# The tuned table with every frequency x {scale:g} (experiments/adaptive.py: "
                            "the robot's resonance scale told)\n"
                      + yaml.safe_dump(load_table("tuned").resonance_scaled(scale).to_dict(), sort_keys=False))
    return path


def known_scale_learned(nominal: list[str], sets: tuple[str, ...]) -> tuple:
    """The nominal policies driven with every frequency x the robot's resonance scale (the scale
    told: ``control.rescale``), as one learned row; () for a robot of nominal resonances."""
    scale = robot_scale(sets)
    if scale is None or not nominal:
        return ()
    return (LearnedSpec("ppo-freq-duration-scaled", tuple(nominal), freq_scale=scale),)


def _insert_row(rows: list[dict], row: dict, after: str = "tuned") -> list[dict]:
    """``rows`` with ``row`` in place of a row of its name, else after ``after``."""
    rows = [r for r in rows if r["controller"] != row["controller"]]
    i = next((j + 1 for j, r in enumerate(rows) if r["controller"] == after), len(rows))
    return rows[:i] + [row] + rows[i:]


def turns_by_scale(scales=(0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15)) -> dict:
    """Noise-free, 1 kHz grid: each resonance scale's fastest clockwise turn and fastest
    frequency, and the best worst-case clockwise turn rate over all the scales (is there one
    frequency that turns every robot of the training range?)."""
    import numpy as np

    from favbot_rl.analysis.characterise import continuous_response
    from favbot_rl.envs.overrides import derived_robot

    per, omegas = [], []
    for sc in scales:
        rec = [r for r in continuous_response(derived_robot("favbot", {"f0_scale": sc}), 1.0)
               if abs(r["freq_khz"] - round(r["freq_khz"])) < 1e-6]
        w = np.array([r["omega"] for r in rec])
        v = np.array([r["v"] for r in rec])
        f = np.array([int(round(r["freq_khz"])) for r in rec])
        omegas.append(w)
        per.append({"f0_scale": sc, "fastest_cw_khz": int(f[np.argmin(w)]), "cw_rad_s": float(-w.min()),
                    "fastest_khz": int(f[np.argmax(v)]), "v_cm_s": float(v.max())})
    worst_cw = (-np.array(omegas)).min(axis=0)          # per frequency: the slowest CW rate over scales
    return {"per_scale": per, "best_worst_case_cw_rad_s": float(max(worst_cw.max(), 0.0)),
            "at_khz": int(f[np.argmax(worst_cw)])}


def _row(rows: list[dict], controller: str) -> dict | None:
    return next((r for r in rows if r["controller"] == controller), None)


def checks(results: dict, adaptive: str, nominal_kind: str | None) -> list[dict]:
    """The issue's must-shows, each with the numbers it compares."""
    out = []
    for robot in ("f0_-10", "f0_+10", "teflon"):
        rows = results[robot]["rows"]
        a, own = _row(rows, adaptive), _row(rows, "own-sweep")
        if a is None:
            continue
        out.append({"robot": robot, "check": "success >= 0.95", "value": a["success"]["mean"],
                    "ci95": a["success"]["ci95"], "passed": a["success"]["mean"] >= 0.95})
        # failure-aware (issue 13): over successes alone a policy that succeeds only on its easy
        # episodes would pass with a short mission time
        t, t_own = a["time_with_failures_s"]["mean"], own["time_with_failures_s"]["mean"] if own else None
        ratio = t / t_own if t is not None and t_own else None
        out.append({"robot": robot, "check": "time with failures <= 1.3 x own-sweep table's", "value": ratio,
                    "times_s": [t, t_own], "passed": ratio is not None and ratio <= 1.3})
    rows = results["nominal"]["rows"]
    a, n = _row(rows, adaptive), _row(rows, nominal_kind) if nominal_kind else None
    if a is not None and n is not None:
        t, tn = a["time_with_failures_s"]["mean"], n["time_with_failures_s"]["mean"]
        ratio = t / tn if t is not None and tn else None
        out.append({"robot": "nominal", "check": f"time with failures <= 1.15 x {nominal_kind}'s", "value": ratio,
                    "times_s": [t, tn], "passed": ratio is not None and ratio <= 1.15})
        hi = a["success"]["ci95"][1] if a["success"]["ci95"][1] is not None else a["success"]["mean"]
        lo = n["success"]["ci95"][0] if n["success"]["ci95"][0] is not None else n["success"]["mean"]
        out.append({"robot": "nominal", "check": f"success no lower than {nominal_kind}'s (CIs overlap)",
                    "value": [a["success"]["mean"], n["success"]["mean"]], "passed": hi >= lo})
    return out


def _fmt(stat: dict, digits: int) -> str:
    if stat["mean"] is None:
        return "n/a"
    lo, hi = stat["ci95"]
    return f"{stat['mean']:.{digits}f}" + ("" if lo is None else f" [{lo:.{digits}f}, {hi:.{digits}f}]")


def markdown(results: dict, meta: dict, check_rows: list[dict]) -> str:
    lines = [f"# Adaptation on held-out robots: {meta['episodes']} episodes per row, seed {meta['seed']}", "",
             f"Model `{meta['model']}`. Static scenario. Success with a Wilson 95 % CI (learned kinds: mean "
             "over training seeds, Student-t 95 % CI across seeds); mission time over successes; time with "
             "failures counted at the 300 s limit. `own-sweep`: the table make-table makes from the robot's "
             f"own {meta['trials']}-trial sweep, which costs {meta['sweep_cost_h']:.2f} h of driving "
             "(100 frequencies x trials x 6.67 s) before the first mission. `tuned-scaled`: the nominal "
             "tuned table with every frequency x the robot's resonance scale, the scale told (no sweep, no "
             "identification): the ceiling of a controller that finds the scale and keeps the nominal table; "
             "`ppo-freq-duration-scaled`: the nominal policies with their frequencies x the scale, likewise.", ""]
    for robot, res in results.items():
        lines += [f"## {robot} (`{' '.join(ROBOTS[robot]) or 'nominal'}`)", "",
                  "| controller | kind | seeds | success | mission time (s) | time with failures (s) |",
                  "|---|---|---|---|---|---|"]
        for r in res["rows"]:
            lines.append(f"| {r['controller']} | {r['kind']} | {','.join(map(str, r['seeds'])) or '-'} | "
                         f"{_fmt(r['success'], 3)} | {_fmt(r['mission_time_s'], 1)} | "
                         f"{_fmt(r['time_with_failures_s'], 1)} |")
        if robot != "nominal":
            lines.append(f"\nOwn-sweep table: {res['own_table']}")
        lines.append("")
    lines += ["## The issue's checks", "", "| robot | check | value | passed |", "|---|---|---|---|"]
    for c in check_rows:
        v = c["value"]
        v = "n/a" if v is None else (", ".join(f"{x:.3f}" for x in v) if isinstance(v, list) else f"{v:.3f}")
        lines.append(f"| {c['robot']} | {c['check']} | {v} | {'yes' if c['passed'] else 'NO'} |")
    tb = meta.get("turns")
    if tb:
        lines += ["", "## One frequency for every robot? (noise-free, 1 kHz grid)", "",
                  "| resonance scale | fastest clockwise turn | rate (rad/s) | fastest forward | v (cm/s) |",
                  "|---|---|---|---|---|"]
        lines += [f"| {r['f0_scale']:.2f} | {r['fastest_cw_khz']} kHz | {r['cw_rad_s']:.3f} | "
                  f"{r['fastest_khz']} kHz | {r['v_cm_s']:.2f} |" for r in tb["per_scale"]]
        lines += ["", f"The best clockwise rate that one frequency gives every scale: "
                      f"{tb['best_worst_case_cw_rad_s']:.3f} rad/s."]
    ep = meta.get("episode")
    if ep:
        lines += ["", f"## One episode ({ep['policy']} on the -10 % robot: `episode.png`)", "",
                  f"Episode {ep['episode']} of seed {meta['seed']}: {'success' if ep['success'] else 'failure'} "
                  f"at {ep['time_s']:.0f} s in {ep['cycles']} cycles; "
                  + ("the star never in view" if ep["first_in_view_cycle"] is None
                     else f"the star first in view at cycle {ep['first_in_view_cycle']}")
                  + f". Frequencies (kHz) per cycle: {ep['freq_khz']}; durations (s): "
                  f"{ep['duration_s']}."]
    lines += ["", "Regenerate: `" + meta["command"] + "`"]
    if meta.get("known_scale_command"):
        lines += ["", "The `tuned-scaled` rows: `" + meta["known_scale_command"] + "`"]
    lines.append("")
    return "\n".join(lines)


def rewrite_report(out: Path, data: dict, what: str) -> None:
    """``OUT/results.json`` and ``results.md`` again from ``data``, the checks recomputed."""
    from favbot_rl.io import atomic_write_json, atomic_write_text

    nominal = next((r["controller"] for r in data["results"].get("nominal", {}).get("rows", [])
                    if r["controller"] == "ppo-freq-duration"), None)
    data["checks"] = checks(data["results"], "ppo-adaptive", nominal)
    atomic_write_json(out / "results.json", data)
    atomic_write_text(out / "results.md", markdown(data["results"], data["meta"], data["checks"]))
    print(f"-> {out}/results.md ({what})")


def episode_figure(policy: str, sets: tuple[str, ...], path: Path, episodes: int = 16, seed: int = 1000) -> dict:
    """One episode of ``policy`` on the robot of ``sets``: the frequency and duration chosen per
    cycle, the heading, the star's bearing in the 60 deg view, and the path. The episode shown
    is the first successful one of ``episodes`` (seed ``seed``), else the first. Returns a
    summary of that episode (frequencies per cycle, the cycle the star first came into view)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from favbot_rl.analysis.benchmark import test_set_env
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.control.learned import policy_controller

    ctrl, pol = policy_controller(policy)
    env = test_set_env(TestSet("figure", "static", sets), path.parent / "derived", interface=pol.env_cfg)
    m, ro = evaluate(ctrl, "set1", episodes, seed, env.scenario, env, return_rollout=True)
    ok = np.flatnonzero(ro.success)
    i = int(ok[0]) if ok.size else 0
    n = int(ro.cycles[i])
    t, pose, tgt = ro.time_s[i, :n + 1], ro.pose[i, :n + 1], ro.target[i, :n + 1]
    bearing = np.rad2deg(np.angle(np.exp(1j * (np.arctan2(tgt[:, 1] - pose[:, 1], tgt[:, 0] - pose[:, 0])
                                                - pose[:, 2]))))
    in_view = np.abs(bearing) <= 30.0
    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    a = ax[0, 0]
    a.bar(t[:-1], ro.freq_khz[i, :n], width=np.maximum(ro.duration_s[i, :n], 0.3), align="edge",
          color=np.where(in_view[:-1], "tab:orange", "tab:blue"))
    a.set(xlabel="mission time (s)", ylabel="frequency (kHz)",
          title="frequency per cycle (bar width: duration; orange: star in view)")
    a = ax[0, 1]
    a.plot(t, np.rad2deg(np.unwrap(pose[:, 2])), ".-")
    a.set(xlabel="mission time (s)", ylabel="heading (deg, unwrapped)", title="heading")
    a = ax[1, 0]
    a.plot(t, bearing, ".-")
    a.axhspan(-30, 30, color="tab:orange", alpha=0.15, label="in the 60 deg view")
    a.set(xlabel="mission time (s)", ylabel="star bearing (deg)", title="the star relative to the heading")
    a.legend(loc="lower right")
    a = ax[1, 1]
    a.plot(pose[:, 0], pose[:, 1], ".-", label="robot")
    a.scatter([tgt[-1, 0]], [tgt[-1, 1]], marker="*", s=250, c="k", label="star")
    a.set_aspect("equal")
    a.set(xlabel="x (cm)", ylabel="y (cm)", title="path")
    a.legend()
    fig.suptitle(f"{pol.name} on {' '.join(sets) or 'the nominal robot'}: episode {i} of seed {seed} "
                 f"({'success' if ro.success[i] else 'failure'} at {t[-1]:.0f} s, {n} cycles)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    first = int(np.argmax(in_view)) if in_view.any() else None
    return {"policy": pol.name, "robot": list(sets), "episode": i, "success": bool(ro.success[i]),
            "time_s": float(t[-1]), "cycles": n, "first_in_view_cycle": first,
            "freq_khz": [int(f) for f in ro.freq_khz[i, :n]], "duration_s": [round(float(d), 2) for d in ro.duration_s[i, :n]],
            "success_of_the_batch": float(m["success_rate"]["mean"]), "figure": str(path)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("experiments/results/adaptive"))
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--trials", type=int, default=16, help="trials per frequency of each own sweep")
    ap.add_argument("--adaptive", nargs="+", default=["ppo-adaptive", "ppo-adaptive-seed1", "ppo-adaptive-seed2"])
    ap.add_argument("--memoryless", nargs="*", default=["ppo-randomised-duration"])
    ap.add_argument("--nominal", nargs="*", default=["ppo-freq-duration", "ppo-freq-duration-seed1",
                                                     "ppo-freq-duration-seed2"])
    ap.add_argument("--robots", nargs="+", default=list(ROBOTS), choices=list(ROBOTS))
    ap.add_argument("--jobs", type=int, default=1, help="worker processes per robot (favbot-rl benchmark --jobs)")
    ap.add_argument("--figure-only", action="store_true", help="only the episode figure (episode.png)")
    ap.add_argument("--known-scale-only", action="store_true",
                    help="only evaluate the tuned-scaled and ppo-freq-duration-scaled rows on the shifted robots "
                         "and merge them into "
                         "OUT/results.json (the other rows are kept)")
    ap.add_argument("--report-only", action="store_true",
                    help="only rewrite results.md and the checks from OUT/results.json (no evaluation)")
    args = ap.parse_args(argv)
    if args.report_only:
        data = json.loads((args.out / "results.json").read_text())
        data["meta"].setdefault("turns", turns_by_scale())
        rewrite_report(args.out, data, "report only")
        return 0
    if args.known_scale_only:
        data = json.loads((args.out / "results.json").read_text())
        for robot in args.robots:
            table = known_scale_table(robot, ROBOTS[robot], args.out)
            if table is None or robot not in data["results"]:
                continue
            cfg = BenchmarkConfig(episodes=data["meta"]["episodes"], seed=data["meta"]["seed"],
                                  test_sets=(TestSet(robot, "static", ROBOTS[robot]),),
                                  controllers=(ControllerSpec("tuned-scaled", "tuned_table", "table", str(table)),),
                                  learned=known_scale_learned(args.nominal, ROBOTS[robot]),
                                  shipped_policies=False, ensemble=False)
            res = run_benchmark(cfg, args.out / "known_scale" / robot, jobs=args.jobs,
                                progress=lambda s: print(s, flush=True),
                                command="python experiments/adaptive.py " + " ".join(sys.argv[1:]))
            rows = data["results"][robot]["rows"]
            for row in res["rows"]:
                rows = _insert_row(rows, row, after="tuned" if row["kind"] != "learned" else "ppo-freq-duration")
            data["results"][robot]["rows"] = rows
        data["meta"]["known_scale_command"] = "JAX_PLATFORMS=cpu python experiments/adaptive.py " + " ".join(sys.argv[1:])
        rewrite_report(args.out, data, "scale-told rows merged")
        return 0
    if args.figure_only:
        ep = episode_figure(args.adaptive[0], ROBOTS["f0_-10"], args.out / "episode.png", seed=args.seed)
        print(json.dumps(ep))
        return 0

    learned = [LearnedSpec("ppo-adaptive", tuple(args.adaptive))]
    if args.memoryless:
        learned.append(LearnedSpec("ppo-randomised-duration", tuple(args.memoryless)))
    if args.nominal:
        learned.append(LearnedSpec("ppo-freq-duration", tuple(args.nominal)))
    t0 = time.perf_counter()
    results = {}
    for robot in args.robots:
        sets = ROBOTS[robot]
        fixed = [ControllerSpec("set1", "paper_table", "table", "set1"),
                 ControllerSpec("tuned", "tuned_table", "table", "tuned")]
        own = None
        if robot != "nominal":
            own = own_sweep_table(robot, sets, args.out, args.trials)
            fixed.append(ControllerSpec("own-sweep", "sweep_table", "table", str(own)))
        known = known_scale_table(robot, sets, args.out)
        if known is not None:
            fixed.insert(2, ControllerSpec("tuned-scaled", "tuned_table", "table", str(known)))
        cfg = BenchmarkConfig(episodes=args.episodes, seed=args.seed, test_sets=(TestSet(robot, "static", sets),),
                              controllers=tuple(fixed),
                              learned=tuple(learned) + known_scale_learned(args.nominal, sets), shipped_policies=False,
                              ensemble=False)
        t = time.perf_counter()
        res = run_benchmark(cfg, args.out / robot, jobs=args.jobs, progress=lambda s: print(s, flush=True),
                            command="python experiments/adaptive.py " + " ".join(sys.argv[1:]))
        own_txt = None
        if own is not None:
            from favbot_rl.actuation import load_table
            own_txt = ", ".join(f"{m.upper()} {v['freq_khz']} kHz / {v['duration_s']:g} s"
                                for m, v in load_table(str(own)).to_dict().items())
        results[robot] = {"rows": res["rows"], "own_table": own_txt, "wall_s": time.perf_counter() - t}
        print(f"{robot}: {time.perf_counter() - t:.0f} s", flush=True)
    from favbot_rl.physics.params import load_robot
    settings = SweepSettings()
    meta = {"episodes": args.episodes, "seed": args.seed, "trials": args.trials, "robots": {r: list(ROBOTS[r]) for r in args.robots},
            "sweep_cost_h": 100 * args.trials * settings.duration_s / 3600.0,
            "policies": {k.name: list(k.policies) for k in learned}, "model": model_version(load_robot("favbot")),
            "wall_s": time.perf_counter() - t0,
            "command": "JAX_PLATFORMS=cpu python experiments/adaptive.py " + " ".join(sys.argv[1:])}
    meta["turns"] = turns_by_scale()
    meta["episode"] = episode_figure(args.adaptive[0], ROBOTS["f0_-10"], args.out / "episode.png", seed=args.seed)
    rewrite_report(args.out, {"meta": meta, "results": results}, f"{meta['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
