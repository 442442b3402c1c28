"""The benchmark: every controller on every test set, same episodes, one leaderboard
(``favbot-rl benchmark``; protocol and env cards in ``docs/benchmark.md``).

A test set is a benchmark task (``configs/benchmark/tasks/<task>.yaml``, the env config of the
registered ``favbot/Bench-*-v0`` id) plus ``KEY=VALUE`` overrides (``envs.overrides``: a
shifted robot, another floor). Every controller meets the same episodes (seed) of each test set
with that set's scenario, robot, camera, vision pause, success radius and time limit; a learned
policy keeps only its interface (``observation``, fixed ``duration_s`` of a frequency-only head).
The cycle cap is the same for every controller (that of a 0.1-s actuation), which changes no
result (the time limit ends an episode first) but lets every table share one compile.

Rows (``leaderboard.json``, the format outside tools read)::

    {"rows": [{"controller": str, "kind": str, "test_set": str, "episodes": int,
               "success": {"mean", "ci95": [lo, hi]}, "mission_time_s": {...},
               "time_with_failures_s": {...}, "seeds": [int, ...]}]}

``kind``: ``random``, ``paper_table``, ``tuned_table``, ``sweep_table``, ``oracle``,
``learned``. A fixed controller's row: success with a Wilson 95 % interval over episodes,
mission time (successful episodes) and time with failures (every episode, a failure counted
at the time limit) with Student-t 95 % intervals over episodes; ``seeds`` is empty. A learned
row is one policy kind: the mean over its training seeds (``seeds``) of each seed's metric,
with a Student-t 95 % interval across seeds (success clipped to [0, 1]).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Literal

from favbot_rl.analysis import sensitivity
from favbot_rl.analysis.stats import mean_ci, rate_ci
from favbot_rl.config import CONFIG_ROOT, load, to_dict

KINDS = ("random", "paper_table", "tuned_table", "sweep_table", "oracle", "learned")
BENCHMARK_GROUP = "benchmark"
#: EnvConfig fields a learned policy keeps from its training env (its interface)
INTERFACE_FIELDS = ("action_mode", "duration_s", "observation", "modes_table")
#: the row keys of leaderboard.json, in order
ROW_KEYS = ("controller", "kind", "test_set", "episodes", "success", "mission_time_s",
            "time_with_failures_s", "seeds", "model", "trained_on")


@dataclasses.dataclass(frozen=True)
class TestSet:
    """A benchmark task with overrides."""
    __test__ = False        # not a pytest class
    name: str                       # e.g. in_distribution, far, f0_-5
    task: str                       # configs/benchmark/tasks/<task>.yaml
    set: tuple[str, ...] = ()       # KEY=VALUE overrides (envs.overrides)


@dataclasses.dataclass(frozen=True)
class ControllerSpec:
    """A fixed controller row (learned rows come from ``BenchmarkConfig.learned``)."""
    name: str                                                   # row label
    kind: Literal["random", "paper_table", "tuned_table", "sweep_table", "oracle"]
    controller: Literal["random", "table", "oracle"]            # make_controller name
    table: str = "set1"                                         # actuation table name or YAML


@dataclasses.dataclass(frozen=True)
class LearnedSpec:
    """A learned policy kind: its policies (one per training seed)."""
    name: str                       # row label (the kind)
    policies: tuple[str, ...]       # shipped policy names or run directories
    freq_scale: float | None = None  # drive each frequency x this (control.rescale: a robot whose
    #                                  resonances are scaled, the scale told); None: as trained

    def __post_init__(self):
        if self.freq_scale is not None and not (isinstance(self.freq_scale, (int, float))
                                                and not isinstance(self.freq_scale, bool)
                                                and 0.5 <= self.freq_scale <= 2.0):
            raise ValueError(f"benchmark: learned {self.name!r}: freq_scale must be a number in "
                             f"[0.5, 2], got {self.freq_scale!r}")


@dataclasses.dataclass(frozen=True)
class BenchmarkConfig:
    """``configs/benchmark/<name>.yaml``."""
    episodes: int = 200             # episodes per (controller, test set)
    seed: int = 1000                # evaluation seed: episode i of a test set is the same for every controller
    test_sets: tuple[TestSet, ...] = ()
    controllers: tuple[ControllerSpec, ...] = ()
    learned: tuple[LearnedSpec, ...] = ()
    shipped_policies: bool = True   # also one learned row per shipped policy kind (favbot-rl policies)
    ensemble: bool = True           # also a test set ensemble/NAME per configs/robot/ensemble/ robot

    def __post_init__(self):
        names = [t.name for t in self.test_sets]
        if len(set(names)) != len(names):
            raise ValueError(f"benchmark: duplicate test set names {names}")
        rows = [c.name for c in self.controllers] + [k.name for k in self.learned]
        if len(set(rows)) != len(rows):
            raise ValueError(f"benchmark: duplicate controller names {rows}")
        if self.episodes < 1 or self.seed < 0:
            raise ValueError(f"benchmark: episodes must be >= 1 and seed >= 0, got {self.episodes}, {self.seed}")


def load_benchmark(name_or_path: str | Path = "default") -> BenchmarkConfig:
    return load(BenchmarkConfig, name_or_path, BENCHMARK_GROUP)


def ensemble_test_sets() -> list[TestSet]:
    """One static test set per ``configs/robot/ensemble/`` robot (none while it does not exist)."""
    root = CONFIG_ROOT / "robot" / "ensemble"
    return [TestSet(f"ensemble/{p.stem}", "static", (f"env.robot=ensemble/{p.stem}",))
            for p in sorted(root.glob("*.yaml"))] if root.is_dir() else []


def shipped_kinds() -> list[LearnedSpec]:
    """Every shipped policy, grouped by kind (``info.json`` ``kind``, else the name without
    ``-seedN``), policies ordered by training seed."""
    import json

    from favbot_rl.control.learned import POLICY_ROOT, shipped_policies

    groups: dict[str, list[tuple[int, str]]] = {}
    for name in shipped_policies():
        p = POLICY_ROOT / name / "info.json"
        info = json.loads(p.read_text()) if p.exists() else {}
        kind = info.get("kind") or re.sub(r"-seed\d+$", "", name)
        groups.setdefault(kind, []).append((int(info.get("train_seed", 0)), name))
    return [LearnedSpec(kind, tuple(n for _, n in sorted(v))) for kind, v in sorted(groups.items())]


def expand(cfg: BenchmarkConfig) -> tuple[list[TestSet], list[ControllerSpec], list[LearnedSpec]]:
    """The test sets and rows a config evaluates (with the ensemble / shipped-policy rows)."""
    test_sets = list(cfg.test_sets) + (ensemble_test_sets() if cfg.ensemble else [])
    learned = list(cfg.learned)
    if cfg.shipped_policies:
        have = {k.name for k in learned}
        learned += [k for k in shipped_kinds() if k.name not in have]
    return test_sets, list(cfg.controllers), learned


# ---------------------------------------------------------------- ENVS OF A TEST SET

def test_set_env(ts: TestSet, derived_dir: str | Path | None = None, interface=None):
    """The ``EnvConfig`` a controller is evaluated on for ``ts``; ``interface``: a learned
    policy's training env, whose ``INTERFACE_FIELDS`` it keeps."""
    from favbot_rl.envs.overrides import apply_overrides
    from favbot_rl.analysis.tune_table import load_task

    env, _ = apply_overrides(load_task(ts.task), None, ts.set, derived_dir)
    if interface is not None:
        env = env.replace(**{f: getattr(interface, f) for f in INTERFACE_FIELDS})
    return env


