"""``control.scale_filter``: the card found in a frame, the scale posterior from pairs of frames,
the search belief and its drive, and the controller's refusals."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import camera
from favbot_rl.control import scale_filter as sf
from favbot_rl.control.table import Controller
from favbot_rl.physics.dynamics import se2_step

RENDER = jax.jit(camera.render, static_argnames="static")
MEASURE = jax.jit(sf.measure)


@pytest.fixture(scope="module")
def tw():
    return jnp.asarray(sf.twist_grid())


def _memory(n, tw, prior=(-130.0, -30.0)):
    policy = Controller("p", lambda *a: None, None, act=lambda env, state, params, key: None)
    return sf.scale_filter_controller(policy, bearing_deg=prior).init_memory(n)


SETTINGS = sf.FilterSettings(*map(jnp.float32, sf.FilterSettings()))


def test_the_card_gives_bearing_and_range_from_the_camera():
    rng = np.random.default_rng(3)
    params = camera.CameraParams()
    errs_b, errs_r = [], []
    for i in range(40):
        dist, bearing, theta = rng.uniform(15, 50), math.radians(rng.uniform(-20, 20)), rng.uniform(-3, 3)
        pose = np.array([rng.uniform(-20, 20), rng.uniform(-20, 20), theta], np.float32)
        cam = pose[:2] + sf.CAM_OFFSET_CM * np.array([math.cos(theta), math.sin(theta)])
        star = cam + dist * np.array([math.cos(theta + bearing), math.sin(theta + bearing)])
        target = np.array([star[0], star[1], theta + bearing + math.pi + rng.uniform(-0.3, 0.3)], np.float32)
        seen, ok, b, r = MEASURE(RENDER(pose, target, params, i))
        assert bool(seen) and bool(ok), (dist, bearing)
        errs_b.append(float(b) - bearing)
        errs_r.append(float(r) / dist - 1.0)
    assert np.max(np.abs(errs_b)) < 0.03          # rad: under a pixel (0.026 rad) at the frame's centre
    assert np.median(np.abs(errs_r)) < 0.1 and np.max(np.abs(errs_r)) < 0.3
    # the star behind the robot: no card
    seen, ok, _, _ = MEASURE(RENDER(np.zeros(3, np.float32), np.array([-30.0, 0.0, 0.0], np.float32), params, 0))
    assert not bool(seen) and not bool(ok)


def test_the_hypotheses_are_floor_major():
    tw = sf.twist_grid(scales=[0.9, 1.1], substrates=("glass", "teflon"))
    assert tw.shape == (4, 100, 3)
    glass = sf.twist_grid(scales=[1.1], substrates=("glass",))
    np.testing.assert_array_equal(tw[1], glass[0])
    assert np.max(np.abs(tw[3, :, 2])) < 0.9 * np.max(np.abs(tw[1, :, 2]))   # Teflon turns slower


def test_builds_add_perturbed_robots_after_each_unperturbed_one():
    """``builds`` = 3: per (floor, scale) the unperturbed robot, then two drawn builds, the same
    draws at every scale; the draws move the turn rates (the tolerances the filter allows for)."""
    tw = sf.twist_grid(scales=[0.9, 1.1], substrates=("glass",), builds=3)
    plain = sf.twist_grid(scales=[0.9, 1.1], substrates=("glass",))
    assert tw.shape == (6, 100, 3)
    np.testing.assert_array_equal(tw[[0, 3]], plain)
    assert np.max(np.abs(tw[1, :, 2] - tw[0, :, 2])) > 0.01              # a build turns differently
    np.testing.assert_array_equal(tw[1:3], sf.twist_grid(scales=[0.9], substrates=("glass",), builds=3)[1:])
    policy = Controller("p", lambda *a: None, None, act=lambda env, state, params, key: None)
    ctrl = sf.scale_filter_controller(policy, substrates=("glass",), builds=2)
    assert ctrl.init_memory(1).logw.shape == (1, 2 * len(sf.S_GRID), sf.N_BEARING)
    for bad in (0, 2.0, True):
        with pytest.raises(ValueError, match=f"builds must be an integer >= 1, got {bad!r}"):
            sf.twist_grid(scales=[1.0], substrates=("glass",), builds=bad)


def test_pairs_of_frames_find_the_scale(tw):
    """Noise-free bearings of a robot with resonances x0.9 after the drives of a nominal turn and
    drive: four pairs put the posterior's MAP on 0.9 from a uniform prior."""
    true = int(np.argmin(np.abs(sf.S_GRID - 0.90)))
    mem = _memory(1, tw)
    mem = mem._replace(seen_once=jnp.ones((1,), bool))
    b, r = jnp.array([0.2]), jnp.array([35.0])
    post = None
    for k, d in [(50, 2.0), (7, 3.0), (52, 1.0), (8, 2.0)]:         # kHz - 1 index, s
        mem = mem._replace(prev_ok=jnp.ones((1,), bool), prev_b=b, prev_r=r,
                           prev_k=jnp.array([k], jnp.int32), prev_d=jnp.array([d]))
        b_new, _ = sf.predicted_bearing(b, r, tw[true, k][None], jnp.array([d]))
        r = r - 2.0
        b = b_new
        mem, post = sf.filter_step(tw, SETTINGS, mem, jnp.ones((1,), bool), jnp.ones((1,), bool), b, r)
    p = np.exp(np.asarray(post[0])).reshape(len(sf.SUBSTRATES), -1).sum(axis=0)      # scale marginal
    s_map = float(sf.S_GRID[int(np.argmax(p))])
    assert abs(s_map - 0.90) <= 0.0125
    assert p[np.abs(sf.S_GRID - 0.90) <= 0.0125].sum() > 0.7       # 0.78 measured


