"""The bristle model: physics directions, parity with the numpy twin, vmap / grad, bad input."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.config import ConfigError, from_dict, to_dict
from favbot_rl.physics import dynamics, model, model_np, passage
from favbot_rl.physics.params import RobotConfig, load_robot


@pytest.fixture(scope="module")
def cfg():
    return load_robot("favbot")


@pytest.fixture(scope="module")
def params(cfg):
    return cfg.params()


def _with_bristle(cfg, **kw):
    bristles = tuple(dataclasses.replace(b, **kw) for b in cfg.bristles)
    return cfg.replace(bristles=bristles)


def test_thicker_bristles_raise_resonances(cfg):
    f0 = np.asarray(model.mode_frequencies_khz(cfg.params()))
    thick = _with_bristle(cfg, diameter_mm=0.9)
    f0_thick = np.asarray(model.mode_frequencies_khz(thick.params()))
    d0 = np.array([cfg.bristles[m.bristle].diameter_mm for m in cfg.modes])
    assert np.all(f0_thick > f0)
    np.testing.assert_allclose(f0_thick / f0, 0.9 / d0, rtol=1e-5)  # f ~ d


def test_shorter_bristles_shift_modes_up(cfg):
    f0 = np.asarray(model.mode_frequencies_khz(cfg.params()))
    short = np.asarray(model.mode_frequencies_khz(_with_bristle(cfg, length_mm=10.0).params()))
    np.testing.assert_allclose(short / f0, (12.0 / 10.0) ** 2, rtol=1e-5)  # f ~ 1 / L^2


def test_more_friction_slows_the_robot(cfg):
    """Every slipping contact drifts slower, and so does the body at the paper's modes."""
    def drift(c):
        p = c.params()
        return np.stack([np.linalg.norm(np.asarray(model.contact_state(float(f), p)[0]), axis=-1)
                         for f in range(1, 101)])
    base, sticky = drift(cfg), drift(cfg.replace(mu_s=1.3))
    moving = base > 0.05
    assert moving.sum() >= 20
    assert np.all(sticky[moving] < base[moving])
    v = lambda c: np.hypot(*np.asarray(model.twist_table(c.params()))[:, :2].T)
    vb, vs = v(cfg), v(cfg.replace(mu_s=1.3))
    for f in (5, 9, 11, 57):   # (at 59 kHz contacts partly cancel: net speed may not drop)
        assert vs[f - 1] < vb[f - 1], f
    assert vs.sum() < 0.8 * vb.sum()


def test_beam_theory_matches_the_physics_notes(cfg):
    """Clamped-guided first mode of the 0.51 mm wire: 3.9 kHz (physics-notes table)."""
    mode = dataclasses.replace(cfg.modes[0], bristle=1, boundary="guided", order=1, calib=1.0)
    one = cfg.replace(modes=(mode,), load_f0_coupling=0.0)
    assert float(model.mode_frequencies_khz(one.params())[0]) == pytest.approx(3.87, abs=0.02)


def _f64(tree):
    return jax.tree_util.tree_map(lambda x: jnp.asarray(x, jnp.float64), tree)


