"""The paper's closed-loop experiments (Sec. V, Fig. 7, 9, 10) in the simulator.

    python experiments/paper_experiments.py [--episodes 1000] [--seed 0] [--out experiments/results]

Writes (small files only) ``OUT/paper.json`` (every measured number), ``OUT/paper.md`` (the
summary, generated from those numbers), ``fig10a_static_set1.png``, ``fig10b_static_set2.png``,
``fig10c_moving.png``, ``fig9_actuation_signal.png``, ``fig7_scouting.png`` and
``episode_static_set1.gif``.

1. Static star, out of view (``configs/scenario/static.yaml``), Set 1 and Set 2 on the same
   worlds (same seed), CNN + table and oracle + table.
2. Over-correction: turn reversals per episode, Set 2 - Set 1, paired by world.
3. Moving target re-placed at three locations (``configs/scenario/moving.yaml``).
4. Scouting: 58 and 59 kHz alternated open loop, heading sweeps while x, y barely move.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.actuation import Mode, load_table
from favbot_rl.analysis.evaluate import episode_stats, evaluate
from favbot_rl.analysis.plots import episode as episode_plots
from favbot_rl.analysis.stats import mean_ci
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.io import atomic_write_json, atomic_write_text
from favbot_rl.physics import dynamics, model

ROOT = Path(__file__).resolve().parent


def scouting_trace(seed: int = 0, segment_s: float = 3.0, segments: int = 8, dt: float = 0.1):
    """Open loop 58, 59, 58, ... kHz on the nominal robot, pose every ``dt`` s (no vision
    pauses): (time (T,), pose (T, 3), freq (T,))."""
    env = FavbotEnv(EnvConfig())
    sim = env.reset_sim(jax.random.PRNGKey(seed))
    robot = env.nominal
    per = int(round(segment_s / dt))
    freq = np.repeat(np.array([58.0 if s % 2 == 0 else 59.0 for s in range(segments)]), per)
    start = np.arange(len(freq)) % per == 0                     # each segment is one actuation
    ns0 = dynamics.init_noise(jax.random.PRNGKey(seed + 1), robot)

    @jax.jit
    def run(key):
        draws = dynamics.draw(key, len(freq), dynamics.FRAME_KICK_SLOTS)
        _, _, poses, _ = dynamics.integrate(jnp.zeros(3), ns0, jnp.asarray(freq), dt, jnp.asarray(start),
                                            robot, model.derive(robot), draws)
        return poses
    poses = np.concatenate([np.zeros((1, 3)), np.asarray(run(sim.key))])
    t = dt * np.arange(len(poses))
    return t, poses, np.concatenate([freq[:1], freq])


def _paired(a, b) -> dict:
    d = np.asarray(b, np.float64) - np.asarray(a, np.float64)
    out = mean_ci(d)
    out.update(more=int((d > 0).sum()), fewer=int((d < 0).sum()), same=int((d == 0).sum()))
    return out


def _turn_per_cycle(ro) -> dict:
    """Mean heading change (deg, CCW +) of one cycle of each mode, measured in a rollout."""
    d = np.diff(ro.pose[:, :, 2], axis=1)
    d = np.degrees(np.arctan2(np.sin(d), np.cos(d)))
    return {m.name: float(d[ro.modes == m].mean()) if (ro.modes == m).any() else None
            for m in (Mode.LEFT, Mode.RIGHT, Mode.STRAIGHT, Mode.SEARCH)}


def _pick(ro, want_initial_search: int = 4, count: int = 3) -> list[int]:
    """Successful episodes, those with ``want_initial_search`` SEARCH cycles first."""
    st = episode_stats(ro)
    ok = np.flatnonzero(st["success"])
    order = sorted(ok, key=lambda i: (abs(int(st["initial_search_cycles"][i]) - want_initial_search), i))
    return [int(i) for i in order[:count]] or [0]


def _f(stat, d=1):
    if stat["mean"] is None:
        return "n/a"
    lo, hi = stat["ci95"]
    return f"{stat['mean']:.{d}f}" + ("" if lo is None else f" [{lo:.{d}f}, {hi:.{d}f}]")


def _vs(a: dict, b: dict) -> str:
    """How statistic ``a`` compares with ``b``: by their 95 % CIs, not by their means alone."""
    (alo, ahi), (blo, bhi) = a["ci95"], b["ci95"]
    if None in (alo, ahi, blo, bhi) or (alo <= bhi and blo <= ahi):
        return "level with (CIs overlap)"
    return "above" if a["mean"] > b["mean"] else "below"


def _overcorrection_verdict(s1: dict, s2: dict) -> str:
    """The closing sentence of Experiment 2, from Set 2's success and SEARCH cycles against
    Set 1's (by their CIs): what the over-correction costs on this model, if anything."""
    fails_more = _vs(s2["success_rate"], s1["success_rate"]) == "below"
    searches_more = _vs(s2["search_cycles"], s1["search_cycles"]) == "above"
    if fails_more and searches_more:
        return ("So the over-correction costs Set 2 the star more often: it succeeds less and "
                "searches more, the paper's risk of oscillation and missed detection.")
    if fails_more:
        return ("So the over-correction costs Set 2 success (the paper's risk of oscillation), "
                "though not through more SEARCH cycles.")
    if searches_more:
        return ("So the over-correction makes Set 2 lose the star more often (more SEARCH "
                "cycles), without a measurable cost in success.")
    return ("So the over-correction shows in the reversals, but on this model it does not make "
            "Set 2 lose the star more often or succeed less than Set 1.")