test_set_env.__test__ = False   # not a pytest function


# ---------------------------------------------------------------- EVALUATION UNITS

def _summary(m: dict) -> dict:
    """The per-evaluation numbers kept (details.json) from an ``evaluate`` metrics dict."""
    keep = ("model", "success_rate", "mission_time_s", "time_with_failures_s", "energy_j", "cycles",
            "search_cycles", "truncated", "cycle_cap_hit")
    return {k: m[k] for k in keep}


def _same_network(a, b) -> bool:
    """Two loaded policies of one kind share a network and an interface (then one compiled
    rollout serves both: the params are a traced argument)."""
    import jax

    norm = lambda cfg: dataclasses.replace(cfg, seed=0, total_timesteps=1 << 30)
    if norm(a.cfg) != norm(b.cfg):
        return False
    if any(getattr(a.env_cfg, f) != getattr(b.env_cfg, f) for f in INTERFACE_FIELDS):
        return False
    shapes = lambda p: jax.tree_util.tree_map(lambda x: tuple(x.shape), p)
    return jax.tree_util.tree_structure(a.params) == jax.tree_util.tree_structure(b.params) \
        and shapes(a.params) == shapes(b.params)


def run_unit(unit: dict) -> list[dict]:
    """Evaluate one unit (a family of controllers sharing a compile) on its test sets:
    ``[{"row", "policy", "test_set", "metrics"}]``. Picklable in and out (``--jobs``)."""
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.analysis.tune_table import shortest_cap
    from favbot_rl.control.learned import policy_controller
    from favbot_rl.control.registry import make_controller
    from favbot_rl.control.rescale import resonance_rescaled

    episodes, seed, derived = unit["episodes"], unit["seed"], unit["derived_dir"]
    test_sets = [TestSet(**t) for t in unit["test_sets"]]
    out = []
    if unit["type"] == "fixed":
        ctrls = {}
        for spec in (ControllerSpec(**c) for c in unit["controllers"]):
            ctrl = ctrls.setdefault(spec.controller, make_controller(spec.controller))
            for ts in test_sets:
                env = test_set_env(ts, derived)
                m = evaluate(ctrl, spec.table, episodes, seed, env.scenario, env, max_cycles=shortest_cap(env))
                out.append({"row": spec.name, "policy": None, "test_set": ts.name, "metrics": _summary(m)})
        return out
    first = None
    for name in unit["policies"]:
        ctrl, pol = policy_controller(name)
        if first is not None and _same_network(first[1], pol):   # reuse the first's compiled rollout
            ctrl = ctrl._replace(act=first[0].act, init_memory=first[0].init_memory)
        elif unit.get("freq_scale") is not None:                 # (the first's act is scaled already)
            ctrl = resonance_rescaled(ctrl, unit["freq_scale"])
        first = first or (ctrl, pol)
        for ts in test_sets:
            env = test_set_env(ts, derived, interface=pol.env_cfg)
            m = evaluate(ctrl, "set1", episodes, seed, env.scenario, env, max_cycles=shortest_cap(env))
            out.append({"row": unit["row"], "policy": name,
                        "train_seed": int(pol.info.get("train_seed", pol.cfg.seed)),
                        "trained_on": pol.info.get("model"),
                        "test_set": ts.name, "metrics": _summary(m)})
    return out


