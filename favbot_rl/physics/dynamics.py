"""Noise, per-episode perturbation and the pose integration of a drive (pure JAX).

A drive holds one frequency for a while. Its result does not depend on how it is cut
into pieces (``integrate``'s ``h``, the env's ``substep_s``): every process below is
integrated exactly over any interval.

* Contact conditions. Per-contact relative jitters of the resonances (local floor
  stiffness) and of static friction are Ornstein-Uhlenbeck processes in time, sampled
  exactly at the start of each actuation (``refresh`` over the time since the last one)
  and held while it drives: the robot sits on one floor patch per actuation. With them
  the twist is constant during a drive. Steep, near-threshold modes turn small jitters
  into large twist changes: the fragility of the 9-11 kHz modes comes out of the physics.
* Speed. The twist is scaled by m(t) = 1 + x(t), x an OU process (std ``speed_sigma``,
  time constant ``speed_tau_s``). For a constant twist direction the path depends on m
  only through the operational time A = integral of m dt, and (x(h), integral of x) is
  jointly Gaussian given x(0): both are drawn exactly (``ou_with_integral``).
* Heading kicks (small obstacles per cm travelled, and the bouncing of strongly driven
  tips per second of bounce) are a Poisson process in operational time: exponential gaps
  split the drive into exact SE(2) arcs of the constant twist, with the kick's rotation
  between arcs. At most ``K`` kicks per piece are drawn (static); the tail mass beyond is
  checked in tests/physics.
* Heading diffusion is Brownian in distance travelled; its end value and, to first order,
  its lateral displacement (the time integral of the heading deviation) are drawn jointly.
* A tilted floor adds downhill drift while the robot vibrates.

Every random number is drawn up front (``Draws``) and consumed by the deterministic
``integrate``, which the numpy twin (``model_np``) mirrors for parity tests. The drive's
path comes back as arcs (``Path``) so that the env can test where it passed
(``passage.first_hit``), not only where it ended.
"""

from __future__ import annotations

import hashlib
import json
from typing import NamedTuple

import jax
import jax.numpy as jnp
from flax import struct

from favbot_rl.config import to_dict
from favbot_rl.physics import fastmath, model
from favbot_rl.physics.params import RobotParams

N_PIECE_NORMALS = 4    # per piece: speed OU end, its integral, heading diffusion end, its integral
N_CONTACT_NORMALS = 6  # per actuation start: resonance jitter x3, friction jitter x3
#: kicks drawn per piece at most when the pieces are 1/30-s video frames (the sweep, replays)
FRAME_KICK_SLOTS = 3
_EPS = 1e-9

#: the revision of this module's processes: bump it when a change moves any result
#: (2: step-size-free drives: OU integrals, Poisson kicks as exact arcs, per-actuation contacts)
DYNAMICS_REVISION = 2


def model_version(*robots) -> str:
    """The name of the model a result was produced on: this module's revision and a hash of
    every robot config in play (``RobotConfig``s), e.g. ``dynamics-2/favbot@3fa9c1e2d0``."""
    names = "+".join(r.name for r in robots)
    blob = json.dumps([to_dict(r) for r in robots], sort_keys=True, default=str).encode()
    return f"dynamics-{DYNAMICS_REVISION}/{names}@{hashlib.sha256(blob).hexdigest()[:10]}"



@struct.dataclass
class NoiseState:
    """Noise processes carried across pieces and actuations."""
    speed: jnp.ndarray   # () OU deviation x of the speed multiplier m = 1 + x
    f0: jnp.ndarray      # (3,) relative resonance jitter per contact (held during a drive)
    mu: jnp.ndarray      # (3,) relative friction jitter per contact (held during a drive)
    since: jnp.ndarray   # () seconds since the contact jitters were last sampled


