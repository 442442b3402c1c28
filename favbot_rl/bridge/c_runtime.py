"""The C side of ``export_c``: the generic kernels every header embeds (``KERNELS``, with
``PFX_`` for the header's prefix), and ``footprint``, a header's flash / RAM estimate against
the nRF52840 (per entry point, from the arrays and buffers it uses)."""

from __future__ import annotations

import re
from typing import Any

NRF52840_FLASH_BYTES = 1024 * 1024   #: nRF52840 flash (1 MB)
NRF52840_RAM_BYTES = 256 * 1024      #: nRF52840 RAM (256 KB)

KERNELS = r"""
/* ---- generic kernels, CHW row-major, shapes as arguments. Suffix: f32, or the input
 * and output code types of the int8 path (u8 = uint8_t, s8 = int8_t; int8 weights, int32
 * accumulators). f32 ignores m; q8 ignores relu (a uint8 output is the ReLU). Dense with
 * out_f != NULL writes the float result (times m[o] if m != NULL) there instead. */
static inline int32_t PFX_sat(float y, float lo, float hi) {   /* round half up, clamp */
    y = floorf(y + 0.5f);
    return (int32_t)(y > hi ? hi : (y < lo ? lo : y));
}
#define PFX_DEFINE_LINEAR(SUF, TI, TW, TB, ACC, TO, STORE)                               \
static inline void PFX_conv2d_##SUF(const TI *in, int ic, int ih, int iw, const TW *w,  \
        const TB *b, const float *m, int oc, int k, int s, int relu, TO *out) {        \
    int oh = (ih - k) / s + 1, ow = (iw - k) / s + 1, o, c, y, x, i, j;                \
    (void)m; (void)relu;                                                               \
    for (o = 0; o < oc; ++o) for (y = 0; y < oh; ++y) for (x = 0; x < ow; ++x) {       \
        ACC acc = b[o];                                                                \
        for (c = 0; c < ic; ++c) for (i = 0; i < k; ++i) for (j = 0; j < k; ++j)      \
            acc += (ACC)w[((o * ic + c) * k + i) * k + j]                              \
                   * (ACC)in[(c * ih + s * y + i) * iw + s * x + j];                   \
        out[(o * oh + y) * ow + x] = STORE;                                            \
    }                                                                                  \
}                                                                                      \
static inline void PFX_dense_##SUF(const TI *in, int n_in, const TW *w, const TB *b,    \
        const float *m, int n_out, int relu, TO *out, float *out_f) {                  \
    int o, i;                                                                          \
    (void)relu;                                                                        \
    for (o = 0; o < n_out; ++o) {                                                      \
        ACC acc = b[o];                                                                \
        for (i = 0; i < n_in; ++i) acc += (ACC)w[o * n_in + i] * (ACC)in[i];           \
        if (out_f != NULL) out_f[o] = (float)acc * (m != NULL ? m[o] : 1.0f);          \
        else out[o] = STORE;                                                           \
    }                                                                                  \
}
PFX_DEFINE_LINEAR(f32, float, float, float, float, float, (relu && acc < 0.0f) ? 0.0f : acc)
PFX_DEFINE_LINEAR(u8u8, uint8_t, int8_t, int32_t, int32_t, uint8_t,
                  (uint8_t)PFX_sat((float)acc * m[o], 0.0f, 255.0f))
PFX_DEFINE_LINEAR(u8s8, uint8_t, int8_t, int32_t, int32_t, int8_t,
                  (int8_t)PFX_sat((float)acc * m[o], -128.0f, 127.0f))
PFX_DEFINE_LINEAR(s8u8, int8_t, int8_t, int32_t, int32_t, uint8_t,
                  (uint8_t)PFX_sat((float)acc * m[o], 0.0f, 255.0f))
PFX_DEFINE_LINEAR(s8s8, int8_t, int8_t, int32_t, int32_t, int8_t,
                  (int8_t)PFX_sat((float)acc * m[o], -128.0f, 127.0f))
#undef PFX_DEFINE_LINEAR
#define PFX_DEFINE_POOL(SUF, T)                                                          \
static inline void PFX_maxpool2_##SUF(const T *in, int c, int ih, int iw, T *out) {     \
    int oh = ih / 2, ow = iw / 2, z, y, x;                                             \
    for (z = 0; z < c; ++z) for (y = 0; y < oh; ++y) for (x = 0; x < ow; ++x) {       \
        const T *p = in + (z * ih + 2 * y) * iw + 2 * x;                               \
        T u = p[0] > p[1] ? p[0] : p[1], v = p[iw] > p[iw + 1] ? p[iw] : p[iw + 1];    \
        out[(z * oh + y) * ow + x] = u > v ? u : v;                                    \
    }                                                                                  \
}
PFX_DEFINE_POOL(f32, float)
PFX_DEFINE_POOL(u8, uint8_t)
PFX_DEFINE_POOL(s8, int8_t)
#undef PFX_DEFINE_POOL
static inline void PFX_relu_f32(float *x, int n) { while (n-- > 0) if (x[n] < 0) x[n] = 0; }
static inline void PFX_relu_s8(int8_t *x, int n) { while (n-- > 0) if (x[n] < 0) x[n] = 0; }
/* probs = softmax(logits) (or the logits if !softmax); returns the first arg-max */
static inline int PFX_finish(const float *logits, int n, int softmax, float *probs) {
    int i, best = 0;
    float sum = 0.0f;
    for (i = 1; i < n; ++i) if (logits[i] > logits[best]) best = i;
    for (i = 0; i < n; ++i) sum += probs[i] = softmax ? expf(logits[i] - logits[best]) : logits[i];
    if (softmax) for (i = 0; i < n; ++i) probs[i] /= sum;
    return best;
}
"""