def make_units(cfg: BenchmarkConfig, derived_dir: str | Path) -> list[dict]:
    """The work: one unit per fixed-controller family (CNN tables, oracle tables, random) and one
    per learned kind, each on every test set."""
    test_sets, fixed, learned = expand(cfg)
    common = {"episodes": cfg.episodes, "seed": cfg.seed, "derived_dir": str(derived_dir),
              "test_sets": [to_dict(t) for t in test_sets]}
    units = []
    for family in ("table", "oracle", "random"):
        specs = [to_dict(c) for c in fixed if c.controller == family]
        if specs:
            units.append({**common, "type": "fixed", "name": family, "controllers": specs})
    for k in learned:
        units.append({**common, "type": "learned", "name": k.name, "row": k.name, "policies": list(k.policies),
                      "freq_scale": k.freq_scale})
    return units


# ---------------------------------------------------------------- ROWS

def _stat(d: dict) -> dict:
    return {"mean": d["mean"], "ci95": list(d["ci95"])}


def across_seeds(ms: list[dict]) -> dict:
    """A learned kind's success, mission time and time with failures: the mean over its
    policies' (training seeds') evaluation metrics, with a Student-t 95 % CI across them."""
    mt = [m["mission_time_s"]["mean"] for m in ms if m["mission_time_s"]["mean"] is not None]
    return {"success": _stat(rate_ci([m["success_rate"]["mean"] for m in ms])),
            "mission_time_s": _stat(mean_ci(mt)),
            "time_with_failures_s": _stat(mean_ci([m["time_with_failures_s"]["mean"] for m in ms]))}


