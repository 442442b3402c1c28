"""Fit the nominal robot (configs/robot/favbot.yaml) from beam theory to the paper's sweep.

    JAX_PLATFORMS=cpu python experiments/fit_nominal_robot.py [--out favbot_rl/configs/robot/favbot.yaml]
        [--targets CSV] [--starts 8] [--steps 2500] [--seed 0] [--name favbot] [--warm ROBOT]
        [--spec default|tolerant|tail|tail-facts|tail-robots|tail-signs] [--spec-set FIELD=VALUE ...]
        [--fine-tune]

The whole chain, scripted:

1. The mode plan (``PLAN``): ten resonances, each tied to one bristle, an effective tip
   boundary condition and mode order (the beam-theory frequency nearest the feature of
   the target table it makes); the starting f0, Q, slip direction, rectification phase,
   participation and gain are the earlier fit's, rounded, with Q brought into 2-30. The
   calibration factor is f0 / beam theory.
2. The fit (``favbot_rl.analysis.fit_robot``): the target table's misfit (the paper's two
   magnitudes and the no-motion bands strongly, the unprinted values weakly), priors
   pulling every calibration factor toward beam theory and Q toward low values inside
   2-30, hinges on the continuous response (0.05 kHz grid: nothing above 1.1 x the paper's
   maxima, stillness inside the bands), margins on the stated maxima and turns, and the same
   facts on robots drawn from the manufacturing tolerances. Multi-start Adam with the dead
   zone sharpening, then L-BFGS; the best start is kept.
3. The names (``relabel``): each fitted resonance is named after the beam-theory mode of its
   bristle nearest to it (the calibration factor closest to 1; its frequency is unchanged).
4. The check: the sweep features (``favbot_rl.analysis.paper``) on 10 seeds x 16 trials (one
   robot as built; its setup and the drive noise vary between trials), the continuous maxima
   on a 0.01 kHz grid; written as ``experiments/results/robot/<name>.report.json``.

``--warm ROBOT`` starts from a fitted robot instead of the plan (the ensemble's fits, and a
further stage of a fit: the shipped nominal robot is the last of a chain of warm-started
stages, see its report). ``--fine-tune`` makes such a stage a fine-tune (the dead zone sharp
from the first step, every term at full weight, smaller steps); ``--spec`` picks the stage's
loss (``SPECS``: ``tolerant``, ``tail``, ``tail-facts``, ``tail-robots`` and ``tail-signs`` weigh
the tail of the tolerance robots) and ``--spec-set FIELD=VALUE`` changes one of its numbers.
The report records the stage.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl import config
from favbot_rl.analysis import calibrate, fit_robot, paper
from favbot_rl.analysis.characterise import run_sweep
from favbot_rl.config import DATA_ROOT, ConfigError
from favbot_rl.envs.overrides import parse_sets
from favbot_rl.io import atomic_write_json
from favbot_rl.physics import model
from favbot_rl.physics.params import BEAM_EIGENVALUES, BristleConfig, ModeConfig, NoiseConfig, RobotConfig, load_robot

TARGETS = DATA_ROOT / "paper_sweep_targets.csv"
BRISTLES = (BristleConfig("front", 0.66, 12.0, 0.0), BristleConfig("left", 0.51, 12.0, 120.0),
            BristleConfig("right", 0.79, 12.0, -120.0))
#: (bristle, boundary, order, start f0 kHz, phi deg, psi deg, share (front, left, right), gain, Q):
#: the starting point, the earlier fit's mode set (commit c4bcd15) rounded, its Q brought into
#: the 2-30 range; the fit's priors pull toward beam theory and low Q, not toward these
PLAN = (
    (1, "free", 1, 2.31, -0.6, 32.5, (0.954, 0.755, 0.880), 0.0908, 2.0),       # 2 kHz forward
    (1, "guided", 1, 3.79, 0.4, -52.3, (0.844, 0.914, 0.810), 0.2621, 2.0),     # 3-4 kHz
    (0, "guided", 1, 5.42, 3.5, -13.1, (0.683, 0.789, 0.889), 0.1603, 13.3),    # 5 kHz straight
    (2, "guided", 1, 7.14, -78.4, -3.5, (0.472, 1.107, 0.628), 0.0326, 7.3),    # 7 kHz
    (1, "pinned", 1, 9.59, -0.3, 33.1, (5.502, 0.811, 0.705), 0.0913, 5.1),     # 9 kHz fastest, CW
    (2, "pinned", 1, 11.30, 0.0, -8.6, (0.013, 0.927, 0.971), 0.1217, 30.0),    # 11 kHz CCW
    (1, "pinned", 2, 34.99, 75.8, -8.6, (0.964, 0.974, -0.918), 0.0466, 30.0),  # 35 kHz lateral
    (2, "pinned", 2, 61.70, -96.1, 13.4, (0.725, 0.899, -0.905), 0.0653, 30.0),  # 60-62 kHz
    (0, "free", 3, 56.45, 99.3, -13.6, (0.259, -0.820, 0.548), 0.0541, 30.0),   # 56-58 kHz CW
    (1, "guided", 3, 59.00, -100.3, -71.7, (0.242, 0.705, -0.826), 0.1476, 30.0),  # 59 kHz fastest turn
)
#: the manufacturing tolerances every fitted robot carries (NoiseConfig's defaults)
TOLERANCES = ("length_rel_sigma", "diameter_rel_sigma", "bristle_tilt_sigma_deg", "com_sigma_mm")
#: the check's seeds and trials
CHECK_SEEDS, CHECK_TRIALS = tuple(range(10)), 16
#: the loss of a stage (``--spec``). ``default`` is ``PaperFit()``. The others aim at issue 12's
#: two checks the shipped robot misses, 99 % of 1,000 tolerance robots within 1.25 x the paper's
#: maxima and every feature on 10 of 10 sweep seeds, as fine-tune stages in turn:
#: ``tolerant``, 64 tolerance robots per evaluation capped at 1.1 x and weighted 50x, 5 kHz
#: straighter than every other 1-12 kHz row by 2 sampling errors; ``tail``, the same with the
#: robots and trials redrawn at every step (a fixed 64 is met by overfitting them); ``tail-facts``,
#: that with the facts weighted up (the sweep-mean facts 3x, the 9 / 11 kHz signs 2x, Set 2's
#: turns by 2 sampling errors, motion and stillness on every trial); ``tail-robots``, ``tail`` with
#: only the tolerance robots redrawn (the facts meet a fixed sweep, a smooth target, as in
#: ``tolerant``, while the caps see fresh robots); ``tail-signs``, that with the tight bands' turn
#: directions by 3 sampling errors, Set 2's turns by 2 and the 9 / 11 kHz signs weighted 2x.
#: ``--spec-set`` changes single numbers of a stage (results/robot/stages/README.md lists the chain)
_TOLERANT = dict(n_perturb=64, perturbed_cap=1.1, caps_perturbed_weight=50.0, straight_sigmas=2.0)
SPECS = {
    "default": fit_robot.PaperFit(),
    "tolerant": fit_robot.PaperFit(**_TOLERANT),
    "tail": fit_robot.PaperFit(**_TOLERANT, resample=True),
    "tail-facts": fit_robot.PaperFit(**_TOLERANT, resample=True, set2_sigmas=2.0, trial_bands_weight=1.0,
                                     noisy_facts_weight=3.0, turns_weight=0.6),
    "tail-robots": fit_robot.PaperFit(**_TOLERANT, resample=True, resample_sweep=False),
    "tail-signs": fit_robot.PaperFit(**_TOLERANT, resample=True, resample_sweep=False, sign_sigmas=3.0,
                                     set2_sigmas=2.0, turns_weight=0.6),
}


def beam_khz(bristle: BristleConfig, boundary: str, order: int, wave_speed: float) -> float:
    """Euler-Bernoulli clamped-root frequency of one bristle, kHz."""
    lam = BEAM_EIGENVALUES[boundary][order - 1]
    length, d = bristle.length_mm * 1e-3, bristle.diameter_mm * 1e-3
    return 1e-3 * lam ** 2 / (2 * math.pi * length ** 2) * (d / 4) * wave_speed


def plan_robot(name: str = "favbot") -> RobotConfig:
    """The robot of the mode plan: calibration factors from where the targets peak."""
    template = RobotConfig(name=name, bristles=BRISTLES, modes=(ModeConfig(0, "free", 1, 1.0, 8.0, 0.1, 0.0, 0.0,
                                                                           (1.0, 1.0, 1.0)),))
    c = math.sqrt(template.youngs_modulus_gpa * 1e9 / template.density_kg_m3)
    modes = tuple(ModeConfig(bristle=b, boundary=bc, order=o, calib=round(f / beam_khz(BRISTLES[b], bc, o, c), 5),
                             q=q, gain=g, phi_deg=phi, psi_deg=psi, share=share)
                  for b, bc, o, f, phi, psi, share, g, q in PLAN)
    return dataclasses.replace(template, modes=modes, speed_scale_cm_s=16.2)


def check(cfg: RobotConfig, seeds=CHECK_SEEDS, trials=CHECK_TRIALS, rows=()) -> dict:
    """The paper's features on several seeded sweeps, and the continuous maxima (``rows``: also
    each sweep's v, omega and omega spread at these commanded frequencies, kHz)."""
    per_seed = []
    for s in seeds:
        records = run_sweep(cfg, trials=trials, seed=int(s))["records"]
        per_seed.append({"seed": int(s), "failed": paper.failed(paper.sweep_features(records)),
                         **paper.band_offenders(records)})
        if rows:
            by = {int(r["freq_khz"]): r for r in records}
            per_seed[-1]["rows"] = {f: {k: float(by[f][k]) for k in ("v", "omega", "omega_std")} for f in rows}
    return {"seeds": [int(s) for s in seeds], "trials": trials, "per_seed": per_seed,
            "all_hold": all(not r["failed"] for r in per_seed),
            "continuous": fit_robot.continuous_maxima(cfg.params())}


