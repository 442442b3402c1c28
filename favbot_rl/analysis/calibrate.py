"""Fit the bristle model's physical parameters to a measured frequency sweep.

Gradient-based (optax Adam through the JAX model), following the recipe in
``shared/docs/physics-notes.md``: Huber loss on the twist, hinge terms that keep every
contact below static friction in the no-motion rows and above it in the moving rows,
priors that keep calibration factors near beam theory and Q in [1, 300], continuation
from a wide, soft dead zone to the sharp one, and many vmapped random starts of which
the best is kept. The gauge mu_s = 1 is fixed (drive units are relative to friction).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from pathlib import Path
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

from favbot_rl.physics import dynamics, model
from favbot_rl.physics.params import SUBSTRATES, RobotConfig, RobotParams

COLUMNS = ("freq_khz", "v", "v_t", "v_l", "omega")
#: a row is "no motion" below these (the paper's dead-band criterion)
STILL_V, STILL_OMEGA = 0.2, 0.01


class Sweep(NamedTuple):
    """A measured sweep: M rows of frequency and mean motion."""
    freq_khz: np.ndarray   # (M,) int
    v: np.ndarray          # (M,) cm/s
    v_t: np.ndarray        # (M,) cm/s
    v_l: np.ndarray        # (M,) cm/s
    omega: np.ndarray      # (M,) rad/s, CCW positive

    @property
    def still(self) -> np.ndarray:
        return (self.v < STILL_V) & (np.abs(self.omega) < STILL_OMEGA)


def read_sweep_csv(path_or_text: str | Path) -> Sweep:
    """Read ``freq_khz,v,v_t,v_l,omega`` rows (``#`` comments allowed); errors name the row."""
    text = Path(path_or_text).read_text() if Path(str(path_or_text)).exists() else str(path_or_text)
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError("sweep CSV is empty: expected a header " + ",".join(COLUMNS))
    reader = csv.DictReader(io.StringIO("\n".join(lines)))
    missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
    if missing:
        raise ValueError(f"sweep CSV is missing column(s) {missing}; required: {list(COLUMNS)}")
    rows, seen = [], {}
    for i, row in enumerate(reader, start=2):
        vals = {}
        for c in COLUMNS:
            try:
                vals[c] = float(row[c])
            except (TypeError, ValueError):
                raise ValueError(f"row {i}: column {c!r} is not a number: {row[c]!r}") from None
            if not math.isfinite(vals[c]):
                raise ValueError(f"row {i}: column {c!r} is not finite: {row[c]!r}")
        f = vals["freq_khz"]
        if f != int(f) or not 1 <= f <= 100:
            raise ValueError(f"row {i}: freq_khz {row['freq_khz']!r} is not an integer in 1..100")
        if int(f) in seen:
            raise ValueError(f"row {i}: duplicate freq_khz {int(f)} (first at row {seen[int(f)]})")
        seen[int(f)] = i
        rows.append(vals)
    if not rows:
        raise ValueError("sweep CSV has a header but no data rows; expected one row per "
                         "measured frequency (1..100 kHz, missing frequencies allowed)")
    cols = {c: np.array([r[c] for r in rows]) for c in COLUMNS}
    cols["freq_khz"] = cols["freq_khz"].astype(np.int64)
    return Sweep(**cols)


#: the default range of Q a fit may reach (``FitVars.q_logit``)
Q_RANGE = (1.0, 300.0)


# The fitted subset of RobotParams, in unconstrained coordinates.
class FitVars(NamedTuple):
    log_calib: jnp.ndarray   # (K,)
    q_logit: jnp.ndarray     # (K,) Q = lo + (hi - lo) sigmoid, (lo, hi) the fit's Q range
    log_gain: jnp.ndarray    # (K,)
    phi: jnp.ndarray         # (K,)
    psi: jnp.ndarray         # (K,)
    share: jnp.ndarray       # (K, 3)
    log_speed: jnp.ndarray   # ()


def _to_vars(p: RobotParams, q_range=Q_RANGE) -> FitVars:
    lo, hi = q_range
    qn = jnp.clip((p.mode_q - lo) / (hi - lo), 1e-4, 1 - 1e-4)
    return FitVars(jnp.log(p.mode_calib), jnp.log(qn / (1 - qn)), jnp.log(p.mode_gain),
                   p.mode_phi, p.mode_psi, p.mode_share, jnp.log(p.speed_scale))


def _to_params(v: FitVars, base: RobotParams, softness, q_range=Q_RANGE) -> RobotParams:
    lo, hi = q_range
    return base.replace(mode_calib=jnp.exp(v.log_calib), mode_q=lo + (hi - lo) * jax.nn.sigmoid(v.q_logit),
                        mode_gain=jnp.exp(v.log_gain), mode_phi=v.phi, mode_psi=v.psi,
                        mode_share=v.share, speed_scale=jnp.exp(v.log_speed),
                        softness=jnp.asarray(softness, jnp.float32))


def _drive_ratio(freq, p: RobotParams):
    """Per contact F_i / (mu_s n_i) and F_i / n_i: drive against friction and against load."""
    d = model.derive(p)
    amp, _ = model.modal_response(freq, d.f0_khz, p.mode_q, p.mode_psi, p)
    mag = jnp.abs(p.mode_share).T @ (p.mode_gain * amp)
    return mag / (p.mu_s * d.loads), mag / d.loads


def _margin(freq, p: RobotParams):
    """max_i (F_i - mu_s n_i) / (mu_s n_i): how far the most driven contact is past friction."""
    return jnp.max(_drive_ratio(freq, p)[0]) - 1.0


def make_loss(sweep: Sweep, base: RobotParams, *, n_perturb=8, seed=0, dead_margin=0.3,
              live_margin=0.15, sensitive_khz=(), prior_weight=1.0):
    """Loss of the fit variables: Huber misfit of the mean twist over ``n_perturb`` perturbed
    robots (fixed draws) + friction hinges + bounce hinges (``sensitive_khz`` rows must bounce,
    the others must not) + priors."""
    freqs = jnp.asarray(sweep.freq_khz, jnp.float32)
    target = jnp.asarray(np.stack([sweep.v_t, sweep.v_l, sweep.omega], -1), jnp.float32)
    still = jnp.asarray(sweep.still)
    sens = jnp.asarray(np.isin(sweep.freq_khz, np.asarray(sensitive_khz, np.int64)))
    use_bounce = len(sensitive_khz) > 0
    scale = jnp.stack([0.05 + 0.05 * jnp.abs(target[:, 0]) + 0.05 * jnp.abs(target[:, 1]),
                       0.05 + 0.05 * jnp.abs(target[:, 0]) + 0.05 * jnp.abs(target[:, 1]),
                       0.004 + 0.05 * jnp.abs(target[:, 2])], -1)
    calib0 = base.mode_calib
    keys = jax.random.split(jax.random.PRNGKey(seed), n_perturb)

    def loss(v: FitVars, softness, ramp=1.0, step=0):   # the same draws at every step
        p = _to_params(v, base, softness)
        def noisy_twist(key):  # a perturbed robot with its noise processes at a random state
            k1, k2 = jax.random.split(key)
            q = dynamics.perturb(k1, p)
            ns = dynamics.init_noise(k2, q)
            d = model.derive(q)
            tw = jax.vmap(lambda f: model.twist(f, q, d, ns.f0, ns.mu))(freqs)
            return tw * (1.0 + ns.speed)
        pred = jnp.mean(jax.vmap(noisy_twist)(keys), axis=0)
        fit = jnp.mean(optax.huber_loss(pred / scale, target / scale, delta=1.0))
        margin = jax.vmap(_margin, in_axes=(0, None))(freqs, p)
        hinge = jnp.where(still, jax.nn.relu(margin + dead_margin), jax.nn.relu(live_margin - margin))
        total = fit + 100.0 * jnp.mean(hinge ** 2)
        if use_bounce:
            load_ratio = jax.vmap(lambda f: jnp.max(_drive_ratio(f, p)[1]))(freqs)
            a = p.bounce_threshold
            bh = jnp.where(sens, jax.nn.relu(a + 0.3 - load_ratio), jax.nn.relu(load_ratio - (a - 0.2)))
            total = total + 10.0 * jnp.mean(bh ** 2)
        prior = jnp.mean((jnp.log(jnp.exp(v.log_calib) / calib0) / 0.3) ** 2)
        return total + prior_weight * 1e-2 * prior
    return loss


#: noise-free twists (M, 3) at frequencies (M,), jitted (op by op it takes seconds)
_twists = jax.jit(jax.vmap(model.twist, in_axes=(0, None)))


def optimise(loss, v0: FitVars, *, starts: int, steps: int, lr: float, seed: int, init_noise: float,
             soft_hi: float, soft_lo: float, polish_steps: int, report_every: int = 0, ramp: bool = True):
    """Minimise ``loss(vars, softness, ramp, step)`` (``ramp`` 0 -> 1 over the first half: the
    weight of terms that should come in gradually, 1 throughout with ``ramp=False``; ``step``
    the Adam step's index, for a loss that redraws its samples every step, 0 in the polish and
    the final loss) from ``starts`` jittered copies of ``v0`` (start 0 is ``v0`` itself; ``init_noise`` a scale, or a ``FitVars`` of scales per variable): Adam while
    the dead zone sharpens from ``soft_hi`` to ``soft_lo``, then L-BFGS on the sharp loss.
    ``report_every`` > 0 prints the starts' losses every so many Adam steps. Returns every
    start's final vars and loss."""
    keys = jax.random.split(jax.random.PRNGKey(seed), starts)
    scales = init_noise if isinstance(init_noise, FitVars) else jax.tree_util.tree_map(
        lambda _: init_noise, v0)

    def jitter(key):
        leaves, tree = jax.tree_util.tree_flatten(v0)
        ks = jax.random.split(key, len(leaves))
        new = [leaf + sc * jax.random.normal(k, leaf.shape)
               for leaf, k, sc in zip(leaves, ks, jax.tree_util.tree_leaves(scales))]
        return jax.tree_util.tree_unflatten(tree, new)

    inits = jax.vmap(jitter)(keys)
    inits = jax.tree_util.tree_map(lambda a, b: a.at[0].set(b), inits, v0)  # start 0 = the prior
    opt = optax.adam(lr)

    def run(v):
        state = opt.init(v)

        def step(carry, i):
            v, state = carry
            frac = i / steps
            softness = soft_hi * (soft_lo / soft_hi) ** jnp.minimum(1.0, 1.5 * frac)
            val, g = jax.value_and_grad(loss)(v, softness, jnp.minimum(1.0, 2.0 * frac) if ramp else 1.0,
                                              i.astype(jnp.int32))
            upd, state = opt.update(g, state, v)
            if report_every:
                jax.lax.cond(jnp.mod(i, report_every) == 0,
                             lambda: jax.debug.print("fit step {i}: loss {l}", i=i, l=val), lambda: None)
            return (optax.apply_updates(v, upd), state), val
        (v, _), hist = jax.lax.scan(step, (v, state), jnp.arange(steps, dtype=jnp.float32))
        # POLISH: L-BFGS on the sharp dead zone, where Adam's fixed step stalls
        sharp = lambda v: loss(v, soft_lo)
        lbfgs = optax.lbfgs()
        value_and_grad = optax.value_and_grad_from_state(sharp)

        def polish(carry, _):
            v, state = carry
            val, g = value_and_grad(v, state=state)
            upd, state = lbfgs.update(g, state, v, value=val, grad=g, value_fn=sharp)
            return (optax.apply_updates(v, upd), state), val
        (v, _), _ = jax.lax.scan(polish, (v, lbfgs.init(v)), None, polish_steps)
        return v, sharp(v)

    return jax.jit(jax.vmap(run))(inits)


def fit(cfg: RobotConfig, sweep: Sweep, *, starts: int = 16, steps: int = 3000, lr: float = 0.01,
        seed: int = 0, init_noise: float = 0.1, n_perturb: int = 16,
        sensitive_khz: tuple[int, ...] = (), polish_steps: int = 200) -> tuple[RobotConfig, dict]:
    """Fit ``cfg``'s modes to ``sweep``; returns the fitted config and a report.

    ``sensitive_khz``: frequencies observed to be erratic (the paper's 9-11 kHz); the fit
    then places exactly those above the bounce threshold. Each start runs ``steps`` of Adam
    while the dead zone sharpens, then ``polish_steps`` of L-BFGS on the sharp loss.
    """
    base = cfg.params()
    loss = make_loss(sweep, base, n_perturb=n_perturb, seed=seed, sensitive_khz=sensitive_khz)
    soft_lo = float(cfg.softness)
    finals, final_loss = optimise(loss, _to_vars(base), starts=starts, steps=steps, lr=lr, seed=seed,
                                  init_noise=init_noise, soft_hi=0.3, soft_lo=soft_lo,
                                  polish_steps=polish_steps)
    best = int(jnp.argmin(final_loss))
    vbest = jax.tree_util.tree_map(lambda a: a[best], finals)
    fitted = to_config(cfg, _to_params(vbest, base, soft_lo))
    return fitted, fit_report(fitted, sweep, best, final_loss)


def fit_report(fitted: RobotConfig, sweep: Sweep, best: int, losses) -> dict:
    """Per-frequency errors and rms of a fitted robot's noise-free twist against ``sweep``."""
    pred = np.asarray(_twists(jnp.asarray(sweep.freq_khz, jnp.float32), fitted.params()))
    err = pred - np.stack([sweep.v_t, sweep.v_l, sweep.omega], -1)
    return {"best_start": best, "loss": float(losses[best]), "losses": [float(x) for x in losses],
            "per_frequency": [{"freq_khz": int(f), "err_v_t": float(e[0]), "err_v_l": float(e[1]),
                               "err_omega": float(e[2])} for f, e in zip(sweep.freq_khz, err)],
            "rms_v": float(np.sqrt(np.mean(err[:, :2] ** 2))),
            "rms_omega": float(np.sqrt(np.mean(err[:, 2] ** 2)))}


def to_config(cfg: RobotConfig, p: RobotParams) -> RobotConfig:
    """Write the fitted mode numbers of ``p`` back into ``cfg``'s YAML-level fields."""
    q_scale = SUBSTRATES[cfg.substrate]["q_scale"]
    r = lambda x, n=5: float(round(float(x), n))
    modes = tuple(dataclasses.replace(
        m, calib=r(p.mode_calib[k]), q=r(p.mode_q[k] / q_scale, 3), gain=r(p.mode_gain[k]),
        phi_deg=r(math.degrees(float(p.mode_phi[k])), 3), psi_deg=r(math.degrees(float(p.mode_psi[k])), 3),
        share=tuple(r(s) for s in np.asarray(p.mode_share[k])))
        for k, m in enumerate(cfg.modes))
    return dataclasses.replace(cfg, modes=modes, speed_scale_cm_s=r(p.speed_scale))
