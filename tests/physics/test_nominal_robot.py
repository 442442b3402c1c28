"""The shipped nominal robot against issue 12's continuous-response bounds, and the fit
loss's allowance for a sweep's sampling error."""

import dataclasses
import functools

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


@functools.lru_cache(maxsize=None)
def _terms(**changes) -> dict:
    """The fit loss's weighted terms on the shipped nominal robot, 8 draws, with ``changes`` to
    the default ``PaperFit`` (the same draws for every spec: the loss's seed is fixed)."""
    cfg = load_robot("favbot")
    base = cfg.params()
    spec = dataclasses.replace(fit_robot.PaperFit(), n_perturb=8, **changes)
    v = calibrate._to_vars(base, spec.q_range)
    t = jax.jit(fit_robot.make_loss(TARGETS, base, spec, terms=True))(v, float(cfg.softness))
    return {k: float(x) for k, x in t.items()}


def _only_changed(t0: dict, t1: dict, changed: tuple[str, ...]) -> None:
    """Every term of ``t0`` is in ``t1`` unchanged, but those in ``changed``."""
    for name, a in t0.items():
        b = t1[name]
        assert np.isfinite(a) and np.isfinite(b), name
        if name not in changed:
            assert b == pytest.approx(a, rel=1e-6, abs=1e-9), (name, a, b)


@pytest.mark.slow
def test_fewer_sweep_trials_only_tighten_the_sampling_terms():
    """``PaperFit.sweep_trials``: a sweep of fewer trials has a larger sampling error, which can
    only raise the two terms that allow for it (5 kHz straightness, 9 / 11 kHz signs); every
    other term is the same on the same draws."""
    t16, t2 = _terms(), _terms(sweep_trials=2)
    sampling = ("straight_noisy", "turns_noisy")
    _only_changed(t16, t2, sampling)
    assert all(t2[n] >= t16[n] for n in sampling), (t16, t2)
    assert sum(t2[n] for n in sampling) > sum(t16[n] for n in sampling)


@pytest.mark.slow
def test_erratic_max_factor_bounds_the_erratic_modes_spread():
    """``PaperFit.erratic_max_factor``: the nominal robot's 9-11 kHz spread is several times its
    5 kHz spread, so a bound of 2.5x adds to the ``erratic`` term and no other; no bound (the
    default) leaves it as it was."""
    t0, t1 = _terms(), _terms(erratic_max_factor=2.5)
    _only_changed(t0, t1, ("erratic",))
    assert t1["erratic"] > t0["erratic"] + 1e-3, (t0["erratic"], t1["erratic"])


@pytest.mark.slow
def test_trial_bands_weight_adds_one_term():
    """``PaperFit.trial_bands_weight``: off by default (no such term, the nominal fit's loss
    unchanged); on, one more term, the bands' motion on the sweep trials, and every other term
    as it was."""
    t0, t1 = _terms(), _terms(trial_bands_weight=3.0)
    assert "trial_bands" not in t0
    assert set(t1) == set(t0) | {"trial_bands"}
    _only_changed(t0, t1, ())
    assert t1["trial_bands"] >= 0.0


@pytest.mark.slow
def test_set2_sigmas_adds_one_term():
    """``PaperFit.set2_sigmas``: off by default; on, one more term (Set 2's turns over 2x Set 1's
    by that many sampling errors), every other term as it was, and a larger margin costs more."""
    t0, t1, t3 = _terms(), _terms(set2_sigmas=1.0), _terms(set2_sigmas=3.0)
    assert "set2_noisy" not in t0 and set(t1) == set(t0) | {"set2_noisy"}
    _only_changed(t0, t1, ())
    assert t3["set2_noisy"] >= t1["set2_noisy"] >= 0.0


@pytest.mark.slow
def test_straight_sigmas_only_tightens_the_straightness_term():
    """``PaperFit.straight_sigmas``: the other 1-12 kHz rows' turns taken that many sampling errors
    nearer zero can only raise the 5 kHz straightness term; every other term as it was."""
    t0, t2 = _terms(), _terms(straight_sigmas=2.0)
    _only_changed(t0, t2, ("straight_noisy",))
    assert t2["straight_noisy"] >= t0["straight_noisy"]


