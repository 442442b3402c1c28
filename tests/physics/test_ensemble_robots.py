"""The ensemble of plausible robots (configs/robot/ensemble/, experiments/fit_ensemble.py):
each member loads by name as ``ensemble/NAME``, stays within issue 12's caps on a 0.01 kHz grid,
and (slow) meets every paper feature on 3 seeds x 8 trials; ``robot_pool: [ensemble]`` is
every member, or a clear error while there is none."""

from __future__ import annotations

import dataclasses

import pytest

from favbot_rl.analysis import fit_robot, paper
from favbot_rl.analysis.characterise import run_sweep
from favbot_rl.config import CONFIG_ROOT, ConfigError
from favbot_rl.envs.config import EnvConfig
from favbot_rl.physics.params import load_robot

MEMBERS = sorted(p.stem for p in (CONFIG_ROOT / "robot" / "ensemble").glob("*.yaml"))


def test_robot_pool_ensemble_is_every_member():
    cfg = dataclasses.replace(EnvConfig(), robot_pool=("ensemble",))
    if not MEMBERS:
        with pytest.raises(ConfigError, match="no robots in configs/robot/ensemble"):
            cfg.pool_robots()
    else:
        assert cfg.pool_robots() == tuple(f"ensemble/{m}" for m in MEMBERS)


@pytest.mark.parametrize("name", MEMBERS)
def test_member_has_no_hidden_peak(name):
    cfg = load_robot(f"ensemble/{name}")
    c = fit_robot.continuous_maxima(cfg.params(), step_khz=0.01)
    assert c["max_v_cm_s"] <= 1.25 * paper.V_MAX_CM_S, c
    assert c["max_abs_omega_rad_s"] <= 1.25 * paper.W_MAX_RAD_S, c


@pytest.mark.slow
@pytest.mark.parametrize("name", MEMBERS)
def test_member_meets_every_paper_feature_on_three_seeds(name):
    cfg = load_robot(f"ensemble/{name}")
    for seed in (0, 1, 2):
        feats = paper.sweep_features(run_sweep(cfg, trials=8, seed=seed)["records"])
        assert paper.failed(feats) == [], (name, seed)