def prepare_start(cfg: RobotConfig, q_clip=(3.0, 20.0)) -> RobotConfig:
    """The stated manufacturing tolerances (``NoiseConfig``'s defaults: bristle length and
    diameter 0.5 %, bristle tilt 1 deg, centre of mass 0.5 mm) on ``cfg``, and every Q moved
    into ``q_clip``, inside the fit's range and clear of its edges (the range is a sigmoid: at
    an edge the gradient vanishes and the mode cannot move)."""
    d = NoiseConfig()
    noise = dataclasses.replace(cfg.noise, **{f: getattr(d, f) for f in TOLERANCES})
    modes = tuple(dataclasses.replace(m, q=float(np.clip(m.q, *q_clip))) for m in cfg.modes)
    return cfg.replace(noise=noise, modes=modes)


def relabel(cfg: RobotConfig) -> RobotConfig:
    """Name every fitted resonance after the beam-theory mode of its bristle nearest to it
    (tip boundary and order with the calibration factor closest to 1); its frequency, and so
    the response, are unchanged: calib x eigenvalue^2 is kept."""
    modes = []
    for m in cfg.modes:
        lam = BEAM_EIGENVALUES[m.boundary][m.order - 1]
        options = [(abs(math.log(m.calib * (lam / mu) ** 2)), bc, o + 1, m.calib * (lam / mu) ** 2)
                   for bc, eigs in BEAM_EIGENVALUES.items() for o, mu in enumerate(eigs)]
        _, bc, o, calib = min(options)
        modes.append(dataclasses.replace(m, boundary=bc, order=o, calib=round(calib, 5)))
    return cfg.replace(modes=tuple(modes))