@pytest.mark.slow
def test_perturbed_cap_and_weight_move_only_the_tolerance_caps():
    """``PaperFit.perturbed_cap`` / ``caps_perturbed_weight`` (the tail stage's knobs): a cap
    below the default's 1.1 x can only raise ``caps_perturbed``; doubling its weight doubles
    it; every other term is the same on the same draws, and the defaults are the loss as it
    was (``perturbed_cap=None`` is ``cap``)."""
    t0 = _terms()
    assert _terms(perturbed_cap=fit_robot.PaperFit().cap) == t0
    low = _terms(perturbed_cap=0.9)
    _only_changed(t0, low, ("caps_perturbed",))
    assert low["caps_perturbed"] > t0["caps_perturbed"] + 1e-3, (t0["caps_perturbed"], low["caps_perturbed"])
    heavy = _terms(perturbed_cap=0.9, caps_perturbed_weight=2.0)
    _only_changed(low, heavy, ("caps_perturbed",))
    assert heavy["caps_perturbed"] == pytest.approx(2.0 * low["caps_perturbed"], rel=1e-5)


@pytest.mark.slow
def test_resample_redraws_the_samples_per_step():
    """``PaperFit.resample``: the loss's ``step`` picks its sweep trials and tolerance robots
    (another step, other draws: another value); off (the default), every step sees the same
    draws, and with it on, step 0 is the same loss again (the polish and the final selection)."""
    cfg = load_robot("favbot")
    base = cfg.params()
    soft = float(cfg.softness)
    fixed = dataclasses.replace(fit_robot.PaperFit(), n_perturb=4)
    fresh = dataclasses.replace(fixed, resample=True)
    v = calibrate._to_vars(base, fixed.q_range)
    lf = jax.jit(fit_robot.make_loss(TARGETS, base, fixed))
    lr = jax.jit(fit_robot.make_loss(TARGETS, base, fresh))
    assert float(lf(v, soft, 1.0, 0)) == float(lf(v, soft, 1.0, 7))
    assert float(lr(v, soft, 1.0, 0)) == float(lr(v, soft, 1.0, 0))
    assert float(lr(v, soft, 1.0, 0)) != float(lr(v, soft, 1.0, 7))


@pytest.mark.slow
def test_resample_robots_only_keeps_the_sweep_trials():
    """``PaperFit.resample_sweep=False`` (the ``tail-robots`` stage): another step redraws the
    tolerance robots (their facts and caps move) and keeps the sweep trials: every other term is
    the fixed-draw loss's, at any step."""
    cfg = load_robot("favbot")
    base = cfg.params()
    soft = float(cfg.softness)
    fixed = dataclasses.replace(fit_robot.PaperFit(), n_perturb=4)
    robots = dataclasses.replace(fixed, resample=True, resample_sweep=False)
    v = calibrate._to_vars(base, fixed.q_range)
    lf = jax.jit(fit_robot.make_loss(TARGETS, base, fixed, terms=True))
    lr = jax.jit(fit_robot.make_loss(TARGETS, base, robots, terms=True))
    as_floats = lambda t: {k: float(x) for k, x in t.items()}
    f0, r0, r7 = (as_floats(t) for t in (lf(v, soft, 1.0, 7), lr(v, soft, 1.0, 0), lr(v, soft, 1.0, 7)))
    tolerance = ("facts_perturbed", "caps_perturbed")
    for k in f0:
        if k not in tolerance:
            assert r0[k] == f0[k] == r7[k], k
    assert r0["facts_perturbed"] != r7["facts_perturbed"]


@pytest.mark.slow
def test_straight_signed_only_changes_the_straightness_term():
    """``PaperFit.straight_signed``: with no allowance it is the clipped term exactly; with an
    allowance larger than the rows' turns the clipped curvatures sit at zero, while the signed
    ones go below it: a larger term, growing with the allowance, and no other term moves."""
    _only_changed(_terms(), _terms(straight_signed=True), ())
    clipped = [_terms(straight_sigmas=s)["straight_noisy"] for s in (20.0, 40.0)]
    signed = [_terms(straight_sigmas=s, straight_signed=True) for s in (20.0, 40.0)]
    _only_changed(_terms(straight_sigmas=20.0), signed[0], ("straight_noisy",))
    assert signed[0]["straight_noisy"] > clipped[0]
    assert signed[1]["straight_noisy"] > signed[0]["straight_noisy"]


@pytest.mark.slow
def test_sign_sigmas_holds_the_tight_bands_by_their_sampling_error():
    """``PaperFit.sign_sigmas``: the tight bands' turn directions by that many sampling errors; a
    term of its own (off by default), rising with the allowance, every other term unchanged."""
    t0 = _terms()
    assert "signs_noisy" not in t0
    t3, t30 = _terms(sign_sigmas=3.0), _terms(sign_sigmas=30.0)
    _only_changed(t0, t3, ("signs_noisy",))
    assert 0.0 <= t3["signs_noisy"] < t30["signs_noisy"]
