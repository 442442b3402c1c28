"""Export a learned policy (``favbot_rl.control.learned``) as ONE self-contained C99 header.

The policy's actor (``rl.networks.ActorCritic`` without its value head, which the robot does
not need) goes through ``export_c``'s generic machinery (float32 and int8 paths) as the
equivalent torch-layout layers: ``conv1`` 4x4 stride 2 (the network's space-to-depth by 2 +
2x2 patch: the same linear map), ``conv2`` 3x3 stride 2, ``torso``, and the action heads
concatenated into one Dense ``pi`` (frequency logits first, then duration logits). The
flax ``(H, W, C)`` flatten before ``torso`` becomes torch's ``(C, H, W)`` order by permuting
the torso weights. On top, ``<prefix>_act`` / ``_act_q8`` return the greedy frequency index
and write the greedy duration index, exactly as ``policies.greedy_env_action``.

The int8 path (``_act_q8``): ``conv1``, ``conv2`` and ``torso`` on int8 weights and 8-bit
activations with int32 accumulators; the torso's accumulators are dequantised to float32
(not requantised to 8 bits), and ``pi`` runs in float32 on the float path's own weights
(``precision="f32"``: 38 KB of flash that ``_act`` needs anyway; only its bias differs).
The duration logits are often near-ties (gaps < 0.07): all in int8, 1.2-2.5 % of the greedy
durations (0.3-1 % of the frequencies) differed from the float network's on 4096 rendered
frames. The activation scales are calibrated, and the biases corrected for the mean
quantisation error (``bias_correction``), on frames rendered by the policy's own env config
(``policy_frames``): the star at random distances and bearings, mostly in view, plus the
episodes' start views. Measured greedy agreement of the int8 path with the float network
for the six shipped policies (ppo-freq, ppo-freq-duration, their -seed1/-seed2 variants):
>= 99.44 % per head on 4096 rendered frames, >= 99.76 % on 2048 closed-loop frames.

A recurrent policy (``networks.RecurrentActorCritic``) exports the same torso through the
generic machinery with the GRU's input projection ``gru_x`` as its last (float32) layer, so
``<prefix>_predict[_q8](img, xg)`` gives ``xg = W_x x + b_x``; on top, the header holds the
GRU state ``<prefix>_state[GRU_SIZE]`` (static), ``<prefix>_reset()`` (zeros: call it at an
episode's start), ``<prefix>_gru(xg)`` (one update, torch's GRU equations as
``networks.gru_step``, float32 on both paths) and the heads on the state: one call of
``<prefix>_act[_q8](img, &j)`` is one control cycle (it advances the state).
``export_recurrent.recurrent_logits`` mirrors that in numpy for a sequence of frames. A GRU that also reads the
previous action (``gru_prev_action``) adds ``<prefix>_prev[N_HEADS]`` (the last greedy action per
head, -1 after ``_reset``) and the columns of ``gru_a`` it selects to ``xg`` before the update.
"""

from __future__ import annotations

import functools
import hashlib
import re
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from favbot_rl.actuation import DURATION_UNIT_S, N_DURATION, N_FREQ
from favbot_rl.bridge import export_c as E
from favbot_rl.bridge.export_recurrent import recurrent_api
from favbot_rl.control.learned import load_policy
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.io import atomic_write_text

PREFIX, HEADER_NAME = "favbot_policy", "favbot_policy.h"
ROWS, COLS = 30, 40
#: the actor as export_c layers (torch layout; int8 path: conv1, conv2, torso int8, pi
#: float32): see the module docstring
POLICY_LAYERS = (E.Conv2d("conv1", stride=2), E.ReLU(), E.Conv2d("conv2", stride=2), E.ReLU(),
                 E.Flatten(), E.Dense("torso"), E.ReLU(), E.Dense("pi", precision="f32"))
_MODES = ("frequency", "duration", "duration_flat")
#: estimated Thumb-2 code of the act wrapper (arg-max over the heads, decode)
_ACT_CODE_BYTES = 96
#: the recurrent torso: up to the GRU's input projection (float32 on the int8 path too)
RECURRENT_LAYERS = POLICY_LAYERS[:-1] + (E.Dense("gru_x", precision="f32"),)
#: estimated Thumb-2 code of the GRU update (two dense calls, the gates, expf / tanhf)
_GRU_CODE_BYTES = 400


