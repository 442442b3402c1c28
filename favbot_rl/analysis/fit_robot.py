"""Fitting a physically regular robot to the paper's sweep (the nominal robot and its ensemble).

``calibrate.make_loss`` fits a measured sweep. The paper prints only two magnitudes, so
a robot fitted to it must be held by physics where the data are silent. ``make_loss`` adds,
to the misfit of a target table (``PaperFit.weak_rows`` weighted down: the values the
paper does not print):

* priors: every resonance's calibration factor log-normal around beam theory (``calib``
  = 1, ``calib_sigma``), Q inside ``q_range`` (the parametrisation), a pull toward low Q
  (the smoothest response that meets the facts);
* the continuous response on a ``grid_khz`` grid, not only at the commanded frequencies:
  no speed above ``cap`` x 6.9 cm/s and no turn rate above ``cap`` x 0.19 rad/s anywhere,
  and stillness inside the no-motion bands;
* the two magnitudes the paper prints (v at 9 kHz, omega at 59 kHz) as strong hinges on
  the noise-free response: without them a still robot is the cheapest way to meet the caps;
* margins on the maxima the paper states (9 kHz fastest by ``v_margin``, 59 kHz the
  fastest turn by ``w_margin``, 5 kHz the straightest) and on the signs and radii of the
  stated turns;
* what a sweep of this robot measures (``n_perturb`` trials: the setup and the drive noise
  drawn, the build as designed, as ``characterise.run_sweep``): the two printed magnitudes
  and the facts on the trial mean;
* the same facts on ``n_perturb`` robots drawn from the manufacturing tolerances
  (``dynamics.perturb``: bristle lengths, diameters and tilt, centre of mass, modal spread),
  so that the response to them is smooth and bounded.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import optax

from favbot_rl.analysis import paper
from favbot_rl.analysis.calibrate import FitVars, Sweep, _drive_ratio, _margin, _to_params
from favbot_rl.physics import dynamics, model
from favbot_rl.physics.params import RobotParams


@dataclasses.dataclass(frozen=True)
class PaperFit:
    """The physical priors and the paper's facts a fit must meet (see the module doc)."""
    # Q of a bristle resonance in contact. The literature is qualitative: ground contact
    # lowers a leg's resonance gain and frequency markedly (Rios, Fleming & Yong, RA-L 2017),
    # and legged micro-robot models treat each leg mode as a damped second-order system
    # identified in contact (Qu, Teeple & Oldham, J. Vib. Acoust. 2017); neither prints a Q
    # for a steel bristle on glass. The paper's own bands bound it: the CW band at 56-58 kHz
    # spans three 1 kHz steps (a feature 2-3 kHz wide: Q = f0 / width ~ 20-30), every
    # 1-4 kHz row moves (Q ~ 2), and no printed feature is narrower than 1 kHz at 9-12 kHz.
    q_range: tuple[float, float] = (2.0, 30.0)
    calib_sigma: float = 0.2        # log-sd of the calibration factor around beam theory
    q_pull: float = 0.02            # weight of mean log Q (smoothness)
    grid_khz: float = 0.05          # the continuous-response grid of the nominal robot
    perturbed_grid_khz: float = 0.25  # and of the perturbed robots
    cap: float = 1.1                # nothing faster than cap x the paper's maxima, anywhere
    v_margin: float = 0.6           # cm/s: v(9) above every other commanded frequency
    w_margin: float = 0.02          # rad/s: |omega(59)| above every other commanded frequency
    sign_margin: float = 0.015      # rad/s: stated turn directions hold by this
    straight_factor: float = 2.0    # curvature(5 kHz) x this <= every other 1-12 kHz curvature
    tight_radius_cm: float = 4.0    # 56-62 kHz: v <= this x |omega|
    lateral_factor: float = 1.3     # 35, 56-62 kHz: |v_l| >= this x |v_t|
    n_perturb: int = 24             # sweep trials and tolerance robots per loss evaluation
    # the unprinted rows, weighted down, but for the tables' commanded 5, 11 and 57 kHz (closed loop)
    weak_rows: tuple[int, ...] = tuple(f for f in range(1, 13) if f not in (5, 9, 11)) + (35, 56, 58, 60, 61, 62)
    weak_weight: float = 0.3        # misfit weight of the rows the paper does not print
    dead_margin: float = 0.3        # no-motion rows: every contact this far below friction
    live_margin: float = 0.15       # moving rows: the most driven contact this far above it
    sensitive_khz: tuple[int, ...] = (9, 10, 11)   # the erratic modes: above the bounce threshold
    bounce_weight: float = 30.0     # the erratic modes above it, the others below
    erratic_factor: float = 2.2     # the sweep's omega spread at 9-11 kHz over that at 5 kHz (the paper: 1.5)
    # and at most this (None: no bound). The paper states 9 kHz CW and 11 kHz CCW *and* that
    # 9-11 kHz are erratic: a spread many times the mean turn (the nominal robot's 9 kHz: 0.115
    # rad/s against a mean of -0.05) flips the sign of an 8-trial sweep's mean on some seeds
    erratic_max_factor: float | None = None
    turns_weight: float = 0.3       # Set 1's turn signs beyond the sampling error of a sweep
    band_weight: float = 0.2        # the unprinted speeds within a factor of 2 of the table's
    noisy_facts_weight: float = 2.0  # the facts on the noisy mean of the sweep trials (what a sweep measures)
    sweep_trials: int = 16          # trials of the sweep the facts are checked on: its sampling error is std / sqrt(this)
    # the no-motion rows still and the moving rows moving on every sweep trial (its setup drawn:
    # resonance and friction shifted), not only on the robot as built (0: off). A shift moves a
    # band edge's mode into 13 or 63 kHz on some trials, and one moving trial of 8 fails "no
    # motion" in the sweep's mean; a slow row (1 kHz) stuck on most trials fails "motion"
    trial_bands_weight: float = 0.0
    # Set 2's turns over 2x Set 1's by this many sampling errors of a ``sweep_trials`` sweep's mean
    # turn at 9 and 11 kHz (0: off; the erratic modes' spread inflates an 8-trial |mean| there)
    set2_sigmas: float = 0.0
    # every other 1-12 kHz row less straight than 5 kHz by this many sampling errors of its own
    # sweep mean turn, and 5 kHz's own mean this many errors further from zero than the one
    # error the term always allows (0: off; an 8-trial mean at 5 kHz 2 errors off zero, or a
    # flat 8 kHz row's near zero, and 5 kHz is no longer the straightest on that seed)
    straight_sigmas: float = 0.0
    # the other rows' turns, less their allowance, enter the straightness term signed (a row
    # nearer zero than its allowance is pulled away from zero) instead of clipped at zero
    # (False: there the clipped curvature is 0 and passes no gradient, so the term saturates
    # instead of moving the row; kept for the stages fitted with it)
    straight_signed: bool = False
    # the caps on the tolerance robots (None: ``cap``) and the weight of their term: the caps
    # must hold on nearly every robot drawn, so a stage that targets the tail samples more
    # robots (``n_perturb``), caps them below the check's 1.25 and weights the term up
    perturbed_cap: float | None = None
    caps_perturbed_weight: float = 1.0
    # draw the sweep trials and the tolerance robots afresh at every optimiser step (the loss's
    # ``step``) instead of once: a fixed set of ``n_perturb`` robots is met by overfitting it,
    # while the robots outside it keep their peaks (False: the same draws at every step)
    resample: bool = False
    # with ``resample``, redraw the sweep trials too (False: only the tolerance robots, so the
    # facts are met on a fixed sweep, a smooth target, while the caps see fresh robots)
    resample_sweep: bool = True
    # the stated turn directions of the tight bands (CW 56-58, CCW 59-62 kHz) in the sweep's mean
    # by this many sampling errors, and their radius within the paper's with the turn taken that
    # many errors nearer zero (0: off; 58 kHz sits next to the CW / CCW boundary, and the trials'
    # resonance shifts carry it across on some 16-trial sweeps: 'motion' and 'tight CW' fail there)
    sign_sigmas: float = 0.0