def test_a_blank_frame_removes_the_bearings_a_turn_would_have_shown(tw):
    """After a 5 s drive at 51 kHz, a frame without the star leaves less mass at the scales that
    drive turns (0.9: the 57 kHz mode x0.9) than at those it does not move (1.1)."""
    mem = _memory(1, tw)
    k = 50
    tw_k = jnp.take_along_axis(tw[None], jnp.array([k])[:, None, None, None], axis=2)[:, :, 0]
    mem = mem._replace(pose=se2_step(mem.pose, tw_k, jnp.full((1, 1), 5.0)))
    no = jnp.zeros((1,), bool)
    mem, post = sf.filter_step(tw, SETTINGS, mem, no, no, jnp.zeros(1), jnp.zeros(1))
    p = np.exp(np.asarray(post[0]))
    i09, i11 = (int(np.argmin(np.abs(sf.S_GRID - s))) for s in (0.90, 1.10))
    assert p[i09] < 0.7 * p[i11]


def test_the_search_drive_turns_the_robot_the_belief_holds(tw):
    """A belief concentrated on one scale searches at that robot's clockwise turn (57 kHz x s)."""
    for s in (0.90, 1.00, 1.10):
        mem = _memory(1, tw)
        keep = np.zeros(tw.shape[0], bool)
        keep[:len(sf.S_GRID)] = np.abs(sf.S_GRID - s) <= 0.006              # glass hypotheses
        logw = jnp.where(jnp.asarray(keep)[None, :, None], mem.logw, -60.0)
        mem = mem._replace(logw=sf._normalise(logw, (1, 2)))
        f = int(sf.search_action(tw, mem)[0]) + 1
        assert abs(f - 57 * s) <= 1.5, (s, f)


def test_a_belief_with_no_drive_left_to_try_restarts_uniform(tw):
    """The star behind a robot that no search drive turns far enough: ``search_drive`` gives
    it no chance, and ``restarted`` forgets what the belief ruled out (only for the stuck
    episodes); the star ahead on the right: a good chance, and nothing restarts."""
    mem = _memory(2, tw)
    behind = np.abs(np.abs(sf.BEARINGS) - math.pi) < 0.1
    right = np.abs(sf.BEARINGS + 0.8) < 0.1
    keep = np.zeros(tw.shape[0], bool)
    keep[:len(sf.S_GRID)] = np.abs(sf.S_GRID - 1.0) <= 0.006                # glass, scale 1
    cells = jnp.asarray(np.stack([keep[:, None] & behind[None], keep[:, None] & right[None]]))
    mem = mem._replace(logw=sf._normalise(jnp.where(cells, 0.0, -60.0), (1, 2)))
    _, p = sf.search_drive(tw, mem)
    assert float(p[0]) < 0.01 and float(p[1]) > 0.5, p
    out = sf.restarted(mem, p < 0.02)
    np.testing.assert_allclose(np.exp(np.asarray(out.logw[0])), 1.0 / mem.logw[0].size, rtol=1e-5)
    np.testing.assert_array_equal(np.asarray(out.logw[1]), np.asarray(mem.logw[1]))