class Draws(NamedTuple):
    """The random numbers of ``P`` pieces with ``K`` kick slots each."""
    normals: jnp.ndarray    # (P, N_PIECE_NORMALS) standard normals
    gaps: jnp.ndarray       # (P, K) standard exponentials: gaps between kicks
    kicks: jnp.ndarray      # (P, K) standard normals: kick sizes
    contacts: jnp.ndarray   # (P, N_CONTACT_NORMALS) standard normals, used where a piece starts an actuation


class Path(NamedTuple):
    """A drive as ``M = P * (K + 1)`` arcs of constant twist, in order (unused arcs have length 0)."""
    start: jnp.ndarray      # (M, 3) pose at each arc's start
    length: jnp.ndarray     # (M,) operational duration of the arc (s)
    t0: jnp.ndarray         # (M,) physical time of the arc's start, from the first piece's start
    rate: jnp.ndarray       # (M,) physical seconds per operational second on the arc
    twist: jnp.ndarray      # (M, 3) body twist [v_t, v_l, omega] of the arc
    drift: jnp.ndarray      # (M, 2) world velocity added along the arc (diffusion, floor tilt), cm per op. s


def init_noise(key: jax.Array, p: RobotParams) -> NoiseState:
    """Draw the noise state from its stationary distribution."""
    return init_noise_from(jax.random.normal(key, (7,)), p)


def init_noise_from(z: jnp.ndarray, p: RobotParams) -> NoiseState:
    """The stationary noise state from 7 standard normals ``z``."""
    n = p.noise
    return NoiseState(n.speed_sigma * z[0], n.f0_jitter_sigma * z[1:4], n.mu_jitter_sigma * z[4:7],
                      jnp.zeros((), z.dtype))


def perturb(key: jax.Array, p: RobotParams, scale=1.0, build=None) -> RobotParams:
    """Per-episode robot: manufacturing tolerances (bristle lengths, diameters and tilt,
    centre of mass: the *build*), and the *setup* (resonance shifts, Q / gain spread,
    friction, floor tilt).

    The sigmas are the robot's own (``p.spread``); ``scale`` multiplies every one of them
    (0 = nominal robot) and ``build`` (default ``scale``) those of the build alone: a sweep
    of one robot varies its setup between trials, never its build (``build=0``). The
    normal draws are the same whatever the scales; all may be traced.
    """
    k = p.num_modes
    z = jax.random.normal(key, (4 + 3 * k + 2 + 2 + 7,))
    zg, zm, zq, zgain = z[0], z[4:4 + k], z[4 + k:4 + 2 * k], z[4 + 2 * k:4 + 3 * k]
    zcom, ztilt, zmu = z[4 + 3 * k:6 + 3 * k], z[6 + 3 * k:8 + 3 * k], z[1]
    zlen, zdia, zbt = z[8 + 3 * k:11 + 3 * k], z[11 + 3 * k:14 + 3 * k], z[2]
    s = jnp.asarray(scale, jnp.float32)
    b = s if build is None else jnp.asarray(build, jnp.float32)
    sp = p.spread
    return p.replace(
        f0_scale=p.f0_scale * (1.0 + s * (sp.f0_global_sigma * zg + sp.f0_mode_sigma * zm)),
        mode_q=p.mode_q * jnp.exp(s * sp.q_log_sigma * zq),
        mode_gain=p.mode_gain * jnp.exp(s * sp.gain_log_sigma * zgain),
        com_cm=p.com_cm + b * sp.com_sigma_cm * zcom,
        mu_s=p.mu_s * jnp.exp(s * sp.mu_log_sigma * zmu),
        tilt_floor_rad=p.tilt_floor_rad + s * jnp.deg2rad(sp.tilt_sigma_deg) * ztilt,
        length_m=p.length_m * (1.0 + b * sp.length_rel_sigma * zlen),
        diameter_m=p.diameter_m * (1.0 + b * sp.diameter_rel_sigma * zdia),
        tilt_rad=p.tilt_rad + b * jnp.deg2rad(sp.bristle_tilt_sigma_deg) * zbt,
    )


