"""Where a drive passed: the swept-path success test on a drive's arcs (pure JAX).

``dynamics.integrate`` returns a drive as arcs of constant twist (``dynamics.Path``); the
env asks whether the robot's body came within the success radius of the star at any time
during the drive, not only where it ended (issue 12: a floor star is driven over, an
upright card stops the robot). ``first_hit`` solves each arc's entry into the disc
analytically (a circle, or where the arc turns by less than 0.05 rad its tangent line or,
``exact``, the arc itself by Newton); ``may_hit`` is its cheap conservative screen, so the
batched step runs ``first_hit`` only on the drives that came near; ``saturated`` tells
whether a drive used all its kick slots (then it is integrated again with more).
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp

from favbot_rl.physics import fastmath
from favbot_rl.physics.dynamics import _EPS, Path, se2_step


def _arc_entry(start, w, omega, g, point, radius, exact=False):
    """Earliest operational time u in [0, g] at which the arc from ``start`` (x, y) with
    world velocity ``w`` at its start and turn rate ``omega`` is within ``radius`` of
    ``point`` (analytic: a line or a circle), and whether there is one. ``exact``: an arc
    turning by less than 0.05 rad is solved as itself (``_near_straight_entry``), not as its
    tangent line."""
    q = start - point
    qq = q[0] * q[0] + q[1] * q[1]
    inside0 = qq <= radius ** 2
    wx, wy = w[0], w[1]
    # line: |q + u w|^2 = r^2
    ww = wx * wx + wy * wy
    qw = q[0] * wx + q[1] * wy
    disc = qw * qw - ww * (qq - radius ** 2)
    u_line = (-qw - jnp.sqrt(jnp.maximum(disc, 0.0))) / jnp.maximum(ww, _EPS)
    hit_line = (disc >= 0.0) & (ww > _EPS) & (u_line >= 0.0) & (u_line <= g)
    # circle: centre c0 = start + R(theta) (-v_l, v_t) / omega, radius rho = |v| / |omega|
    om = jnp.where(jnp.abs(omega) > _EPS, omega, _EPS)
    cx, cy = start[0] - wy / om, start[1] + wx / om
    rho = jnp.sqrt(ww) / jnp.abs(om)
    dx, dy = cx - point[0], cy - point[1]
    dist = jnp.sqrt(dx * dx + dy * dy)
    cos_lim = (radius ** 2 - dist ** 2 - rho ** 2) / jnp.maximum(2.0 * dist * rho, _EPS)
    a_c = fastmath.arccos(cos_lim)
    alpha0 = fastmath.atan2(start[1] - cy, start[0] - cx)
    beta = fastmath.atan2(dy, dx)
    gam = fastmath.mod(alpha0 - beta, 2.0 * jnp.pi)
    two_pi = 2.0 * jnp.pi
    up = jnp.where(gam < a_c, a_c - gam, jnp.where(gam > two_pi - a_c, two_pi + a_c - gam, 0.0))
    down = jnp.where(gam < a_c, gam + a_c, jnp.where(gam > two_pi - a_c, gam - (two_pi - a_c), 0.0))
    u_circ = jnp.where(omega > 0, up, down) / jnp.abs(om)
    hit_circ = (cos_lim > -1.0) & (u_circ <= g)
    straight = jnp.abs(omega) * g < 0.05
    if exact:
        # a nearly straight arc stays within sag = |w| |omega| g^2 / 2 of its tangent line
        # (the line leaves it out: entry error up to 0.35 cm, experiments/first_hit_accuracy.py)
        hit_near, u_near = _near_straight_entry(q, wx, wy, omega, g, radius)
        line = jnp.abs(omega) * g < 1e-6       # a line to float32 precision: exact already
        u_line, hit_line = jnp.where(line, u_line, u_near), jnp.where(line, hit_line, hit_near)
    u = jnp.where(inside0, 0.0, jnp.where(straight, u_line, u_circ))
    hit = (g > 0.0) & (inside0 | jnp.where(straight, hit_line, hit_circ))
    return hit, jnp.clip(u, 0.0, g)


_NEWTON_STEPS = 5
_ENTRY_TOL_CM = 1e-3


def _near_straight_entry(q, wx, wy, omega, g, radius):
    """First entry ``(hit, u)`` of a nearly straight arc (``|omega| g < 0.05``) into the disc of
    ``radius`` around the point, ``q`` = start - point: the entry of the tangent line into the
    disc grown by the arc's sag (no later than the arc's own), then Newton on
    ``|q + S(u) w + C(u) J w|^2 - radius^2``, which moves forward only (from outside, toward
    the disc) and stops at the arc's end. A hit where the distance there is within
    ``_ENTRY_TOL_CM`` of the radius."""
    ww = wx * wx + wy * wy
    sag = jnp.sqrt(ww) * jnp.abs(omega) * g * g / 2.0
    r_out = radius + sag
    qq = q[0] * q[0] + q[1] * q[1]
    qw = q[0] * wx + q[1] * wy
    disc = qw * qw - ww * (qq - r_out ** 2)
    root = jnp.sqrt(jnp.maximum(disc, 0.0))
    inv_ww = 1.0 / jnp.maximum(ww, _EPS)
    u_in, u_out = (-qw - root) * inv_ww, (-qw + root) * inv_ww
    candidate = (disc >= 0.0) & (ww > _EPS) & (u_out >= 0.0) & (u_in <= g)
    u = jnp.clip(u_in, 0.0, g)

    def dist2_and_slope(u):
        phi = omega * u
        p2 = phi * phi
        s_ = u * (1.0 - p2 / 6.0 + p2 * p2 / 120.0)              # sin(phi) / omega
        c_ = u * phi * (0.5 - p2 / 24.0)                          # (1 - cos(phi)) / omega
        dx = q[0] + s_ * wx - c_ * wy
        dy = q[1] + s_ * wy + c_ * wx
        cos_p, sin_p = 1.0 - p2 / 2.0 + p2 * p2 / 24.0, phi * (1.0 - p2 / 6.0)
        vx, vy = cos_p * wx - sin_p * wy, cos_p * wy + sin_p * wx   # the arc's velocity at u
        return dx * dx + dy * dy - radius ** 2, 2.0 * (dx * vx + dy * vy)

    def newton(_, u):
        f, df = dist2_and_slope(u)
        step = jnp.where((f > 0.0) & (df < 0.0), -f / jnp.minimum(df, -_EPS), 0.0)
        return jnp.minimum(u + step, g)

    # a loop, not unrolled: fused across unrolled steps, XLA recomputed each step's u in every
    # use of it, and the cost grew geometrically with the steps (5 steps: 20x one step)
    u = jax.lax.fori_loop(0, _NEWTON_STEPS, newton, u)
    f, _ = dist2_and_slope(u)
    hit = candidate & (f <= 2.0 * radius * _ENTRY_TOL_CM)
    return hit, u


def saturated(path: Path, slots: int):
    """Whether some piece of a drive integrated with ``slots`` kick slots used all of them
    (then a later kick may have been left off); where not, the drive is the one with more
    slots, arc for arc (the extra arcs have length 0). A piece's last arc has a positive
    length exactly when its last slot's kick came before the piece's end."""
    return jnp.any(path.length.reshape(-1, slots + 1)[:, -1] > 0.0)


def may_hit(path: Path, point, radius):
    """Whether ``first_hit(path, point, radius)`` can report a hit: a conservative screen, a
    few multiplies per arc against ``first_hit``'s arccos, two atan2 and two passes.

    On arc ``i`` the robot stays within ``(|v_i| + |drift_i|) * length_i`` of the arc's start
    (a chord is no longer than its arc; ``first_hit``'s drift correction moves the point by
    at most ``|drift_i| * length_i``), so a hit needs ``|start_i - point| <= radius +
    (|v_i| + |drift_i|) * length_i``. The margin (1e-3 relative, 1e-3 cm) covers float32
    rounding: where this is False, ``first_hit`` returns no hit (tested on random drives)."""
    q = path.start[:, :2] - jnp.asarray(point)[:2]
    v = jnp.sqrt(path.twist[:, 0] ** 2 + path.twist[:, 1] ** 2) \
        + jnp.sqrt(path.drift[:, 0] ** 2 + path.drift[:, 1] ** 2)
    reach = (radius + v * path.length) * 1.001 + 1e-3
    return jnp.any((path.length > 0.0) & (q[:, 0] ** 2 + q[:, 1] ** 2 <= reach ** 2))


def first_hit(path: Path, point, radius, exact: bool = False):
    """Where a drive first came within ``radius`` of ``point`` (x, y): ``(hit, t, pose)`` with
    ``t`` the physical time from the drive's start and ``pose`` the robot's pose there.
    ``exact`` (static; ``EnvConfig.exact_hit``): nearly straight arcs solved as arcs, not as
    their tangent lines (the default, dynamics revision 2: on 1,000 episodes of Set 1, Set 2 and
    ``ppo-freq-duration`` each, no success verdict differs, 8 of 3,000 mission times move by a
    cycle; ``experiments/first_hit_accuracy.py --closed-loop``)."""
    # the drift shifts each arc linearly in u: test the arc against the point moved back by
    # the drift at the drift-free entry, once (the error left is second order, ~1e-3 cm)
    entry = jax.vmap(functools.partial(_arc_entry, exact=exact), in_axes=(0, 0, 0, 0, 0, None))
    xy = jnp.broadcast_to(jnp.asarray(point)[:2], path.drift.shape)
    # each arc's world velocity at its start, once for both passes: left to itself XLA
    # recomputes the sine and cosine in every fusion that reads them (4x, on CPU the bulk of
    # this function's time)
    c, s = fastmath.sincos(path.start[:, 2])
    tw = path.twist
    w = jax.lax.optimization_barrier(jnp.stack([c * tw[:, 0] - s * tw[:, 1], s * tw[:, 0] + c * tw[:, 1]], -1))
    hit0, u0 = entry(path.start[:, :2], w, tw[:, 2], path.length, xy, radius)
    u0 = jnp.where(hit0, u0, 0.0)
    hit, u = entry(path.start[:, :2], w, tw[:, 2], path.length, xy - path.drift * u0[:, None], radius)
    t = jnp.where(hit, path.t0 + u * path.rate, jnp.inf)
    k = jnp.argmin(t)
    pose = se2_step(path.start[k], path.twist[k], u[k])
    pose = pose.at[:2].add(path.drift[k] * u[k])
    return jnp.any(hit), jnp.where(jnp.any(hit), t[k], 0.0), pose