def _one(values) -> str | None:
    """The value every item shares, else the distinct values joined with ``+`` (never hidden)."""
    vals = list(dict.fromkeys(v for v in values if v is not None))
    return "+".join(vals) if vals else None


def models_named(rows: list[dict]) -> dict:
    """Per test set, the model its episodes ran on (``model``), and the models its learned
    rows' policies were trained on (``trained_on``): what ``meta.json`` and the markdown name."""
    out = {}
    for r in rows:
        d = out.setdefault(r["test_set"], {"model": [], "trained_on": []})
        for key in ("model", "trained_on"):
            if r[key] is not None and r[key] not in d[key]:
                d[key].append(r[key])
    return out


def leaderboard_rows(cfg: BenchmarkConfig, results: list[dict]) -> list[dict]:
    """``leaderboard.json`` rows (``ROW_KEYS``), in config order: controllers then learned
    kinds, each on every test set in order."""
    test_sets, fixed, learned = expand(cfg)
    by = {}
    for r in results:
        by.setdefault((r["row"], r["test_set"]), []).append(r)
    rows = []
    for spec in fixed:
        for ts in test_sets:
            m = by[(spec.name, ts.name)][0]["metrics"]
            rows.append({"controller": spec.name, "kind": spec.kind, "test_set": ts.name,
                         "episodes": m["success_rate"]["n"], "success": _stat(m["success_rate"]),
                         "mission_time_s": _stat(m["mission_time_s"]),
                         "time_with_failures_s": _stat(m["time_with_failures_s"]), "seeds": [],
                         "model": m["model"], "trained_on": None})
    for k in learned:
        for ts in test_sets:
            rs = sorted(by[(k.name, ts.name)], key=lambda r: r["train_seed"])
            ms = [r["metrics"] for r in rs]
            rows.append({"controller": k.name, "kind": "learned", "test_set": ts.name,
                         "episodes": ms[0]["success_rate"]["n"], **across_seeds(ms),
                         "seeds": [r["train_seed"] for r in rs],
                         "model": _one(m["model"] for m in ms),
                         "trained_on": _one(r.get("trained_on") for r in rs)})
    return rows


def extra_columns(cfg: BenchmarkConfig, results: list[dict]) -> dict:
    """Energy and cycles per (row, test set): mean over episodes, or over seeds' means."""
    acc: dict = {}
    for r in results:
        acc.setdefault((r["row"], r["test_set"]), []).append(r["metrics"])
    return {key: {"energy_j": sum(m["energy_j"]["mean"] for m in ms) / len(ms),
                  "cycles": sum(m["cycles"]["mean"] for m in ms) / len(ms)} for key, ms in acc.items()}


def _fmt(stat: dict, digits: int) -> str:
    if stat["mean"] is None:
        return "n/a"
    lo, hi = stat["ci95"]
    return f"{stat['mean']:.{digits}f}" + ("" if lo is None else f" [{lo:.{digits}f}, {hi:.{digits}f}]")


