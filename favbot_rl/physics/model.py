"""The reduced-order bristle-robot model: drive frequency -> body twist (pure JAX).

Chain of physics, each step a function (all take ``RobotParams`` as a traced argument):

1. ``mode_frequencies_khz``: every mode's resonance from its bristle's geometry by
   Euler-Bernoulli beam theory, f0 = c * (beta L)^2 / (2 pi L^2) * (d / 4) * sqrt(E / rho),
   with an effective tip boundary condition (free / guided / pinned: the tip in contact is
   neither free nor pinned) and a calibration factor c (contact lowers f0: Rios et al.
   2017), shifted by the per-episode ``f0_scale`` and by the extra load on the bristle.
2. ``drive_harmonics``: the 24 V square wave's odd harmonics n = 1, 3, 5 weighted 1/n, through
   the driver's first-order roll-off G(f) = (1 + (f / f_c)^2)^-1/2.
3. ``modal_response``: per mode and harmonic, r = n f / f0, a = 1 - r^2, b = r / Q; amplitude
   A = sqrt(sum (G/n)^2 / (a^2 + b^2)) and rectified thrust
   T = sum (G/n) (a sin psi + b cos psi) / (a^2 + b^2). psi = 0: one-signed peak; psi != 0:
   the thrust reverses direction across the resonance (higher-order modes).
4. ``contact_drift``: at each bristle tip, vibration magnitude F_i = sum_k |S_ik| g_k A_k and
   signed drive D_i = sum_k S_ik g_k T_k (cos phi_k, sin phi_k). Stick-slip only moves the
   tip when F_i beats static friction mu_s n_i (n_i: normal load of the contact), through a
   smooth dead zone: w_i = v0 eta e_tilt (D_i / F_i) s softplus((F_i - mu_s n_i) / s). The
   no-motion bands are where every F_i is below threshold: they emerge, no table says so.
   Far above it, the tip vibration outgrows what the load keeps in contact (F_i / n_i >
   a_hop) and the tip bounces: the strongest modes (9-11 kHz) become erratic.
5. ``twist``: quasi-static force / moment balance of three contacts weighted by their loads
   (vibration linearises Coulomb friction) = weighted least squares for a rigid motion:
   omega = sum c_i (q_i x w_i) / sum c_i |q_i|^2, v = w_bar - omega z x p_bar.

Units: kHz, cm, cm/s, rad/s. omega > 0 is counter-clockwise (the paper's LEFT); v_t is
along the heading, v_l to the robot's left.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from favbot_rl.physics.params import RobotParams

HARMONICS = (1.0, 3.0, 5.0)          # odd harmonics of the square-wave drive
_EPS = 1e-9
_REF_TILT_EFF = 0.6427876096865394   # sin(2 * 20 deg): thrust efficiency of the design tilt


def contact_loads(p: RobotParams) -> jnp.ndarray:
    """Normal-load share of each contact (3,), 1 each for a centred, unloaded robot.

    Exact statics of three point supports: the loads are the barycentric coordinates of
    the centre of mass in the contact triangle (x3), tempered by ``load_sensitivity`` and
    scaled by the payload.
    """
    a, b, c = p.contact_xy[0], p.contact_xy[1], p.contact_xy[2]
    e1, e2, r = a - c, b - c, p.com_cm - c
    det = e1[0] * e2[1] - e1[1] * e2[0]
    l1 = (r[0] * e2[1] - r[1] * e2[0]) / det
    l2 = (e1[0] * r[1] - e1[1] * r[0]) / det
    bary = jnp.stack([l1, l2, 1.0 - l1 - l2])
    share = 1.0 + p.load_sensitivity * (3.0 * bary - 1.0)
    return share * (p.mass_g + p.payload_g) / p.mass_g


class Derived(NamedTuple):
    """Per-episode quantities of ``RobotParams`` that do not depend on the drive.

    Computed once per robot (``derive``) so the per-actuation work is only the drive-
    dependent part: the env carries it in its state.
    """
    loads: jnp.ndarray     # (3,) normal-load shares
    f0_khz: jnp.ndarray    # (K,) resonance frequencies
    inv_q: jnp.ndarray     # (K,) 1 / Q
    sin_psi: jnp.ndarray   # (K,)
    cos_psi: jnp.ndarray   # (K,)
    amp_mat: jnp.ndarray   # (3, K) |S_ik| g_k: vibration magnitude per contact
    thr_mat: jnp.ndarray   # (3, 2, K) S_ik g_k (cos phi_k, sin phi_k): signed drive (K minor: the
                           # layout the contraction with the thrust reads, so no step transposes it)
    mu: jnp.ndarray        # (3,) friction threshold mu_s n_i
    speed_k: jnp.ndarray   # () v0 * eta * tilt efficiency
    weights: jnp.ndarray   # (3,) normalised contact weights of the rigid fit
    p_bar: jnp.ndarray     # (2,) weighted contact centroid
    q: jnp.ndarray         # (3, 2) contacts relative to the centroid
    inertia: jnp.ndarray   # () sum c_i |q_i|^2


def derive(p: RobotParams) -> Derived:
    """Compute once per robot (per episode), reuse for every actuation."""
    loads = contact_loads(p)
    direction = jnp.stack([jnp.cos(p.mode_phi), jnp.sin(p.mode_phi)], axis=-1)      # (K, 2)
    share_t = p.mode_share.T * p.mode_gain[None, :]                                   # (3, K)
    c = loads / jnp.sum(loads)
    p_bar = c @ p.contact_xy
    q = p.contact_xy - p_bar
    return Derived(
        loads=loads, f0_khz=mode_frequencies_khz(p, loads), inv_q=1.0 / p.mode_q,
        sin_psi=jnp.sin(p.mode_psi), cos_psi=jnp.cos(p.mode_psi),
        amp_mat=jnp.abs(share_t), thr_mat=share_t[:, None, :] * direction.T[None], mu=p.mu_s * loads,
        speed_k=p.speed_scale * p.efficiency * jnp.sin(2.0 * p.tilt_rad) / _REF_TILT_EFF,
        weights=c, p_bar=p_bar, q=q, inertia=jnp.sum(c * jnp.sum(q ** 2, axis=-1)))


def mode_frequencies_khz(p: RobotParams, loads: jnp.ndarray | None = None) -> jnp.ndarray:
    """Resonance frequency of every mode (K,), kHz, from bristle geometry."""
    loads = contact_loads(p) if loads is None else loads
    d = p.mode_bristle @ p.diameter_m
    length = p.mode_bristle @ p.length_m
    extra_load = p.mode_bristle @ loads - 1.0
    beam_hz = p.mode_eig ** 2 / (2.0 * jnp.pi * length ** 2) * (d / 4.0) * p.wave_speed
    return 1e-3 * beam_hz * p.mode_calib * p.f0_scale * (1.0 - p.load_f0_coupling * extra_load)


def drive_harmonics(freq_khz: jnp.ndarray, p: RobotParams) -> tuple[jnp.ndarray, jnp.ndarray]:
    """Frequencies (H,) and amplitude weights (H,) of the square-wave drive's harmonics."""
    n = jnp.asarray(HARMONICS, p.rolloff_khz.dtype)
    f = n * freq_khz
    weight = (p.voltage_v / 24.0) / n / jnp.sqrt(1.0 + (f / p.rolloff_khz) ** 2)
    return f, weight


