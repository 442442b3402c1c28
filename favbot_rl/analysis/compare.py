"""The comparison of the paper's controller with the learned policies: the perturbed robot,
per-seed and per-kind statistics, the markdown table (``favbot-rl compare``)."""

from __future__ import annotations

import re
from pathlib import Path

from favbot_rl.analysis.stats import format_ci, mean_ci, rate_ci
from favbot_rl.config import save
from favbot_rl.physics.params import load_robot, shift_resonances


def perturbed_robot(shift: float, path: Path, base: str = "favbot") -> Path:
    """Write a robot config with every mode's resonance scaled by ``1 + shift``."""
    save(shift_resonances(load_robot(base), shift), path)
    return path


def _ci(stat: dict, digits: int) -> str:
    return format_ci(stat, digits)


def markdown(rows: list[dict], meta: dict) -> str:
    lines = [f"# favbot-rl compare: {meta['episodes']} episodes per row, scenario "
             f"`{meta['scenario']}`, seed {meta['seed']}", "",
             f"Model: `{meta.get('model', 'not recorded')}` (nominal robot).", "",
             "Success rate with Wilson 95 % CI; mission time (successful episodes), energy and "
             "cycles as mean [Student-t 95 % CI]. Same episodes (seed) for every row of a robot.", "",
             "| robot | controller | success | mission time (s) | energy (J) | cycles | vs Set 1 time |",
             "|---|---|---|---|---|---|---|"]
    base = {r["robot"]: r for r in rows if r["controller"] == "set1"}
    for r in rows:
        m = r["metrics"]
        t1 = base.get(r["robot"], {}).get("metrics", {}).get("mission_time_s", {}).get("mean")
        t = m["mission_time_s"]["mean"]
        rel = f"{100 * (t - t1) / t1:+.1f} %" if t1 and t is not None else "n/a"
        lines.append(f"| {r['robot']} | {r['label']} | {_ci(m['success_rate'], 3)} | "
                     f"{_ci(m['mission_time_s'], 1)} | {_ci(m['energy_j'], 1)} | "
                     f"{_ci(m['cycles'], 1)} | {rel} |")
    kinds = kind_summary(rows)
    if kinds:
        lines += ["", "Across training seeds: mean over seeds of each seed's metric, Student-t 95 % CI "
                  "across seeds (mission time's on the log scale), worst and best seed; vs Set 1: mean of the seeds' mission-time "
                  "changes.", "",
                  "| robot | policy kind | seeds | success | success worst / best | mission time (s) "
                  "| time worst / best | vs Set 1 time |", "|---|---|---|---|---|---|---|---|"]
        for k in kinds:
            sr, t = k["success_rate"], k["mission_time_s"]
            rel = "n/a" if k["vs_set1_time"]["mean"] is None else f"{k['vs_set1_time']['mean']:+.1f} %"
            tw = "n/a" if t["mean"] is None else f"{k['time_range'][1]:.1f} / {k['time_range'][0]:.1f}"
            lines.append(f"| {k['robot']} | {k['kind']} | {len(k['seeds'])} ({', '.join(map(str, k['seeds']))}) "
                         f"| {_ci(sr, 3)} | {k['success_range'][0]:.3f} / {k['success_range'][1]:.3f} "
                         f"| {_ci(t, 1)} | {tw} | {rel} |")
    lines += ["", "Regenerate: `" + meta["command"] + "`", ""]
    return "\n".join(lines)


def policy_kind(name: str, info: dict) -> str:
    """The kind of a policy (its ``info.json`` ``kind``, else its name without ``-seedN``)."""
    return info.get("kind") or re.sub(r"-seed\d+$", "", name)


def kind_summary(rows: list[dict]) -> list[dict]:
    """Per robot and policy kind with >= 2 training seeds: statistics across the seeds."""
    set1 = {r["robot"]: r["metrics"]["mission_time_s"]["mean"] for r in rows if r["controller"] == "set1"}
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        if r.get("kind"):
            groups.setdefault((r["robot"], r["kind"]), []).append(r)
    out = []
    for (robot, kind), rs in groups.items():
        if len(rs) < 2:
            continue
        sr = [r["metrics"]["success_rate"]["mean"] for r in rs]
        t = [r["metrics"]["mission_time_s"]["mean"] for r in rs
             if r["metrics"]["mission_time_s"]["mean"] is not None]
        rel = [100 * (x - set1[robot]) / set1[robot] for x in t] if set1.get(robot) else []
        out.append({"robot": robot, "kind": kind, "seeds": [r.get("train_seed") for r in rs],
                    "policies": [r["label"] for r in rs], "success_rate": rate_ci(sr),
                    "success_range": [min(sr), max(sr)], "mission_time_s": mean_ci(t, positive=True),
                    "time_range": [min(t), max(t)] if t else [None, None],
                    "vs_set1_time": mean_ci(rel)})
    return out