class PolicyExport(NamedTuple):
    header: str               # the C text
    net: Any                  # export_c.Network (float + int8), for ``export_c.forward``
    policy: Any               # policies.LoadedPolicy
    action_nvec: tuple        # logits per head
    fixed_duration_index: int  # frequency-only policy: the j it always writes; else -1
    gru: dict | None = None   # recurrent: float32 "gru_h.weight" (3H, H), "gru_h.bias", "pi.weight"
                              # (n, H), "pi.bias" (torch layout; ``net`` ends at gru_x), and with a
                              # previous-action input "gru_a.weight" (3H, n); else None


def policy_state_dict(params: Any, action_nvec: tuple) -> dict[str, np.ndarray]:
    """Flax ``ActorCritic`` params -> the torch-layout state dict of ``POLICY_LAYERS``; a
    ``RecurrentActorCritic``'s also has ``gru_x.*`` (``RECURRENT_LAYERS``'s last layer),
    ``gru_h.*`` and heads ``pi.*`` on the GRU state."""
    p = {k: {n: np.asarray(v, np.float32) for n, v in d.items()}
         for k, d in dict(params.get("params", params)).items()}
    recurrent = "gru_x" in p
    need = ["conv1", "conv2", "torso", *(f"pi{i}" for i in range(len(action_nvec)))]
    need += ["gru_x", "gru_h"] if recurrent else []
    if not set(need) <= set(p):
        raise ValueError(f"policy params lack {sorted(set(need) - set(p))}: not an ActorCritic")
    k1, k2, kt = p["conv1"]["kernel"], p["conv2"]["kernel"], p["torso"]["kernel"]
    c0, c1, hidden = k1.shape[1], k2.shape[1], kt.shape[1]
    # conv1: patches(space_to_depth(x), 2, 1): feature (i*2 + j)*4 + dy*2 + dx reads pixel
    # (2(y + i) + dy, 2(x + j) + dx): a 4x4 stride-2 kernel at (2i + dy, 2j + dx)
    h1, w1 = ROWS // 2 - 1, COLS // 2 - 1
    h2, w2 = (h1 - 3) // 2 + 1, (w1 - 3) // 2 + 1                # conv2: patches(x, 3, 2)
    if k1.shape != (16, c0) or k2.shape != (9 * c0, c1) or kt.shape[0] != h2 * w2 * c1:
        raise ValueError(f"policy conv kernels {k1.shape}, {k2.shape}, torso {kt.shape} do not "
                         f"fit a {ROWS}x{COLS} ActorCritic (4x4/2 then 3x3/2 convolutions)")
    heads = [p[f"pi{i}"] for i in range(len(action_nvec))]
    head_in = p["gru_h"]["kernel"].shape[0] if recurrent else hidden
    if [h["kernel"].shape for h in heads] != [(head_in, n) for n in action_nvec]:
        raise ValueError(f"policy heads {[h['kernel'].shape for h in heads]} do not match the "
                         f"action space {action_nvec}")
    if recurrent:
        size = head_in
        if p["gru_x"]["kernel"].shape != (hidden, 3 * size) or p["gru_h"]["kernel"].shape != (size, 3 * size):
            raise ValueError(f"policy GRU kernels {p['gru_x']['kernel'].shape}, {p['gru_h']['kernel'].shape} "
                             f"do not fit torso {hidden} and GRU state {size}")
    extra = {"gru_x.weight": p["gru_x"]["kernel"].T.copy(), "gru_x.bias": p["gru_x"]["bias"],
             "gru_h.weight": p["gru_h"]["kernel"].T.copy(), "gru_h.bias": p["gru_h"]["bias"]} \
        if recurrent else {}
    if recurrent and "gru_a" in p:   # the previous-action input: one column per one-hot entry
        if p["gru_a"]["kernel"].shape != (sum(action_nvec), 3 * size):
            raise ValueError(f"policy gru_a kernel {p['gru_a']['kernel'].shape} does not fit the action "
                             f"space {action_nvec} and GRU state {size}")
        extra["gru_a.weight"] = p["gru_a"]["kernel"].T.copy()
    return {**extra,
        "conv1.weight": k1.reshape(2, 2, 2, 2, c0).transpose(4, 0, 2, 1, 3).reshape(c0, 1, 4, 4),
        "conv1.bias": p["conv1"]["bias"],
        "conv2.weight": k2.reshape(3, 3, c0, c1).transpose(3, 2, 0, 1),   # (i*3 + j)*C0 + c
        "conv2.bias": p["conv2"]["bias"],
        "torso.weight": kt.reshape(h2, w2, c1, hidden).transpose(3, 2, 0, 1).reshape(hidden, -1),
        "torso.bias": p["torso"]["bias"],
        "pi.weight": np.concatenate([h["kernel"].T for h in heads]),
        "pi.bias": np.concatenate([h["bias"] for h in heads]),
    }


