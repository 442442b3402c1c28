"""The recurrent part of a policy's C header (``bridge.export_policy``): the GRU state, its
reset and update, the heads on the state, and ``recurrent_logits``, the header's numpy mirror
for a sequence of frames. The memoryless torso up to the GRU's input projection goes through
``export_c`` as for every policy (``export_policy.RECURRENT_LAYERS``).
"""

from __future__ import annotations

import numpy as np

from favbot_rl.bridge import export_c as E

def recurrent_api(prefix: str, doc: str, api: str, nvec: tuple, gru: dict, pixels: int) -> tuple[str, str]:
    """(header comment, entry points) of a recurrent policy: the memoryless ones' decode,
    with the GRU state, its reset and update, and act / logits that advance it; ``pixels``: one
    uint8 frame's size."""
    P, n = prefix.upper(), sum(nvec)
    size = gru["gru_h.weight"].shape[1]
    reads_prev = "gru_a.weight" in gru
    offsets = [int(sum(nvec[:i])) for i in range(len(nvec))]
    doc = doc.replace(" * The value head", (
        f" * RECURRENT (a GRU of {size}): {prefix}_state[{P}_GRU_SIZE] is the policy's memory, "
        f"carried from\n *   cycle to cycle. Call {prefix}_reset() at each episode's start; "
        f"each {prefix}_act[_q8] or\n *   {prefix}_logits[_q8] call is ONE control cycle: the torso "
        f"on img gives the GRU's\n *   input projection ({prefix}_predict[_q8](img, xg)), "
        f"{prefix}_gru(xg) updates the state\n *   (torch's GRU equations, float32 on both paths), "
        f"the heads read the state.\n *   The f32 and q8 entry points share the one state: use one "
        f"of them per episode.\n"
        + (f" *   The GRU also reads the previous greedy action: {prefix}_prev[{P}_N_HEADS] (-1 after "
           f"{prefix}_reset),\n *   its gru_a columns added to xg before the update; each cycle "
           f"stores its own.\n" if reads_prev else "")
        + " * The value head"), 1)
    api = api[:api.index(f"static inline void {prefix}_logits(")]
    api += (f"/* ---- the recurrent state (see the comment at the top) */\n"
            f"#define {P}_GRU_SIZE {size}\n"
            f"static float {prefix}_state[{size}];   /* the GRU state: zeros at an episode's start */\n"
            + E._array("float", f"{prefix}_gru_h_w_f32", gru["gru_h.weight"])
            + E._array("float", f"{prefix}_gru_h_b_f32", gru["gru_h.bias"])
            + E._array("float", f"{prefix}_pi_w_f32", gru["pi.weight"])
            + E._array("float", f"{prefix}_pi_b_f32", gru["pi.bias"])
            + (f"#define {P}_N_HEADS {len(nvec)}\n"
               f"static int {prefix}_prev[{len(nvec)}];   /* the previous greedy action per head, -1: none */\n"
               + E._array("float", f"{prefix}_gru_a_f32", np.ascontiguousarray(gru["gru_a.weight"].T))
               if reads_prev else "")
            + f"static inline void {prefix}_reset(void) {{   /* call at an episode's start */\n"
            f"    int i;\n    for (i = 0; i < {size}; ++i) {prefix}_state[i] = 0.0f;\n"
            + (f"    for (i = 0; i < {len(nvec)}; ++i) {prefix}_prev[i] = -1;\n" if reads_prev else "")
            + "}\n"
            f"static inline float {prefix}_sigmoidf(float x) {{ return 1.0f / (1.0f + expf(-x)); }}\n"
            f"/* state <- GRU(xg, state): r, z, n gates as torch.nn.GRU (networks.gru_step) */\n"
            f"static inline void {prefix}_gru(const float xg[{3 * size}]) {{\n"
            f"    float hg[{3 * size}];\n    int i;\n"
            f"    {prefix}_dense_f32({prefix}_state, {size}, {prefix}_gru_h_w_f32, {prefix}_gru_h_b_f32, "
            f"NULL, {3 * size}, 0, hg, NULL);\n"
            f"    for (i = 0; i < {size}; ++i) {{\n"
            f"        float r = {prefix}_sigmoidf(xg[i] + hg[i]);\n"
            f"        float z = {prefix}_sigmoidf(xg[{size} + i] + hg[{size} + i]);\n"
            f"        float c = tanhf(xg[{2 * size} + i] + r * hg[{2 * size} + i]);\n"
            f"        {prefix}_state[i] = (1.0f - z) * c + z * {prefix}_state[i];\n    }}\n}}\n")
    add_prev = store_prev = ""
    if reads_prev:
        api += (f"/* xg += the gru_a columns of the previous action's one-hot entries */\n"
                f"static inline void {prefix}_add_prev(float xg[{3 * size}]) {{\n"
                f"    static const int off[{len(nvec)}] = {{{', '.join(map(str, offsets))}}};\n"
                f"    int h, i;\n    for (h = 0; h < {len(nvec)}; ++h) {{\n"
                f"        if ({prefix}_prev[h] < 0) continue;\n"
                f"        for (i = 0; i < {3 * size}; ++i) xg[i] += {prefix}_gru_a_f32[(off[h] + {prefix}_prev[h]) * "
                f"{3 * size} + i];\n    }}\n}}\n")
        add_prev = f"    {prefix}_add_prev(xg);\n"
        store_prev = "".join(f"    {prefix}_prev[{h}] = {prefix}_argmax(logits + {o}, {k});\n"
                             for h, (o, k) in enumerate(zip(offsets, nvec)))
    for suf in ("", "_q8"):
        api += (f"static inline int {prefix}_logits{suf}(const uint8_t img[{pixels}], "
                f"float logits[{n}]) {{   /* one cycle: advances the state */\n"
                f"    float xg[{3 * size}];\n"
                f"    if ({prefix}_predict{suf}(img, xg) < 0 || logits == NULL) return {P}_ERR_NULL;\n"
                + add_prev +
                f"    {prefix}_gru(xg);\n"
                f"    {prefix}_dense_f32({prefix}_state, {size}, {prefix}_pi_w_f32, {prefix}_pi_b_f32, "
                f"NULL, {n}, 0, logits, NULL);\n" + store_prev + "    return 0;\n}\n"
                f"static inline int {prefix}_act{suf}(const uint8_t img[{pixels}], "
                f"int *duration_index) {{   /* one cycle: advances the state */\n"
                f"    float logits[{n}];\n"
                f"    if ({prefix}_logits{suf}(img, logits) < 0) return {P}_ERR_NULL;   /* img NULL */\n"
                f"    return {prefix}_decode(logits, duration_index);\n}}\n")
    return doc, api