def modal_response(freq_khz, f0_khz, q, psi, p: RobotParams):
    """Amplitude A (K,) and rectified thrust T (K,) of every mode at drive ``freq_khz``."""
    return _response(freq_khz, f0_khz, 1.0 / q, jnp.sin(psi), jnp.cos(psi), p)


def _response(freq_khz, f0_khz, inv_q, sin_psi, cos_psi, p: RobotParams):
    f, w = drive_harmonics(freq_khz, p)
    r = f[:, None] / f0_khz[None, :]                      # (H, K)
    a = 1.0 - r ** 2
    b = r * inv_q[None, :]
    wden = w[:, None] / (a ** 2 + b ** 2)
    amp = jnp.sqrt(jnp.sum(w[:, None] * wden, axis=0))
    thrust = jnp.sum(wden * (a * sin_psi + b * cos_psi), axis=0)
    return amp, thrust


def contact_state(freq_khz, p: RobotParams, d: Derived | None = None, f0_jitter=None, mu_jitter=None):
    """Tip drift velocity w (3, 2) cm/s, loads n (3,) and bounce excess (3,) at the contacts.

    ``f0_jitter`` (3,) and ``mu_jitter`` (3,) are optional relative per-contact deviations
    (local floor stiffness and friction) used by the noisy actuation. The bounce excess
    softplus(F_i / n_i - a_hop) measures how far the tip vibration exceeds what the load
    keeps in contact: past it the tip hops, which makes the motion erratic.
    """
    d = derive(p) if d is None else d
    f0 = d.f0_khz
    if f0_jitter is not None:
        f0 = f0 * (1.0 + p.mode_bristle @ f0_jitter)
    amp, thrust = _response(freq_khz, f0, d.inv_q, d.sin_psi, d.cos_psi, p)
    mag = d.amp_mat @ amp                                       # (3,) F_i
    drive = jnp.einsum("ick,k->ic", d.thr_mat, thrust)          # (3, 2) D_i
    mu = d.mu if mu_jitter is None else d.mu * (1.0 + mu_jitter)
    excess = p.softness * jax.nn.softplus((mag - mu) / p.softness)
    scale = d.speed_k * excess / (mag + _EPS)
    bounce = p.softness * jax.nn.softplus((mag / d.loads - p.bounce_threshold) / p.softness)
    return drive * scale[:, None], d.loads, bounce