def ou_step(x, z, dt, tau, sigma):
    """Exact OU update over ``dt`` with stationary std ``sigma``."""
    a = jnp.exp(-dt / tau)
    return a * x + sigma * jnp.sqrt(1.0 - a * a) * z


def ou_with_integral(x, z0, z1, h, tau, sigma):
    """Exact joint draw of an OU process's value after ``h`` and its integral over [0, h],
    given ``x`` at 0 (standard normals ``z0``, ``z1``)."""
    a = jnp.exp(-h / tau)
    x_h = a * x + sigma * jnp.sqrt(jnp.maximum(1.0 - a * a, 0.0)) * z0
    # E[I | x_h]: the mean x tau (1 - a) plus the regression on x_h's innovation, whose
    # coefficient Cov(I, x_h) / Var(x_h) = tau (1 - a)^2 / (1 - a^2) = tau (1 - a) / (1 + a)
    mean = x * tau * (1.0 - a) + tau * (1.0 - a) / (1.0 + a) * (x_h - a * x)
    # Var(I | x_h) = sigma^2 tau^2 [(2 h / tau - 3 + 4 a - a^2) - (1 - a)^3 / (1 + a)]
    var = sigma ** 2 * tau ** 2 * ((2.0 * h / tau - 3.0 + 4.0 * a - a * a) - (1.0 - a) ** 3 / (1.0 + a))
    return x_h, mean + jnp.sqrt(jnp.maximum(var, 0.0)) * z1


def refresh(ns: NoiseState, z: jnp.ndarray, p: RobotParams) -> NoiseState:
    """Sample the contact jitters after ``ns.since`` seconds (exact OU), normals ``z`` (6,)."""
    n, dt = p.noise, ns.since
    return ns.replace(f0=ou_step(ns.f0, z[0:3], dt, n.speed_tau_s, n.f0_jitter_sigma),
                      mu=ou_step(ns.mu, z[3:6], dt, n.speed_tau_s, n.mu_jitter_sigma),
                      since=jnp.zeros_like(ns.since))


def idle(ns: NoiseState, z, duration_s, p: RobotParams) -> NoiseState:
    """Vibration off (the vision pipeline runs): the robot stays put, the speed process
    evolves (normal ``z``), the contact jitters age."""
    n = p.noise
    dt = jnp.asarray(duration_s, p.mu_s.dtype)
    return ns.replace(speed=ou_step(ns.speed, z, dt, n.speed_tau_s, n.speed_sigma), since=ns.since + dt)


def arc_displacement(tw: jnp.ndarray, g):
    """Body-frame displacement (x, y) after ``g`` seconds of the constant twist ``tw``."""
    s = tw[..., 2] * g
    ch, sh = fastmath.sincos(0.5 * s)
    z = 0.25 * s * s
    small = z < 1e-2
    sinc_h = jnp.where(small, 1.0 - z / 6.0 + z * z / 120.0, sh / jnp.where(small, 1.0, 0.5 * s))   # sin(s/2) / (s/2)
    a = ch * sinc_h                                  # sin(s) / s
    b = sh * sinc_h                                  # (1 - cos s) / s
    return g * (a * tw[..., 0] - b * tw[..., 1]), g * (b * tw[..., 0] + a * tw[..., 1])


def se2_step(pose: jnp.ndarray, tw: jnp.ndarray, dt) -> jnp.ndarray:
    """Exact SE(2) integration of a constant body twist ``[v_t, v_l, omega]`` over ``dt``."""
    dx_b, dy_b = arc_displacement(tw, dt)
    c, sn = fastmath.sincos(pose[..., 2])
    return jnp.stack([pose[..., 0] + c * dx_b - sn * dy_b, pose[..., 1] + sn * dx_b + c * dy_b,
                      pose[..., 2] + tw[..., 2] * dt], axis=-1)