def recurrent_logits(ex, frames: np.ndarray, resets: np.ndarray, q8: bool = False) -> np.ndarray:
    """The C header's logits ``(T, n)`` for a sequence of frames ``uint8 (T, 30, 40)`` in numpy
    (float32, up to ``expf`` / ``tanhf`` rounding): ``resets[t]`` zeroes the state before
    frame t (``<prefix>_reset``); ``q8``: the int8 torso (``_act_q8``); ``ex``: an
    ``export_policy.PolicyExport``."""
    if ex.gru is None:
        raise ValueError(f"policy {ex.policy.name!r} is not recurrent")
    xg = E.forward(ex.net, frames, q8=q8).astype(np.float32)
    w, b = ex.gru["gru_h.weight"], ex.gru["gru_h.bias"]
    size = w.shape[1]
    h, out = np.zeros(size, np.float32), []
    wa = ex.gru.get("gru_a.weight")                     # (3H, n): the previous-action input
    offsets = np.cumsum((0,) + tuple(ex.action_nvec))[:-1]
    prev = None
    sig = lambda v: np.float32(1.0) / (np.float32(1.0) + np.exp(-v))
    for x, reset in zip(xg, resets):
        h = np.zeros_like(h) if reset else h
        if wa is not None:
            prev = None if reset else prev
            if prev is not None:
                x = (x + wa[:, offsets + prev].sum(axis=1)).astype(np.float32)
        hg = w @ h + b
        r, z = sig(x[:size] + hg[:size]), sig(x[size:2 * size] + hg[size:2 * size])
        h = ((1 - z) * np.tanh(x[2 * size:] + r * hg[2 * size:]) + z * h).astype(np.float32)
        out.append(ex.gru["pi.weight"] @ h + ex.gru["pi.bias"])
        if wa is not None:   # the greedy action per head (the first max), read by the next frame
            prev = np.array([int(np.argmax(out[-1][o:o + k])) for o, k in zip(offsets, ex.action_nvec)])
    return np.asarray(out, np.float32)
