"""``experiments/blind_probe.py``'s controller: the nominal policy x the current probe scale,
the probe advancing after N blank cycles and holding while the star is in view."""

from __future__ import annotations

import types

import jax.numpy as jnp
import pytest

from favbot_rl.control.table import Controller


@pytest.fixture(scope="module")
def probe(load_script):
    return load_script("experiments/blind_probe.py")


def test_probe_advances_after_n_blank_cycles_and_holds_on_the_star(probe, monkeypatch):
    from favbot_rl.vision import cnn_jax

    policy = Controller("p", lambda *a: None, None,
                        act=lambda env, state, params, key: jnp.array([[56, 9]], jnp.int32))   # 57 kHz
    ctrl = probe.probe_controller(policy, [f / 57.0 for f in probe.PROBE_KHZ], n_blank=2)
    classes = iter([3, 3, 3, 3, 3, 0, 1, 3, 3, 3])
    monkeypatch.setattr(cnn_jax, "predict_class", lambda params, obs: jnp.array([next(classes)]))
    mem, freqs = ctrl.init_memory(1), []
    for _ in range(10):
        a, mem = ctrl.act(None, types.SimpleNamespace(obs=None), ctrl.params, None, mem)
        freqs.append(int(a[0, 0]) + 1)
        assert int(a[0, 1]) == 9                                   # the duration is the policy's
    # two blank cycles per probe: 57, 57, 56, 56, 58; the star (classes 0, 1) holds 58; then 58, 58, 55
    assert freqs == [57, 57, 56, 56, 58, 58, 58, 58, 58, 55]
    with pytest.raises(ValueError, match="n_blank"):
        probe.probe_controller(policy, [1.0], n_blank=0)


def test_probe_scales_cover_the_training_range(probe):
    s = sorted(f / 57.0 for f in probe.PROBE_KHZ)
    assert s[0] < 0.85 and s[-1] > 1.15 and len(set(probe.PROBE_KHZ)) == len(probe.PROBE_KHZ)