def policy_frames(env_cfg: Any, n: int = 1024, seed: int = 0) -> np.ndarray:
    """``uint8 (n, 30, 40)`` frames rendered by ``FavbotEnv(env_cfg)``: each episode's world
    (``reset_sim(split(PRNGKey(seed), n)[i])``) seen from 3-60 cm (closer more often) in
    front of the card, the star within +-40 deg of the view axis (70 %) or anywhere, and
    10 % the episode's start view. The action mode plays no part (one compile for all)."""
    import jax

    render = _renderer(env_cfg.replace(action_mode="frequency"))
    return np.asarray(render(jax.random.split(jax.random.PRNGKey(seed), n)), np.uint8)


@functools.lru_cache(maxsize=4)
def _renderer(env_cfg: Any):
    import jax
    import jax.numpy as jnp


    env = FavbotEnv(env_cfg)

    def one(key):
        k_reset, k_u = jax.random.split(key)
        sim = env.reset_sim(k_reset)
        tgt = env.target(sim)
        u = jax.random.uniform(k_u, (4,))
        d = 3.0 + 57.0 * u[0] ** 2
        side = tgt[2] + jnp.deg2rad(50.0) * (2.0 * u[1] - 1.0)
        xy = tgt[:2] + d * jnp.stack([jnp.cos(side), jnp.sin(side)])
        look = jnp.arctan2(tgt[1] - xy[1], tgt[0] - xy[0])
        bear = jnp.where(u[3] < 0.7, jnp.deg2rad(40.0), jnp.pi) * (2.0 * u[2] - 1.0)
        pose = jnp.where(u[3] < 0.9, jnp.concatenate([xy, (look + bear)[None]]), sim.pose)
        return env.observe(sim.replace(pose=pose.astype(jnp.float32)))
    return jax.jit(jax.vmap(one))


def _head(env_cfg: Any) -> tuple[tuple, int]:
    """(logits per head, fixed duration index or -1) of a policy's env config."""
    mode, obs = env_cfg.action_mode, getattr(env_cfg, "observation", "pixels")
    if mode not in _MODES or obs != "pixels":
        raise ValueError(f"policy with action_mode {mode!r}, observation {obs!r}: only pixel "
                         f"policies with action modes {list(_MODES)} can be exported")
    nvec = {"frequency": (N_FREQ,), "duration": (N_FREQ, N_DURATION),
            "duration_flat": (N_FREQ * N_DURATION,)}[mode]
    j = int(round(env_cfg.duration_s / DURATION_UNIT_S)) - 1 if mode == "frequency" else -1
    if mode == "frequency" and not 0 <= j < N_DURATION:
        raise ValueError(f"frequency-only policy: its env's duration_s {env_cfg.duration_s} s is "
                         f"not one of the duration actions 0.1..{N_DURATION * DURATION_UNIT_S} s")
    return nvec, j


def params_sha256(params: Any) -> str:
    """sha256 of the params' float32 leaves (tree order): the same for a run's checkpoint and
    the shipped policy made from it."""
    import jax

    h = hashlib.sha256()
    for leaf in jax.tree_util.tree_leaves(params):
        h.update(np.ascontiguousarray(leaf, np.float32).tobytes())
    return h.hexdigest()


