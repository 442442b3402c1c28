"""Camera renderer: geometry, labels, anti-aliasing, noise, parity with the numpy twin."""

from __future__ import annotations

import functools
import math

import chex
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import camera
from favbot_rl.camera import geometry as camera_geometry
from favbot_rl.camera import pixels as camera_render
from favbot_rl.camera import twin as camera_ref
from favbot_rl.config import ConfigError, from_dict, load
from favbot_rl.envs import viewer

RENDER = jax.jit(camera.render, static_argnames="static")
CLASS = jax.jit(camera.true_class, static_argnames="static")
UPRIGHT, FLOOR = camera.CameraStatic(), camera.CameraStatic(mode="floor")
GENERAL = camera.CameraStatic(star="general")
CLEAN = camera.CameraParams(noise_std=0.0)


def scene(dist, bearing_deg, theta=0.7, face_offset=0.0, origin=(5.0, -3.0)):
    """Robot at ``origin`` heading ``theta``; star ``dist`` cm away from the robot centre
    at ``bearing_deg``; card facing the robot (+ face_offset rad)."""
    ang = theta + math.radians(bearing_deg)
    pose = np.array([origin[0], origin[1], theta], np.float32)
    target = np.array([origin[0] + dist * math.cos(ang), origin[1] + dist * math.sin(ang),
                       ang + math.pi + face_offset], np.float32)
    return pose, target


def frame(pose, target, params=CLEAN, seed=0, static=UPRIGHT):
    return np.asarray(RENDER(pose, target, params, seed, static=static)).astype(np.int32)


def star_mask(pose, target, params=CLEAN, static=UPRIGHT):
    """Pixels the star changes (render vs the same scene with an unprinted card)."""
    blank = params.replace(star_level=params.card_level)
    return frame(pose, target, params, static=static) != frame(pose, target, blank, static=static)


