"""A policy for a robot whose every resonance is scaled: its frequencies scaled to match.

A bristle robot's modes move together when its build changes (bristle length, stiffness), and
the response of a robot whose resonances are x ``s`` at ``s f`` is, to first order, the nominal
robot's at ``f``. So a controller made for the nominal robot drives the scaled one by scaling
every frequency it commands: ``f -> round(f s)`` (half up, clipped to the commandable 1..100
kHz), durations unchanged. ``ActuationTable.resonance_scaled`` does this for a table;
``resonance_rescaled`` does it for a policy (a ``Controller`` with ``act``, recurrent or not).
It needs the scale told: it is the ceiling of an adaptive controller that finds the scale
online and keeps the nominal policy (``experiments/adaptive.py``).
"""

from __future__ import annotations

import jax.numpy as jnp

from favbot_rl.actuation import check_scale, scaled_freq_khz
from favbot_rl.control.table import Controller


def scale_freq_index(k: jnp.ndarray, scale: float) -> jnp.ndarray:
    """Frequency action indices ``k`` (``k + 1`` kHz) of the nominal robot -> those of the robot
    whose resonances are x ``scale`` (same dtype)."""
    return (scaled_freq_khz(k + 1, scale, jnp) - 1).astype(k.dtype)


def resonance_rescaled(ctrl: Controller, scale: float) -> Controller:
    """``ctrl`` (a policy: it has ``act``) driving a robot whose every resonance is x ``scale``."""
    scale = check_scale(scale, "resonance scale")
    if ctrl.act is None:
        raise ValueError(f"controller {ctrl.name!r} drives a table: scale the table instead "
                         "(ActuationTable.resonance_scaled)")
    act = ctrl.act

    def rescale(a):
        return a.at[..., 0].set(scale_freq_index(a[..., 0], scale))

    if ctrl.init_memory is None:
        def scaled_act(env, state, params, key):
            return rescale(act(env, state, params, key))
    else:
        def scaled_act(env, state, params, key, memory):
            a, memory = act(env, state, params, key, memory)
            return rescale(a), memory
    return ctrl._replace(name=f"{ctrl.name} x{scale:g}", act=scaled_act)
