"""What the paper states about FAVbot's frequency response (Sec. III, Fig. 6b), as checks.

``sweep_features(records)`` turns a characterisation sweep (``characterise.run_sweep``'s
records: per commanded frequency v, v_t, v_l, omega and their trial spreads) into one
boolean per stated feature. The tests, the nominal robot's fit, the ensemble and the
tolerance table all use this one list. Sign convention: omega > 0 is counter-clockwise
(the paper's LEFT).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

V_MAX_CM_S, V_MAX_KHZ = 6.9, 9          #: fastest linear speed (label i)
W_MAX_RAD_S, W_MAX_KHZ = 0.19, 59       #: fastest turn, counter-clockwise (label t)
DEAD_BANDS_KHZ = ((13, 34), (36, 55), (63, 100))
MOVING_KHZ = tuple(range(1, 13)) + (35,) + tuple(range(56, 63))
DEAD_KHZ = tuple(f for lo, hi in DEAD_BANDS_KHZ for f in range(lo, hi + 1))
STRAIGHTEST_KHZ = 5
#: "no motion" in a measured sweep (the paper's dead-band criterion)
STILL_V, STILL_OMEGA = 0.2, 0.01
#: tolerance on the two printed magnitudes
V_TOL, W_TOL = 0.35, 0.02
TIGHT_RADIUS_CM = 5.0
STRAIGHT_RADIUS_CM = 50.0


def _still(r: Mapping) -> bool:
    return r["v"] < STILL_V and abs(r["omega"]) < STILL_OMEGA


def sweep_features(records) -> dict[str, bool]:
    """Every frequency-response feature the paper states, from a sweep's records (a list
    of dicts with ``freq_khz``, ``v``, ``v_t``, ``v_l``, ``omega``, ``omega_std``)."""
    rec = {int(r["freq_khz"]): r for r in records}
    v = {f: r["v"] for f, r in rec.items()}
    w = {f: r["omega"] for f, r in rec.items()}
    radius = {f: v[f] / max(abs(w[f]), 1e-12) for f in rec}
    low = range(1, 13)
    curvature = {f: abs(w[f]) / max(v[f], 1e-12) for f in low}
    signs = np.sign([w[f] for f in low])
    out = {
        "fastest linear speed at 9 kHz": max(v, key=v.get) == V_MAX_KHZ,
        "v(9 kHz) = 6.9 +- 0.35 cm/s": abs(v[V_MAX_KHZ] - V_MAX_CM_S) <= V_TOL,
        "fastest turn at 59 kHz": max(w, key=lambda f: abs(w[f])) == W_MAX_KHZ,
        "omega(59 kHz) = +0.19 +- 0.02 rad/s (CCW)": abs(w[W_MAX_KHZ] - W_MAX_RAD_S) <= W_TOL,
        "no motion in 13-34, 36-55, 63-100 kHz": all(_still(rec[f]) for f in DEAD_KHZ),
        "motion in 1-12, 35, 56-62 kHz": not any(_still(rec[f]) for f in MOVING_KHZ),
        "9 kHz turns CW, 11 kHz CCW": w[9] < 0 < w[11],
        "56-58 kHz tight CW turns": all(w[f] < 0 and radius[f] <= TIGHT_RADIUS_CM for f in (56, 57, 58)),
        "59-62 kHz tight CCW turns": all(w[f] > 0 and radius[f] <= TIGHT_RADIUS_CM for f in (59, 60, 61, 62)),
        "Set 2's turns > 2x Set 1's": min(abs(w[57]), abs(w[59])) >= 2 * max(abs(w[9]), abs(w[11])),
        "5 kHz straight (radius >= 50 cm)": radius[STRAIGHTEST_KHZ] >= STRAIGHT_RADIUS_CM,
        "5 kHz the straightest of 1-12 kHz": min(curvature, key=curvature.get) == STRAIGHTEST_KHZ,
        "4 and 7 kHz steer to opposite sides": w[4] * w[7] < 0,
        "2 and 8 kHz forward, steering to opposite sides": w[2] * w[8] < 0 and rec[2]["v_t"] > 0 and rec[8]["v_t"] > 0,
        "1-12 kHz: CW and CCW bands alternate (>= 3 changes)": int(np.sum(signs[1:] != signs[:-1])) >= 3,
        "lateral drift dominates at 35 and 56-62 kHz": all(abs(rec[f]["v_l"]) > abs(rec[f]["v_t"])
                                                           for f in (35,) + tuple(range(56, 63))),
        "9-11 kHz erratic (omega spread >= 1.5x that of 5 kHz)": all(
            rec[f]["omega_std"] >= 1.5 * rec[STRAIGHTEST_KHZ]["omega_std"] for f in (9, 10, 11)),
    }
    return {k: bool(x) for k, x in out.items()}


def band_offenders(records) -> dict[str, list[int]]:
    """The rows that break the two band features of a sweep: ``moving_dead`` (a no-motion row
    that moves), ``still_moving`` (a moving row that does not)."""
    rec = {int(r["freq_khz"]): r for r in records}
    return {"moving_dead": [f for f in DEAD_KHZ if not _still(rec[f])],
            "still_moving": [f for f in MOVING_KHZ if _still(rec[f])]}


def failed(features: Mapping[str, bool]) -> list[str]:
    """The names of the features that do not hold."""
    return [k for k, ok in features.items() if not ok]
