"""Finding an unknown robot's resonance scale online: a Bayesian filter on what the camera sees.

A robot whose every resonance is x ``s`` responds at ``f s`` as the nominal one does at ``f``
(``control.rescale``), so a nominal policy drives it once ``s`` is known. This controller finds
``s`` while it drives. It knows the nominal model family, not the robot: the noise-free twist
``(v_t, v_l, omega)`` of the nominal robot on each floor of ``SUBSTRATES`` with its resonances
x ``s`` at every commandable frequency, ``s`` on a grid (``S_GRID``, 0.84-1.16 in steps of
0.005). Its belief is a posterior over those (floor, scale) hypotheses, updated from the camera
frames alone. It does not know the robot's build or the noise; its likelihoods allow for the
noise, and ``builds`` > 1 adds, per (floor, scale), ``builds - 1`` robots drawn from the
per-episode randomisation (``twist_grid``): the posterior's scale marginal then sums over builds.

1. **Search (the star not seen yet).** The belief is a grid over (hypothesis, ``beta``), ``beta``
   the star's bearing at the start (72 bins; prior: the task's start range, ``bearing_deg``). A
   drive moves the robot along the exact arc each hypothesis predicts; a frame without the star
   lowers the (hypothesis, ``beta``) that would have put it in the 60-degree view, a frame with it
   weighs each by the bearing it predicts. The drive chosen is the one most likely to bring the
   star into view at the next frame (one step ahead; 5 s drives at 45-70 kHz, the turning band).
2. **Drive.** After the first sight the nominal policy drives, every frequency x the MAP scale
   of the scale marginal. Between two frames that both show the card, the bearing the card moved
   is compared with what each hypothesis predicts from the exact arc of the commanded drive and
   the card's range (its height in pixels). A frame with a usable card re-anchors the grid there,
   so frames without the star keep updating it while the policy searches.

Two variants are settings (``FilterSettings``), measured and off by default: ``identify=1``
chooses, while the star is in view and the posterior wide, the drive whose predicted bearings
differ most across it; ``research=1`` uses the search drive whenever the star is out of view, not
only before the first sight. On 200 episodes of each held-out robot (``ppo-freq-duration`` seed
0, glass hypotheses only) neither helped: success -10 % / +10 % / nominal 0.805 / 0.840 / 0.740
with both off, 0.755 / 0.840 / 0.770 with ``identify=1``, 0.585 / 0.590 / 0.630 with
``research=1``. A third variant, not kept: each policy frequency replaced by the one whose twist
is closest, in expectation over the posterior, to the nominal robot's there (instead of x the MAP
scale) gave 0.475 / 0.760 / 0.465 (200 episodes, both floors' hypotheses); the one whose twist
most probably lies within 50 % of the nominal one's (the MAP-scaled one unless 0.05 less
probable) gave 0.695 / 0.810 / 0.730 against 0.825 / 0.780 / 0.795 (200 episodes, seed 1000);
the policy x a scale drawn from the posterior (Thompson sampling) instead of the MAP gave 0.735 /
0.735 / 0.760 drawn while the star is out of view, 0.670 / 0.720 / 0.650 drawn every cycle;
the search drive once the star has been out of view 2 (4) frames in a row after its first sight
gave 0.800 / 0.720 / 0.725 (0.750 / 0.735 / 0.780). Replacing the policy while the card is in
view by the drive (1-13 or 45-70 kHz, 0.5-3 s) whose predicted bearing is nearest the centre in
posterior expectation, keeping the card in view under 0.8 of it, gave 0.820 / 0.780 / 0.780 off
centre only, and 0.795 / 0.795 / 0.795 choosing every in-view drive by the expected range after it;
wider pair likelihoods (``sigma_turn`` 0.3 or 0.5, ``sigma_pair`` 0.06) moved no robot by over
0.015. In the planner's failures on -10 %, 32 of 41 saw the card and lost it for good.
The MAP is the weak link, not the rule built on it: in the failed episodes that saw the star, the
MAP lies within 0.0125 of the true scale on 7 % of the cycles after the first sight (48 % in the
successes; -10 %, 200 episodes). With the MAP replaced by the true scale after the first sight
(an oracle, not a controller) -10 % reaches 0.925 (15 failures: 6 never saw the star, 9 first saw
it at a median cycle 27), so the search alone costs about 0.07.

Builds in the hypotheses (``builds=8``: 1,040 of them) raised success on all three robots (200
episodes, seed 1000): 0.850 / 0.830 / 0.895 against 0.825 / 0.780 / 0.795 (``builds=4`` on -10 %:
0.845). On -10 % the failures that saw the star fell from 29 to 7 of 200, and those that never saw
it rose from 6 to 23. Before the first sight a frame without the star says nothing of how the robot
moved, so the plan is the same for every episode until then: all 23 drove 49 to 66 kHz in 24
drives, then 66 kHz to the end, and from 58 kHz on the -10 % robot does not move. Not kept: mixing
the search belief with 5 % of a uniform one on every blank frame (so that it cannot rule a
hypothesis out for good) cut -10 %'s never-seen episodes from 23 to 1 but gave 0.885 / 0.725 /
0.635 (with ``research=1`` as well: -10 % 0.860); search drives of 1, 2, 3 or 5 s chosen by P(seen)
/ (drive + 3.6 s of vision) gave -10 % 0.815 (``builds=1``). Restarting the search belief uniform
only once no drive shows the star with probability 0.02 (``restart=0.02``, with ``builds=8``), so
that the plan is unchanged until it has run out, gave 0.895 / 0.825 / 0.895 (-10 %: never seen 5
of 200 instead of 23); on 1,000 episodes 0.882 / 0.807 / 0.910 against 0.856 / 0.813 / 0.910 with
``builds=8`` alone; on 1,000 episodes x 3 policy seeds 0.872 / 0.814 / 0.900 against 0.849 / 0.818 /
0.900, Teflon 0.249 both (``experiments/results/adaptive/filter-builds8-restart``).

The card is found in a frame by its brightness (pixels 26 grey levels above the median of the top
three rows, which see the background): its column centroid gives the bearing (0.44 px rms on the
static scenario's frames, about 0.013 rad), its height the range (about 4 % low, 11 % at the 90th
percentile). A card that touches the frame's border gives neither.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.actuation import DURATION_UNIT_S
from favbot_rl.control.rescale import scale_freq_index
from favbot_rl.control.table import Controller
from favbot_rl.envs.overrides import derived_robot
from favbot_rl.physics import model
from favbot_rl.physics.dynamics import arc_displacement, perturb, se2_step
from favbot_rl.physics.params import SUBSTRATES as KNOWN_SUBSTRATES

#: the scale grid of the belief
S_GRID = np.round(np.arange(0.84, 1.16 + 1e-9, 0.005), 3)
#: the floors of the belief (``physics.params.SUBSTRATES`` names): a floor changes every magnitude
SUBSTRATES = ("glass", "teflon")
#: star-bearing bins of the search belief (rad, bin centres over the whole circle)
N_BEARING = 72
BEARINGS = (np.arange(N_BEARING) + 0.5) * (2 * math.pi / N_BEARING) - math.pi
#: half the horizontal field of view (rad)
HALF_FOV = math.radians(30.0)
#: card geometry (cm) and the camera's offset ahead of the body centre (cm)
CARD_HEIGHT_CM = 6.0
CAM_OFFSET_CM = 1.5
#: search drives: frequencies (kHz) of the turning band, 5 s each
SEARCH_KHZ = np.arange(45, 71)
SEARCH_S = 5.0
#: identification drives: (kHz, s) candidates
ID_KHZ = np.concatenate([np.arange(1, 14), np.arange(45, 71)])
ID_S = np.array([0.5, 1.0, 2.0, 3.0])
#: hand over to the policy when this much posterior mass lies within TOL of the MAP scale
TOL = 0.0125
CONFIDENT = 0.8
#: the star's range assumed before it is first seen (cm; the static scenario's 20-60 cm)
START_RANGE_CM = 40.0


class FilterSettings(NamedTuple):
    """The likelihoods' noise levels (rad), passed traced (``scale_filter_controller``'s params:
    changing one does not recompile), and the variants' switches (``identify``, ``research``,
    ``restart``), read when the controller is built (a variant that is off is not computed)."""
    sigma_search: float = 0.15      # bearing error of the rotation-only search model
    sigma_pair: float = 0.03        # bearing error of a pair of frames, plus...
    sigma_turn: float = 0.15        # ... this fraction of the predicted rotation
    outlier: float = 0.1            # weight of an outlier in every likelihood
    in_view: float = 0.8            # identification drives keep the star in view under this mass
    outlier_miss: float = 0.1       # weight of a frame without the star where one was predicted
    spread0: float = 0.05           # soft edge of the view (rad), plus...
    spread_turn: float = 0.2        # ... this fraction of the rotation since the last usable frame
    identify: float = 0.0           # 1: identification drives while the posterior is wide; 0: none
    research: float = 0.0           # 1: the search drive whenever the star is out of view; 0: only
                                    #    before its first sight (the policy x the MAP scale after)
    restart: float = 0.0            # before the first sight: the search belief restarts uniform when
                                    #    no search drive shows the star with a higher probability (0: never)


def twist_grid(robot: str = "favbot", scales=S_GRID, substrates=SUBSTRATES, builds: int = 1,
               seed: int = 0) -> np.ndarray:
    """Noise-free twist (len(substrates) x len(scales) x builds, 100, 3) of ``robot`` on each
    substrate with its resonances x each scale (substrate-major, then scale: the hypotheses of the
    belief). ``builds`` > 1 adds, per (substrate, scale), ``builds - 1`` robots drawn from the
    per-episode randomisation (``dynamics.perturb``, the same draws for every scale: seed
    ``seed``) after the unperturbed one."""
    if isinstance(builds, bool) or not isinstance(builds, int) or builds < 1:
        raise ValueError(f"builds must be an integer >= 1, got {builds!r}")
    table = jax.jit(model.twist_table)
    keys = jax.random.split(jax.random.PRNGKey(seed), max(builds - 1, 1))[:builds - 1]
    drawn = jax.jit(jax.vmap(lambda k, p: model.twist_table(perturb(k, p)), in_axes=(0, None)))
    out = []
    for sub in substrates:
        for s in scales:
            p = derived_robot(robot, {"substrate": sub, "f0_scale": float(s)}).params()
            out.append(np.asarray(table(p))[None])
            if builds > 1:
                out.append(np.asarray(drawn(keys, p)))
    return np.concatenate(out).astype(np.float32)


def measure(frame):
    """(card seen, bearing and range usable, bearing (rad, left positive), range (cm)) of one
    ``uint8 (rows, cols)`` frame; vmappable."""
    f = frame.astype(jnp.float32)
    rows, cols = f.shape
    bg = jnp.median(f[:3])
    mask = f > bg + 26.0
    n = jnp.sum(mask)
    seen = n >= 6
    col = jnp.arange(cols, dtype=jnp.float32)
    row_any = jnp.any(mask, axis=1)
    col_any = jnp.any(mask, axis=0)
    u = jnp.sum(mask * col[None, :]) / jnp.maximum(n, 1) + 0.5
    r_idx = jnp.arange(rows)
    top = jnp.min(jnp.where(row_any, r_idx, rows))
    bottom = jnp.max(jnp.where(row_any, r_idx, -1))
    edge = col_any[0] | col_any[-1] | row_any[0] | row_any[-1]
    focal = 0.5 * cols / math.tan(HALF_FOV)
    bearing = -jnp.arctan((u - 0.5 * cols) / focal)
    rng = focal * CARD_HEIGHT_CM / jnp.maximum(bottom - top + 1, 1).astype(jnp.float32)
    return seen, seen & ~edge, bearing, rng


def _wrap(a):
    return jnp.mod(a + jnp.pi, 2 * jnp.pi) - jnp.pi


def predicted_bearing(b, r, tw, d):
    """Bearing of the card after a drive of twist ``tw`` (..., 3) for ``d`` s, seen before at
    bearing ``b`` and range ``r`` (from the camera, ``CAM_OFFSET_CM`` ahead of the centre)."""
    dx, dy = arc_displacement(tw, d)
    dth = tw[..., 2] * d
    tx, ty = CAM_OFFSET_CM + r * jnp.cos(b), r * jnp.sin(b)
    px, py = tx - dx, ty - dy
    c, s = jnp.cos(dth), jnp.sin(dth)
    nx, ny = c * px + s * py, -s * px + c * py
    return jnp.arctan2(ny, nx - CAM_OFFSET_CM), dth


class Memory(NamedTuple):
    logw: jnp.ndarray        # (n, S, B) belief over (scale, star bearing at the anchor)
    pose: jnp.ndarray        # (n, S, 3) pose since the anchor under each scale (x, y, theta)
    anchor_r: jnp.ndarray    # (n,) star range at the anchor (cm)
    seen_once: jnp.ndarray   # (n,) bool
    logp: jnp.ndarray        # (n, S) scale posterior
    prev_ok: jnp.ndarray     # (n,) bool: the previous frame gave a bearing and range
    prev_b: jnp.ndarray      # (n,)
    prev_r: jnp.ndarray      # (n,)
    prev_k: jnp.ndarray      # (n,) int32 frequency index commanded after it
    prev_d: jnp.ndarray      # (n,) duration commanded after it (s)


def _normalise(x, axes):
    return x - jax.scipy.special.logsumexp(x, axis=axes, keepdims=True)


def _grid_bearings(mem: Memory):
    """(n, S, B) bearing of the star from the camera under each (scale, anchor bearing)."""
    beta = jnp.asarray(BEARINGS, jnp.float32)
    r = mem.anchor_r[:, None, None]
    tx, ty = CAM_OFFSET_CM + r * jnp.cos(beta), r * jnp.sin(beta)               # anchor frame
    x, y, th = (mem.pose[..., i][..., None] for i in range(3))
    c, s = jnp.cos(th), jnp.sin(th)
    px, py = tx - x, ty - y
    return jnp.arctan2(-s * px + c * py, c * px + s * py - CAM_OFFSET_CM)


def _anchored(logp, b, sigma=0.06):
    """(n, S, B) belief: ``logp`` x a narrow bearing prior around ``b`` (n,)."""
    z = _wrap(jnp.asarray(BEARINGS, jnp.float32)[None] - b[:, None]) / sigma
    return _normalise(logp[:, :, None] - 0.5 * (z * z)[:, None, :], (1, 2))


def filter_step(tw, settings: FilterSettings, mem: Memory, seen, ok, b, r):
    """One frame's update of the belief (every array batched over episodes). Returns the new
    memory (re-anchored on a usable frame; its prev_* not yet set) and the scale posterior."""
    st = settings
    rel = _grid_bearings(mem)                                                    # (n, S, B)
    spread = (st.spread0 + st.spread_turn * jnp.abs(mem.pose[..., 2]))[..., None]   # rotation error grows
    in_fov = jax.nn.sigmoid((HALF_FOV - jnp.abs(rel)) / spread)
    miss = jnp.log(st.outlier_miss + (1.0 - st.outlier_miss) * (1.0 - in_fov))
    b_seen = jnp.where(ok, b, jnp.sign(b) * HALF_FOV)[:, None, None]           # card on the border
    z = _wrap(rel - b_seen) / (jnp.where(ok, st.sigma_search, 2 * st.sigma_search)[:, None, None] + spread)
    hit = jnp.log(st.outlier + jnp.exp(-0.5 * z * z))
    logw = _normalise(mem.logw + jnp.where(seen[:, None, None], hit, miss), (1, 2))
    logp = jax.scipy.special.logsumexp(logw, axis=2)
    # a pair of consecutive frames that both show the card: the exact-arc prediction instead
    tw_k = jnp.take_along_axis(tw[None], mem.prev_k[:, None, None, None], axis=2)[:, :, 0]   # (n, S, 3)
    bh, dth = predicted_bearing(mem.prev_b[:, None], mem.prev_r[:, None], tw_k, mem.prev_d[:, None])
    sig = jnp.sqrt(st.sigma_pair ** 2 + (st.sigma_turn * dth) ** 2)
    zp = _wrap(b[:, None] - bh) / sig
    pair = mem.prev_ok & ok
    logp = _normalise(jnp.where(pair[:, None], mem.logp + jnp.log(st.outlier + jnp.exp(-0.5 * zp * zp)), logp), (1,))
    # re-anchor on a usable frame
    logw = jnp.where(ok[:, None, None], _anchored(logp, b), logw)
    pose = jnp.where(ok[:, None, None], 0.0, mem.pose)
    anchor_r = jnp.where(ok, r, mem.anchor_r)
    return mem._replace(logw=logw, logp=logp, pose=pose, anchor_r=anchor_r,
                        seen_once=mem.seen_once | seen), logp


def search_action(tw, mem: Memory):
    """(n,) frequency index of the 5 s drive most likely to bring the star into view at the next
    frame (its small translation neglected). Looking two or three drives ahead (the best
    ``P(seen within m drives) / m``) changed nothing on 200 episodes of each held-out robot."""
    return search_drive(tw, mem)[0]


def search_drive(tw, mem: Memory):
    """``search_action`` and (n,) the probability that its drive shows the star."""
    ks = jnp.asarray(SEARCH_KHZ - 1)
    w = jnp.exp(mem.logw)                                                        # (n, S, B)
    rel = _grid_bearings(mem)                                                    # (n, S, B)
    rot = tw[:, ks, 2] * SEARCH_S                                                # (S, K)

    def p_seen(rot_k):                     # one candidate at a time: (n, S, B), not (n, S, K, B)
        after = _wrap(rel - rot_k[None, :, None])
        return jnp.einsum("nsb,nsb->n", w, (jnp.abs(after) < HALF_FOV - 0.05).astype(jnp.float32))

    p = jax.lax.map(p_seen, rot.T)                                               # (K, n)
    return ks[jnp.argmax(p, axis=0)], jnp.max(p, axis=0)


def scale_marginal(post, n_sub: int, builds: int):
    """(n, len(S_GRID)) the scale marginal of a posterior ``post`` (n, hypotheses) over (floor,
    scale, build) hypotheses (``twist_grid``'s order)."""
    return jnp.exp(post).reshape(post.shape[0], n_sub, len(S_GRID), builds).sum(axis=(1, 3))


def restarted(mem: Memory, stuck) -> Memory:
    """``mem`` with the search belief of the ``stuck`` (n,) episodes uniform over every
    (hypothesis, bearing): what they ruled out is forgotten."""
    uniform = -math.log(mem.logw.shape[1] * mem.logw.shape[2])
    return mem._replace(logw=jnp.where(stuck[:, None, None], uniform, mem.logw))


def identify_action(tw, settings: FilterSettings, post, b, r):
    """(n, 2) (frequency index, duration s) of the drive whose predicted bearings differ most
    across the posterior ``post`` (n, S), among those keeping the star in view under
    ``settings.in_view`` of it (else the first candidate)."""
    ks = jnp.asarray(np.repeat(ID_KHZ - 1, len(ID_S)))
    ds = jnp.asarray(np.tile(ID_S, len(ID_KHZ)), jnp.float32)
    p = jnp.exp(post)                                                            # (n, S)
    tw_c = tw[:, ks]                                                             # (S, C, 3)
    bh, _ = predicted_bearing(b[:, None, None], r[:, None, None], tw_c[None], ds[None, None])  # (n, S, C)
    inside = jnp.einsum("ns,nsc->nc", p, (jnp.abs(bh) < HALF_FOV - 0.08).astype(jnp.float32))
    mean = jnp.einsum("ns,nsc->nc", p, bh)
    spread = jnp.einsum("ns,nsc->nc", p, jnp.minimum((bh - mean[:, None]) ** 2, 0.3 ** 2))
    score = jnp.where(inside >= settings.in_view, spread, -1.0)
    c = jnp.argmax(score, axis=1)
    return ks[c], ds[c], jnp.max(score, axis=1) > 0


def scale_filter_controller(policy: Controller, robot: str = "favbot", settings: FilterSettings = FilterSettings(),
                            bearing_deg: tuple[float, float] = (-130.0, -30.0), substrates=SUBSTRATES,
                            builds: int = 1):
    """``policy`` (a memoryless duration-mode nominal policy) driven through the scale filter;
    ``bearing_deg``: where the star may be at the start (the search belief's prior: the task's
    start distribution, ``ScenarioConfig.bearing_deg``, with a margin)."""
    lo, hi = map(float, bearing_deg)
    if not -180.0 <= lo < hi <= 180.0:
        raise ValueError(f"bearing_deg must be (lo, hi) with -180 <= lo < hi <= 180, got {bearing_deg!r}")
    if policy.act is None or policy.init_memory is not None:
        raise ValueError(f"the scale filter drives a memoryless policy with an act; got {policy.name!r}")
    if not substrates or any(x not in KNOWN_SUBSTRATES for x in substrates):
        raise ValueError(f"substrates must be a non-empty subset of {sorted(KNOWN_SUBSTRATES)}, "
                         f"got {list(substrates)!r}")
    n_sub = len(substrates)
    tw_grid = twist_grid(robot, S_GRID, tuple(substrates), builds)
    n_h = tw_grid.shape[0]                     # hypotheses: (floor, scale, build), floor-major
    grid = jnp.asarray(S_GRID, jnp.float32)
    act_policy = policy.act
    identify, research, restart = bool(settings.identify), bool(settings.research), bool(settings.restart)

    def init(n):
        # normalised here, once, and broadcast after: normalising the broadcast inside a jitted
        # rollout had XLA constant-fold a reduction over (n, hypotheses, bearings), 25 s a compile
        inside = (BEARINGS >= math.radians(lo)) & (BEARINGS <= math.radians(hi))
        logw0 = np.where(inside, 0.0, -30.0)
        logw0 = logw0 - (math.log(n_h) + np.log(np.sum(np.exp(logw0))))
        z = jnp.zeros((n,), jnp.float32)
        return Memory(logw=jnp.broadcast_to(jnp.asarray(logw0, jnp.float32), (n, n_h, N_BEARING)),
                      pose=jnp.zeros((n, n_h, 3)),
                      anchor_r=jnp.full((n,), START_RANGE_CM, jnp.float32), seen_once=jnp.zeros((n,), bool),
                      logp=jnp.full((n, n_h), -math.log(n_h)), prev_ok=jnp.zeros((n,), bool),
                      prev_b=z, prev_r=z, prev_k=jnp.zeros((n,), jnp.int32), prev_d=z)

    def act(env, state, params, key, mem: Memory):
        pol_params, tw, st = params
        seen, ok, b, r = jax.vmap(measure)(state.obs)
        mem, post = filter_step(tw, st, mem, seen, ok, b, r)
        p = scale_marginal(post, n_sub, builds)
        s_map = grid[jnp.argmax(p, axis=1)]
        conf = jnp.sum(p * (jnp.abs(grid[None] - s_map[:, None]) <= TOL + 1e-6), axis=1)
        a_pol = act_policy(env, state, pol_params, key)
        k_pol = scale_freq_index(a_pol[..., 0], s_map)
        d_pol = (a_pol[..., 1] + 1).astype(jnp.float32) * DURATION_UNIT_S
        k_search, p_search = search_drive(tw, mem)
        if restart:
            mem = restarted(mem, ~seen & ~mem.seen_once & (p_search < st.restart))
        searching = ~seen if research else ~seen & ~mem.seen_once
        k = jnp.where(searching, k_search, k_pol).astype(jnp.int32)
        d = jnp.where(searching, SEARCH_S, d_pol)
        if identify:
            k_id, d_id, any_id = identify_action(tw, st, post, b, r)
            chosen = ~searching & ok & (conf < CONFIDENT) & any_id
            k, d = jnp.where(chosen, k_id, k).astype(jnp.int32), jnp.where(chosen, d_id, d)
        tw_k = jnp.take_along_axis(tw[None], k[:, None, None, None], axis=2)[:, :, 0]      # (n, S, 3)
        mem = mem._replace(pose=se2_step(mem.pose, tw_k, d[:, None]), prev_ok=ok, prev_b=b, prev_r=r, prev_k=k, prev_d=d)
        j_dur = (jnp.round(d / DURATION_UNIT_S) - 1).astype(a_pol.dtype)
        return jnp.stack([k.astype(a_pol.dtype), j_dur], axis=-1), mem

    params = (policy.params, jnp.asarray(tw_grid),
              FilterSettings(*map(jnp.float32, settings)))
    return Controller(f"{policy.name} + scale filter", policy.classify, params, act=act, init_memory=init)
