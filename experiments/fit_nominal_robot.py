"""Re-fit the nominal robot (configs/robot/favbot.yaml) to the paper's sweep targets.

    JAX_PLATFORMS=cpu python experiments/fit_nominal_robot.py [--from CONFIG] [--out PATH]

The committed config came out of a chain of such fits (an initial hand-built mode set ->
multi-start fits while the noise defaults were settled -> fine-tunes like this one with 48
perturbed robots per loss evaluation). This script runs the last link: a fine-tune that
starts from a config and writes the fitted one with its report.
"""

import argparse
import json
from pathlib import Path

from favbot_rl import config
from favbot_rl.analysis import calibrate
from favbot_rl.io import atomic_write_json
from favbot_rl.physics.params import NoiseConfig, load_robot

TARGETS = Path(__file__).resolve().parent.parent / "favbot_rl" / "data" / "paper_sweep_targets.csv"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--from", dest="start", default="favbot")
    ap.add_argument("--out", default="runs/fit/favbot.yaml")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--starts", type=int, default=4)
    args = ap.parse_args()
    cfg = load_robot(args.start).replace(noise=NoiseConfig())
    sweep = calibrate.read_sweep_csv(TARGETS)
    fitted, report = calibrate.fit(cfg, sweep, starts=args.starts, steps=args.steps, init_noise=0.01,
                                   n_perturb=48, sensitive_khz=(9, 10, 11))
    config.save(fitted, args.out)
    atomic_write_json(Path(args.out).with_suffix(".report.json"), report)
    print(json.dumps({k: report[k] for k in ("loss", "rms_v", "rms_omega")}))


if __name__ == "__main__":
    main()