def _piece(pose, x, tw, bounce, h, p: RobotParams, zn, gaps, kicks):
    """One piece of ``h`` seconds at the constant twist ``tw``: the pose and speed state at
    its end, and its ``K + 1`` arcs (start poses, operational lengths), the physical seconds
    per operational second, and the drift velocity spread along it."""
    n = p.noise
    x_h, integral = ou_with_integral(x, zn[0], zn[1], h, n.speed_tau_s, n.speed_sigma)
    op = jnp.maximum(h + integral, 0.0)                    # operational duration, integral of m dt
    speed = jnp.sqrt(tw[0] ** 2 + tw[1] ** 2)
    # KICKS: a Poisson process in operational time, rate per cm travelled + per unit of bounce
    lam_roll, lam_bounce = n.kick_rate_per_cm * speed, n.bounce_kick_rate * bounce
    lam = lam_roll + lam_bounce
    # one jump size for the merged process, with its variance rate (lam x size^2) exact
    size = jnp.sqrt((lam_roll * n.kick_sigma_rad ** 2 + lam_bounce * n.bounce_kick_sigma_rad ** 2)
                    / jnp.maximum(lam, _EPS))
    times = jnp.cumsum(gaps) / jnp.maximum(lam, _EPS)
    active = times < op
    u = jnp.concatenate([jnp.zeros((1,), op.dtype), jnp.minimum(times, op)])   # (K + 1,) arc starts
    g = jnp.concatenate([u[1:], op[None]]) - u
    kappa = jnp.where(active, size * kicks, 0.0)
    turned = jnp.concatenate([jnp.zeros((1,), op.dtype), jnp.cumsum(kappa)])
    th = pose[2] + tw[2] * u + turned                       # heading at each arc's start
    dx_b, dy_b = arc_displacement(tw, g)
    c, sn = fastmath.sincos(th)
    # each arc's displacement, once: fused into the prefix sum below, XLA recomputes every
    # arc's sines and cosines in each term of each sum that reads it (K + 1 times over)
    steps = jax.lax.optimization_barrier(jnp.stack([c * dx_b - sn * dy_b, sn * dx_b + c * dy_b], -1))  # (K + 1, 2)
    xy = pose[:2] + jnp.concatenate([jnp.zeros((1, 2), op.dtype), jnp.cumsum(steps, 0)[:-1]], 0)
    th_end = pose[2] + tw[2] * op + turned[-1]
    # HEADING DIFFUSION: Brownian per cm; its end value and, to first order, the lateral
    # displacement it causes (speed x its time integral), drawn jointly
    du = n.heading_diffusion * speed                        # rad^2 per operational second
    w_end = jnp.sqrt(du * op) * zn[2]
    lateral = speed * (0.5 * op * w_end + jnp.sqrt(du * op ** 3 / 12.0) * zn[3])
    th_mid = 0.5 * (pose[2] + th_end)
    # FLOOR TILT: downhill drift while vibrating (physical time)
    activity = speed / (speed + 0.5)
    shift = lateral * jnp.stack([-jnp.sin(th_mid), jnp.cos(th_mid)]) \
        + p.tilt_drift * p.tilt_floor_rad * activity * h
    safe = jnp.maximum(op, _EPS)
    frac = u / safe                                         # spread diffusion and drift along the piece
    starts = jnp.concatenate([xy + frac[:, None] * shift, (th + frac * w_end)[:, None]], axis=1)
    end = jnp.concatenate([xy[-1] + steps[-1] + shift, (th_end + w_end)[None]])
    rate = jnp.where(op > _EPS, h / safe, 1.0)
    drift = jnp.broadcast_to(shift / safe, (u.shape[0], 2))
    return end, x_h, starts, g, rate, drift, (u + 0.0) * rate


