"""Plain-numpy twin of ``model`` and ``dynamics``: same equations, float64, no JAX.

Used as the test oracle (parity with the JAX model) and as the reference in benchmarks.
Parameters are a ``RobotParams`` whose leaves are converted with ``to_numpy``.
"""

from __future__ import annotations

import jax
import numpy as np

from favbot_rl.physics.model import _EPS, _REF_TILT_EFF, HARMONICS
from favbot_rl.physics.params import RobotParams


def to_numpy(p: RobotParams) -> RobotParams:
    """The same pytree with float64 numpy leaves."""
    return jax.tree_util.tree_map(lambda x: np.asarray(x, np.float64), p)


def _softplus(x):
    return np.logaddexp(0.0, x)


def contact_loads(p) -> np.ndarray:
    a, b, c = p.contact_xy
    e1, e2, r = a - c, b - c, p.com_cm - c
    det = e1[0] * e2[1] - e1[1] * e2[0]
    l1 = (r[0] * e2[1] - r[1] * e2[0]) / det
    l2 = (e1[0] * r[1] - e1[1] * r[0]) / det
    bary = np.array([l1, l2, 1.0 - l1 - l2])
    return (1.0 + p.load_sensitivity * (3.0 * bary - 1.0)) * (p.mass_g + p.payload_g) / p.mass_g


def mode_frequencies_khz(p, loads) -> np.ndarray:
    d = p.mode_bristle @ p.diameter_m
    length = p.mode_bristle @ p.length_m
    extra = p.mode_bristle @ loads - 1.0
    beam = p.mode_eig ** 2 / (2.0 * np.pi * length ** 2) * (d / 4.0) * p.wave_speed
    return 1e-3 * beam * p.mode_calib * p.f0_scale * (1.0 - p.load_f0_coupling * extra)


def modal_response(freq_khz, f0, q, psi, p):
    n = np.asarray(HARMONICS)
    f = n * freq_khz
    w = (p.voltage_v / 24.0) / n / np.sqrt(1.0 + (f / p.rolloff_khz) ** 2)
    r = f[:, None] / f0[None, :]
    a = 1.0 - r ** 2
    b = r / q[None, :]
    den = a ** 2 + b ** 2
    amp = np.sqrt(np.sum(w[:, None] ** 2 / den, axis=0))
    thrust = np.sum(w[:, None] * (a * np.sin(psi) + b * np.cos(psi)) / den, axis=0)
    return amp, thrust


def twist_and_bounce(freq_khz, p, f0_jitter=None, mu_jitter=None):
    loads = contact_loads(p)
    f0 = mode_frequencies_khz(p, loads)
    if f0_jitter is not None:
        f0 = f0 * (1.0 + p.mode_bristle @ f0_jitter)
    amp, thrust = modal_response(float(freq_khz), f0, p.mode_q, p.mode_psi, p)
    mag = np.abs(p.mode_share).T @ (p.mode_gain * amp)
    direction = np.stack([np.cos(p.mode_phi), np.sin(p.mode_phi)], axis=-1)
    drive = p.mode_share.T @ ((p.mode_gain * thrust)[:, None] * direction)
    mu = p.mu_s * loads
    if mu_jitter is not None:
        mu = mu * (1.0 + mu_jitter)
    excess = p.softness * _softplus((mag - mu) / p.softness)
    tilt_eff = np.sin(2.0 * p.tilt_rad) / _REF_TILT_EFF
    drift = drive * (p.speed_scale * p.efficiency * tilt_eff * excess / (mag + _EPS))[:, None]
    bounce = p.softness * _softplus((mag / loads - p.bounce_threshold) / p.softness)
    c = loads / loads.sum()
    p_bar = c @ p.contact_xy
    q = p.contact_xy - p_bar
    w_bar = c @ drift
    cross = q[:, 0] * drift[:, 1] - q[:, 1] * drift[:, 0]
    omega = np.sum(c * cross) / np.sum(c * np.sum(q ** 2, axis=-1))
    v = w_bar - omega * np.array([-p_bar[1], p_bar[0]])
    return np.array([v[0], v[1], omega]), bounce.sum()


def twist(freq_khz, p, f0_jitter=None, mu_jitter=None) -> np.ndarray:
    return twist_and_bounce(freq_khz, p, f0_jitter, mu_jitter)[0]


