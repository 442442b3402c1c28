"""Fit the ensemble of plausible robots (configs/robot/ensemble/*.yaml).

    JAX_PLATFORMS=cpu python experiments/fit_ensemble.py [--n 8] [--seed 0] [--first-member 0] [--starts 4] [--steps 1500]

Runs on other seeds add members: ``--seed 1 --first-member 1 --n 4`` names its first kept robot member01.

The paper prints two magnitudes (6.9 cm/s at 9 kHz, 0.19 rad/s at 59 kHz); every other
number of the target table (``favbot_rl/data/paper_sweep_targets.csv``) is a plausible
choice. Each ensemble member is fitted, by the nominal robot's procedure
(``experiments/fit_nominal_robot.py``, warm-started from the nominal robot), to a target
table drawn from these stated uncertainties:

* every unprinted speed in 1-12 kHz, at 35 and 56-62 kHz: x lognormal(0, 0.35), and the
  two printed numbers and the no-motion rows as printed;
* every unprinted turn rate: x lognormal(0, 0.35) with its stated sign (9 kHz CW, 11 kHz
  CCW, 56-58 CW, 59-62 CCW); the pairs the paper only calls opposite (4 vs 7, 2 vs 8 kHz)
  swap sides with probability 1/2; 1, 3, 6, 10 and 12 kHz keep their magnitude drawn, sign
  kept, so the low band still alternates.

A moving row that barely turns (1-12 kHz, 35 kHz: |omega| < 2 x the still criterion's 0.01
rad/s) is drawn at least ``SPEED_FLOOR`` fast (2 x the criterion's 0.2 cm/s), else an 8-trial
sweep of a robot fitted to it calls it still ("motion in 1-12, 35, 56-62 kHz").
A draw must itself be a reading of the paper: its ordering statements hold on the drawn table
(``plausible``: 9 kHz the fastest, 59 kHz the fastest turn, Set 2's turns > 2x Set 1's), else
it is drawn again; 87 % of raw draws are (1,000 draws, seed 0), most for a turn at 56-60 kHz
faster than the printed 59 kHz one or an 11 kHz turn over half of 57 kHz's: a robot fitted to
such a table meets the paper's facts only against its targets. And no
1-12 kHz row but 5 kHz is drawn straighter than ``CURV_FLOOR`` (1 rad/m, a 1 m radius; a flatter
row is raised to it, its sign kept): "5 kHz the straightest" is checked on 8-trial sweeps, whose
5 kHz mean turn carries a sampling error of about 0.021 / sqrt(8) = 0.007 rad/s on the nominal
robot (``omega_std`` at 5 kHz, 0.021-0.027 rad/s on seeds 0, 5 and 9), i.e. 0.002 rad/cm at
3 cm/s; the nominal table's flattest rows (6 and 10 kHz, 0.005-0.007 rad/cm) leave little room.
The members' fit (``SPEC``) also bounds the erratic modes' spread (``erratic_max_factor``,
3.5x 5 kHz's; the paper asks 1.5x) so that 9 kHz CW and 11 kHz CCW survive an 8-trial mean, and
asks every band to hold on every sweep trial (``trial_bands_weight``: the no-motion rows still,
the moving ones moving, with the trial's resonance and friction shifts), with wider friction
margins (``dead_margin`` 0.45, ``live_margin`` 0.3) than the nominal fit's; Set 2's turns over 2x
Set 1's by 2 sampling errors of an 8-trial mean (``set2_sigmas``), and 5 kHz 2.5x straighter than
any other 1-12 kHz row (``straight_factor``; nominal 2x) with that row's turn taken 2 sampling
errors nearer zero and 5 kHz's 3 errors from it (``straight_sigmas``: on the seed that failed,
the 8-trial mean at 5 kHz came out 2 errors off zero, 0.018 rad/s, and 8 kHz's at 0.014): the
two facts the draws under the band terms failed (3 draws, 1-2 of 3 seeds each).

A member is kept when every paper feature holds on 3 seeds x 8 trials (``check``) and its
noise-free maxima on a 0.01 kHz grid stay within 1.25 x the paper's (6.9 cm/s, 0.19 rad/s);
its loss takes the sampling error of those 8-trial sweeps (``PaperFit.sweep_trials``); the
script draws until ``--n`` members are kept (at most 3 x n draws) and writes each YAML, its
target table and ``experiments/results/robot/ensemble.json`` (targets, checks with the rows that
break a band, maxima); a rejected draw's robot goes to ``ensemble_rejected/drawNN.yaml`` beside the report.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fit_nominal_robot import TARGETS, check, fit, prepare_start, relabel  # noqa: E402

from favbot_rl import config  # noqa: E402
from favbot_rl.analysis import calibrate, fit_robot, paper  # noqa: E402
from favbot_rl.config import CONFIG_ROOT  # noqa: E402
from favbot_rl.io import atomic_write_json, atomic_write_text  # noqa: E402
from favbot_rl.physics.params import load_robot  # noqa: E402

PRINTED = {paper.V_MAX_KHZ: "v", paper.W_MAX_KHZ: "omega"}
SPREAD = 0.35
CAP = 1.25          # a member's noise-free maxima on a 0.01 kHz grid: within 1.25 x the paper's
CHECK_TRIALS = 8    # a member is checked on sweeps of 8 trials (3 seeds) ...
SPEC = fit_robot.PaperFit(sweep_trials=CHECK_TRIALS,    # ... so its loss allows for their sampling error
                          erratic_max_factor=3.5, dead_margin=0.45, live_margin=0.3, trial_bands_weight=1.0,
                          set2_sigmas=2.0, straight_factor=2.5, straight_sigmas=2.0)
CURV_FLOOR = 0.01   # rad/cm: no 1-12 kHz row but 5 kHz straighter than a 1 m radius (module doc)
SPEED_FLOOR = 2.0 * paper.STILL_V   # cm/s: a moving row that barely turns is drawn at least this fast
MAX_REDRAWS = 1000


def plausible(t: calibrate.Sweep) -> list[str]:
    """The paper's ordering statements a target table breaks (empty: none)."""
    idx = {int(f): i for i, f in enumerate(t.freq_khz)}
    v, w = np.asarray(t.v), np.asarray(t.omega)
    rows = np.arange(len(v))
    broken = []
    if v[idx[paper.V_MAX_KHZ]] <= np.max(v[rows != idx[paper.V_MAX_KHZ]]):
        broken.append("9 kHz the fastest")
    if abs(w[idx[paper.W_MAX_KHZ]]) <= np.max(np.abs(w[rows != idx[paper.W_MAX_KHZ]])):
        broken.append("59 kHz the fastest turn")
    if min(abs(w[idx[57]]), abs(w[idx[59]])) < 2.0 * max(abs(w[idx[9]]), abs(w[idx[11]])):
        broken.append("Set 2's turns > 2x Set 1's")
    return broken