def integrate(pose, ns: NoiseState, freq_khz, h, start, p: RobotParams, d: model.Derived, draws: Draws):
    """The one integrator: ``P`` pieces, piece ``i`` at ``freq_khz[i]`` for ``h[i]`` seconds;
    where ``start[i]``, a new actuation begins and the contact jitters are sampled.

    The env drives one actuation cut into pieces of at most ``substep_s``; the
    characterisation sweep one actuation cut into video frames; a command-log replay its
    actuations frame by frame. Returns the final pose and noise state, the pose after every
    piece (P, 3) and the ``Path``.
    """
    dtype = p.mu_s.dtype
    n_pieces = draws.normals.shape[0]
    freq = jnp.broadcast_to(jnp.asarray(freq_khz, dtype), (n_pieces,))
    hs = jnp.broadcast_to(jnp.asarray(h, dtype), (n_pieces,))
    starts = jnp.broadcast_to(jnp.asarray(start, bool), (n_pieces,))

    def body(carry, xs):
        pose, ns, t = carry
        f, dt, new, zn, gaps, kicks, zc = xs
        ns = jax.lax.cond(new, lambda s: refresh(s, zc, p), lambda s: s, ns)
        tw, bounce = model.twist_and_bounce(f, p, d, f0_jitter=ns.f0, mu_jitter=ns.mu)
        end, x_h, arc_start, g, rate, drift, t_arc = _piece(pose, ns.speed, tw, bounce, dt, p, zn, gaps, kicks)
        ns = ns.replace(speed=x_h, since=ns.since + dt)
        arcs = Path(start=arc_start, length=g, t0=t + t_arc, rate=jnp.broadcast_to(rate, g.shape),
                    twist=jnp.broadcast_to(tw, (g.shape[0], 3)), drift=drift)
        return (end, ns, t + dt), (end, arcs)

    xs = (freq, hs, starts, draws.normals, draws.gaps, draws.kicks, draws.contacts)
    (pose, ns, _), (poses, arcs) = jax.lax.scan(body, (pose, ns, jnp.zeros((), dtype)), xs)
    path = jax.tree_util.tree_map(lambda a: a.reshape((-1,) + a.shape[2:]), arcs)
    return pose, ns, poses, path


def drive_pieces(duration_s, substep_s: float, n_pieces: int):
    """Piece lengths (n_pieces,) of one drive: ``ceil(duration / substep_s)`` equal pieces
    (at most ``n_pieces``), the rest 0; and which piece starts the actuation."""
    dur = jnp.asarray(duration_s, jnp.float32)
    used = jnp.clip(jnp.ceil(dur / substep_s - 1e-6), 1, n_pieces)
    i = jnp.arange(n_pieces)
    return jnp.where(i < used, dur / used, 0.0), i == 0


def draw(key: jax.Array, n_pieces: int, kicks: int) -> Draws:
    """All random numbers of ``n_pieces`` pieces with ``kicks`` kick slots each (threefry)."""
    kn, kg, kk, kc = jax.random.split(key, 4)
    return Draws(normals=jax.random.normal(kn, (n_pieces, N_PIECE_NORMALS)),
                 gaps=jax.random.exponential(kg, (n_pieces, kicks)),
                 kicks=jax.random.normal(kk, (n_pieces, kicks)),
                 contacts=jax.random.normal(kc, (n_pieces, N_CONTACT_NORMALS)))


def actuate(key, pose, ns: NoiseState, freq_khz, duration_s, p: RobotParams, *, substep_s: float = 5.0,
            n_pieces: int = 1, kicks: int = 12, d: model.Derived | None = None):
    """Drive at ``freq_khz`` for ``duration_s`` (one actuation): new pose (3,), noise state, path."""
    d = model.derive(p) if d is None else d
    h, start = drive_pieces(duration_s, substep_s, n_pieces)
    pose, ns, _, path = integrate(pose, ns, freq_khz, h, start, p, d, draw(key, n_pieces, kicks))
    return pose, ns, path