def twist_table(p) -> np.ndarray:
    return np.stack([twist(f, p) for f in range(1, 101)])


def arc_displacement(tw, g):
    s = tw[2] * g
    a = np.sinc(s / np.pi)
    b = 0.5 * s * np.sinc(s / (2.0 * np.pi)) ** 2
    return g * (a * tw[0] - b * tw[1]), g * (b * tw[0] + a * tw[1])


def se2_step(pose, tw, dt) -> np.ndarray:
    dx, dy = arc_displacement(tw, dt)
    x, y, th = pose
    return np.array([x + np.cos(th) * dx - np.sin(th) * dy, y + np.sin(th) * dx + np.cos(th) * dy,
                     th + tw[2] * dt])


def _ou(x, z, dt, tau, sigma):
    a = np.exp(-dt / tau)
    return a * x + sigma * np.sqrt(1.0 - a * a) * z


def ou_with_integral(x, z0, z1, h, tau, sigma):
    a = np.exp(-h / tau)
    x_h = a * x + sigma * np.sqrt(max(1.0 - a * a, 0.0)) * z0
    mean = x * tau * (1.0 - a) + tau * (1.0 - a) / (1.0 + a) * (x_h - a * x)
    var = sigma ** 2 * tau ** 2 * ((2.0 * h / tau - 3.0 + 4.0 * a - a * a) - (1.0 - a) ** 3 / (1.0 + a))
    return x_h, mean + np.sqrt(max(var, 0.0)) * z1


def integrate(pose, noise, freq_khz, h, start, p, normals, gaps, kicks, contacts):
    """Mirror of ``dynamics.integrate`` (poses only). ``noise`` = (speed, f0 (3,), mu (3,),
    since); arrays as ``dynamics.Draws``, one row per piece. Returns pose, noise, poses."""
    n = p.noise
    speed_x, f0_x, mu_x, since = noise
    pose = np.asarray(pose, np.float64)
    out = []
    for i in range(len(normals)):
        zn, zg, zk, zc = (np.asarray(a[i], np.float64) for a in (normals, gaps, kicks, contacts))
        if start[i]:
            f0_x = _ou(f0_x, zc[0:3], since, n.speed_tau_s, n.f0_jitter_sigma)
            mu_x = _ou(mu_x, zc[3:6], since, n.speed_tau_s, n.mu_jitter_sigma)
            since = 0.0
        tw, bounce = twist_and_bounce(freq_khz[i], p, f0_x, mu_x)
        speed_x, integral = ou_with_integral(speed_x, zn[0], zn[1], h[i], n.speed_tau_s, n.speed_sigma)
        op = max(h[i] + integral, 0.0)
        speed = np.hypot(tw[0], tw[1])
        lam_roll, lam_bounce = n.kick_rate_per_cm * speed, n.bounce_kick_rate * bounce
        lam = lam_roll + lam_bounce
        size = np.sqrt((lam_roll * n.kick_sigma_rad ** 2 + lam_bounce * n.bounce_kick_sigma_rad ** 2)
                       / max(lam, 1e-9))
        th0 = pose[2]
        x, y, th, u = pose[0], pose[1], pose[2], 0.0
        for gap, jump in zip(np.cumsum(zg) / max(lam, 1e-9), zk):   # arcs between kicks
            if gap >= op:
                break
            x, y, th = se2_step((x, y, th), tw, gap - u)
            th, u = th + size * jump, gap
        x, y, th = se2_step((x, y, th), tw, op - u)
        du = n.heading_diffusion * speed
        w_end = np.sqrt(du * op) * zn[2]
        lateral = speed * (0.5 * op * w_end + np.sqrt(du * op ** 3 / 12.0) * zn[3])
        th_mid = 0.5 * (th0 + th)
        drift = p.tilt_drift * p.tilt_floor_rad * speed / (speed + 0.5) * h[i]
        pose = np.array([x - lateral * np.sin(th_mid) + drift[0], y + lateral * np.cos(th_mid) + drift[1],
                         th + w_end])
        since += h[i]
        out.append(pose)
    return pose, (speed_x, f0_x, mu_x, since), np.array(out)