def random_scenes(n, seed, max_bearing_deg=22.0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        pose, target = scene(rng.uniform(6, 80), rng.uniform(-max_bearing_deg, max_bearing_deg),
                             theta=rng.uniform(-math.pi, math.pi), face_offset=rng.uniform(-1.0, 1.0),
                             origin=rng.uniform(-30, 30, 2))
        out.append((pose, target, float(rng.uniform(-0.1, 0.1))))
    return out


def test_shape_dtype_and_config_defaults():
    cfg = load(camera.CameraConfig, "default", "camera")
    params, static = cfg.params(), cfg.static()
    assert static == UPRIGHT and hash(static) == hash(UPRIGHT)
    assert params.hfov_rad == pytest.approx(math.radians(60.0))
    code_defaults = camera.CameraConfig().params()
    for name in ("height_cm", "pitch_rad", "hfov_rad", "star_outer_cm", "noise_std"):
        assert getattr(code_defaults, name) == pytest.approx(getattr(camera.CameraParams(), name))
    pose, target = scene(20, 0)
    for st in (UPRIGHT, FLOOR):
        img = RENDER(pose, target, params, 3, static=st)
        assert img.shape == (30, 40) and img.dtype == jnp.uint8


def test_config_rejects_unknown_key_and_bad_value(tmp_path):
    path = tmp_path / "typo.yaml"
    path.write_text("height_cm: 3.0\nhieght_cm: 2.0\n")
    with pytest.raises(ConfigError, match="hieght_cm"):
        load(camera.CameraConfig, path, "camera")
    with pytest.raises(ConfigError, match="star_inner_ratio"):
        from_dict(camera.CameraConfig, {"star_inner_ratio": 1.5})
    with pytest.raises(ConfigError, match="mode"):
        from_dict(camera.CameraConfig, {"mode": "sideways"})
    with pytest.raises(ConfigError, match="star: general"):  # a ratio the fast star can't draw
        from_dict(camera.CameraConfig, {"star_inner_ratio": 0.3})
    cfg = from_dict(camera.CameraConfig, {"star": "general", "star_inner_ratio": 0.3, "pitch_deg": 10})
    assert cfg.static().star == "general" and cfg.params().star_inner_ratio == 0.3
    assert cfg.params().pitch_rad == pytest.approx(math.radians(10))


def test_vmap_over_pose_target_params_seed_matches_single_frames():
    scenes = random_scenes(6, seed=1)
    poses = jnp.asarray(np.stack([s[0] for s in scenes]))
    targets = jnp.asarray(np.stack([s[1] for s in scenes]))
    base = camera.CameraParams()
    params = jax.tree.map(lambda x: jnp.full(6, x, jnp.float32), base)
    params = params.replace(brightness=jnp.linspace(-0.1, 0.1, 6), pitch_rad=jnp.linspace(-0.1, 0.1, 6))
    seeds = jnp.arange(6, dtype=jnp.uint32) * 977
    batched = jax.jit(jax.vmap(functools.partial(camera.render, static=UPRIGHT)))
    imgs = np.asarray(batched(poses, targets, params, seeds))
    assert imgs.shape == (6, 30, 40) and imgs.dtype == np.uint8
    for i in range(6):
        single = RENDER(poses[i], targets[i], jax.tree.map(lambda x: x[i], params), seeds[i], static=UPRIGHT)
        np.testing.assert_array_equal(imgs[i], np.asarray(single))
    classes = jax.vmap(functools.partial(camera.true_class, static=UPRIGHT))(poses, targets, params)
    assert classes.shape == (6,) and classes.dtype == jnp.int32


def test_jit_traces_once_for_repeated_calls():
    chex.clear_trace_counter()

    @jax.jit
    @chex.assert_max_traces(n=1)
    def render(pose, target, params, seed):
        return camera.render(pose, target, params, seed)

    for i in range(3):
        pose, target = scene(15 + 10 * i, 5 * i)
        render(pose, target, CLEAN.replace(contrast=1.0 - 0.1 * i), jnp.uint32(i)).block_until_ready()


def test_star_shrinks_with_distance():
    counts, inks = [], []
    for dist in (10, 20, 40, 70):
        pose, target = scene(dist, 0)
        counts.append(int(star_mask(pose, target).sum()))
        blank = CLEAN.replace(star_level=CLEAN.card_level)
        inks.append((frame(pose, target, blank) - frame(pose, target)).sum())
    assert all(a > b for a, b in zip(counts, counts[1:])) and counts[-1] > 0, counts
    assert 3.0 < inks[0] / inks[1] < 5.0, inks  # area ~ 1 / distance^2


@pytest.mark.parametrize("bearing_deg, expected", [(20, 0), (0, 1), (-20, 2), (40, 3), (-40, 3), (180, 3)])
def test_bearing_to_column_third_and_class(bearing_deg, expected):
    pose, target = scene(30, bearing_deg)
    error = float(camera.bearing(pose, target)) - math.radians(bearing_deg)
    assert abs(math.remainder(error, 2 * math.pi)) < 1e-5
    assert int(CLASS(pose, target, CLEAN, static=UPRIGHT)) == expected
    mask = star_mask(pose, target)
    if expected == 3:
        assert mask.sum() == 0
    else:
        cols = np.nonzero(mask)[1]
        assert len(cols) > 5
        lo, hi = expected * 40 / 3, (expected + 1) * 40 / 3
        assert lo <= cols.min() and cols.max() < hi, (cols.min(), cols.max())


def test_left_right_mirror_symmetry():
    left = frame(*scene(25, 12, theta=0.0, origin=(0, 0)))
    right = frame(*scene(25, -12, theta=0.0, origin=(0, 0)))
    assert np.abs(left - right[:, ::-1]).max() <= 1  # mirror image, up to rounding
    assert np.abs(left - right).mean() > 5  # and really not the same picture


def test_antialiased_edges_have_intermediate_levels():
    pose, target = scene(18, 3)
    img, mask = frame(pose, target), star_mask(pose, target)
    star_tone, card_tone = 255 * CLEAN.star_level, 255 * CLEAN.card_level
    partial = mask & (img > star_tone + 3) & (img < card_tone - 3)
    assert partial.sum() >= 10
    levels = np.unique(img[mask])
    assert len(levels) >= 8  # a hard 0/1 mask would give one or two levels


def test_noise_seed_determinism_and_statistics():
    pose, target = scene(25, 5)
    noisy = camera.CameraParams(noise_std=0.03)
    a, b = frame(pose, target, noisy, seed=11), frame(pose, target, noisy, seed=11)
    c = frame(pose, target, noisy, seed=12)
    d = frame(pose, target, noisy, seed=np.array([11, 1], np.uint32))
    np.testing.assert_array_equal(a, b)
    assert (a != c).mean() > 0.5 and (a != d).mean() > 0.5
    resid = (a - frame(pose, target)).ravel()
    assert abs(resid.mean()) < 0.5
    assert resid.std() == pytest.approx(0.03 * 255, rel=0.12)
    assert abs(np.corrcoef(resid[:-1], resid[1:])[0, 1]) < 0.1  # neighbours independent


def test_perspective_foreshortening_of_turned_card():
    pose, target = scene(20, 0)
    turned = target.copy()
    turned[2] += math.radians(60)
    rows0, cols0 = np.nonzero(star_mask(pose, target))
    rows1, cols1 = np.nonzero(star_mask(pose, turned))
    width0, width1 = np.ptp(cols0) + 1, np.ptp(cols1) + 1
    height0, height1 = np.ptp(rows0) + 1, np.ptp(rows1) + 1
    assert width1 < 0.75 * width0 and height1 >= 0.85 * height0


def test_card_seen_from_behind_is_blank():
    pose, target = scene(20, 0)
    target[2] += math.pi  # printed face points away from the robot
    img = frame(pose, target)
    assert star_mask(pose, target).sum() == 0
    assert (np.abs(img - 255 * CLEAN.card_level) <= 1).sum() > 20  # the card's back is drawn
    assert int(CLASS(pose, target, CLEAN, static=UPRIGHT)) == 3


def test_floor_mode_star_lies_below_horizon():
    params = CLEAN.replace(pitch_rad=0.35)
    pose, target = scene(12, 0)
    rows, _ = np.nonzero(star_mask(pose, target, params, FLOOR))
    horizon = 15 - camera.CameraParams().focal_px(40) * math.tan(0.35)
    assert len(rows) > 5 and rows.min() > horizon
    assert int(CLASS(pose, target, params, static=FLOOR)) == 1


def test_parity_with_numpy_twin_on_random_visible_scenes():
    """50 scenes: 25 upright pentagram, 10 upright and 15 floor stars of other ratios."""
    maes = []
    cases = ([(s, UPRIGHT) for s in random_scenes(25, seed=7)]
             + [(s, GENERAL) for s in random_scenes(10, seed=9)]
             + [(s, FLOOR.replace(star="general")) for s in random_scenes(15, seed=8)])
    for i, ((pose, target, pitch), static) in enumerate(cases):
        params = camera.CameraParams(pitch_rad=pitch + (0.3 if static.mode == "floor" else 0.0),
                                     brightness=0.05 * math.sin(i), contrast=1.0 + 0.2 * math.cos(i),
                                     star_inner_ratio=0.3 + 0.25 * (i % 5) / 4)
        assert int(CLASS(pose, target, params, static=static)) < 3
        jx = frame(pose, target, params, seed=i, static=static)
        ref = camera_ref.render_np(pose, target, params, i, static).astype(np.int32)
        maes.append(np.abs(jx - ref).mean())
    assert max(maes) <= 2.0 and np.mean(maes) < 1.0, (max(maes), np.mean(maes))


def test_parity_when_card_crosses_behind_the_camera():
    pose = np.array([0.0, 0.0, 0.0], np.float32)
    target = np.array([2.5, 2.5, -math.pi / 2], np.float32)  # card beside the robot, along x
    params = CLEAN.replace(card_half_width_cm=4.0)
    jx = frame(pose, target, params)
    ref = camera_ref.render_np(pose, target, params, 0, UPRIGHT).astype(np.int32)
    assert np.abs(jx - ref).mean() <= 2.0
    assert (np.abs(jx - 255 * CLEAN.card_level) <= 2).sum() > 20  # the card is in view


def test_supersampling_agrees_with_analytic_coverage():
    st2 = camera.CameraStatic(supersample=2)
    pose, target = scene(25, -8, face_offset=0.5)
    a, b = frame(pose, target), frame(pose, target, static=st2)
    ref = camera_ref.render_np(pose, target, CLEAN, 0, st2).astype(np.int32)
    assert np.abs(a - b).mean() < 1.0 and np.abs(b - ref).mean() <= np.abs(a - ref).mean() + 0.05


def test_true_class_agrees_with_rendered_star_centroid():
    for pose, target, _ in random_scenes(20, seed=3, max_bearing_deg=28.0):
        mask = star_mask(pose, target)
        cls = int(CLASS(pose, target, CLEAN, static=UPRIGHT))
        u, v, depth, _ = camera.project_centre(pose, target, CLEAN)
        if cls == 3:
            assert not (0 <= float(u) < 40) or mask.sum() == 0 or not (0 <= float(v) < 30)
            continue
        if min(abs(float(u) - b) for b in (40 / 3, 80 / 3)) < 1.5 or mask.sum() < 4:
            continue  # too close to a boundary (or too small) for a centroid to decide
        cols = np.nonzero(mask)[1] + 0.5
        weights = (255 * CLEAN.card_level - frame(pose, target))[mask]
        assert int(np.average(cols, weights=weights) * 3 // 40) == cls


def test_viewer_topdown_shows_robot_trail_and_inset():
    pose, target = scene(25, 10, origin=(-10.0, 0.0))
    cam_frame = np.asarray(RENDER(pose, target, camera.CameraParams(), 5, static=UPRIGHT))
    trail = np.stack([np.linspace(-30, -10, 20), np.linspace(-15, 0, 20)], -1)
    img = viewer.render_topdown(trail, pose, target, cam_frame, arena_half_cm=50.0, size_px=400)
    assert img.shape == (400, 400, 3) and img.dtype == np.uint8
    inset = np.repeat(np.repeat(cam_frame, 4, 0), 4, 1)
    np.testing.assert_array_equal(img[2:122, 400 - 2 - 160:398, 0], inset)
    scale = 400 / 100.0
    rx, ry = int((pose[0] + 50) * scale), int((50 - pose[1]) * scale)
    patch = img[ry - 8:ry + 9, rx - 8:rx + 9]
    assert (np.abs(patch.astype(int) - viewer.BACKGROUND).sum(-1) > 100).any()  # robot drawn
    tx, ty = int((trail[5, 0] + 50) * scale), int((50 - trail[5, 1]) * scale)
    assert (np.abs(img[ty - 2:ty + 3, tx - 2:tx + 3].astype(int) - viewer.TRAIL).sum(-1) < 60).any()


def test_star_models_agree_at_the_pentagram_ratio_and_general_honours_ratio():
    pose, target = scene(14, 6, face_offset=0.4)
    regular = CLEAN.replace(star_inner_ratio=camera.PENTAGRAM_RATIO)
    fast, general = frame(pose, target, regular), frame(pose, target, regular, static=GENERAL)
    assert np.abs(fast - general).max() <= 1
    thin = star_mask(pose, target, CLEAN.replace(star_inner_ratio=0.25), GENERAL).sum()
    fat = star_mask(pose, target, CLEAN.replace(star_inner_ratio=0.55), GENERAL).sum()
    assert fat > 1.3 * thin
    np.testing.assert_array_equal(frame(pose, target, CLEAN.replace(star_inner_ratio=0.25)), fast)


@pytest.mark.parametrize("dist", [200.0, 300.0])
def test_far_flat_card_thinner_than_a_pixel_keeps_its_true_ink(dist):
    pose = np.array([0.0, 0.0, 0.3], np.float32)
    target = np.array([dist * math.cos(0.35), dist * math.sin(0.35), 1.0], np.float32)
    jx = frame(pose, target, static=FLOOR)
    ref = camera_ref.render_np(pose, target, CLEAN, 0, FLOOR).astype(np.int32)
    assert np.abs(jx - ref).max() <= 10 and np.abs(jx - ref).sum() <= 400
    assert (jx != frame(pose, target, CLEAN.replace(card_level=CLEAN.floor_level), static=FLOOR)).any()


# ---------------------------------------------------------------- speed-up guards (issue 3)

@pytest.fixture(scope="module")
def ref(load_script):
    """benchmarks/render_reference.py: a frozen reference renderer (same scene model and noise)."""
    return load_script("benchmarks/render_reference.py")


def _wide_scenes(n, seed):
    """n (pose, target) pairs from near (0.5 cm) to far (300 cm), any bearing and facing,
    and batched camera params with pitch, fov, star and card sizes varied."""
    rng = np.random.default_rng(seed)
    th = rng.uniform(-math.pi, math.pi, n)
    dist = np.exp(rng.uniform(math.log(0.5), math.log(300.0), n))
    bear = rng.uniform(-math.pi, math.pi, n) * np.where(rng.random(n) < 0.6, 0.3, 1.0)
    face = th + bear + math.pi + rng.uniform(-math.pi, math.pi, n) * np.where(rng.random(n) < 0.5, 0.3, 1.0)
    poses = np.stack([rng.uniform(-20, 20, n), rng.uniform(-20, 20, n), th], -1).astype(np.float32)
    targets = np.stack([poses[:, 0] + dist * np.cos(th + bear), poses[:, 1] + dist * np.sin(th + bear),
                        face], -1).astype(np.float32)
    outer = rng.uniform(1.0, 3.0, n)
    tight = np.arange(n) % 3 == 0  # star tips touching the card's edges
    params = jax.tree.map(lambda x: jnp.full((n,), x, jnp.float32), camera.CameraParams())
    params = params.replace(
        pitch_rad=jnp.asarray(rng.uniform(-0.5, 0.6, n), jnp.float32),
        hfov_rad=jnp.asarray(rng.uniform(0.5, 2.5, n), jnp.float32),
        star_outer_cm=jnp.asarray(outer, jnp.float32),
        star_inner_ratio=jnp.asarray(rng.uniform(0.2, 0.7, n), jnp.float32),
        card_half_width_cm=jnp.asarray(np.where(tight, outer, rng.uniform(3.0, 6.0, n)), jnp.float32),
        card_half_height_cm=jnp.asarray(np.where(tight, outer, 3.0), jnp.float32),
        brightness=jnp.asarray(rng.uniform(-0.1, 0.1, n), jnp.float32))
    return poses, targets, params, jnp.arange(n, dtype=jnp.uint32) * 7919


STATICS = [UPRIGHT, FLOOR, GENERAL, FLOOR.replace(star="general"), camera.CameraStatic(supersample=2),
           camera.CameraStatic(rows=24, cols=32)]


@pytest.mark.parametrize("static", STATICS, ids=lambda s: f"{s.mode}-{s.star}-{s.supersample}-{s.rows}")
def test_matches_the_frozen_reference_renderer(static, ref):
    """Same scene model and noise: the frozen old renderer differs by float rounding only."""
    poses, targets, params, seeds = _wide_scenes(1500, seed=11)
    new = jax.jit(jax.vmap(functools.partial(camera.render, static=static)))(poses, targets, params, seeds)
    old = jax.jit(jax.vmap(functools.partial(ref.render_reference, static=static)))(
        poses, targets, params, seeds)
    diff = np.abs(np.asarray(new).astype(int) - np.asarray(old))
    assert diff.max() <= 1 and diff.mean() < 1e-4, (diff.max(), diff.mean())


@pytest.mark.parametrize("static", STATICS, ids=lambda s: f"{s.mode}-{s.star}-{s.supersample}-{s.rows}")
def test_rows_the_card_cannot_reach_are_exactly_background(static):
    """The coverage pass skipped on rows outside the card's image changes no pixel."""
    poses, targets, params, seeds = _wide_scenes(3000, seed=12)
    skip, full = (jax.jit(jax.vmap(functools.partial(camera_render._render, static=static, skip_rows=s)))
                  (poses, targets, params, seeds) for s in (True, False))
    np.testing.assert_array_equal(np.asarray(skip), np.asarray(full))
    fr = jax.jit(jax.vmap(lambda p, t, c, s: camera_geometry._frame(p, t, c, s, static)))(
        poses, targets, params, seeds)
    lo, hi = (np.asarray(x) for x in fr.rows)
    rows = np.clip(np.minimum(hi, static.rows) - np.maximum(lo, 0), 0, static.rows)
    assert 0.2 < rows.mean() / static.rows < 0.8  # the scenes exercise both branches


def test_uint8_conversion_saturates_and_extreme_levels_clip(ref):
    """render relies on XLA's float -> uint8 conversion saturating (no explicit clip)."""
    x = jnp.array([-300.0, -0.5, 0.7, 254.99, 255.5, 256.0, 1e9, jnp.nan, jnp.inf, -jnp.inf])
    np.testing.assert_array_equal(np.asarray(jax.jit(lambda x: x.astype(jnp.uint8))(x)),
                                  [0, 0, 0, 254, 255, 255, 255, 0, 255, 0])
    pose, target = scene(20, 0)
    noisy = camera.CameraParams(noise_std=0.2)
    assert np.all(frame(pose, target, noisy.replace(brightness=2.0)) == 255)
    assert np.all(frame(pose, target, noisy.replace(brightness=-2.0)) == 0)
    for b in (-0.45, 0.45):
        p = noisy.replace(brightness=b)
        old = jax.jit(ref.render_reference, static_argnames="static")(pose, target, p, 3, static=UPRIGHT)
        old = np.asarray(old)
        assert np.abs(frame(pose, target, p, seed=3) - old).max() <= 1


def test_sincos_accuracy():
    x = np.concatenate([np.linspace(-30.0, 30.0, 100001), np.random.default_rng(0).uniform(-1e4, 1e4, 20000)])
    c, s = jax.jit(camera_geometry._sincos)(jnp.asarray(x, jnp.float32))
    x32 = x.astype(np.float32).astype(np.float64)
    assert np.abs(np.asarray(c) - np.cos(x32)).max() < 2e-7
    assert np.abs(np.asarray(s) - np.sin(x32)).max() < 2e-7