def _api(prefix: str, pol: Any, nvec: tuple, j_fixed: int, sha: str) -> tuple[str, str]:
    """(header comment, act entry points) for a policy with heads ``nvec``."""
    P, n = prefix.upper(), sum(nvec)
    mode = pol.env_cfg.action_mode
    decode = {"frequency": f"k = {prefix}_argmax(logits, {N_FREQ});\n    j = {j_fixed};",
              "duration": f"k = {prefix}_argmax(logits, {N_FREQ});\n"
                          f"    j = {prefix}_argmax(logits + {N_FREQ}, {N_DURATION});",
              "duration_flat": f"k = {prefix}_argmax(logits, {n});\n"
                               f"    j = k % {N_DURATION};\n    k /= {N_DURATION};"}[mode]
    if mode == "frequency":
        dur = (f"j = {j_fixed} always: a frequency-only policy, its env's fixed actuation time\n"
               f" *   duration_s = {pol.env_cfg.duration_s} s = ({j_fixed} + 1) x 100 ms "
               f"({P}_FIXED_DURATION_INDEX)")
        logits = f"{N_FREQ} frequency logits"
    elif mode == "duration":
        dur = f"j in 0..{N_DURATION - 1}: the duration head's greedy choice"
        logits = f"{N_FREQ} frequency logits (k), then {N_DURATION} duration logits (j)"
    else:
        dur = f"(k, j) = divmod(a, {N_DURATION}) of the flat head's greedy a"
        logits = f"{n} flat logits, a = k * {N_DURATION} + j"
    doc = (f"/* {prefix}.h: the learned FAVbot policy {pol.name!r} "
           f"(favbot_rl.bridge.export_policy) -- do not edit.\n"
           f" * env action_mode {mode!r}; network params sha256\n *   {sha}.\n *\n"
           f" * Input: one camera frame, row-major 30x40 uint8 grayscale, img[r * 40 + c] with "
           f"r = 0 the top\n *   row (the env's observation; the same layout as favbot_cnn.h); "
           f"the network sees img / 255.\n"
           f" * int k = {prefix}_act(img, &j): the greedy action (the most likely of each head, "
           f"as\n *   favbot_rl.control.learned.greedy_env_action): drive at (k + 1) kHz, k in "
           f"0..{N_FREQ - 1}, for\n *   (j + 1) x 100 ms; {dur}.\n"
           f" *   j may be NULL; img may not ({prefix.upper()}_ERR_NULL, -1, if it is). {prefix}_act_q8: the same with conv1, conv2, torso on int8 "
           f"weights and\n *   8-bit activations (the torso's int32 accumulators dequantised to "
           f"float32), and pi in\n *   float32 on {prefix}_act's own weights (bias corrected for "
           f"the int8 layers' mean error).\n"
           f" * {prefix}_logits[_q8](img, logits): the {P}_N_LOGITS raw logits:\n"
           f" *   {logits}.\n"
           f" * {prefix}_predict[_q8] are the generic entry points under them (their return "
           f"value is the\n *   arg-max over all logits: use {prefix}_act).\n"
           f" * The value head (critic) is not exported: the robot only acts. "
           f"Not reentrant (static buffers).\n */\n")
    api = (f"/* ---- the policy's action (see the comment at the top) */\n"
           f"#define {P}_N_FREQ {N_FREQ}\n"
           f"#define {P}_N_DURATION {N_DURATION if mode != 'frequency' else 0}"
           f"   /* 0: frequency-only head */\n"
           f"#define {P}_N_LOGITS {n}\n"
           f"#define {P}_FIXED_DURATION_INDEX {j_fixed}   /* -1: the policy chooses j */\n"
           f"static inline int {prefix}_argmax(const float *x, int n) {{   /* the first max */\n"
           f"    int i, best = 0;\n"
           f"    for (i = 1; i < n; ++i) if (x[i] > x[best]) best = i;\n    return best;\n}}\n"
           f"static inline int {prefix}_decode(const float logits[{n}], int *duration_index) {{\n"
           f"    int k, j;\n    {decode}\n"
           f"    if (duration_index != NULL) *duration_index = j;\n    return k;\n}}\n")
    for suf in ("", "_q8"):
        api += (f"static inline void {prefix}_logits{suf}(const uint8_t img[{ROWS * COLS}], "
                f"float logits[{n}]) {{\n    (void){prefix}_predict{suf}(img, logits);\n}}\n"
                f"static inline int {prefix}_act{suf}(const uint8_t img[{ROWS * COLS}], "
                f"int *duration_index) {{\n    float logits[{n}];\n"
                f"    if ({prefix}_predict{suf}(img, logits) < 0) return {prefix.upper()}_ERR_NULL;"
                f"   /* img NULL */\n"
                f"    return {prefix}_decode(logits, duration_index);\n}}\n")
    return doc, api


