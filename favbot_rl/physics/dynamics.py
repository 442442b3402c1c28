"""Noise, per-episode perturbation and pose integration of an actuation (pure JAX).

An actuation of duration d at frequency f is integrated in ``n_sub`` sub-steps. In each,
the twist is constant and the pose advances by the exact SE(2) exponential. The noise is
a set of Ornstein-Uhlenbeck processes (exact discretisation, so the statistics do not
depend on ``n_sub``): a lognormal speed multiplier and per-contact relative jitters of the
resonances (local floor stiffness) and of static friction. Steep, high-Q modes near
threshold turn those small jitters into large twist changes: the fragility of the 9-11
kHz modes comes out of the physics, not a per-frequency rule. Heading diffuses, and
jumps (small obstacles, Poisson per cm travelled); a tilted floor adds downhill drift
while the robot vibrates. Every random number is drawn up front (``draw``) and consumed
by deterministic ``actuate_from_draws``, which the numpy twin mirrors for parity tests.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct

from favbot_rl.physics import model
from favbot_rl.physics.params import RobotParams

N_NORMALS = 9   # per sub-step: speed, f0 x3, mu x3, heading diffusion, kick size
N_UNIFORMS = 1  # per sub-step: kick event


@struct.dataclass
class NoiseState:
    """OU noise processes carried across sub-steps and actuations."""
    speed: jnp.ndarray   # () log speed multiplier deviation
    f0: jnp.ndarray      # (3,) relative resonance jitter per contact
    mu: jnp.ndarray      # (3,) relative friction jitter per contact


def init_noise(key: jax.Array, p: RobotParams) -> NoiseState:
    """Draw the noise state from its stationary distribution."""
    return init_noise_from(jax.random.normal(key, (7,)), p)


def init_noise_from(z: jnp.ndarray, p: RobotParams) -> NoiseState:
    """The stationary noise state from 7 standard normals ``z``."""
    n = p.noise
    return NoiseState(n.speed_sigma * z[0], n.f0_jitter_sigma * z[1:4], n.mu_jitter_sigma * z[4:7])


def perturb(key: jax.Array, p: RobotParams, scale=1.0) -> RobotParams:
    """Per-episode robot: resonance shifts, Q / gain spread, CoM shift, friction, floor tilt.

    The sigmas are the robot's own (``p.spread``); ``scale`` multiplies every one of them
    (0 = nominal robot); both may be traced.
    """
    k = p.num_modes
    z = jax.random.normal(key, (4 + 3 * k + 2 + 2,))
    zg, zm, zq, zgain = z[0], z[4:4 + k], z[4 + k:4 + 2 * k], z[4 + 2 * k:4 + 3 * k]
    zcom, ztilt, zmu = z[4 + 3 * k:6 + 3 * k], z[6 + 3 * k:8 + 3 * k], z[1]
    s = jnp.asarray(scale, jnp.float32)
    sp = p.spread
    return p.replace(
        f0_scale=p.f0_scale * (1.0 + s * (sp.f0_global_sigma * zg + sp.f0_mode_sigma * zm)),
        mode_q=p.mode_q * jnp.exp(s * sp.q_log_sigma * zq),
        mode_gain=p.mode_gain * jnp.exp(s * sp.gain_log_sigma * zgain),
        com_cm=p.com_cm + s * sp.com_sigma_cm * zcom,
        mu_s=p.mu_s * jnp.exp(s * sp.mu_log_sigma * zmu),
        tilt_floor_rad=p.tilt_floor_rad + s * jnp.deg2rad(sp.tilt_sigma_deg) * ztilt,
    )


def ou_step(x, z, dt, tau, sigma):
    """Exact OU update over ``dt`` with stationary std ``sigma``."""
    a = jnp.exp(-dt / tau)
    return a * x + sigma * jnp.sqrt(1.0 - a * a) * z


def advance_noise(ns: NoiseState, z: jnp.ndarray, dt, p: RobotParams) -> NoiseState:
    """Advance every OU process by ``dt`` using normals ``z[0:7]``."""
    n = p.noise
    tau = n.speed_tau_s
    return NoiseState(ou_step(ns.speed, z[0], dt, tau, n.speed_sigma),
                      ou_step(ns.f0, z[1:4], dt, tau, n.f0_jitter_sigma),
                      ou_step(ns.mu, z[4:7], dt, tau, n.mu_jitter_sigma))


def se2_step(pose: jnp.ndarray, tw: jnp.ndarray, dt) -> jnp.ndarray:
    """Exact SE(2) integration of a constant body twist ``[v_t, v_l, omega]`` over ``dt``."""
    x, y, th = pose[0], pose[1], pose[2]
    s = tw[2] * dt
    a = jnp.sinc(s / jnp.pi)                        # sin(s) / s
    b = 0.5 * s * jnp.sinc(s / (2.0 * jnp.pi)) ** 2  # (1 - cos s) / s
    dx_b = dt * (a * tw[0] - b * tw[1])
    dy_b = dt * (b * tw[0] + a * tw[1])
    c, sn = jnp.cos(th), jnp.sin(th)
    return jnp.stack([x + c * dx_b - sn * dy_b, y + sn * dx_b + c * dy_b, th + s])


def draw(key: jax.Array, n_sub: int) -> tuple[jnp.ndarray, jnp.ndarray]:
    """All random numbers one actuation of ``n_sub`` sub-steps consumes."""
    kn, ku = jax.random.split(key)
    return jax.random.normal(kn, (n_sub, N_NORMALS)), jax.random.uniform(ku, (n_sub, N_UNIFORMS))


def substep(pose, ns: NoiseState, freq_khz, dt, p: RobotParams, d: model.Derived, normals, uniforms):
    """One sub-step: advance the noise, integrate the noisy twist. Returns pose, state, twist."""
    ns = advance_noise(ns, normals, dt, p)
    mult = jnp.exp(ns.speed - 0.5 * p.noise.speed_sigma ** 2)
    tw, bounce = model.twist_and_bounce(freq_khz, p, d, f0_jitter=ns.f0, mu_jitter=ns.mu)
    tw = tw * mult
    speed = jnp.sqrt(tw[0] ** 2 + tw[1] ** 2)
    new = se2_step(pose, tw, dt)
    activity = speed / (speed + 0.5)
    drift = p.tilt_drift * p.tilt_floor_rad * activity * dt
    dist = speed * dt
    hazard = p.noise.kick_rate_per_cm * dist + p.noise.bounce_kick_rate * bounce * dt
    kick = (uniforms[0] < -jnp.expm1(-hazard)).astype(hazard.dtype)
    dth = jnp.sqrt(p.noise.heading_diffusion * dist) * normals[7] + kick * p.noise.kick_sigma_rad * normals[8]
    new = new + jnp.stack([drift[0], drift[1], dth])
    return new, ns, tw


def integrate(pose, ns: NoiseState, freq_khz, dt, p: RobotParams, d: model.Derived, normals, uniforms):
    """The one integrator: ``T`` sub-steps (``normals`` (T, N_NORMALS), ``uniforms``
    (T, N_UNIFORMS)) at drive ``freq_khz`` for ``dt`` each (scalars or (T,) arrays).

    Returns the final pose and noise state, and per sub-step poses (T, 3) and twists (T, 3).
    The env, the characterisation sweep and the command-log replay all drive the robot here.
    """
    n_sub = normals.shape[0]
    dtype = p.mu_s.dtype
    freq = jnp.broadcast_to(jnp.asarray(freq_khz, dtype), (n_sub,))
    dts = jnp.broadcast_to(jnp.asarray(dt, dtype), (n_sub,))

    def body(carry, xs):
        pose, ns = carry
        f, h, zn, zu = xs
        pose, ns, tw = substep(pose, ns, f, h, p, d, zn, zu)
        return (pose, ns), (pose, tw)
    (pose, ns), (poses, tws) = jax.lax.scan(body, (pose, ns), (freq, dts, normals, uniforms))
    return pose, ns, poses, tws


def actuate_from_draws(pose, ns: NoiseState, freq_khz, duration_s, p: RobotParams, normals, uniforms,
                       d: model.Derived | None = None):
    """Deterministic actuation given its draws (n_sub, ...). Returns pose, noise state, mean twist."""
    d = model.derive(p) if d is None else d
    n_sub = normals.shape[0]
    dt = jnp.asarray(duration_s, p.mu_s.dtype) / n_sub
    pose, ns, _, tws = integrate(pose, ns, freq_khz, dt, p, d, normals, uniforms)
    return pose, ns, jnp.mean(tws, axis=0)


def actuate(key, pose, ns: NoiseState, freq_khz, duration_s, p: RobotParams, n_sub: int = 4,
            d: model.Derived | None = None):
    """Drive at ``freq_khz`` for ``duration_s``: new pose (3,), noise state, mean twist (3,).

    ``d`` (``model.derive(p)``) may be passed to skip recomputing per-episode quantities.
    """
    normals, uniforms = draw(key, n_sub)
    return actuate_from_draws(pose, ns, freq_khz, duration_s, p, normals, uniforms, d)


def idle(key, ns: NoiseState, duration_s, p: RobotParams) -> NoiseState:
    """Vibration off (the vision pipeline runs): the robot stays put, the noise evolves."""
    return advance_noise(ns, jax.random.normal(key, (7,)), jnp.asarray(duration_s, p.mu_s.dtype), p)