#: Estimated Thumb-2 code bytes (-Os): one entry point's kernels (+ the float kernels an int8
#: path with float layers also calls), one kernel call, and libm's expf + floorf; plus a
#: stack allowance. Data sizes are read off the header.
_CODE_BYTES, _CALL_BYTES, _LIBM_BYTES, _STACK_BYTES = ({"f32": 1200, "q8": 1500, "mixed": 150},
                                                       24, 1024, 96)


def footprint(header: str) -> dict[str, Any]:
    """Flash / RAM per entry point ("f32", "q8") and for "both", against the nRF52840.

    flash = the weight arrays the entry point reads (once in "both" if both read one) + code
    estimate (+ libm once); ram = its static buffers + the stack allowance (logits, locals).
    Fractions are of 1 MB flash / 256 KB RAM.
    """
    size = {"float": 4, "int8_t": 1, "uint8_t": 1, "int32_t": 4}
    arrays = {name: size[t] * int(n) for t, name, n in
              re.findall(r"static const (float|int8_t|int32_t) (\w+)\[(\d+)\]", header)}
    buffers = re.findall(r"static (float|uint8_t) \w+_buf\d_(f32|q8)\[(\d+)\];", header)
    out: dict[str, Any] = {"flash_limit_bytes": NRF52840_FLASH_BYTES,
                           "ram_limit_bytes": NRF52840_RAM_BYTES}
    used = {}
    for m in re.finditer(r"^static inline int \w+_predict(_q8)?\(.*?^}", header, re.M | re.S):
        path, body = "q8" if m.group(1) else "f32", m.group(0)
        used[path] = {a for a in arrays if re.search(rf"\b{a}\b", body)}
        calls = len(re.findall(r"^    \w+_(?:conv2d|dense|maxpool2|relu)_(\w+)\(", body, re.M))
        code = _CODE_BYTES[path] + _CALL_BYTES * calls + (
            _CODE_BYTES["mixed"] if path == "q8" and re.search(r"_f32\(", body) else 0)
        weights = sum(arrays[a] for a in used[path])
        ram = sum(size[t] * int(n) for t, p, n in buffers if p == path) + _STACK_BYTES
        out[path] = {"weights_bytes": weights, "code_bytes_est": code,
                     "flash_bytes": weights + code + _LIBM_BYTES, "ram_bytes": ram}
    out["both"] = {"flash_bytes": sum(arrays[a] for a in used["f32"] | used["q8"]) + _LIBM_BYTES
                   + out["f32"]["code_bytes_est"] + out["q8"]["code_bytes_est"],
                   "ram_bytes": out["f32"]["ram_bytes"] + out["q8"]["ram_bytes"]}
    for entry in ("f32", "q8", "both"):
        out[entry]["flash_fraction"] = out[entry]["flash_bytes"] / NRF52840_FLASH_BYTES
        out[entry]["ram_fraction"] = out[entry]["ram_bytes"] / NRF52840_RAM_BYTES
    return out