def spec_with(spec: fit_robot.PaperFit, changes) -> fit_robot.PaperFit:
    """``spec`` with ``FIELD=VALUE`` changes (values parsed as YAML and checked against the
    field's type, as every ``--set`` is)."""
    return config.from_dict(fit_robot.PaperFit, {**config.to_dict(spec), **parse_sets(changes)}, _where="spec")


def fit(start: RobotConfig, targets, *, starts: int, steps: int, seed: int, spec=fit_robot.PaperFit(),
        init_noise=None, fine_tune: bool = False) -> tuple[RobotConfig, dict]:
    """Fit ``start`` to ``targets`` under ``spec``. ``fine_tune``: a stage from a fitted robot
    (the dead zone sharp from the first step, every term at full weight, Adam at 0.003, the
    starts jittered 3x less) instead of from the plan (sharpening from 0.3, terms ramped in)."""
    base = start.params()
    v0 = calibrate._to_vars(base, spec.q_range)
    jitter = 0.3 if fine_tune else 1.0
    if init_noise is None:   # the starts explore near the start: the loss is rugged (sharp modes, hinges)
        k = base.num_modes
        init_noise = calibrate.FitVars(*(jitter * x for x in (
            jnp.full(k, 0.01), jnp.full(k, 0.3), jnp.full(k, 0.1), jnp.full(k, 0.1),
            jnp.full(k, 0.1), jnp.full((k, 3), 0.1), jnp.float32(0.02))))
    loss = fit_robot.make_loss(targets, base, spec, seed=seed)
    soft = float(start.softness)
    finals, losses = calibrate.optimise(loss, v0, starts=starts, steps=steps, lr=0.003 if fine_tune else 0.01,
                                        seed=seed, init_noise=init_noise, soft_hi=soft if fine_tune else 0.3,
                                        soft_lo=soft, polish_steps=0 if spec.resample else 300,
                                        report_every=250, ramp=not fine_tune)
    best = int(jnp.argmin(losses))
    vbest = jax.tree_util.tree_map(lambda a: a[best], finals)
    fitted = calibrate.to_config(start, calibrate._to_params(vbest, base, float(start.softness), spec.q_range))
    return fitted, calibrate.fit_report(fitted, targets, best, losses)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="favbot_rl/configs/robot/favbot.yaml")
    ap.add_argument("--targets", default=str(TARGETS))
    ap.add_argument("--report", default=None,
                    help="report JSON (default experiments/results/robot/<name>.report.json)")
    ap.add_argument("--name", default="favbot")
    ap.add_argument("--warm", default=None, help="start from this robot (name or YAML) instead of the plan")
    ap.add_argument("--starts", type=int, default=8)
    ap.add_argument("--steps", type=int, default=2500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--spec", default="default", choices=list(SPECS), help="the stage's loss (SPECS)")
    ap.add_argument("--spec-set", action="append", default=[], metavar="FIELD=VALUE",
                    help="change one number of the stage's loss (a PaperFit field; repeatable)")
    ap.add_argument("--fine-tune", action="store_true",
                    help="a stage from the --warm robot: sharp dead zone, full weights, small steps")
    ap.add_argument("--check-seeds", type=int, default=len(CHECK_SEEDS))
    ap.add_argument("--check-trials", type=int, default=CHECK_TRIALS)
    args = ap.parse_args(argv)
    if args.fine_tune and not args.warm:
        ap.error("--fine-tune needs --warm ROBOT (a fitted robot to start from)")
    try:
        spec = spec_with(SPECS[args.spec], args.spec_set)
    except ConfigError as e:
        ap.error(f"--spec-set: {e}")
    t0 = time.perf_counter()
    start = prepare_start(load_robot(args.warm).replace(name=args.name) if args.warm else plan_robot(args.name))
    targets = calibrate.read_sweep_csv(args.targets)
    fitted, report = fit(start, targets, starts=args.starts, steps=args.steps, seed=args.seed,
                         spec=spec, fine_tune=args.fine_tune)
    fitted = relabel(fitted)
    report["fit_s"] = time.perf_counter() - t0
    report["stage"] = {"warm": args.warm, "spec": args.spec, "spec_set": args.spec_set, "fine_tune": args.fine_tune,
                       "starts": args.starts, "steps": args.steps, "seed": args.seed}
    report["check"] = check(fitted, seeds=range(args.check_seeds), trials=args.check_trials)
    report["targets"] = str(args.targets)
    report["q"] = [m.q for m in fitted.modes]
    report["calib"] = [m.calib for m in fitted.modes]
    report["f0_khz"] = np.round(np.asarray(model.mode_frequencies_khz(fitted.params())), 3).tolist()
    config.save(fitted, args.out)
    report_path = Path(args.report or Path(__file__).resolve().parent / "results" / "robot" / f"{args.name}.report.json")
    atomic_write_json(report_path, report)
    print(json.dumps({"loss": report["loss"], "rms_v": report["rms_v"], "rms_omega": report["rms_omega"],
                      "all_hold": report["check"]["all_hold"], "continuous": report["check"]["continuous"],
                      "failed": [r for r in report["check"]["per_seed"] if r["failed"]],
                      "seconds": round(time.perf_counter() - t0)}, indent=1))
    return report


if __name__ == "__main__":
    main()