def markdown(rows: list[dict], extra: dict, meta: dict, reference: str | None) -> str:
    """``leaderboard.md``: one table per test set; ``vs ref`` is the change of the time with
    failures against the reference row (the tuned table) on the same episodes."""
    lines = [f"# favbot-rl benchmark: {meta['episodes']} episodes per row and test set, seed {meta['seed']}", "",
             "Success with a Wilson 95 % CI (learned kinds: mean over training seeds, Student-t 95 % CI "
             "across seeds); mission time over successful episodes; time with failures counted at the "
             "time limit over every episode (Student-t 95 % CIs). Same episodes for every row of a test set."
             + (f" Reference row: `{reference}`." if reference else ""), ""]
    for ts in dict.fromkeys(r["test_set"] for r in rows):
        rs = [r for r in rows if r["test_set"] == ts]
        ref = next((r for r in rs if r["controller"] == reference), None)
        named = models_named(rs)[ts]
        stale = [m for m in named["trained_on"] if m not in named["model"]]
        lines += [f"## {ts}", "", "Model " + ", ".join(f"`{m}`" for m in named["model"]) + "."
                  + (" Learned rows trained on another model: " + ", ".join(f"`{m}`" for m in stale) + "."
                     if stale else ""), "",
                  "| controller | kind | seeds | success | mission time (s) | time with failures (s) "
                  "| vs ref | energy (J) | cycles |", "|---|---|---|---|---|---|---|---|---|"]
        for r in rs:
            t, t0 = r["time_with_failures_s"]["mean"], ref["time_with_failures_s"]["mean"] if ref else None
            rel = f"{100 * (t - t0) / t0:+.1f} %" if t is not None and t0 else "n/a"
            e = extra.get((r["controller"], ts), {})
            lines.append(f"| {r['controller']} | {r['kind']} | {','.join(map(str, r['seeds'])) or '-'} | "
                         f"{_fmt(r['success'], 3)} | {_fmt(r['mission_time_s'], 1)} | "
                         f"{_fmt(r['time_with_failures_s'], 1)} | {rel} | {e.get('energy_j', float('nan')):.1f} | "
                         f"{e.get('cycles', float('nan')):.1f} |")
        lines.append("")
    lines += ["Regenerate: `" + meta["command"] + "`", ""]
    return "\n".join(lines)


# ---------------------------------------------------------------- RUN

def run_benchmark(cfg: BenchmarkConfig, out: str | Path, jobs: int = 1, progress=print,
                  command: str | None = None) -> dict:
    """Evaluate everything; write ``leaderboard.json`` (rows only: the same seed gives the
    same file), ``leaderboard.md``, ``leaderboard.png``, ``details.json`` (per policy and test
    set), ``meta.json`` (configs, timings) and, with the ensemble among the test sets,
    ``sensitivity.md`` / ``.json`` (``analysis.sensitivity``). Returns ``{"rows", "results", "meta"}``."""
    import time

    from favbot_rl.io import atomic_write_json, atomic_write_text

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    units = make_units(cfg, out / "derived")
    t0 = time.perf_counter()
    results, walls = [], {}
    if jobs <= 1:
        for u in units:
            t = time.perf_counter()
            results += run_unit(u)
            walls[u["name"]] = time.perf_counter() - t
            progress(f"  {u['name']}: {walls[u['name']]:.0f} s")
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=jobs, mp_context=mp.get_context("spawn")) as pool:
            futures = [(u["name"], pool.submit(run_unit, u)) for u in units]
            for name, f in futures:
                results += f.result()
                progress(f"  {name}: done at {time.perf_counter() - t0:.0f} s")
    # a canonical order, whatever the completion order
    order = {u["name"]: i for i, u in enumerate(units)}
    results.sort(key=lambda r: (order.get(r["row"], -1), r["row"], str(r.get("policy")), r["test_set"]))
    rows = leaderboard_rows(cfg, results)
    extra = extra_columns(cfg, results)
    kinds = {r["controller"]: r["kind"] for r in rows}
    reference = next((n for n, k in kinds.items() if k == "tuned_table"), None)
    meta = {"episodes": cfg.episodes, "seed": cfg.seed, "config": to_dict(cfg), "jobs": jobs,
            "wall_s": time.perf_counter() - t0, "unit_wall_s": walls, "reference": reference,
            "models": models_named(rows),
            "command": command or f"favbot-rl benchmark --out {out} --episodes {cfg.episodes} --seed {cfg.seed}"}
    atomic_write_json(out / "leaderboard.json", {"rows": rows})
    atomic_write_json(out / "details.json", {"results": results})
    atomic_write_json(out / "meta.json", meta)
    atomic_write_text(out / "leaderboard.md", markdown(rows, extra, meta, reference))
    from favbot_rl.analysis.plots.benchmark import plot
    plot(rows, out / "leaderboard.png", reference)
    if sensitivity.applies(rows):
        sensitivity.write(out, rows)
    return {"rows": rows, "results": results, "meta": meta}
