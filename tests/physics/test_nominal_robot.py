"""The shipped nominal robot against issue 12's continuous-response bounds, and the fit
loss's allowance for a sweep's sampling error."""

import dataclasses

import jax
import numpy as np
import pytest

from favbot_rl.analysis import calibrate, fit_robot, paper
from favbot_rl.config import DATA_ROOT
from favbot_rl.physics.params import load_robot

TARGETS = calibrate.read_sweep_csv(DATA_ROOT / "paper_sweep_targets.csv")


def test_nominal_has_no_hidden_peak():
    """Noise-free, on a 0.01 kHz grid over 1-100 kHz: nothing faster than 1.25 x the paper's
    maxima (6.9 cm/s, 0.19 rad/s), and the maxima where the paper puts them."""
    c = fit_robot.continuous_maxima(load_robot("favbot").params(), step_khz=0.01)
    assert c["max_v_cm_s"] <= 1.25 * paper.V_MAX_CM_S, c
    assert c["max_abs_omega_rad_s"] <= 1.25 * paper.W_MAX_RAD_S, c
    assert abs(c["max_v_khz"] - paper.V_MAX_KHZ) < 0.5, c
    assert abs(c["max_abs_omega_khz"] - paper.W_MAX_KHZ) < 0.5, c


@pytest.mark.slow
def test_fewer_sweep_trials_only_tighten_the_sampling_terms():
    """``PaperFit.sweep_trials``: a sweep of fewer trials has a larger sampling error, which can
    only raise the two terms that allow for it (5 kHz straightness, 9 / 11 kHz signs); every
    other term is the same on the same draws."""
    cfg = load_robot("favbot")
    base = cfg.params()
    spec16 = dataclasses.replace(fit_robot.PaperFit(), n_perturb=8)
    spec2 = dataclasses.replace(spec16, sweep_trials=2)
    v = calibrate._to_vars(base, spec16.q_range)
    t16 = jax.jit(fit_robot.make_loss(TARGETS, base, spec16, terms=True))(v, float(cfg.softness))
    t2 = jax.jit(fit_robot.make_loss(TARGETS, base, spec2, terms=True))(v, float(cfg.softness))
    for name in t16:
        a, b = float(t16[name]), float(t2[name])
        assert np.isfinite(a) and np.isfinite(b), name
        if name in ("straight_noisy", "turns_noisy"):
            assert b >= a, (name, a, b)
        else:
            assert b == pytest.approx(a, rel=1e-6, abs=1e-9), (name, a, b)
    assert float(t2["straight_noisy"]) + float(t2["turns_noisy"]) > float(t16["straight_noisy"]) + float(t16["turns_noisy"])


@pytest.mark.slow
def test_erratic_max_factor_bounds_the_erratic_modes_spread():
    """``PaperFit.erratic_max_factor``: the nominal robot's 9-11 kHz spread is several times its
    5 kHz spread, so a bound of 2.5x adds to the ``erratic`` term and no other; no bound (the
    default) leaves it as it was."""
    cfg = load_robot("favbot")
    base = cfg.params()
    spec = dataclasses.replace(fit_robot.PaperFit(), n_perturb=8)
    bounded = dataclasses.replace(spec, erratic_max_factor=2.5)
    v = calibrate._to_vars(base, spec.q_range)
    t0 = jax.jit(fit_robot.make_loss(TARGETS, base, spec, terms=True))(v, float(cfg.softness))
    t1 = jax.jit(fit_robot.make_loss(TARGETS, base, bounded, terms=True))(v, float(cfg.softness))
    for name in t0:
        a, b = float(t0[name]), float(t1[name])
        if name == "erratic":
            assert b > a + 1e-3, (a, b)
        else:
            assert b == pytest.approx(a, rel=1e-6, abs=1e-9), (name, a, b)
