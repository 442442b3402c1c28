"""Tuned tables: the paper's controller (CNN + table) with its four (frequency, duration)
pairs searched on validation episodes (``favbot-rl tune-table``), the baseline a learned
policy must beat.

Search: optuna's multivariate TPE sampler (seeded, trials run one after another, so a seed
gives the same table; multivariate because the pairs interact: a longer SEARCH wants a
different STRAIGHT), ``budget`` trials over every mode's frequency (integer kHz within
``freq_window`` = 6 kHz of Set 1's, so that a robot whose resonances moved by 10 % is still
covered) and duration (0.1..5.0 s in 0.1 s, the env's duration actions). Why a window: the
robot moves at a few frequencies only (see the characterisation sweep), and over the full
1..100 kHz range most trials drive an immobile robot: 300 multivariate TPE trials there did
not beat Set 1 (``freq_window=100`` searches the full range). The paper's tables that lie in
the search space (Set 1; Set 2 too with a wide window) are the first trials, so the result is
never worse than them on the validation episodes. Objective: the
mean time with failures counted at the time limit (``time_with_failures_s``) over the
validation episodes of each task (averaged over tasks), so a faster but less reliable table
does not win. Validation episodes come from ``val_seed`` (default 5000, the seed the shipped
policies' checkpoints were selected on); the benchmark's test episodes from its own seed
(default 1000): disjoint worlds.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Iterable

from favbot_rl.actuation import DURATION_UNIT_S, N_DURATION, N_FREQ, ActuationTable, Mode, ModeSetting, load_table
from favbot_rl.analysis.evaluate import default_max_cycles, evaluate
from favbot_rl.envs.overrides import apply_overrides
from favbot_rl.config import load
from favbot_rl.control.registry import make_controller
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.registration import BENCHMARK_TASK_GROUP

#: the first trials: the paper's tables
START_TABLES = ("set1", "set2")
DEFAULT_VAL_SEED = 5000
#: each mode's frequency is searched within this many kHz of the ``around`` table's
DEFAULT_FREQ_WINDOW = 6


def load_task(name_or_path: str) -> EnvConfig:
    """A benchmark task's env config (``configs/benchmark/tasks/<name>.yaml`` or a path)."""
    return load(EnvConfig, name_or_path, BENCHMARK_TASK_GROUP)


def shortest_cap(env_cfg: EnvConfig) -> int:
    """The cycle cap of the shortest actuation (0.1 s): one cap (one compile) for every table."""
    short = ModeSetting(1, DURATION_UNIT_S)
    return default_max_cycles(env_cfg, ActuationTable(short, short, short, short))


def _table_of(params: dict) -> ActuationTable:
    return ActuationTable(**{m.key: ModeSetting(params[f"{m.key}_freq_khz"],
                                                params[f"{m.key}_duration_units"] / 10) for m in Mode})


def _params_of(table: ActuationTable) -> dict:
    out = {}
    for m in Mode:
        s = table[m]
        out[f"{m.key}_freq_khz"] = s.freq_khz
        out[f"{m.key}_duration_units"] = min(s.duration_units, N_DURATION)
    return out


def freq_ranges(around: ActuationTable, window: int) -> dict[str, tuple[int, int]]:
    """Each mode's frequency range: ``around``'s frequency +- ``window`` kHz, within 1..100."""
    return {m.key: (max(1, around[m].freq_khz - window), min(N_FREQ, around[m].freq_khz + window)) for m in Mode}


def tune_table(budget: int = 300, seed: int = 0, episodes: int = 200, val_seed: int = DEFAULT_VAL_SEED,
               tasks: Iterable[str] = ("static",), sets: Iterable[str] = (), controller: str = "table",
               derived_dir: str | Path | None = None, progress=None, freq_window: int = DEFAULT_FREQ_WINDOW,
               around: str = "set1") -> dict:
    """Search the table; ``{"table": ActuationTable, "value": best objective, "trials": [...],
    "models": the model of each task's episodes, ...}``.

    ``sets``: ``KEY=VALUE`` overrides of every task (``envs.overrides``: ``env.robot=...``,
    ``robot.f0_scale=0.95``); ``controller``: ``table`` (CNN) or ``oracle`` (true classes);
    each mode's frequency is searched within ``freq_window`` kHz of ``around``'s (a table).
    """
    import optuna

    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ValueError(f"budget must be an integer >= 1, got {budget!r}")
    if controller not in ("table", "oracle"):
        raise ValueError(f"controller must be table or oracle, got {controller!r}")
    if isinstance(freq_window, bool) or not isinstance(freq_window, int) or freq_window < 0:
        raise ValueError(f"freq_window must be an integer >= 0 (kHz), got {freq_window!r}")
    ranges = freq_ranges(load_table(around), freq_window)
    tasks, sets = list(tasks), list(sets)
    if not tasks:
        raise ValueError("at least one task")
    envs = [apply_overrides(load_task(t), None, sets, derived_dir)[0] for t in tasks]
    ctrl = make_controller(controller)
    caps = [shortest_cap(e) for e in envs]
    models: list[str] = []     # per task, the model its episodes ran on (the same every trial)

    def objective_of(table: ActuationTable) -> tuple[float, list[dict]]:
        ms = [evaluate(ctrl, table, episodes, val_seed, e.scenario, e, max_cycles=c) for e, c in zip(envs, caps)]
        models[:] = [m["model"] for m in ms]
        per = [{"success": m["success_rate"]["mean"], "time_with_failures_s": m["time_with_failures_s"]["mean"],
                "mission_time_s": m["mission_time_s"]["mean"]} for m in ms]
        return sum(p["time_with_failures_s"] for p in per) / len(per), per

    records = []

    def objective(trial):
        p = {}
        for m in Mode:
            p[f"{m.key}_freq_khz"] = trial.suggest_int(f"{m.key}_freq_khz", *ranges[m.key])
            p[f"{m.key}_duration_units"] = trial.suggest_int(f"{m.key}_duration_units", 1, N_DURATION)
        table = _table_of(p)
        value, per = objective_of(table)
        records.append({"trial": trial.number, "table": table.to_dict(), "value": value, "tasks": per})
        if progress is not None:
            progress(trial.number, value, table)
        return value

    import warnings

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=min(20, budget), multivariate=True)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    starts = [load_table(n) for n in START_TABLES]
    starts = [t for t in starts if all(lo <= t[m].freq_khz <= hi for m, (lo, hi) in zip(Mode, ranges.values()))]
    for table in starts[:budget]:
        study.enqueue_trial(_params_of(table))
    study.optimize(objective, n_trials=budget, gc_after_trial=False)
    best = study.best_trial
    return {"table": _table_of(best.params), "value": best.value, "best_trial": best.number,
            "trials": records, "tasks": tasks, "models": models, "sets": sets, "episodes": episodes, "val_seed": val_seed,
            "seed": seed, "budget": budget, "controller": controller, "freq_ranges": ranges,
            "around": around, "freq_window": freq_window,
            "envs": [dataclasses.asdict(e) for e in envs]}