_TRIAL_S = 200 / 30      # a sweep trial (characterise.SweepSettings)
_TRIAL_EFF = (_TRIAL_S - 4.0 / 3.0) / (_TRIAL_S - 1.0) ** 2


def _dead_mask(freqs) -> jnp.ndarray:
    f = np.asarray(freqs)
    return jnp.asarray(np.any([(f >= lo) & (f <= hi) for lo, hi in paper.DEAD_BANDS_KHZ], axis=0))


def _hinge(x) -> jnp.ndarray:
    """Penalty of a violation ``x > 0``: quadratic below 1, linear beyond (a far-off start is
    pulled in without these terms swamping the misfit)."""
    return optax.huber_loss(jax.nn.relu(x), delta=1.0)


def _fact_hinges(tab: jnp.ndarray, spec: PaperFit) -> jnp.ndarray:
    """Squared hinges of the stated facts on a noise-free twist table (100, 3) at 1..100 kHz."""
    v = jnp.sqrt(tab[:, 0] ** 2 + tab[:, 1] ** 2 + 1e-12)
    w = tab[:, 2]
    at = lambda f: f - 1
    others = lambda f: jnp.arange(100) != at(f)
    v_other = jnp.max(jnp.where(others(paper.V_MAX_KHZ), v, 0.0))
    w_other = jnp.max(jnp.where(others(paper.W_MAX_KHZ), jnp.abs(w), 0.0))
    m = spec.sign_margin
    cw = jnp.stack([w[at(f)] + m for f in (9, 56, 57, 58, 4, 8)])        # must be <= 0
    ccw = jnp.stack([m - w[at(f)] for f in (11, 59, 60, 61, 62, 7, 2)])  # must be <= 0
    tight = jnp.stack([v[at(f)] - spec.tight_radius_cm * jnp.abs(w[at(f)]) for f in range(56, 63)])
    lateral = jnp.stack([spec.lateral_factor * jnp.abs(tab[at(f), 0]) - jnp.abs(tab[at(f), 1])
                         for f in (35,) + tuple(range(56, 63))])
    low = jnp.arange(12)
    curv = jnp.abs(w[low]) / (v[low] + 0.05)
    straight = spec.straight_factor * curv[at(5)] - jnp.min(jnp.where(low != at(5), curv, jnp.inf))
    set2 = 2.5 * jnp.maximum(jnp.abs(w[at(9)]), jnp.abs(w[at(11)])) - jnp.minimum(jnp.abs(w[at(57)]),
                                                                                 jnp.abs(w[at(59)]))
    forward = jnp.stack([0.5 - tab[at(2), 0], 0.5 - tab[at(8), 0]])
    terms = [(spec.v_margin - (v[at(9)] - v_other)) / 0.5, (spec.w_margin - (jnp.abs(w[at(59)]) - w_other)) / 0.02,
             cw / 0.02, ccw / 0.02, tight / 0.05, lateral / 0.03, straight / 0.02, set2 / 0.02, forward / 0.5]
    return sum(jnp.sum(_hinge(t)) for t in terms)


