"""Confidence intervals for evaluation metrics: Student-t for means, Wilson for rates.

Quantities that cannot be negative (times, energies, counts, distances) take
``mean_ci(x, positive=True)``: the t interval is built for ``log(mean)`` (delta method,
standard error ``se / mean``) and mapped back, ``[mean / f, mean * f]`` with
``f = exp(t * se / mean)``, so it contains the mean and never goes below zero (a plain t
interval of 3 seeds gave ``98.7 [-120.4, 317.7]`` s)."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats


def mean_ci(x, positive: bool = False) -> dict:
    """Mean, Student-t 95 % CI of the mean, sd and n of ``x`` (CI null for n < 2);
    ``positive``: ``x`` cannot be negative, the interval is taken on the log scale (module
    docstring) and stays within [0, inf)."""
    x = np.asarray(x, np.float64)
    n = int(x.size)
    if n == 0:
        return {"mean": None, "ci95": [None, None], "sd": None, "n": 0}
    mean = float(x.mean())
    if n < 2:
        return {"mean": mean, "ci95": [None, None], "sd": None, "n": n}
    sd = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.975, n - 1)) * sd / math.sqrt(n)
    if positive:
        if np.any(x < 0):
            raise ValueError(f"mean_ci(positive=True) of data with negative values (min {x.min()!r})")
        if mean == 0.0:
            return {"mean": mean, "ci95": [0.0, 0.0], "sd": sd, "n": n, "ci_scale": "log"}
        f = math.exp(min(half / mean, 700.0))
        return {"mean": mean, "ci95": [mean / f, mean * f], "sd": sd, "n": n, "ci_scale": "log"}
    return {"mean": mean, "ci95": [mean - half, mean + half], "sd": sd, "n": n}


def rate_ci(x) -> dict:
    """``mean_ci`` of rates (e.g. success rates over seeds), its interval clipped to [0, 1]."""
    stat = mean_ci(x)
    if stat["ci95"][0] is not None:
        stat["ci95"] = [max(0.0, stat["ci95"][0]), min(1.0, stat["ci95"][1])]
    return stat


def format_ci(stat: dict, digits: int) -> str:
    """``mean [lo, hi]`` of a ``mean_ci`` / success-rate dict ("n/a" without a mean)."""
    if stat.get("mean") is None:
        return "n/a"
    lo, hi = stat["ci95"]
    ci = "" if lo is None else f" [{lo:.{digits}f}, {hi:.{digits}f}]"
    return f"{stat['mean']:.{digits}f}{ci}"


def wilson_ci(k: int, n: int, z: float = 1.959963984540054) -> list[float]:
    """Wilson score 95 % interval of a proportion k / n."""
    if n == 0:
        return [None, None]
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return [max(0.0, centre - half), min(1.0, centre + half)]
