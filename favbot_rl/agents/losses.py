"""Pure functions of PPO: categorical distributions, GAE, the clipped losses.

Every function is shape-polymorphic over leading axes and free of state, so each one is
tested against hand-computed numbers (``tests/agents/test_ppo.py``).

Factorised actions (frequency x duration) are a tuple of logits, one per component, and an
int action ``(..., n_components)``; the components are independent given the frame, so the
log-probability and the entropy are sums over components.
"""

from __future__ import annotations

from typing import Sequence

import jax
import jax.numpy as jnp


# ----------------------------------------------------------------------------- categorical
def categorical_log_prob(logits: jnp.ndarray, action: jnp.ndarray) -> jnp.ndarray:
    """``log p(action)`` of ``Categorical(logits)``: logits ``(..., n)``, action int ``(...)``."""
    logp = jax.nn.log_softmax(logits, axis=-1)
    return jnp.take_along_axis(logp, action[..., None].astype(jnp.int32), axis=-1)[..., 0]


def categorical_entropy(logits: jnp.ndarray) -> jnp.ndarray:
    """Entropy (nats) of ``Categorical(logits)``, ``(...)``."""
    logp = jax.nn.log_softmax(logits, axis=-1)
    return -jnp.sum(jnp.exp(logp) * logp, axis=-1)


def categorical_sample_icdf(logits: jnp.ndarray, u: jnp.ndarray) -> jnp.ndarray:
    """Inverse-CDF sample of ``Categorical(logits)`` from one uniform ``u`` in [0, 1) each.

    ``a = #{i : cdf_i <= u * cdf_n}``: one random word per draw instead of one per class
    (``jax.random.categorical``'s Gumbel trick): on CPU the PRNG is the bound.
    """
    cdf = jnp.cumsum(jax.nn.softmax(logits, axis=-1), axis=-1)
    idx = jnp.sum(cdf <= (u * cdf[..., -1])[..., None], axis=-1)
    return jnp.minimum(idx, logits.shape[-1] - 1).astype(jnp.int32)


def multi_log_prob(logits: Sequence[jnp.ndarray], action: jnp.ndarray) -> jnp.ndarray:
    """Log-probability of a factorised action ``(..., len(logits))``: the sum over components."""
    return sum(categorical_log_prob(lg, action[..., i]) for i, lg in enumerate(logits))


def multi_entropy(logits: Sequence[jnp.ndarray]) -> jnp.ndarray:
    """Entropy of a factorised categorical: the sum over components."""
    return sum(categorical_entropy(lg) for lg in logits)


def multi_sample(key: jax.Array, logits: Sequence[jnp.ndarray]) -> jnp.ndarray:
    """A factorised action ``(..., len(logits))`` int32, one uniform per component."""
    u = jax.random.uniform(key, logits[0].shape[:-1] + (len(logits),))
    return jnp.stack([categorical_sample_icdf(lg, u[..., i]) for i, lg in enumerate(logits)], axis=-1)


def multi_mode(logits: Sequence[jnp.ndarray]) -> jnp.ndarray:
    """The most likely factorised action (greedy evaluation)."""
    return jnp.stack([jnp.argmax(lg, axis=-1).astype(jnp.int32) for lg in logits], axis=-1)


# ----------------------------------------------------------------------------- GAE
def next_values(values: jnp.ndarray, last_value: jnp.ndarray, truncated: jnp.ndarray) -> jnp.ndarray:
    """``V(s_{t+1})`` for each step of a rollout ``(T, ...)``.

    ``values[t + 1]`` (``last_value`` after the last step), except after a truncated step:
    the auto-reset env has replaced that successor with the next episode's first frame, and
    the truncated state's own frame is not rendered. There the bootstrap is ``values[t]``,
    the value of the last frame the agent saw (a documented simplification: the mission-time
    limit is not observable, so the state just before it is the closest estimate).
    """
    nxt = jnp.concatenate([values[1:], last_value[None]], axis=0)
    return jnp.where(truncated > 0, values, nxt)


def gae(rewards, values, next_vals, terminated, done, gamma: float, lam: float):
    """Generalised advantage estimation over a rollout ``(T, ...)``; returns (advantages, targets).

    ``delta_t = r_t + gamma (1 - terminated_t) V(s_{t+1}) - V(s_t)`` and
    ``A_t = delta_t + gamma lam (1 - done_t) A_{t+1}``: a terminated step does not bootstrap,
    a truncated one does (from ``next_vals``), and no advantage flows across an episode end
    (``done`` = terminated or truncated). Targets are ``A_t + V(s_t)``.
    """
    deltas = rewards + gamma * (1.0 - terminated) * next_vals - values

    def backward(adv, step):
        delta, d = step
        adv = delta + gamma * lam * (1.0 - d) * adv
        return adv, adv

    _, adv = jax.lax.scan(backward, jnp.zeros_like(deltas[0]), (deltas, done), reverse=True)
    return adv, adv + values


# ----------------------------------------------------------------------------- PPO losses
def policy_loss(log_prob, old_log_prob, advantages, clip: float) -> jnp.ndarray:
    """Clipped surrogate: ``-mean(min(rho A, clip(rho, 1 - eps, 1 + eps) A))``."""
    ratio = jnp.exp(log_prob - old_log_prob)
    unclipped = ratio * advantages
    clipped = jnp.clip(ratio, 1.0 - clip, 1.0 + clip) * advantages
    return -jnp.mean(jnp.minimum(unclipped, clipped))


def value_loss(values, old_values, targets, clip: float | None) -> jnp.ndarray:
    """``0.5 mean((V - target)^2)``; with ``clip``, the max with the clipped update's error."""
    err = jnp.square(values - targets)
    if clip is not None:
        clipped = old_values + jnp.clip(values - old_values, -clip, clip)
        err = jnp.maximum(err, jnp.square(clipped - targets))
    return 0.5 * jnp.mean(err)


def normalize(x: jnp.ndarray, eps: float = 1e-8) -> jnp.ndarray:
    """Zero mean, unit standard deviation."""
    return (x - x.mean()) / (x.std() + eps)


def ppo_loss(logits, values, action, old_log_prob, old_values, advantages, targets, *,
             clip: float, clip_value: bool, vf_coef: float, ent_coef: float,
             normalize_advantages: bool = True):
    """Total PPO loss of a minibatch and its parts (a dict of scalars)."""
    log_prob = multi_log_prob(logits, action)
    if normalize_advantages:
        advantages = normalize(advantages)
    pg = policy_loss(log_prob, old_log_prob, advantages, clip)
    vf = value_loss(values, old_values, targets, clip if clip_value else None)
    ent = jnp.mean(multi_entropy(logits))
    total = pg + vf_coef * vf - ent_coef * ent
    log_ratio = log_prob - old_log_prob
    stats = {"loss/total": total, "loss/policy": pg, "loss/value": vf, "loss/entropy": ent,
             # k3 estimator of KL(old || new) (Schulman)
             "loss/approx_kl": jnp.mean(jnp.exp(log_ratio) - 1.0 - log_ratio),
             "loss/clip_frac": jnp.mean((jnp.abs(jnp.exp(log_ratio) - 1.0) > clip).astype(jnp.float32))}
    return total, stats
