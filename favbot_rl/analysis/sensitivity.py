"""Which of the benchmark's headline conclusions depend on the invented magnitudes.

The paper prints two magnitudes; the nominal robot and every ``configs/robot/ensemble/``
robot are fits to other plausible values of the rest. The benchmark evaluates every
controller on the nominal robot (``in_distribution``) and on each ensemble robot
(``ensemble/NAME``, the same static task and episodes). For each robot this module states
each headline comparison of the time with failures (the benchmark's headline metric) and
whether it holds there:

* ``set2_vs_set1``: the paper's two tables;
* ``learned_vs_set1``: the best learned kind (lowest time with failures on the nominal
  robot) against the paper's Set 1;
* ``learned_vs_tuned``: the same against the table tuned on the nominal robot.

A comparison's verdict is ``faster`` / ``slower`` when the two rows' 95 % CIs do not
overlap, else ``level``. The policies were trained, and the table tuned, on the nominal
robot only: on an ensemble robot a learned row measures a policy on a robot it was not
trained on (said in the output).

    python -m favbot_rl.analysis.sensitivity experiments/results/benchmark

writes ``sensitivity.md`` and ``sensitivity.json`` beside ``leaderboard.json``
(``favbot-rl benchmark`` writes them too, when the ensemble is among its test sets).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from favbot_rl.io import atomic_write_json, atomic_write_text

NOMINAL = "in_distribution"
#: (key, the row compared, the row it is compared against)
COMPARISONS = (("set2_vs_set1", "set2", "set1"),
               ("learned_vs_set1", "LEARNED", "set1"),
               ("learned_vs_tuned", "LEARNED", "tuned"))


def _verdict(a: dict, b: dict) -> str:
    """``a`` against ``b`` (time with failures): faster / slower when the CIs are apart."""
    (alo, ahi), (blo, bhi) = a["ci95"], b["ci95"]
    if ahi < blo:
        return "faster"
    if alo > bhi:
        return "slower"
    return "level"


def _robots(rows: list[dict]) -> list[str]:
    """The test sets that are robots of the comparison: the nominal one first, then the ensemble."""
    return [NOMINAL] + sorted({r["test_set"] for r in rows if r["test_set"].startswith("ensemble/")})


def applies(rows: list[dict]) -> bool:
    """Whether ``rows`` hold what the comparisons need: the nominal robot and an ensemble robot,
    with every compared table and a learned kind on each."""
    have = {(r["controller"], r["test_set"]) for r in rows}
    learned = {r["controller"] for r in rows if r["kind"] == "learned"}
    tables = {c for _, a, b in COMPARISONS for c in (a, b) if c != "LEARNED"}
    robots = _robots(rows)
    return (len(robots) > 1 and bool(learned)
            and all((c, t) in have for c in tables | learned for t in robots))


def best_learned(rows: list[dict]) -> str:
    """The learned kind with the lowest time with failures on the nominal robot."""
    learned = [r for r in rows if r["kind"] == "learned" and r["test_set"] == NOMINAL]
    if not learned:
        raise ValueError(f"sensitivity: no learned row on test set {NOMINAL!r}")
    return min(learned, key=lambda r: r["time_with_failures_s"]["mean"])["controller"]


def sensitivity(rows: list[dict]) -> dict:
    """Per robot (the nominal one, then each ensemble robot) each comparison: the relative
    change of the time with failures, both rows' success, and the verdict; and per
    comparison the robots where its nominal verdict holds."""
    learned = best_learned(rows)
    robots = _robots(rows)
    by = {(r["controller"], r["test_set"]): r for r in rows}
    table = []
    for robot in robots:
        entry = {"robot": "nominal" if robot == NOMINAL else robot, "test_set": robot}
        for key, a, b in COMPARISONS:
            ra, rb = by[(learned if a == "LEARNED" else a, robot)], by[(b, robot)]
            ta, tb = ra["time_with_failures_s"], rb["time_with_failures_s"]
            entry[key] = {"change": (ta["mean"] - tb["mean"]) / tb["mean"], "time_s": [ta["mean"], tb["mean"]],
                          "success": [ra["success"]["mean"], rb["success"]["mean"]], "verdict": _verdict(ta, tb)}
        table.append(entry)
    nominal = table[0]
    holds = {key: {"nominal": nominal[key]["verdict"],
                   "holds_on": [e["robot"] for e in table if e[key]["verdict"] == nominal[key]["verdict"]],
                   "robots": len(table)} for key, _, _ in COMPARISONS}
    return {"learned": learned, "robots": table, "holds": holds}


def markdown(s: dict) -> str:
    def cell(c: dict) -> str:
        return f"{100 * c['change']:+.1f} % ({c['verdict']})"

    head = {"set2_vs_set1": "Set 2 vs Set 1", "learned_vs_set1": f"`{s['learned']}` vs Set 1",
            "learned_vs_tuned": f"`{s['learned']}` vs tuned table"}
    lines = ["# Sensitivity of the headline results to the invented magnitudes", "",
             "Time with failures (300 s limit), change of the first row against the second, on the same "
             "200 static-star episodes per robot; `faster` / `slower` where the two 95 % CIs are apart, "
             "else `level`. Policies trained and the table tuned on the nominal robot only. Success: "
             "Set 1 / Set 2 / tuned / learned.", "",
             "| robot | " + " | ".join(head[k] for k, _, _ in COMPARISONS) + " | success |",
             "|---|" + "---|" * (len(COMPARISONS) + 1)]
    for e in s["robots"]:
        succ = (e["set2_vs_set1"]["success"][1], e["set2_vs_set1"]["success"][0],
                e["learned_vs_tuned"]["success"][1], e["learned_vs_tuned"]["success"][0])
        lines.append(f"| {e['robot']} | " + " | ".join(cell(e[k]) for k, _, _ in COMPARISONS)
                     + " | " + " / ".join(f"{x:.3f}" for x in succ) + " |")
    lines += ["", "Verdict on the nominal robot, and the robots where it holds:", ""]
    for k, _, _ in COMPARISONS:
        h = s["holds"][k]
        lines.append(f"- {head[k]}: {h['nominal']} on the nominal robot; holds on {len(h['holds_on'])} of "
                     f"{h['robots']} robots")
    return "\n".join(lines) + "\n"


def write(out: str | Path, rows: list[dict] | None = None) -> dict:
    """``sensitivity.json`` / ``.md`` in ``out`` (rows: ``out/leaderboard.json``'s by default)."""
    out = Path(out)
    if rows is None:
        rows = json.loads((out / "leaderboard.json").read_text())["rows"]
    s = sensitivity(rows)
    atomic_write_json(out / "sensitivity.json", s)
    atomic_write_text(out / "sensitivity.md", markdown(s))
    return s


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python -m favbot_rl.analysis.sensitivity BENCHMARK_DIR")
    print(markdown(write(sys.argv[1])), end="")
