"""The paper's table-making procedure automated: pick the four motion modes' frequencies from a
characterisation sweep (``favbot-rl sweep``'s ``sweep.json``), durations as Set 1's.

The rule (``TableRule``; ``v_t`` forward speed, ``omega`` yaw rate, CCW positive, radius
``R = v / |omega|``, each the sweep's mean over trials):

* **STRAIGHT**: the fastest forward frequency (largest ``v_t > 0``) whose turning radius is at
  least ``straight_min_radius_cm``;
* **LEFT** / **RIGHT**: the fastest-turning counter-clockwise / clockwise frequency (largest
  ``|omega|`` with that sign) that still moves forward at ``v_t >= turn_speed_fraction`` x
  STRAIGHT's speed (a turn that approaches, not a spin);
* **SEARCH**: the fastest turn in place (largest ``|omega|`` with ``R <=
  search_max_radius_cm``), clockwise as the paper's (``search_direction``).

Ties go to the lower frequency. A mode no frequency satisfies is a ``ValueError`` naming the
rule and the closest candidate.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Literal

import numpy as np

from favbot_rl.actuation import ActuationTable, ModeSetting, load_table


#: SEARCH: |omega| at least this x the sweep's largest |omega| (not an immobile frequency's noise)
MIN_TURN_FRACTION = 0.25


@dataclasses.dataclass(frozen=True)
class TableRule:
    """The thresholds of the frequency choice (module docstring)."""
    straight_min_radius_cm: float = 30.0   # STRAIGHT: turning radius at least this
    turn_speed_fraction: float = 0.25      # LEFT / RIGHT: v_t at least this x STRAIGHT's v_t
    search_max_radius_cm: float = 5.0      # SEARCH: turning radius at most this (in place)
    search_direction: Literal["cw", "ccw", "any"] = "cw"
    durations: str = "set1"                # the table whose durations are kept

    def __post_init__(self):
        if not self.straight_min_radius_cm > 0 or not self.search_max_radius_cm > 0:
            raise ValueError("straight_min_radius_cm and search_max_radius_cm must be > 0")
        if not 0 <= self.turn_speed_fraction <= 1:
            raise ValueError(f"turn_speed_fraction must be in [0, 1], got {self.turn_speed_fraction}")
        if self.search_direction not in ("cw", "ccw", "any"):
            raise ValueError(f"search_direction must be cw, ccw or any, got {self.search_direction!r}")


def sweep_model(path: str | Path) -> str | None:
    """The model a ``favbot-rl sweep`` output was produced on (``None``: a sweep that names
    none, e.g. a measured one or one from before sweeps recorded it)."""
    path = Path(path)
    return json.loads((path / "sweep.json" if path.is_dir() else path).read_text()).get("model")


def load_sweep(path: str | Path) -> list[dict]:
    """The records of a ``favbot-rl sweep`` output (``sweep.json``, or its directory)."""
    path = Path(path)
    if path.is_dir():
        path = path / "sweep.json"
    if not path.exists():
        raise ValueError(f"no sweep file {str(path)!r}: give favbot-rl sweep's sweep.json or its directory")
    records = json.loads(path.read_text()).get("records")
    if not records or not all({"freq_khz", "v_t", "omega", "v"} <= set(r) for r in records):
        raise ValueError(f"{path}: expected {{'records': [{{freq_khz, v, v_t, omega, ...}}, ...]}}")
    return records


def _pick(freq, score, ok, what: str) -> int:
    if not ok.any():
        raise ValueError(f"make-table: no frequency satisfies the {what} rule")
    s = np.where(ok, score, -np.inf)
    return int(freq[int(np.argmax(s))])     # argmax: the first (lowest) frequency on ties


def choose_frequencies(records: list[dict], rule: TableRule = TableRule()) -> dict[str, int]:
    """``{"straight": kHz, "left": ..., "right": ..., "search": ...}`` by ``rule``."""
    recs = sorted(records, key=lambda r: r["freq_khz"])
    f = np.array([int(round(r["freq_khz"])) for r in recs])
    v = np.array([r["v"] for r in recs], float)
    vt = np.array([r["v_t"] for r in recs], float)
    w = np.array([r["omega"] for r in recs], float)
    radius = np.where(np.abs(w) > 0, v / np.maximum(np.abs(w), 1e-12), np.inf)
    straight = _pick(f, vt, (vt > 0) & (radius >= rule.straight_min_radius_cm),
                     f"STRAIGHT (v_t > 0, radius >= {rule.straight_min_radius_cm} cm)")
    floor = rule.turn_speed_fraction * vt[f == straight][0]
    left = _pick(f, w, (w > 0) & (vt >= floor), f"LEFT (omega > 0, v_t >= {floor:.3g} cm/s)")
    right = _pick(f, -w, (w < 0) & (vt >= floor), f"RIGHT (omega < 0, v_t >= {floor:.3g} cm/s)")
    sign = {"cw": w < 0, "ccw": w > 0, "any": np.ones_like(w, bool)}[rule.search_direction]
    turning = np.abs(w) >= MIN_TURN_FRACTION * np.abs(w).max()
    search = _pick(f, np.abs(w), sign & turning & (radius <= rule.search_max_radius_cm),
                   f"SEARCH ({rule.search_direction}, radius <= {rule.search_max_radius_cm} cm)")
    return {"straight": straight, "left": left, "right": right, "search": search}


def table_from_sweep(records: list[dict], rule: TableRule = TableRule()) -> ActuationTable:
    """The actuation table of ``choose_frequencies`` with ``rule.durations``' durations."""
    freqs = choose_frequencies(records, rule)
    base = load_table(rule.durations)
    return ActuationTable(**{m: ModeSetting(freqs[m], getattr(base, m).duration_s) for m in freqs})


def save_table(table: ActuationTable, path: str | Path, comment: str = "") -> Path:
    """Write ``table`` as an actuation-table YAML (``--table`` / ``--actuation`` of the
    commands), ``comment`` (how it was made) as a ``#`` header."""
    import yaml

    from favbot_rl.io import atomic_write_text

    head = "".join(f"# {line}\n" if line else "#\n" for line in comment.splitlines())
    body = "".join(f"{m}: {yaml.safe_dump(v, default_flow_style=True, sort_keys=False).strip()}\n"
                   for m, v in table.to_dict().items())
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, head + body)
    load_table(path)   # it reads back
    return path