def draw_targets(base: calibrate.Sweep, rng: np.random.Generator) -> calibrate.Sweep:
    """One plausible target table (see the module doc): drawn until ``plausible`` holds."""
    for _ in range(MAX_REDRAWS):
        t = _draw_once(base, rng)
        if not plausible(t):
            return t
    raise RuntimeError(f"no plausible target table in {MAX_REDRAWS} draws (SPREAD={SPREAD})")


def _draw_once(base: calibrate.Sweep, rng: np.random.Generator) -> calibrate.Sweep:
    v_t, v_l, w = base.v_t.copy(), base.v_l.copy(), base.omega.copy()
    for i, f in enumerate(base.freq_khz):
        if f in paper.DEAD_KHZ:
            continue
        if PRINTED.get(int(f)) != "v":
            s = np.exp(SPREAD * rng.standard_normal())
            v_t[i], v_l[i] = v_t[i] * s, v_l[i] * s
        if PRINTED.get(int(f)) != "omega":
            w[i] *= np.exp(SPREAD * rng.standard_normal())
    idx = {int(f): i for i, f in enumerate(base.freq_khz)}
    for a, b in ((4, 7), (2, 8)):
        if rng.random() < 0.5:
            w[idx[a]], w[idx[b]] = -w[idx[a]], -w[idx[b]]
    for f in paper.MOVING_KHZ:       # a moving row drawn clear of the still criterion (2x)
        i = idx[f]
        sp = np.hypot(v_t[i], v_l[i])
        if sp < SPEED_FLOOR and abs(w[i]) < 2.0 * paper.STILL_OMEGA:
            v_t[i], v_l[i] = v_t[i] * SPEED_FLOOR / sp, v_l[i] * SPEED_FLOOR / sp
    v = np.hypot(v_t, v_l)
    for f in range(1, 13):           # no row but 5 kHz straighter than the floor, sign kept
        i = idx[f]
        if f != paper.STRAIGHTEST_KHZ and abs(w[i]) < CURV_FLOOR * v[i]:
            w[i] = np.copysign(CURV_FLOOR * v[i], w[i] if w[i] != 0 else 1.0)
    return calibrate.Sweep(base.freq_khz, v, v_t, v_l, w)