def export_policy_header(policy: Any, path: str | Path | None = None,
                         calib: np.ndarray | None = None, prefix: str = PREFIX) -> PolicyExport:
    """A policy (name, run / policy directory, checkpoint, or a ``LoadedPolicy``) as one C
    header; written atomically to ``path`` if given. ``calib``: uint8 frames (N, 30, 40) for
    the int8 scales; default ``policy_frames(env_cfg, 1024, seed=0)``."""

    pol = policy if hasattr(policy, "params") and hasattr(policy, "env_cfg") \
        else load_policy(policy)
    nvec, j_fixed = _head(pol.env_cfg)
    state = policy_state_dict(pol.params, nvec)
    if calib is None:
        calib = policy_frames(pol.env_cfg, 1024, seed=0)
    recurrent = "gru_x.weight" in state
    net = E.build_network(RECURRENT_LAYERS if recurrent else POLICY_LAYERS, state, (1, ROWS, COLS),
                          calib, "u8", bias_correction=True)
    doc, api = _api(prefix, pol, nvec, j_fixed, params_sha256(pol.params))
    gru = None
    if recurrent:
        gru = {k: state[k] for k in ("gru_h.weight", "gru_h.bias", "pi.weight", "pi.bias", "gru_a.weight")
               if k in state}
        doc, api = recurrent_api(prefix, doc, api, nvec, gru, ROWS * COLS)
    body = E.emit_header(net, prefix, softmax=False)
    end = f"#endif /* {prefix.upper()}_H */\n"
    assert body.endswith(end)
    header = doc + body[:-len(end)] + "\n" + api + "\n" + end
    if path is not None:
        atomic_write_text(path, header)
    return PolicyExport(header, net, pol, nvec, j_fixed, gru)


def footprint(header: str, n_logits: int) -> dict[str, Any]:
    """``export_c.footprint`` plus the act wrapper: its code (once in "both"), and two logits
    arrays on the stack (the wrapper's and the generic entry point's)."""
    fp = E.footprint(header)
    for path in ("f32", "q8"):
        fp[path]["code_bytes_est"] += _ACT_CODE_BYTES
        fp[path]["flash_bytes"] += _ACT_CODE_BYTES
        fp[path]["ram_bytes"] += 2 * 4 * n_logits
    fp["both"]["flash_bytes"] += _ACT_CODE_BYTES
    fp["both"]["ram_bytes"] += 2 * 2 * 4 * n_logits
    gru = re.search(r"^#define \w+_GRU_SIZE (\d+)$", header, re.M)
    if gru:   # recurrent: GRU + heads weights (float32, shared), the state, xg / hg on the stack
        size = int(gru.group(1))
        weights = sum(4 * int(k) for k in re.findall(r"static const float \w+_(?:gru_h|gru_a|pi)_[wb]?_?f32\[(\d+)\]",
                                                     header))
        for path in ("f32", "q8"):
            fp[path]["weights_bytes"] += weights
            fp[path]["code_bytes_est"] += _GRU_CODE_BYTES
            fp[path]["flash_bytes"] += weights + _GRU_CODE_BYTES
            fp[path]["ram_bytes"] += 4 * size + 2 * 4 * 3 * size
        fp["both"]["flash_bytes"] += weights + 2 * _GRU_CODE_BYTES
        fp["both"]["ram_bytes"] += 4 * size + 2 * 2 * 4 * 3 * size   # one state for both
        fp["gru_size"] = size
    for entry in ("f32", "q8", "both"):
        fp[entry]["flash_fraction"] = fp[entry]["flash_bytes"] / E.NRF52840_FLASH_BYTES
        fp[entry]["ram_fraction"] = fp[entry]["ram_bytes"] / E.NRF52840_RAM_BYTES
    return fp