def _speed(tw) -> jnp.ndarray:
    """|(v_t, v_l)| with a finite gradient at rest (the no-motion bands are exactly still)."""
    return jnp.sqrt(tw[..., 0] ** 2 + tw[..., 1] ** 2 + 1e-12)


def _caps(v, w, spec: PaperFit, step_khz: float, cap: float | None = None) -> jnp.ndarray:
    """The excess over the caps (``cap`` x the paper's maxima, default ``spec.cap``) integrated
    over frequency (per kHz: a narrow peak counts as much on any grid, and is not diluted by
    the rest of the band)."""
    cap = spec.cap if cap is None else cap
    return step_khz * (jnp.sum(_hinge(v - cap * paper.V_MAX_CM_S))
                       + jnp.sum(_hinge((jnp.abs(w) - cap * paper.W_MAX_RAD_S) / 0.02)))


def make_loss(targets: Sweep, base: RobotParams, spec: PaperFit = PaperFit(), seed: int = 0,
              terms: bool = False):
    """``loss(vars, softness)`` of the fit variables against ``targets`` and the facts
    (``terms``: a dict of the weighted terms instead of their sum)."""
    freqs = jnp.asarray(targets.freq_khz, jnp.float32)
    target = jnp.asarray(np.stack([targets.v_t, targets.v_l, targets.omega], -1), jnp.float32)
    weight = jnp.asarray(np.where(np.isin(targets.freq_khz, spec.weak_rows), spec.weak_weight, 1.0), jnp.float32)
    still = jnp.asarray(targets.still)
    sens = jnp.asarray(np.isin(targets.freq_khz, np.asarray(spec.sensitive_khz, np.int64)))
    scale = jnp.stack([0.05 + 0.05 * jnp.abs(target[:, 0]) + 0.05 * jnp.abs(target[:, 1]),
                       0.05 + 0.05 * jnp.abs(target[:, 0]) + 0.05 * jnp.abs(target[:, 1]),
                       0.004 + 0.05 * jnp.abs(target[:, 2])], -1)
    table = jnp.arange(1.0, 101.0)
    grid = jnp.arange(1.0, 100.0 + 1e-6, spec.grid_khz)
    coarse = jnp.arange(1.0, 100.0 + 1e-6, spec.perturbed_grid_khz)
    dead_grid = _dead_mask(np.asarray(grid))
    keys = jax.random.split(jax.random.PRNGKey(seed), spec.n_perturb)

    order = np.argsort(np.asarray(targets.freq_khz))
    if not np.array_equal(np.asarray(targets.freq_khz)[order], np.arange(1, 101)):
        raise ValueError("the target table must hold every commanded frequency 1..100 kHz once, got "
                         f"{sorted(np.asarray(targets.freq_khz).tolist())!r}")
    target_speed = jnp.asarray(np.hypot(targets.v_t, targets.v_l)[order], jnp.float32)
    band_rows = jnp.asarray([f in paper.MOVING_KHZ and f != paper.V_MAX_KHZ for f in range(1, 101)], jnp.float32)
    order = jnp.asarray(order)

    def loss(v: FitVars, softness, ramp=1.0, step=0):
        p = _to_params(v, base, softness, spec.q_range)
        twists = jax.vmap(model.twist, in_axes=(0, None, None))

        def robot(sweep_key, robot_key):
            """One trial of the sweep (this robot as built, its setup and noise drawn): its
            noisy twist at the targets; and one tolerance robot (build drawn too): its facts
            and caps."""
            k1, k2, _ = jax.random.split(sweep_key, 3)
            k3 = jax.random.split(robot_key, 3)[2]
            s = dynamics.perturb(k1, p, 1.0, build=0.0)
            ns = dynamics.init_noise(k2, s)
            ds = model.derive(s)
            tw_s, bounce_s = jax.vmap(lambda f: model.twist_and_bounce(f, s, ds, ns.f0, ns.mu))(freqs)
            noisy = tw_s * (1.0 + ns.speed)
            # the heading's variance rate from the kicks and the diffusion (rad^2 / s)
            n, spd = s.noise, _speed(noisy)
            rate = (n.kick_rate_per_cm * n.kick_sigma_rad ** 2 + n.heading_diffusion) * spd \
                + n.bounce_kick_rate * n.bounce_kick_sigma_rad ** 2 * bounce_s
            q = dynamics.perturb(k3, p)
            d = model.derive(q)
            tab = twists(table, q, d)
            tw = twists(coarse, q, d)
            return noisy, rate, _fact_hinges(tab, spec), _caps(_speed(tw), tw[:, 2], spec, spec.perturbed_grid_khz,
                                                               spec.perturbed_cap)
        draws = jax.vmap(lambda k: jax.random.fold_in(k, step))(keys) if spec.resample else keys
        noisy, rate, facts_r, caps_r = jax.vmap(robot)(draws if spec.resample_sweep else keys, draws)
        pred = jnp.mean(noisy, axis=0)
        trial_speed = _speed(noisy)
        # any motion of a trial at a no-motion row (cm/s over 0.05, rad/s over 0.0025), and a
        # moving row of a trial within 2x of the still criterion (paper.STILL_V, STILL_OMEGA)
        motion = jnp.maximum(trial_speed / paper.STILL_V, jnp.abs(noisy[..., 2]) / paper.STILL_OMEGA)
        trial_bands = jnp.mean(jnp.sum(jnp.where(still, _hinge(trial_speed / 0.05 - 1.0)
                                                 + _hinge(jnp.abs(noisy[..., 2]) / 0.0025 - 1.0),
                                                 _hinge(2.0 - motion)), axis=-1))
        # what a sweep measures: the mean over its trials (build fixed, setup drawn), its speed the mean |v|
        pred_tab = pred[order]
        noisy_speed = jnp.mean(trial_speed, axis=0)[order]
        # the trial-to-trial spread of a sweep's omega: the setup's, plus the kicks' over a
        # trial (a mean of 1 s increments over T s: variance ~ rate (T - 4/3) / (T - 1)^2)
        omega_std = jnp.sqrt(jnp.var(noisy[..., 2], axis=0) + jnp.mean(rate, axis=0) * _TRIAL_EFF)[order]
        erratic = sum(_hinge((spec.erratic_factor * omega_std[paper.STRAIGHTEST_KHZ - 1] - omega_std[f - 1]) / 0.02)
                      for f in spec.sensitive_khz)
        if spec.erratic_max_factor is not None:
            erratic = erratic + sum(
                _hinge((omega_std[f - 1] - spec.erratic_max_factor * omega_std[paper.STRAIGHTEST_KHZ - 1]) / 0.02)
                for f in spec.sensitive_khz)
        # 5 kHz the straightest as a sweep of ``sweep_trials`` trials sees it: its mean omega
        # carries the sampling error of the trials (std / sqrt(trials)), every other 1-12 kHz row its mean
        low = jnp.arange(12)
        s5 = paper.STRAIGHTEST_KHZ - 1
        err = omega_std / jnp.sqrt(jnp.float32(spec.sweep_trials))
        turn_low = jnp.abs(pred_tab[low, 2]) - spec.straight_sigmas * err[low]
        curv = (turn_low if spec.straight_signed else jax.nn.relu(turn_low)) / (noisy_speed[low] + 0.05)
        curv5 = jnp.sqrt(pred_tab[s5, 2] ** 2 + ((1.0 + spec.straight_sigmas) * err[s5]) ** 2) / (noisy_speed[s5] + 0.05)
        straight = _hinge((spec.straight_factor * curv5 - jnp.min(jnp.where(low != s5, curv, jnp.inf))) / 0.01)
        # Set 1's turns (9 kHz CW, 11 kHz CCW) hold their sign in the sweep's mean: 3 sampling errors
        turns = _hinge((3.0 * err[8] + pred_tab[8, 2]) / 0.01) + _hinge((3.0 * err[10] - pred_tab[10, 2]) / 0.01)
        set1_turn = jnp.maximum(jnp.abs(pred_tab[8, 2]) + spec.set2_sigmas * err[8],
                                jnp.abs(pred_tab[10, 2]) + spec.set2_sigmas * err[10])
        set2_noisy = _hinge((2.0 * set1_turn - jnp.minimum(jnp.abs(pred_tab[56, 2]), jnp.abs(pred_tab[58, 2]))
                             + spec.set2_sigmas * jnp.maximum(err[56], err[58])) / 0.01)
        # the unprinted speeds as a band: within a factor of 2 of the plausible value
        band = jnp.sum(band_rows * (_hinge((0.5 * target_speed - noisy_speed) / (0.05 + 0.1 * target_speed))
                                    + _hinge((noisy_speed - 2.0 * target_speed) / (0.05 + 0.2 * target_speed))))
        fit = jnp.sum(weight[:, None] * optax.huber_loss(pred / scale, target / scale, delta=1.0)) \
            / (3.0 * jnp.sum(weight))
        d = model.derive(p)
        margin = jax.vmap(_margin, in_axes=(0, None))(freqs, p)
        friction = jnp.where(still, jax.nn.relu(margin + spec.dead_margin), jax.nn.relu(spec.live_margin - margin))
        grid_margin = jax.vmap(_margin, in_axes=(0, None))(grid, p)
        dead = jnp.sum(jnp.where(dead_grid, jax.nn.relu(grid_margin + 0.5 * spec.dead_margin), 0.0) ** 2) \
            / jnp.sum(dead_grid)
        load_ratio = jax.vmap(lambda f: jnp.max(_drive_ratio(f, p)[1]))(freqs)
        a = p.bounce_threshold
        bounce = jnp.where(sens, jax.nn.relu(a + 0.3 - load_ratio), jax.nn.relu(load_ratio - (a - 0.2)))
        tab = twists(table, p, d)
        tw = twists(grid, p, d)
        prior = jnp.mean((jnp.log(p.mode_calib) / spec.calib_sigma) ** 2)
        # the paper's two printed magnitudes as a sweep measures them (the noisy mean over its
        # trials), inside half their stated spread
        printed = (_hinge((jnp.abs(noisy_speed[paper.V_MAX_KHZ - 1] - paper.V_MAX_CM_S) - 0.5 * paper.V_TOL)
                          / (0.5 * paper.V_TOL))
                   + _hinge((jnp.abs(pred_tab[paper.W_MAX_KHZ - 1, 2] - paper.W_MAX_RAD_S) - 0.5 * paper.W_TOL)
                            / (0.5 * paper.W_TOL)))
        # the facts and caps come in gradually (``ramp`` 0 -> 1 over the first half of the fit)
        parts = {"fit": fit, "friction": 100.0 * jnp.mean(friction ** 2), "dead_grid": 100.0 * dead,
                 "bounce": spec.bounce_weight * jnp.mean(bounce ** 2), "facts": ramp * 0.5 * _fact_hinges(tab, spec),
                 "facts_perturbed": ramp * 0.1 * jnp.mean(facts_r),
                 "facts_noisy": ramp * spec.noisy_facts_weight * _fact_hinges(pred_tab, spec),
                 "erratic": ramp * spec.noisy_facts_weight * erratic,
                 "straight_noisy": ramp * spec.noisy_facts_weight * straight,
                 "turns_noisy": ramp * spec.turns_weight * turns, "band": ramp * spec.band_weight * band,
                 "caps": ramp * 5.0 * _caps(_speed(tw), tw[:, 2], spec, spec.grid_khz),
                 "caps_perturbed": ramp * spec.caps_perturbed_weight * jnp.mean(caps_r), "calib_prior": 1e-2 * prior,
                 "q_pull": spec.q_pull * jnp.mean(jnp.log(p.mode_q)), "printed": 10.0 * printed}
        if spec.trial_bands_weight:
            parts["trial_bands"] = spec.trial_bands_weight * trial_bands
        if spec.set2_sigmas:
            parts["set2_noisy"] = ramp * spec.noisy_facts_weight * set2_noisy
        if spec.sign_sigmas:
            rows = jnp.arange(55, 62)                     # 56..62 kHz
            sgn = jnp.where(rows < 58, -1.0, 1.0)          # CW below 59 kHz, CCW from it
            turn = sgn * pred_tab[rows, 2] - spec.sign_sigmas * err[rows]   # the turn a sweep can count on
            radius = noisy_speed[rows] - paper.TIGHT_RADIUS_CM * jax.nn.relu(turn)
            parts["signs_noisy"] = ramp * spec.noisy_facts_weight * (
                jnp.sum(_hinge((spec.sign_margin - turn) / 0.01)) + jnp.sum(_hinge(radius / 0.05)))
        return parts if terms else sum(parts.values())
    return loss


def continuous_maxima(p: RobotParams, step_khz: float = 0.01) -> dict:
    """The noise-free response's maxima on a fine grid over 1-100 kHz."""
    grid = jnp.arange(1.0, 100.0 + 1e-6, step_khz)
    tw = np.asarray(jax.jit(jax.vmap(model.twist, in_axes=(0, None)))(grid, p))
    v = np.hypot(tw[:, 0], tw[:, 1])
    g = np.asarray(grid)
    return {"max_v_cm_s": float(v.max()), "max_v_khz": float(g[v.argmax()]),
            "max_abs_omega_rad_s": float(np.abs(tw[:, 2]).max()),
            "max_abs_omega_khz": float(g[np.abs(tw[:, 2]).argmax()])}