def write_summary(res: dict, out: Path) -> None:
    rows = []
    for scen in ("static", "moving"):
        for key, m in res[scen].items():
            sr = m["success_rate"]
            rows.append(f"| {scen} | {key.replace('_', ' + ')} | {sr['mean']:.3f} "
                        f"[{sr['ci95'][0]:.3f}, {sr['ci95'][1]:.3f}] | {_f(m['mission_time_s'])} | "
                        f"{_f(m['energy_j'])} | {_f(m['cycles'])} | {_f(m['search_cycles'])} | "
                        f"{_f(m['initial_search_cycles'])} | {_f(m['turn_reversals_per_episode'], 2)} | "
                        f"{_f(m['final_distance_cm'])} | {_f(m['placements_reached'], 2)} |")
    ov = res["overcorrection"]
    tab, ora = ov["table"], ov["oracle"]
    sc = res["scouting"]
    tpc = res["turn_per_cycle_deg"]
    s1 = res["static"]["table_set1"]
    s2 = res["static"]["table_set2"]
    shows = tab["mean"] > 0 and tab["ci95"][0] is not None and tab["ci95"][0] > 0
    text = f"""# The paper's closed-loop experiments, measured in the simulator

Generated by `experiments/paper_experiments.py --episodes {res['episodes']} --seed {res['seed']}`
({res['wall_s']:.0f} s on this machine, compile included), on the model
`{s1['model']}`; every number below is read from `paper.json`, written by the same run. `table` = the shipped CNN's class of the 30x40 frame
-> mode -> Table II setting (the paper's controller); `oracle` = the true class of the true pose
(same table), which separates vision errors from actuation errors. 95 % CIs in brackets:
Wilson for the success rate, Student-t of the mean otherwise (mission time over successful
episodes only). Time limit {res['env']['max_time_s']:.0f} s of mission time, success radius
{res['env']['success_radius_cm']:.0f} cm, vision pause {res['env']['vision_s']} s per cycle.

Scenarios: **static** = the star 20-60 cm away, out of view on the clockwise side (bearing
-120..-40 deg), so the robot first SEARCHes (57 kHz, clockwise), as in the paper's run with 4
SEARCH cycles before the star was seen. **moving** = the star starts in view 20-40 cm away and
is re-placed twice, every 60 s, 15-35 cm from its last spot (three locations, Fig. 10c);
success = reaching the third placement, `placements reached` = the fraction of the three
placements reached while active. Same seed = same worlds for every row of a scenario.

| scenario | controller + table | success rate | mission time (s) | energy (J) | cycles | SEARCH cycles | initial SEARCH cycles | turn reversals / episode | final distance (cm) | placements reached |
|---|---|---|---|---|---|---|---|---|---|---|
{chr(10).join(rows)}

## Experiment 1: static star, Set 1
The CNN + Set 1 robot searches first ({_f(s1['initial_search_cycles'])} SEARCH cycles before
its first other mode; the paper's run: 4), then reaches the star in
{100 * s1['success_rate']['mean']:.1f} % of episodes, in {_f(s1['mission_time_s'])} s.

## Experiment 2: Set 2 over-corrects
Turn reversals (LEFT directly followed by RIGHT or RIGHT by LEFT) per episode, Set 2 minus Set 1
on the same worlds: CNN {_f(tab, 2)} (Set 2 more in {tab['more']}, fewer in {tab['fewer']},
equal in {tab['same']} of {res['episodes']} episodes); oracle {_f(ora, 2)}.
{"The simulator shows the paper's over-correction" if shows else "The simulator does NOT show a clear over-correction"}:
measured mean heading change per cycle (CCW +), Set 2 LEFT {tpc['set2']['LEFT']:+.1f} deg and RIGHT
{tpc['set2']['RIGHT']:+.1f} deg, against Set 1 LEFT {tpc['set1']['LEFT']:+.1f} deg and RIGHT
{tpc['set1']['RIGHT']:+.1f} deg (SEARCH {tpc['set1']['SEARCH']:+.1f} deg). A side third of the 60 deg
view is 20 deg wide, so a Set 2 turn can carry the star from one side third across to the
other, while a Set 1 turn only nudges it. Against Set 1 on the same worlds, Set 2's success is
{_vs(s2['success_rate'], s1['success_rate'])} Set 1's ({_f(s2['success_rate'], 3)} vs {_f(s1['success_rate'], 3)}),
its mission time {_vs(s2['mission_time_s'], s1['mission_time_s'])} ({_f(s2['mission_time_s'])} vs {_f(s1['mission_time_s'])} s)
and its SEARCH cycles {_vs(s2['search_cycles'], s1['search_cycles'])} ({_f(s2['search_cycles'])} vs {_f(s1['search_cycles'])}).
{_overcorrection_verdict(s1, s2)}

## Experiment 3: moving target
See the moving rows above and `fig10c_moving.png`.

## Scouting (Fig. 7)
Alternating 58 and 59 kHz every {sc['segment_s']:.0f} s for {sc['duration_s']:.0f} s (open loop,
nominal robot): the heading sweeps over a {sc['heading_range_deg']:.0f} deg range (mean
{sc['heading_rate_58_deg_s']:.1f} deg/s at 58 kHz, {sc['heading_rate_59_deg_s']:.1f} deg/s at
59 kHz) while the centre stays within {sc['max_excursion_cm']:.1f} cm of its start.

## Figures
- `fig10a_static_set1.png`, `fig10b_static_set2.png`: top-down paths, a heading mark per
  cycle coloured by the mode driven (same worlds in both figures).
- `fig10c_moving.png`: a moving-target episode (numbers = order of the star placements).
- `fig9_actuation_signal.png`: drive frequency blocks with the vision gaps, Set 2 episode.
- `fig7_scouting.png`: the 58/59 kHz alternation.
- `episode_static_set1.gif`: one Set 1 episode, top-down with the robot's camera frame.
"""
    atomic_write_text(out / "paper.md", text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--plot-episodes", type=int, default=16, help="episodes of the recorded runs")
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    ap.add_argument("--summary-only", action="store_true",
                    help="rewrite OUT/paper.md from OUT/paper.json without running anything")
    args = ap.parse_args()
    if args.summary_only:
        src = args.out / "paper.json"
        if not src.is_file():
            raise SystemExit(f"--summary-only: {src} does not exist; run without --summary-only first")
        write_summary(json.loads(src.read_text()), args.out)
        print(f"wrote {args.out / 'paper.md'} from {src}")
        return
    t0 = time.perf_counter()
    env_cfg = EnvConfig()
    res = {"episodes": args.episodes, "seed": args.seed,
           "env": {"max_time_s": env_cfg.max_time_s, "success_radius_cm": env_cfg.success_radius_cm,
                   "vision_s": env_cfg.vision_s},
           "tables": {s: load_table(s).to_dict() for s in ("set1", "set2")}}

    # ---------------------------------------------------------- STATIC AND MOVING
    rollouts = {}
    for scen in ("static", "moving"):
        res[scen] = {}
        for ctrl in ("table", "oracle"):
            for tab in ("set1", "set2"):
                m, ro = evaluate(ctrl, tab, args.episodes, args.seed, scen, env_cfg, return_rollout=True)
                res[scen][f"{ctrl}_{tab}"] = m
                rollouts[scen, ctrl, tab] = ro
                print(f"{scen:7s} {ctrl:6s} {tab}: success {m['success_rate']['mean']:.3f}, "
                      f"reversals {m['turn_reversals_per_episode']['mean']:.2f}", flush=True)
    res["overcorrection"] = {
        ctrl: _paired(episode_stats(rollouts["static", ctrl, "set1"])["turn_reversals"],
                      episode_stats(rollouts["static", ctrl, "set2"])["turn_reversals"])
        for ctrl in ("table", "oracle")}
    res["turn_per_cycle_deg"] = {tab: _turn_per_cycle(rollouts["static", "table", tab])
                                 for tab in ("set1", "set2")}
    del rollouts

    # ---------------------------------------------------------- FIGURES
    out = args.out
    n = args.plot_episodes
    _, r1 = evaluate("table", "set1", n, args.seed, "static", env_cfg, return_rollout=True, record_frames=True)
    _, r2 = evaluate("table", "set2", n, args.seed, "static", env_cfg, return_rollout=True, record_frames=True)
    _, rm = evaluate("table", "set1", n, args.seed, "moving", env_cfg, return_rollout=True)
    picks = _pick(r1)
    episode_plots.plot_trajectories(r1, picks, out / "fig10a_static_set1.png",
                                    suptitle="static star, Set 1 (CNN + table)")
    episode_plots.plot_trajectories(r2, picks, out / "fig10b_static_set2.png",
                                    suptitle="static star, Set 2 (CNN + table), same worlds")
    st_m = episode_stats(rm)
    mv = int(np.argmax(st_m["placements_reached"] + 0.01 * st_m["success"]))
    episode_plots.plot_trajectories(rm, [mv], out / "fig10c_moving.png",
                                    suptitle="moving target, 3 placements, Set 1 (CNN + table)")
    st2 = episode_stats(r2)
    rev2 = st2["turn_reversals"]
    # a reached episode with the most reversals (ties: the shortest), else the most reversals
    score = rev2 * 1000.0 - st2["cycles"] + 1e6 * st2["success"]
    sig = int(np.argmax(score))
    episode_plots.plot_actuation_signal(r2, sig, out / "fig9_actuation_signal.png",
                                        title=f"Set 2, episode {sig}: {int(rev2[sig])} turn reversals")
    frames = episode_plots.episode_gif(r1, picks[0], out / "episode_static_set1.gif")
    res["figures"] = {"static_episodes": picks, "moving_episode": mv, "signal_episode": sig,
                      "gif_frames": frames}

    # ---------------------------------------------------------- SCOUTING
    seg, segs = 3.0, 8
    t, pose, freq = scouting_trace(args.seed, seg, segs)
    episode_plots.plot_scouting(t, pose, freq, out / "fig7_scouting.png")
    head = np.degrees(np.unwrap(pose[:, 2]))
    dh = np.diff(head) / np.diff(t)
    res["scouting"] = {"segment_s": seg, "duration_s": seg * segs,
                       "heading_range_deg": float(head.max() - head.min()),
                       "heading_rate_58_deg_s": float(dh[freq[1:] == 58].mean()),
                       "heading_rate_59_deg_s": float(dh[freq[1:] == 59].mean()),
                       "max_excursion_cm": float(np.linalg.norm(pose[:, :2] - pose[0, :2], axis=1).max())}

    res["wall_s"] = time.perf_counter() - t0
    atomic_write_json(out / "paper.json", res)
    write_summary(res, out)
    print(json.dumps({"out": str(out), "wall_s": round(res["wall_s"], 1),
                      "static_set1_success": res["static"]["table_set1"]["success_rate"]["mean"],
                      "reversals_set2_minus_set1": res["overcorrection"]["table"]["mean"]}))


if __name__ == "__main__":
    main()