def test_the_first_belief_is_the_normalised_bearing_prior(tw):
    """``init_memory``: every episode's belief sums to 1, uniform over the hypotheses and the
    bearings of the prior, e^-30 below them elsewhere; it equals normalising the broadcast (what
    the controller did before it normalised once, outside the rollout)."""
    mem = _memory(3, tw, prior=(-130.0, -30.0))
    w = np.exp(np.asarray(mem.logw, np.float64))
    np.testing.assert_allclose(w.sum(axis=(1, 2)), 1.0, rtol=1e-5)
    inside = (sf.BEARINGS >= math.radians(-130.0)) & (sf.BEARINGS <= math.radians(-30.0))
    np.testing.assert_allclose(w[:, :, inside], 1.0 / (tw.shape[0] * inside.sum()), rtol=1e-5)
    assert np.all(w[:, :, ~inside] < 1e-13 * w[:, :, inside].max())
    old = sf._normalise(jnp.broadcast_to(jnp.asarray(np.where(inside, 0.0, -30.0), jnp.float32),
                                         mem.logw.shape), (1, 2))
    np.testing.assert_allclose(np.asarray(mem.logw), np.asarray(old), atol=2e-5)


def test_bad_settings_are_refused():
    policy = Controller("p", lambda *a: None, None, act=lambda env, state, params, key: None)
    with pytest.raises(ValueError, match="bearing_deg"):
        sf.scale_filter_controller(policy, bearing_deg=(30.0, -30.0))
    with pytest.raises(ValueError, match="memoryless"):
        sf.scale_filter_controller(policy._replace(init_memory=lambda n: None))
    with pytest.raises(ValueError, match="memoryless"):
        sf.scale_filter_controller(policy._replace(act=None))
    with pytest.raises(ValueError, match="substrates.*'carpet'"):
        sf.scale_filter_controller(policy, substrates=("glass", "carpet"))


def test_the_experiment_checks_and_settings(load_script):
    ex = load_script("experiments/scale_filter.py")
    with pytest.raises(ValueError, match="sigma_search"):
        ex._settings(["nonsense=1"])
    assert ex._settings(["identify=1"]).identify == 1.0
    row = lambda robot, succ, twf: {"robot": robot, "success": {"mean": succ}, "time_with_failures_s": {"mean": twf}}
    adaptive = {"results": {"f0_-10": {"rows": [{"controller": "own-sweep", "time_with_failures_s": {"mean": 100.0}}]},
                            "nominal": {"rows": [{"controller": "ppo-freq-duration",
                                                  "time_with_failures_s": {"mean": 60.0}}]}}}
    out = ex.checks([row("f0_-10", 0.96, 125.0), row("nominal", 0.99, 72.0)], adaptive)
    got = {(c["robot"], c["check"][:7]): c["passed"] for c in out}
    assert got == {("f0_-10", "success"): True, ("f0_-10", "time wi"): True, ("nominal", "time wi"): False}


@pytest.mark.slow
def test_the_diagnosis_runs_and_reports_the_map_and_the_turn_rates(load_script):
    """``experiments/scale_filter_diagnosis.py`` on a few episodes: the MAP's fractions are
    fractions, and at 51 kHz (the -10 % robot's clockwise turn) the robot turns clockwise, as the
    model says."""
    ex = load_script("experiments/scale_filter_diagnosis.py")
    out = ex.main(["--robot", "f0_-10", "--episodes", "24"])
    assert out["model"].startswith("dynamics-") and out["builds"] == 1
    assert 0 <= out["never_seen_failures"] <= out["failures"] <= 24
    fr = [v for v in out["map_within_tol"].values() if v is not None]
    assert fr and all(0.0 <= v <= 1.0 for v in fr)
    assert out["turn_rates"][51]["mean"] < 0 and out["turn_rates"][51]["model"] < 0

