"""``control.rescale``: a policy's frequencies scaled for a robot whose resonances are scaled
(round half up, clipped to 1..100 kHz; durations and memory untouched), and the benchmark's
``LearnedSpec.freq_scale`` that drives it."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.analysis.benchmark import BenchmarkConfig, LearnedSpec, TestSet, make_units
from favbot_rl.control.rescale import resonance_rescaled, scale_freq_index
from favbot_rl.control.table import Controller


def test_frequency_indices_scale_half_up_and_clip():
    k = jnp.array([0, 4, 8, 56, 99], jnp.int32)           # 1, 5, 9, 57, 100 kHz
    assert scale_freq_index(k, 0.9).tolist() == [0, 4, 7, 50, 89]     # 0.9 -> 1, 4.5 -> 5, 8.1, 51.3, 90
    assert scale_freq_index(k, 1.1).tolist() == [0, 5, 9, 62, 99]     # 5.5 -> 6, 9.9 -> 10, 62.7 -> 63, 110 -> 100
    assert scale_freq_index(k, 1.0).tolist() == k.tolist()
    assert scale_freq_index(k, 1.0).dtype == k.dtype


def _policy(memory: bool) -> Controller:
    def act(env, state, params, key, *mem):
        a = jnp.stack([state, jnp.full_like(state, 7)], axis=-1)       # frequency index, duration index
        return (a, mem[0] + 1) if memory else a
    return Controller("p", lambda *a: None, None, act=act,
                      init_memory=(lambda n: jnp.zeros((n,))) if memory else None)


@pytest.mark.parametrize("memory", [False, True])
def test_rescaled_policy_scales_only_the_frequency(memory):
    ctrl = resonance_rescaled(_policy(memory), 0.9)
    state = jnp.array([56, 8], jnp.int32)
    out = ctrl.act(None, state, None, None, jnp.zeros((2,))) if memory else ctrl.act(None, state, None, None)
    a, mem = out if memory else (out, None)
    np.testing.assert_array_equal(a, [[50, 7], [7, 7]])
    if memory:
        np.testing.assert_array_equal(mem, [1.0, 1.0])          # the memory passes through
    assert ctrl.name == "p x0.9" and (ctrl.init_memory is None) == (not memory)


def test_bad_scales_and_table_controllers_are_refused():
    for bad in (0, -1.0, float("inf"), True, "0.9"):
        with pytest.raises(ValueError, match="resonance scale"):
            resonance_rescaled(_policy(False), bad)
    with pytest.raises(ValueError, match="resonance_scaled"):
        resonance_rescaled(Controller("table", lambda *a: None), 0.9)
    with pytest.raises(ValueError, match="freq_scale"):
        LearnedSpec("x", ("ppo-freq",), freq_scale=3.0)


def test_benchmark_units_carry_the_scale():
    cfg = BenchmarkConfig(episodes=4, test_sets=(TestSet("f0_-10", "static", ("robot.f0_scale=0.9",)),),
                          learned=(LearnedSpec("scaled", ("ppo-freq-duration",), freq_scale=0.9),
                                   LearnedSpec("plain", ("ppo-freq-duration",))),
                          shipped_policies=False, ensemble=False)
    units = {u["name"]: u for u in make_units(cfg, "/tmp/unused")}
    assert units["scaled"]["freq_scale"] == 0.9 and units["plain"]["freq_scale"] is None


@pytest.mark.slow
def test_scaled_policy_drives_the_scaled_robot(tmp_path):
    """The shipped nominal policy on the -10 % robot: 0.18 success as trained, 0.99 with its
    frequencies x 0.9 (experiments/results/adaptive, 1,000 episodes); 16 episodes here."""
    from favbot_rl.analysis.benchmark import run_unit

    cfg = BenchmarkConfig(episodes=16, seed=1000,
                          test_sets=(TestSet("f0_-10", "static", ("robot.f0_scale=0.9",)),),
                          learned=(LearnedSpec("scaled", ("ppo-freq-duration",), freq_scale=0.9),
                                   LearnedSpec("plain", ("ppo-freq-duration",))),
                          shipped_policies=False, ensemble=False)
    succ = {u["name"]: run_unit(u)[0]["metrics"]["success_rate"]["successes"]
            for u in make_units(cfg, tmp_path)}
    assert succ["scaled"] >= 14 and succ["plain"] <= 8, succ