def to_csv(t: calibrate.Sweep, note: str) -> str:
    rows = [f"# {note}", "freq_khz,v,v_t,v_l,omega"] + [
        f"{int(f)},{v:.4f},{vt:.4f},{vl:.4f},{w:.4f}" for f, v, vt, vl, w in zip(t.freq_khz, t.v, t.v_t, t.v_l, t.omega)]
    return "\n".join(rows) + "\n"


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--first-member", type=int, default=0,
                    help="number of the first kept member's name (memberNN), so that runs on other seeds add members")
    ap.add_argument("--starts", type=int, default=4)
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--out", default=str(CONFIG_ROOT / "robot" / "ensemble"))
    ap.add_argument("--report", default=str(Path(__file__).resolve().parent / "results" / "robot" / "ensemble.json"))
    args = ap.parse_args(argv)
    if args.n < 1:
        ap.error(f"--n must be at least 1 (the members to keep), got {args.n}")
    if args.first_member < 0:
        ap.error(f"--first-member must be at least 0, got {args.first_member}")
    rng = np.random.default_rng(args.seed)
    base = calibrate.read_sweep_csv(TARGETS)
    nominal = prepare_start(load_robot("favbot"), q_clip=(2.25, 29.0))
    out = Path(args.out)
    kept, tried = [], []
    t0 = time.perf_counter()
    for draw in range(3 * args.n):
        if len(kept) == args.n:
            break
        name = f"member{args.first_member + len(kept):02d}"
        targets = draw_targets(base, rng)
        fitted, rep = fit(nominal.replace(name=name), targets, starts=args.starts, steps=args.steps,
                          seed=1000 * args.seed + draw, spec=SPEC)
        fitted = relabel(fitted)        # named as the nominal robot's modes are (response unchanged)
        chk = check(fitted, seeds=(0, 1, 2), trials=CHECK_TRIALS)
        c = chk["continuous"]
        chk["within_caps"] = bool(c["max_v_cm_s"] <= CAP * paper.V_MAX_CM_S
                                  and c["max_abs_omega_rad_s"] <= CAP * paper.W_MAX_RAD_S)
        keep = chk["all_hold"] and chk["within_caps"]
        entry = {"draw": draw, "name": name if keep else None, "loss": rep["loss"],
                 "rms_v": rep["rms_v"], "rms_omega": rep["rms_omega"], "check": chk,
                 "targets": {"freq_khz": targets.freq_khz.tolist(), "v_t": targets.v_t.tolist(),
                             "v_l": targets.v_l.tolist(), "omega": targets.omega.tolist()}}
        tried.append(entry)
        print(json.dumps({"draw": draw, "kept": keep, "failed": [r["failed"] for r in chk["per_seed"]],
                          "band_offenders": [{k: r[k] for k in ("moving_dead", "still_moving")} for r in chk["per_seed"]],
                          "continuous": chk["continuous"], "s": round(time.perf_counter() - t0)}), flush=True)
        if keep:
            config.save(fitted, out / f"{name}.yaml")
            atomic_write_text(out / f"{name}.targets.csv", to_csv(
                targets, f"ensemble {name}: targets drawn by experiments/fit_ensemble.py (seed {args.seed}, draw {draw})"))
            kept.append(name)
        else:                           # kept for diagnosis, beside the report, not with the robots
            config.save(fitted.replace(name=f"draw{draw:02d}"), Path(args.report).parent / "ensemble_rejected"
                        / f"draw{draw:02d}.yaml")
        report = {"seed": args.seed, "n": args.n, "starts": args.starts, "steps": args.steps, "kept": kept,
                  "draws": tried, "seconds": time.perf_counter() - t0}
        atomic_write_json(args.report, report)      # after every draw: a stopped run leaves its report
    print(f"kept {len(kept)} of {len(tried)} draws -> {out}")
    return report


if __name__ == "__main__":
    main()