def test_numpy_twin_parity(params):
    """Same equations: float64 JAX vs the numpy twin to 1e-5; the float32 model to 1e-4."""
    pn = model_np.to_numpy(params)
    np_tab = model_np.twist_table(pn)
    with jax.enable_x64(True):
        jax_tab64 = np.asarray(model.twist_table(_f64(params), jnp.arange(1, 101, dtype=jnp.float64)))
    np.testing.assert_allclose(jax_tab64, np_tab, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(np.asarray(model.twist_table(params)), np_tab, rtol=1e-4, atol=1e-4)


def test_numpy_twin_parity_noisy_drive(params):
    """The integrator (OU speed with its integral, Poisson kicks as arcs, diffusion, drift)
    against the numpy twin: float64 to 1e-5, float32 to 1e-3."""
    p = dynamics.perturb(jax.random.PRNGKey(3), params, 3.0)
    ns = dynamics.init_noise(jax.random.PRNGKey(4), p).replace(since=jnp.float32(1.3))
    draws = dynamics.draw(jax.random.PRNGKey(5), 6, 12)
    pose0 = np.array([1.0, -2.0, 0.3])
    h = np.array([0.5, 0.5, 0.7, 0.0, 1.1, 0.2])
    start = np.array([True, False, True, False, False, True])
    for freq in (5, 9, 10, 57):
        freqs = np.full(6, float(freq))
        ref_pose, ref_ns, ref_poses = model_np.integrate(
            pose0, (float(ns.speed), np.asarray(ns.f0), np.asarray(ns.mu), float(ns.since)), freqs, h,
            start, model_np.to_numpy(p), *(np.asarray(a) for a in draws))
        with jax.enable_x64(True):
            pose, ns64, poses, _ = dynamics.integrate(jnp.asarray(pose0), _f64(ns), jnp.asarray(freqs), jnp.asarray(h),
                                                      jnp.asarray(start), _f64(p), model.derive(_f64(p)), _f64(draws))
        np.testing.assert_allclose(np.asarray(poses), ref_poses, rtol=1e-5, atol=1e-5)
        assert float(ns64.speed) == pytest.approx(ref_ns[0], abs=1e-9)
        pose32, _, _, _ = dynamics.integrate(jnp.asarray(pose0, jnp.float32), ns, freqs, h, start, p,
                                             model.derive(p), draws)
        np.testing.assert_allclose(np.asarray(pose32), ref_pose, rtol=1e-3, atol=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("freq", [5.0, 9.0, 57.0])
def test_a_drive_has_the_same_distribution_however_it_is_cut(params, freq):
    """4 s at one frequency as 1 piece or as 8: the end pose's mean and spread agree (4000
    robots; two-sample z-scores of the means and ratios of the standard deviations)."""
    p = dynamics.perturb(jax.random.PRNGKey(0), params, 0.0)
    d = model.derive(p)

    def run(n, key):
        k_ns, k_d = jax.random.split(key)
        ns = dynamics.init_noise(k_ns, p)
        h, start = dynamics.drive_pieces(4.0, 4.0 / n, n)
        pose, _, _, _ = dynamics.integrate(jnp.zeros(3), ns, freq, h, start, p, d, dynamics.draw(k_d, n, 12))
        return pose
    keys = jax.random.split(jax.random.PRNGKey(1), 4000)
    a = np.asarray(jax.jit(jax.vmap(lambda k: run(1, k)))(keys))
    b = np.asarray(jax.jit(jax.vmap(lambda k: run(8, k)))(jax.random.split(jax.random.PRNGKey(2), 4000)))
    se = np.sqrt((a.var(0) + b.var(0)) / len(a)) + 1e-9
    assert np.all(np.abs(a.mean(0) - b.mean(0)) / se < 4.0), (a.mean(0), b.mean(0))
    sd_a, sd_b = a.std(0), b.std(0)
    assert np.all(np.abs(sd_a - sd_b) <= 0.1 * np.maximum(sd_a, sd_b) + 1e-4), (sd_a, sd_b)


def test_ou_integral_moments():
    """The exact joint draw of an OU value and its integral: sample moments vs closed form."""
    tau, sigma, h, x0 = 0.5, 0.06, 1.3, 0.05
    z = np.asarray(jax.random.normal(jax.random.PRNGKey(0), (2, 200_000)))
    x_h, integral = dynamics.ou_with_integral(x0, z[0], z[1], h, tau, sigma)
    x_h, integral = np.asarray(x_h), np.asarray(integral)
    a = np.exp(-h / tau)
    assert x_h.mean() == pytest.approx(a * x0, abs=5e-4)
    assert integral.mean() == pytest.approx(x0 * tau * (1 - a), abs=5e-4)
    assert integral.var() == pytest.approx(sigma ** 2 * tau ** 2 * (2 * h / tau - 3 + 4 * a - a * a), rel=0.02)
    assert np.cov(x_h, integral)[0, 1] == pytest.approx(sigma ** 2 * tau * (1 - a) ** 2, rel=0.03)


def test_kick_slots_hold_the_poisson_tail(params):
    """The static kick slots (``EnvConfig.kick_slots`` per piece in the env, 3 per video frame
    in the sweep) leave a tail mass below 1e-3 at every commanded frequency of the nominal robot."""
    from scipy import stats

    from favbot_rl.envs.config import EnvConfig

    d = model.derive(params)
    n = params.noise
    tw, bounce = jax.vmap(lambda f: model.twist_and_bounce(f, params, d))(jnp.arange(1.0, 101.0))
    lam = n.kick_rate_per_cm * jnp.hypot(tw[:, 0], tw[:, 1]) + n.bounce_kick_rate * bounce
    op = 5.0 * (1 + 4 * float(n.speed_sigma))            # the longest drive, speed 4 sigma up
    assert float(stats.poisson.sf(EnvConfig().kick_slots, float(lam.max()) * op)) < 1e-3
    assert float(stats.poisson.sf(dynamics.FRAME_KICK_SLOTS, float(lam.max()) * op / 30 / 5.0)) < 1e-3


def test_first_hit_on_arcs_matches_dense_sampling():
    """The analytic entry of a drive's arcs into a disc = the first of 20,000 sampled points."""
    rng = np.random.default_rng(0)
    trials = []
    for _ in range(200):
        tw = [rng.uniform(0, 6), rng.uniform(-1, 1), rng.choice([0.0, rng.uniform(-1, 1)])]
        start = [0.0, 0.0, rng.uniform(-np.pi, np.pi)]
        g = float(rng.uniform(0.5, 6.0))
        trials.append((tw, start, g, rng.uniform(-15, 15, 2)))
    tw, start, g, star = (jnp.asarray(np.array(x), jnp.float32) for x in zip(*trials))

    def hit_one(tw, start, g, star):
        path = dynamics.Path(start=start[None], length=g[None], t0=jnp.zeros(1), rate=jnp.ones(1),
                             twist=tw[None], drift=jnp.zeros((1, 2)))
        return passage.first_hit(path, star, 4.0)

    hit, t, pose = jax.jit(jax.vmap(hit_one))(tw, start, g, star)
    us = np.linspace(0.0, 1.0, 20_000)[None] * np.asarray(g)[:, None]             # (200, 20000)
    pts = np.asarray(jax.jit(jax.vmap(jax.vmap(dynamics.se2_step, (None, None, 0)), (0, 0, 0)))(
        start, tw, jnp.asarray(us, jnp.float32)))
    inside = np.linalg.norm(pts[..., :2] - np.asarray(star)[:, None], axis=-1) <= 4.0
    for trial in range(len(trials)):
        assert bool(hit[trial]) == bool(inside[trial].any()), trial
        if inside[trial].any():
            u0 = us[trial, np.argmax(inside[trial])]
            assert float(t[trial]) == pytest.approx(u0, abs=2e-3 * float(g[trial]) + 1e-4), trial
            assert np.linalg.norm(np.asarray(pose[trial, :2]) - np.asarray(star[trial])) == pytest.approx(
                4.0 if u0 > 0 else np.linalg.norm(np.asarray(start[trial, :2] - star[trial])), abs=0.02)


def test_first_hit_exact_on_nearly_straight_arcs_matches_dense_sampling():
    """Arcs turning by less than 0.05 rad: ``exact=True`` finds the entry (Newton from the
    sag-grown tangent line) as the first of 20,000 sampled points, to 2e-3 cm; the default
    tangent line misplaces some by over 0.05 cm (up to 0.3, experiments/first_hit_accuracy.py)."""
    rng = np.random.default_rng(5)
    n = 400
    g = rng.uniform(0.5, 5.0, n)
    omega = rng.uniform(1e-4, 0.05, n) * rng.choice([-1.0, 1.0], n) / g
    tw = np.stack([rng.uniform(0.5, 6.0, n), rng.uniform(-1.0, 1.0, n), omega], -1)
    start = np.stack([np.zeros(n), np.zeros(n), rng.uniform(-np.pi, np.pi, n)], -1)
    f32 = lambda x: jnp.asarray(x, jnp.float32)
    near = np.asarray(jax.vmap(dynamics.se2_step)(f32(start), f32(tw), f32(rng.uniform(0.3, 1.0, n) * g)))
    star = near[:, :2] + rng.uniform(-4.4, 4.4, (n, 2))
    us = np.linspace(0.0, 1.0, 20_000)[None] * g[:, None]
    pts = np.asarray(jax.jit(jax.vmap(jax.vmap(dynamics.se2_step, (None, None, 0)), (0, 0, 0)))(
        f32(start), f32(tw), f32(us)))
    dist = np.linalg.norm(pts[..., :2] - star[:, None], axis=-1)
    inside = dist <= 4.0
    u0 = us[np.arange(n), np.argmax(inside, axis=1)]
    grazing = np.abs(dist.min(axis=1) - 4.0) < 2e-3     # a verdict may differ only there
    errors = {}
    for exact in (False, True):
        def hit_one(tw, start, g, star):
            path = dynamics.Path(start=start[None], length=g[None], t0=jnp.zeros(1), rate=jnp.ones(1),
                                 twist=tw[None], drift=jnp.zeros((1, 2)))
            return passage.first_hit(path, star, 4.0, exact=exact)

        hit, t, pose = map(np.asarray, jax.jit(jax.vmap(hit_one))(f32(tw), f32(start), f32(g), f32(star)))
        entered = hit & inside.any(axis=1) & ~inside[:, 0]
        assert entered.sum() > 100
        errors[exact] = np.abs(np.linalg.norm(pose[:, :2] - star, axis=1) - 4.0)[entered].max()
        if exact:
            assert not np.any((hit != inside.any(axis=1)) & ~grazing)
            assert np.abs(t - u0)[entered].max() <= 2e-3 * g.max()
    assert errors[True] < 2e-3 < 0.05 < errors[False]


def test_exact_hit_is_an_env_setting():
    """``env.exact_hit`` reaches the env's static settings (a compile-time switch) and is
    checked: a non-bool names the field."""
    from favbot_rl.config import ConfigError
    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.envs.core import FavbotEnv
    assert FavbotEnv(EnvConfig(exact_hit=True)).static.exact_hit and not FavbotEnv().static.exact_hit
    with pytest.raises(ConfigError, match="env.exact_hit"):
        EnvConfig(exact_hit="yes")


def test_may_hit_screens_conservatively(params):
    """``may_hit`` is False only where ``first_hit`` finds no hit: real drives of a perturbed
    robot (frequencies 1-100 kHz, 0.1-5 s, 16 kick slots, the drift of a tilted floor),
    stars placed near their end poses and near random points along them, and far away."""
    p = params
    rng = np.random.default_rng(3)
    n = 3000
    keys = jax.random.split(jax.random.PRNGKey(3), n)
    freq = jnp.asarray(rng.integers(1, 101, n), jnp.float32)
    dur = jnp.asarray(rng.uniform(0.1, 5.0, n), jnp.float32)

    def drive(key, f, t):
        k_robot, k_noise, k_drive = jax.random.split(key, 3)
        robot = dynamics.perturb(k_robot, p, scale=3.0)
        _, _, path = dynamics.actuate(k_drive, jnp.zeros(3), dynamics.init_noise(k_noise, robot), f, t, robot,
                                      kicks=16)
        return path

    paths = jax.jit(jax.vmap(drive))(keys, freq, dur)
    ends = np.asarray(paths.start[:, -1, :2])
    where = rng.choice(3, n)                                 # near the end, near an arc start, far
    arc = np.asarray(paths.start[np.arange(n), rng.integers(0, paths.start.shape[1], n), :2])
    star = np.where((where == 0)[:, None], ends, np.where((where == 1)[:, None], arc, 0.0))
    star = star + rng.uniform(-9.0, 9.0, (n, 2)) + (where == 2)[:, None] * 150.0
    radius = jnp.asarray(rng.uniform(1.0, 6.0, n), jnp.float32)
    star = jnp.asarray(star, jnp.float32)
    hit = np.asarray(jax.jit(jax.vmap(passage.first_hit))(paths, star, radius)[0])
    near = np.asarray(jax.jit(jax.vmap(passage.may_hit))(paths, star, radius))
    assert not np.any(hit & ~near), np.flatnonzero(hit & ~near)
    assert hit.sum() > 200 and (~near).sum() > 1000, (hit.sum(), (~near).sum())   # enough of both to test
    assert not near[where == 2].any()                         # 200 cm away: screened out


def test_se2_step_is_exact_arc():
    """Constant twist: the robot moves on a circle of radius v / omega."""
    tw = jnp.array([2.0, 0.0, 0.5])
    pose = jnp.zeros(3)
    for _ in range(10):
        pose = dynamics.se2_step(pose, tw, 0.3)
    one = dynamics.se2_step(jnp.zeros(3), tw, 3.0)
    np.testing.assert_allclose(np.asarray(pose), np.asarray(one), atol=1e-5)
    centre = np.array([0.0, 4.0])  # radius 2 / 0.5 = 4 cm to the left
    assert np.linalg.norm(np.asarray(one[:2]) - centre) == pytest.approx(4.0, abs=1e-5)
    straight = dynamics.se2_step(jnp.array([0.0, 0.0, np.pi / 2]), jnp.array([1.0, 0.0, 0.0]), 2.0)
    np.testing.assert_allclose(np.asarray(straight), [0.0, 2.0, np.pi / 2], atol=1e-6)


def test_vmap_over_parameter_sets(params, cfg):
    keys = jax.random.split(jax.random.PRNGKey(0), 8)
    tabs = jax.jit(lambda ks: jax.vmap(model.twist_table)(jax.vmap(lambda k: dynamics.perturb(k, params))(ks)))(keys)
    assert tabs.shape == (8, 100, 3)
    assert np.all(np.isfinite(np.asarray(tabs)))
    assert float(jnp.std(tabs[:, 8, 0])) > 0  # the robots differ


@pytest.mark.slow
def test_grad_through_the_sweep(params):
    def loss(p):
        return jnp.sum(model.twist_table(p) ** 2)
    g = jax.grad(loss)(params)
    for name in ("mode_calib", "mode_q", "mode_gain", "mu_s", "speed_scale"):
        arr = np.asarray(getattr(g, name))
        assert np.all(np.isfinite(arr)) and np.any(arr != 0), name


def test_perturb_is_deterministic_and_scale_zero_is_nominal(params, cfg):
    a = dynamics.perturb(jax.random.PRNGKey(1), params)
    b = dynamics.perturb(jax.random.PRNGKey(1), params)
    assert jax.tree_util.tree_all(jax.tree_util.tree_map(lambda x, y: bool(jnp.all(x == y)), a, b))
    z = dynamics.perturb(jax.random.PRNGKey(1), params, 0.0)
    np.testing.assert_allclose(np.asarray(model.twist_table(z)), np.asarray(model.twist_table(params)))


def test_substrates_are_parameter_sets(cfg):
    v = {s: float(model.twist(9.0, cfg.replace(substrate=s).params())[0]) for s in ("glass", "teflon", "silicon")}
    assert v["glass"] > v["teflon"] > 0 and v["glass"] > v["silicon"]


@pytest.mark.parametrize("change, match", [
    (dict(mu_s=-1.0), "mu_s"),
    (dict(substrate="ice"), "glass"),
    (dict(payload_g=-1.0), "payload_g"),
])
def test_bad_robot_values_are_refused(cfg, change, match):
    with pytest.raises(ConfigError, match=match):
        cfg.replace(**change)


def test_bad_geometry_and_q_are_refused(cfg):
    data = to_dict(cfg)
    data["bristles"][0]["diameter_mm"] = 0.0
    with pytest.raises(ConfigError, match="diameter_mm"):
        from_dict(RobotConfig, data)
    data = to_dict(cfg)
    data["modes"][2]["q"] = -3.0
    with pytest.raises(ConfigError, match="quality factor"):
        from_dict(RobotConfig, data)


def test_unknown_or_ill_typed_key_is_refused(cfg):
    data = to_dict(cfg)
    data["frobnicate"] = 1
    with pytest.raises(ConfigError, match=r"frobnicate.*valid keys"):
        from_dict(RobotConfig, data)
    data = to_dict(cfg)
    data["mass_g"] = "heavy"
    with pytest.raises(ConfigError, match="mass_g"):
        from_dict(RobotConfig, data)
    data = to_dict(cfg)
    data["modes"][0]["boundary"] = "glued"
    with pytest.raises(ConfigError, match="glued"):
        from_dict(RobotConfig, data)


def test_config_round_trips(cfg):
    assert from_dict(RobotConfig, to_dict(cfg)) == cfg


@pytest.mark.parametrize("bad", [0, 101, -5, 2.5])
def test_frequency_outside_range_is_refused(params, bad):
    with pytest.raises(ValueError, match=r"1\.\.100"):
        model.twist_at(bad, params)
    assert np.asarray(model.twist_at(9, params)).shape == (3,)
