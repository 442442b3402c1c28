"""The bristle model: physics directions, parity with the numpy twin, vmap / grad, bad input."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.config import ConfigError, from_dict, to_dict
from favbot_rl.physics import dynamics, model, model_np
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


def test_numpy_twin_parity_noisy_actuation(params):
    key = jax.random.PRNGKey(3)
    p = dynamics.perturb(key, params, 3.0)
    ns = dynamics.init_noise(jax.random.PRNGKey(4), p)
    normals, uniforms = dynamics.draw(jax.random.PRNGKey(5), 8)
    pose0 = np.array([1.0, -2.0, 0.3])
    for freq in (5, 9, 57):
        ref_pose, _, ref_tw = model_np.actuate_from_draws(
            pose0, (float(ns.speed), np.asarray(ns.f0), np.asarray(ns.mu)), freq, 2.0,
            model_np.to_numpy(p), np.asarray(normals), np.asarray(uniforms))
        with jax.enable_x64(True):
            pose, _, tw = dynamics.actuate_from_draws(
                jnp.asarray(pose0), _f64(ns), jnp.float64(freq), 2.0, _f64(p),
                jnp.asarray(normals, jnp.float64), jnp.asarray(uniforms, jnp.float64))
        np.testing.assert_allclose(np.asarray(pose), ref_pose, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(np.asarray(tw), ref_tw, rtol=1e-5, atol=1e-5)
        pose32, _, _ = dynamics.actuate_from_draws(jnp.asarray(pose0, jnp.float32), ns, freq, 2.0, p,
                                                   normals, uniforms)
        np.testing.assert_allclose(np.asarray(pose32), ref_pose, rtol=1e-3, atol=1e-3)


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
    batch = jax.vmap(lambda k: dynamics.perturb(k, params))(keys)
    tabs = jax.vmap(model.twist_table)(batch)
    assert tabs.shape == (8, 100, 3)
    assert np.all(np.isfinite(np.asarray(tabs)))
    assert float(jnp.std(tabs[:, 8, 0])) > 0  # the robots differ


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
