"""AutoReset: the compacted fresh-scenario paths give the same rollouts as drawing for all;
the batched transition's compacted success test gives the same transitions as testing all."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import camera
from favbot_rl import config as cfgio
from favbot_rl.envs import core
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.wrappers import AutoReset, default_reset_caps
from favbot_rl.physics import dynamics, model, passage
from favbot_rl.physics.params import load_robot

N = 16


def _rollout(env, caps, steps=14, seed=0):
    wrapped = AutoReset(env, N, reset_caps=caps)
    state = jax.jit(wrapped.reset)(jax.random.PRNGKey(seed))
    step = jax.jit(wrapped.step)
    states, counts = [], []
    for t in range(steps):
        state = step(state, jnp.asarray((np.arange(N) * 7 + 3 * t) % 100, jnp.int32))
        states.append(jax.device_get(state))
        counts.append(int(np.asarray(state.done).sum()))
    return states, counts


def _leaves_match(a, b):
    """Integers, keys and flags equal bitwise, floats to float32 rounding."""
    for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)):
        x, y = np.asarray(x), np.asarray(y)
        if np.issubdtype(x.dtype, np.floating):
            np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-5)
        else:
            np.testing.assert_array_equal(x, y)


def test_default_caps():
    assert default_reset_caps(4096) == (128, 512)
    assert default_reset_caps(16) == (1, 2)
    assert default_reset_caps(1) == ()


@pytest.mark.slow
def test_compacted_resets_match_drawing_for_every_env():
    """Every path draws env i's scenario from env i's key: integers, keys and flags equal
    bitwise, floats to float32 rounding (XLA may vectorise the scenario's trigonometry
    differently for a batch of 1, 2 or 16: one such 1-ulp difference, 1.9e-6 on a 24.6 cm star
    position, was seen on the refitted robot). A wrong key would move a star by centimetres."""
    # short, jittery control cycles: episodes time out at different steps, so steps see
    # 0, 1, 2 and more finished envs (every branch of the switch)
    env = FavbotEnv(EnvConfig(max_time_s=20.0, vision_std_s=1.5))
    full, counts = _rollout(env, caps=())
    assert {0, 1, 2} <= set(counts) and max(counts) > 2, counts
    for caps in (None, (1,), (3, 5)):
        other, other_counts = _rollout(env, caps=caps)
        assert other_counts == counts
        for a, b in zip(full, other):
            _leaves_match(a, b)


def test_finished_envs_get_fresh_scenarios_and_others_keep_theirs():
    env = FavbotEnv(EnvConfig(max_time_s=20.0, vision_std_s=1.5))
    wrapped = AutoReset(env, N)
    state = jax.jit(wrapped.reset)(jax.random.PRNGKey(0))
    step = jax.jit(wrapped.step)
    for t in range(8):
        before = np.asarray(state.pipeline_state.targets)
        state = step(state, jnp.zeros((N,), jnp.int32))
        done = np.asarray(state.done) == 1.0
        after = np.asarray(state.pipeline_state.targets)
        np.testing.assert_array_equal(after[~done], before[~done])
        assert np.all(np.any(after[done] != before[done], axis=(1, 2)))
        assert np.all(np.asarray(state.pipeline_state.steps)[done] == 0)



@pytest.mark.parametrize("mode", ["upright", "floor"])
def test_transition_batch_is_vmapped_transition(mode, tmp_path):
    """The batched transition tests only the drives that came near their star, on every
    path of its switch (no drive near, a few compacted, more than the caps hold), and gives
    ``vmap(transition)``'s transitions: the same hits, times and poses (a card stops the
    robot, a floor star is driven over)."""
    cfgio.save(dataclasses.replace(camera.load_camera("default"), mode=mode), tmp_path / "cam.yaml")
    env = FavbotEnv(EnvConfig(action_mode="duration", camera=str(tmp_path / "cam.yaml")))
    n = 32
    sims = jax.jit(jax.vmap(env.reset_sim))(jax.random.split(jax.random.PRNGKey(4), n))
    rng = np.random.default_rng(4)
    pose = np.asarray(sims.pose)
    ahead = np.stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])], -1)
    # 5 kHz (the straightest drive, ~17 cm) for 5 s toward a star 2-15 cm ahead of each robot
    act = jnp.asarray(np.stack([np.full(n, 4), np.full(n, 49)], -1), jnp.int32)
    full = jax.jit(jax.vmap(env.transition))
    batched = {caps: jax.jit(lambda s, a, caps=caps: env.transition_batch(s, a, caps=caps))
               for caps in ((), (4,), (2, 8), None)}
    live_only = jax.jit(lambda s, a, live: env.transition_batch(s, a, live=live))
    for near_count in (0, 3, n):
        dist = np.where(np.arange(n) < near_count, rng.uniform(2.0, 15.0, n), 400.0)
        xy = pose[:, :2] + dist[:, None] * ahead
        tgt = np.concatenate([xy, np.asarray(sims.targets)[:, 0, 2:]], -1)
        s = sims.replace(targets=jnp.broadcast_to(jnp.asarray(tgt, jnp.float32)[:, None], sims.targets.shape))
        want = full(s, act)
        if near_count:
            assert int(np.asarray(want.metrics["touched"]).sum()) >= min(near_count, 2)
        else:
            assert not np.asarray(want.metrics["touched"]).any()
        for run in batched.values():
            _leaves_match(want, run(s, act))
        # envs that are not live report no hit, whatever their drive
        got = live_only(s, act, jnp.asarray(np.arange(n) % 2 == 0))
        touched = np.asarray(got.metrics["touched"]) > 0
        assert not touched[1::2].any()
        np.testing.assert_array_equal(touched[::2], np.asarray(want.metrics["touched"])[::2] > 0)


def test_transition_batch_drives_again_what_used_every_first_pass_kick_slot():
    """``transition_batch`` drives with ``FIRST_KICK_SLOTS`` kick slots first and again, with all
    ``kick_slots``, where a drive used every one of them: on every path of that switch (none, a
    few compacted, more than its caps hold) the transitions are ``vmap(transition)``'s, and the
    drives with more kicks than the first pass holds are among them (9 kHz for 5 s, the kickiest
    drive, about 2.5 kicks on average)."""
    env = FavbotEnv(EnvConfig(action_mode="duration"))
    n, slots = 32, core.FIRST_KICK_SLOTS
    assert slots < env.static.kick_slots
    sims = jax.jit(jax.vmap(env.reset_sim))(jax.random.split(jax.random.PRNGKey(7), n))
    full = jax.jit(jax.vmap(env.transition))
    batched = jax.jit(env.transition_batch)
    kicks = jax.jit(jax.vmap(lambda s, a: jnp.sum(env.drive(s, a).path.length > 0) - 1))
    used_all = jax.jit(jax.vmap(lambda s, a: passage.saturated(env.drive(s, a, slots=slots).path, slots)))
    seen = set()
    for kicky in (0, 3, n):
        # 9 kHz (index 8) for 5 s on the first `kicky` envs, 1 kHz for 0.1 s on the others
        act = jnp.asarray(np.where((np.arange(n) < kicky)[:, None], [8, 49], [0, 0]), jnp.int32)
        for step in range(3):
            s = sims.replace(steps=sims.steps + step)
            redo = np.asarray(used_all(s, act))
            np.testing.assert_array_equal(redo, np.asarray(kicks(s, act)) >= slots)
            caps = core.default_caps(n)
            seen.add(0 if not redo.any() else "compacted" if redo.sum() <= max(caps) else "all")
            _leaves_match(full(s, act), batched(s, act))
    assert seen == {0, "compacted", "all"}, seen


def test_a_drive_with_fewer_kicks_than_slots_is_the_full_drive_arc_for_arc():
    """Integrated with fewer kick slots, a drive that did not use them all (``saturated`` False)
    has the full drive's end pose and noise state (bitwise) and arcs (to float32 rounding: XLA
    vectorises 4 and 17 arcs apart); the full drive's extra arcs have length 0. One that used
    them all had at least that many kicks."""
    p = load_robot("favbot").params()
    d = model.derive(p)
    key = jax.random.PRNGKey(2)
    slots, big = 3, 16

    def both(k, f):
        draws = dynamics.draw(k, 2, big)
        few = draws._replace(gaps=draws.gaps[:, :slots], kicks=draws.kicks[:, :slots])
        ns = dynamics.init_noise(k, p)
        args = (jnp.zeros(3), ns, f, jnp.array([2.5, 2.5]), jnp.array([True, False]), p, d)
        return dynamics.integrate(*args, draws), dynamics.integrate(*args, few)

    run = jax.jit(jax.vmap(both))
    keys = jax.random.split(key, 400)
    freqs = jnp.tile(jnp.array([9.0, 10.0, 5.0, 58.0]), 100)
    (pose_b, ns_b, _, path_b), (pose_s, ns_s, _, path_s) = run(keys, freqs)
    sat = np.asarray(jax.vmap(lambda q: passage.saturated(q, slots))(path_s))
    n_kicks = np.asarray(jnp.sum(path_b.length.reshape(400, 2, big + 1)[:, :, 1:] > 0, axis=-1).max(-1))
    assert 0 < sat.sum() < 400
    np.testing.assert_array_equal(n_kicks[sat] >= slots, True)
    np.testing.assert_array_equal(n_kicks[~sat] < slots, True)
    ok = ~sat
    np.testing.assert_array_equal(np.asarray(pose_b)[ok], np.asarray(pose_s)[ok])
    for a, b in zip(jax.tree_util.tree_leaves(ns_b), jax.tree_util.tree_leaves(ns_s)):
        np.testing.assert_array_equal(np.asarray(a)[ok], np.asarray(b)[ok])
    for a, b in zip(path_b, path_s):
        a = np.asarray(a).reshape((400, 2, big + 1) + a.shape[2:])[ok]
        b = np.asarray(b).reshape((400, 2, slots + 1) + b.shape[2:])[ok]
        np.testing.assert_allclose(a[:, :, :slots + 1], b, rtol=1e-5, atol=1e-5)
    np.testing.assert_array_equal(np.asarray(path_b.length).reshape(400, 2, big + 1)[ok][:, :, slots + 1:], 0.0)