def rigid_fit(d: Derived, drift):
    """Weighted least-squares rigid motion (v_x, v_y, omega) of the body origin.

    omega = sum c_i (q_i x w_i) / sum c_i |q_i|^2, v = w_bar - omega z x p_bar.
    """
    w_bar = d.weights @ drift
    cross = d.q[:, 0] * drift[:, 1] - d.q[:, 1] * drift[:, 0]
    omega = jnp.sum(d.weights * cross) / d.inertia
    return w_bar[0] + omega * d.p_bar[1], w_bar[1] - omega * d.p_bar[0], omega


def twist(freq_khz, p: RobotParams, d: Derived | None = None, f0_jitter=None, mu_jitter=None):
    """Body twist ``[v_t, v_l, omega]`` (cm/s, cm/s, rad/s) at drive ``freq_khz``."""
    return twist_and_bounce(freq_khz, p, d, f0_jitter, mu_jitter)[0]


def twist_and_bounce(freq_khz, p: RobotParams, d: Derived | None = None, f0_jitter=None, mu_jitter=None):
    """Twist (3,) and total contact bounce excess () at drive ``freq_khz``."""
    d = derive(p) if d is None else d
    drift, _, bounce = contact_state(jnp.asarray(freq_khz, p.mu_s.dtype), p, d, f0_jitter, mu_jitter)
    v_t, v_l, omega = rigid_fit(d, drift)
    return jnp.stack([v_t, v_l, omega]), jnp.sum(bounce)


def twist_table(p: RobotParams, freqs_khz=None) -> jnp.ndarray:
    """Noise-free twist at every commanded frequency 1..100 kHz: (100, 3)."""
    freqs = jnp.arange(1, 101, dtype=jnp.float32) if freqs_khz is None else freqs_khz
    return jax.vmap(twist, in_axes=(0, None))(freqs, p)


def check_frequency(freq_khz) -> int:
    """Host-side validation of a commanded frequency: an integer kHz in 1..100."""
    f = float(freq_khz)
    if not (f == int(f) and 1 <= f <= 100):
        raise ValueError(f"frequency {freq_khz!r} kHz is outside the commanded range: an integer 1..100")
    return int(f)


def twist_at(freq_khz, p: RobotParams) -> jnp.ndarray:
    """``twist`` for a validated commanded frequency (host entry point; raises on bad input)."""
    return _twist_jit(jnp.float32(check_frequency(freq_khz)), p)


_twist_jit = jax.jit(twist)
