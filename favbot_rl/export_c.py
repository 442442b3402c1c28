"""Export small feed-forward networks to ONE self-contained C99 header (float32 + int8).

A tuple of layer specs (``Conv2d`` valid, any stride, ``MaxPool2`` floor mode, ``ReLU``,
``Flatten`` in torch (C, H, W) order, ``Dense``) and a torch state dict give a header with
generic kernels (shapes are arguments), the weights, static buffers, and two entry points
returning the arg-max class: ``<p>_predict`` (float32) and ``<p>_predict_q8``: int8
weights (symmetric, per output channel), 8-bit activation codes with per-channel scales
calibrated on sample inputs (uint8 for input frames, used as they are, and after a fused
ReLU; int8 otherwise), int32 biases and accumulators, requantised by one float multiplier
per channel (the nRF52840's Cortex-M4F has an FPU) rounding half up; the last layer is
dequantised to float logits. Inputs: ``"u8"`` frames (the float net sees ``value / 255``)
or ``"f32"`` vectors (a policy's observation). ``forward(net, x, q8)`` mirrors the C code
in numpy (the int8 path bit-exactly, up to ``expf``). ``export_policy`` is one more layer
tuple through ``build_network``. A program pays only for the entry point it calls:
unused static inline code, and the data only it uses, are dropped by the compiler.
"""

from __future__ import annotations

import dataclasses
import functools
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from favbot_rl.io import atomic_write_text

NRF52840_FLASH_BYTES = 1024 * 1024   #: nRF52840 flash (1 MB)
NRF52840_RAM_BYTES = 256 * 1024      #: nRF52840 RAM (256 KB)


# LAYER SPECS
@dataclasses.dataclass(frozen=True)
class Layer:
    """"conv" (valid, ``stride``; weight (OC, IC, K, K)), "dense" (weight (OUT, IN) as
    torch.nn.Linear), "pool" (2x2 max, stride 2, floor), "relu" (fused into a directly
    preceding conv/dense), "flatten" ((C, H, W) -> C*H*W, torch order; free in C).
    ``name``: the state-dict prefix of a conv/dense layer's ``weight`` and ``bias``."""

    kind: str
    name: str = ""
    stride: int = 1                 # conv only


Conv2d = functools.partial(Layer, "conv")
Dense = functools.partial(Layer, "dense")
MaxPool2 = functools.partial(Layer, "pool")
ReLU = functools.partial(Layer, "relu")
Flatten = functools.partial(Layer, "flatten")
#: favbot_rl.vision.cnn.LeNet.forward: conv2 has no ReLU (paper text, Keras default).
LENET_LAYERS = (Conv2d("conv1"), ReLU(), MaxPool2(), Conv2d("conv2"), MaxPool2(), Flatten(),
                Dense("fc1"), ReLU(), Dense("fc2"))
LENET_INPUT_SHAPE = (1, 30, 40)
_LINEAR = ("conv", "dense")
_RANGE = {"u8": (0, 255), "s8": (-128, 127)}


@dataclasses.dataclass
class Op:
    """One resolved layer: shapes, float weights and (after quantisation) 8-bit ones."""

    kind: str                       # "conv" | "dense" | "pool" | "relu" | "flatten"
    name: str
    in_shape: tuple[int, ...]
    out_shape: tuple[int, ...]
    relu: bool = False              # fused ReLU (conv/dense)
    stride: int = 1                 # conv
    w: np.ndarray | None = None     # float32 weights, torch layout
    b: np.ndarray | None = None     # float32 bias
    wq: np.ndarray | None = None    # int8 weights acting on the input codes, scale ws[o]
    bq: np.ndarray | None = None    # int32 bias, scale ws[o]
    m: np.ndarray | None = None     # float32 ws[o] / output code scale[o] (ws[o] if last)
    qin: str = "s8"                 # code type of the input: "u8" or "s8"
    qout: str = "s8"                # code type of the output ("u8" after a fused ReLU)


@dataclasses.dataclass
class Network:
    ops: list[Op]
    input_shape: tuple[int, ...]
    input_kind: str                 # "u8" or "f32"
    in_scale: float = 1.0 / 255     # scale of the input codes


def _to_numpy(params: Any) -> dict[str, np.ndarray]:
    """A torch module, state dict (tensors or arrays), or safetensors path -> numpy."""
    if isinstance(params, (str, Path)):
        from safetensors.numpy import load_file
        params = load_file(str(params))
    params = params.state_dict() if hasattr(params, "state_dict") else params
    return {k: np.asarray(v.detach().cpu().numpy() if hasattr(v, "detach") else v, np.float32)
            for k, v in params.items()}


def _plan(layers: Sequence[Layer], params: Mapping[str, np.ndarray], shape: tuple) -> list[Op]:
    ops: list[Op] = []
    for layer in layers:
        kind = getattr(layer, "kind", None)
        if kind == "relu" and ops and ops[-1].kind in _LINEAR and not ops[-1].relu:
            ops[-1].relu = True
            continue
        if kind in _LINEAR:
            keys = (f"{layer.name}.weight", f"{layer.name}.bias")
            if not set(keys) <= set(params):
                raise ValueError(f"state dict lacks {keys}; it has {sorted(params)}")
            w, b = (np.asarray(params[k], np.float32) for k in keys)
            s = int(layer.stride)
            fits = (len(shape) == 3 and w.ndim == 4 and w.shape[2] == w.shape[3] <= min(shape[1:])
                    and s >= 1) if kind == "conv" else (len(shape) == 1 and w.ndim == 2 and s == 1)
            if not fits or w.shape[1] != shape[0] or b.shape != w.shape[:1] \
                    or not (np.isfinite(w).all() and np.isfinite(b).all()):
                raise ValueError(f"{layer.name}: weight {w.shape} bias {b.shape} must be finite "
                                 f"and fit input {shape} (Conv2d takes (C, H, W); Dense a flat "
                                 f"input: add Flatten)")
            out = (w.shape[0],) if kind == "dense" else \
                (w.shape[0], (shape[1] - w.shape[2]) // s + 1, (shape[2] - w.shape[3]) // s + 1)
            ops.append(Op(kind, layer.name, shape, out, stride=s, w=w, b=b))
        elif kind in ("relu", "flatten") or (kind == "pool" and len(shape) == 3):
            out = {"relu": shape, "flatten": (int(np.prod(shape)),)}.get(kind) \
                or (shape[0], shape[1] // 2, shape[2] // 2)
            ops.append(Op(kind, f"{kind}{len(ops)}", shape, out))
        else:
            raise ValueError(f"unsupported layer {layer!r} on input {shape}; use Conv2d, "
                             f"Dense, MaxPool2 (on (C, H, W)), ReLU, Flatten")
        shape = ops[-1].out_shape
    if not ops or ops[-1].kind != "dense" or ops[-1].relu:
        raise ValueError("the last layer must be a Dense without ReLU (it gives the logits)")
    return ops


# NUMPY MIRRORS OF THE C KERNELS
def _linear(op: Op, x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Bias-free conv/dense in float64 (exact for the int8 path: sums < 2**53)."""
    w2 = w.reshape(len(w), -1).T.astype(np.float64)
    if op.kind == "dense":
        return x.reshape(len(x), -1) @ w2
    k = w.shape[2]
    win = np.lib.stride_tricks.sliding_window_view(x, (k, k), axis=(2, 3))  # N,C,OH,OW,K,K
    win = win[:, :, ::op.stride, ::op.stride]
    win = win.transpose(0, 2, 3, 1, 4, 5).reshape(len(x), *win.shape[2:4], -1)
    return (win @ w2).transpose(0, 3, 1, 2)


def _shape_op(op: Op, x: np.ndarray) -> np.ndarray:
    if op.kind == "pool":
        c, h, w = op.out_shape
        return x[:, :, :2 * h, :2 * w].reshape(len(x), c, h, 2, w, 2).max(axis=(3, 5))
    return np.maximum(x, 0) if op.kind == "relu" else x.reshape(len(x), -1)


def _per_channel(op: Op, v: np.ndarray) -> np.ndarray:
    return v[None, :, None, None] if op.kind == "conv" else v[None, :]


def _sat(y: np.ndarray, q: str) -> np.ndarray:
    return np.clip(np.floor(y.astype(np.float32) + np.float32(0.5)), *_RANGE[q])


def _forward(net: Network, x: np.ndarray, q8: bool) -> list[np.ndarray]:
    """Every op's output; the int8 path's codes are held as (exact) float64."""
    x = np.asarray(x)
    if q8 and net.input_kind == "f32":
        x = _sat(x.astype(np.float32) * np.float32(1.0 / net.in_scale), "s8")
    elif not q8 and net.input_kind == "u8":
        x = x.astype(np.float32) / np.float32(255.0)
    h, outs = x.astype(np.float32).astype(np.float64).reshape(len(x), *net.input_shape), []
    for i, op in enumerate(net.ops):
        if op.kind not in _LINEAR:
            h = _shape_op(op, h)
        elif q8:   # int32 accumulator -> float32, times the per-channel multiplier
            y = (_linear(op, h, op.wq) + _per_channel(op, op.bq)).astype(np.float32) \
                * _per_channel(op, op.m)
            h = y if i == len(net.ops) - 1 else _sat(y, op.qout).astype(np.float64)
        else:
            h = _linear(op, h, op.w) + _per_channel(op, op.b)
            h = np.maximum(h, 0) if op.relu else h
        outs.append(h)
    return outs


def forward(net: Network, x: np.ndarray, q8: bool = False) -> np.ndarray:
    """Logits (N, out): float path (float64 arithmetic), or the int8 path exactly as in C."""
    return _forward(net, x, q8)[-1].astype(np.float32)


def build_network(layers: Sequence[Layer], params: Any, input_shape: Sequence[int],
                  calib: np.ndarray, input_kind: str = "u8") -> Network:
    """Resolve shapes and quantise; ``calib``: sample inputs (N, *input_shape) for scales.

    Code scales are per channel: a linear op's multipliers are per output channel, so each
    output channel gets its own scale (peak over ``calib`` / 255 or 127), folded into the
    next linear op's weights (ReLU and max-pool commute with positive channel scales).
    """
    if input_kind not in ("u8", "f32"):
        raise ValueError(f"input_kind {input_kind!r} must be 'u8' or 'f32'")
    shape = tuple(int(d) for d in input_shape)
    net = Network(_plan(layers, _to_numpy(params), shape), shape, input_kind)
    calib = np.asarray(calib)
    if len(calib) == 0 or calib[0].size != int(np.prod(shape)):
        raise ValueError(f"calibration inputs {calib.shape} must be (N > 0, *{shape})")
    if input_kind == "f32":
        net.in_scale = float(np.abs(calib).max() / 127) or 1.0
    scale, q = np.full(shape[0], net.in_scale), "u8" if input_kind == "u8" else "s8"
    for i, (op, act) in enumerate(zip(net.ops, _forward(net, calib, False))):
        op.qin = op.qout = q
        if op.kind == "flatten":
            scale = np.repeat(scale, int(np.prod(op.in_shape[1:])))
        if op.kind not in _LINEAR:
            continue
        w = op.w * scale.reshape(1, -1, *[1] * (op.w.ndim - 2))   # weights on the codes
        ws = np.abs(w.reshape(len(w), -1)).max(axis=1) / 127
        ws[ws == 0] = 1.0
        op.wq = np.clip(np.round(w / ws.reshape(-1, *[1] * (w.ndim - 1))), -127, 127)
        op.wq, bq = op.wq.astype(np.int8), np.round(op.b / ws)
        if np.abs(bq).max() + 255 * 127 * op.w[0].size >= 2 ** 31:
            raise ValueError(f"{op.name}: its int32 accumulator could overflow")
        op.bq, op.qout = bq.astype(np.int32), "u8" if op.relu else "s8"
        q, peak = op.qout, np.abs(act).max(axis=tuple(k for k in range(act.ndim) if k != 1))
        scale = np.where(peak > 0, peak, peak.max() or 1.0) / _RANGE[q][1]  # dead: harmless
        op.m = (ws / (1.0 if i == len(net.ops) - 1 else scale)).astype(np.float32)
    return net


# C EMISSION
_KERNELS = r"""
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


def _array(ctype: str, name: str, values: np.ndarray) -> str:
    flat = np.asarray(values).ravel()
    items = [str(int(v)) for v in flat] if ctype != "float" else [  # C float literals
        (t if any(ch in t for ch in ".e") else t + ".0") + "f"
        for t in (f"{v:.9g}" for v in flat.astype(np.float32).tolist())]
    rows = ",\n    ".join(", ".join(items[i:i + 10]) for i in range(0, len(items), 10))
    return f"static const {ctype} {name}[{len(flat)}] = {{\n    {rows}\n}};\n"


def _schedule(net: Network, q8: bool) -> tuple[list[tuple[Op, int, int]], list[int]]:
    """Kernel calls ``(op, src, dst)`` on ping-pong buffers 0/1 (-1: the caller's input,
    -2: the logits) and the two buffer sizes. The int8 path reads uint8 frames in place;
    ReLU runs in place; Flatten, and ReLU of uint8 codes, need no call."""
    cur = -1 if q8 and net.input_kind == "u8" else 0
    sizes, steps = [0 if cur else int(np.prod(net.input_shape)), 0], []
    for k, op in enumerate(net.ops):
        if op.kind in ("flatten", "relu"):
            steps += [(op, cur, cur)] if op.kind == "relu" and not (q8 and op.qin == "u8") else []
            continue
        dst = -2 if k == len(net.ops) - 1 else (0 if cur == -1 else 1 - cur)
        steps.append((op, cur, dst))
        if dst >= 0:
            sizes[dst] = max(sizes[dst], int(np.prod(op.out_shape)))
        cur = dst
    return steps, [max(n, 1) for n in sizes]


def _predict(net: Network, p: str, q8: bool, softmax: bool) -> str:
    steps, size = _schedule(net, q8)
    suf, t = ("q8", "uint8_t") if q8 else ("f32", "float")
    n_out, n_in = net.ops[-1].out_shape[0], int(np.prod(net.input_shape))
    bufs = [f"{p}_buf0_{suf}", f"{p}_buf1_{suf}"]

    def ref(i: int, q: str) -> str:   # a buffer, as the code type the kernel expects
        name = {-1: "in", -2: "logits"}.get(i) or bufs[i]
        return f"((int8_t *){name})" if q8 and q == "s8" and i >= 0 else name

    fill = {(True, "f32"): f"(int8_t){p}_sat(in[i] * {1.0 / net.in_scale:.9g}f, -128, 127)",
            (False, "u8"): "(float)in[i] / 255.0f", (False, "f32"): "in[i]"}
    body = [f"    float logits[{n_out}];"]
    if (q8, net.input_kind) in fill:
        body += [f"    int i;\n    for (i = 0; i < {n_in}; ++i) "
                 f"{ref(0, 's8')}[i] = {fill[q8, net.input_kind]};"]
    for op, src, dst in steps:
        c, n, a, z = op.in_shape, f"{p}_{op.name}", ref(src, op.qin), ref(dst, op.qout)
        kern = {"conv": "conv2d", "dense": "dense", "pool": "maxpool2"}.get(op.kind, op.kind)
        kern += (f"_{op.qin}{op.qout}" if op.kind in _LINEAR else f"_{op.qin}") if q8 else "_f32"
        lin = [f"{n}_w_{suf}", f"{n}_b_{suf}", f"{n}_m_q8" if q8 else "NULL"]
        if op.kind == "conv":
            args = [*c, *lin, op.out_shape[0], op.w.shape[2], op.stride, int(op.relu), z]
        elif op.kind == "dense":
            args = [c[0], *lin, op.out_shape[0], int(op.relu),
                    *(["NULL", "logits"] if dst == -2 else [z, "NULL"])]
        else:
            args = [*c, z] if op.kind == "pool" else [int(np.prod(c))]
        body.append(f"    {p}_{kern}({', '.join(map(str, [a, *args]))});")
    in_t = "uint8_t" if net.input_kind == "u8" else "float"
    return (f"static {t} {bufs[0]}[{size[0]}];\nstatic {t} {bufs[1]}[{size[1]}];\n"
            f"static inline int {p}_predict{'_q8' if q8 else ''}(const {in_t} in[{n_in}], "
            f"float probs[{n_out}]) {{\n" + "\n".join(body)
            + f"\n    return {p}_finish(logits, {n_out}, {int(softmax)}, probs);\n}}\n")


def emit_header(net: Network, prefix: str, softmax: bool = True) -> str:
    """The C99 header text for ``net``; every symbol starts with ``prefix``."""
    if not re.fullmatch(r"[A-Za-z_]\w*", prefix):
        raise ValueError(f"prefix {prefix!r} is not a C identifier")
    guard = prefix.upper() + "_H"
    desc = "\n".join(f" *   {op.kind:7s} {op.name:7s} {op.in_shape} -> {op.out_shape}"
                     + (f" stride {op.stride}" if op.stride > 1 else "")
                     + (" + ReLU" if op.relu else "") + f"  [{op.qin} -> {op.qout}]"
                     for op in net.ops)
    parts = [f"/* {prefix}: generated by favbot_rl.export_c -- do not edit.\n"
             f" * Input {net.input_kind} {net.input_shape}, row-major. Layers [int8-path codes]:"
             f"\n{desc}\n * {prefix}_predict: float32. {prefix}_predict_q8: int8 weights, "
             f"8-bit activations,\n * int32 accumulators. Not reentrant (static buffers).\n */\n"
             f"#ifndef {guard}\n#define {guard}\n\n#include <math.h>\n#include <stddef.h>\n"
             f"#include <stdint.h>\n", _KERNELS.replace("PFX_", prefix + "_")]
    for op in (op for op in net.ops if op.kind in _LINEAR):
        n = f"{prefix}_{op.name}"
        parts += [_array("float", f"{n}_w_f32", op.w), _array("float", f"{n}_b_f32", op.b),
                  _array("int8_t", f"{n}_w_q8", op.wq), _array("int32_t", f"{n}_b_q8", op.bq),
                  _array("float", f"{n}_m_q8", op.m)]
    parts += [_predict(net, prefix, q8, softmax) for q8 in (False, True)]
    return "\n".join(parts) + f"\n#endif /* {guard} */\n"


def export_network(layers: Sequence[Layer], params: Any, input_shape: Sequence[int],
                   calib: np.ndarray, prefix: str, input_kind: str = "u8",
                   softmax: bool = True, path: str | Path | None = None) -> str:
    """Build, quantise and emit; write ``path`` atomically if given; return the text."""
    net = build_network(layers, params, input_shape, calib, input_kind)
    text = emit_header(net, prefix, softmax)
    if path is not None:
        atomic_write_text(path, text)
    return text


def export_cnn(params: Any, path: str | Path | None = None, calib: np.ndarray | None = None,
               prefix: str = "favbot_cnn") -> str:
    """The paper's LeNet (module, state dict or safetensors path) as one C header.

    ``calib``: uint8 frames (N, 30, 40) setting the activation scales, mostly from the
    training distribution. Default: 1000 ``vision.synth.generate`` frames (seed 12345) and
    50 uniform-noise frames, which keep glare/noise-like inputs from saturating.
    """
    if calib is None:
        from favbot_rl.vision.synth import generate
        noise = np.random.default_rng(12345).integers(0, 256, (50, 30, 40), dtype=np.uint8)
        calib = np.concatenate([generate(1000, seed=12345, workers=1)[0], noise])
    return export_network(LENET_LAYERS, params, LENET_INPUT_SHAPE, calib, prefix, "u8",
                          True, path)


#: Estimated Thumb-2 code bytes (-Os): one entry point's kernels, one kernel call, and
#: libm's expf + floorf; plus a stack allowance. Data sizes are read off the header.
_CODE_BYTES, _CALL_BYTES, _LIBM_BYTES, _STACK_BYTES = {"f32": 1200, "q8": 1500}, 24, 1024, 96


def footprint(header: str) -> dict[str, Any]:
    """Flash / RAM per entry point ("f32", "q8") and for "both", against the nRF52840.

    flash = weight arrays + code estimate (+ libm once); ram = the two static buffers +
    the stack allowance (logits, locals). Fractions are of 1 MB flash / 256 KB RAM.
    """
    arrays = re.findall(r"static const (float|int8_t|int32_t) \w+_(f32|q8)\[(\d+)\]", header)
    buffers = re.findall(r"static (float|uint8_t) \w+_buf\d_(f32|q8)\[(\d+)\];", header)
    calls = len(re.findall(r"^    \w+_(?:conv2d|dense|maxpool2|relu)_f32\(", header, re.M))
    size = {"float": 4, "int8_t": 1, "uint8_t": 1, "int32_t": 4}
    out: dict[str, Any] = {"flash_limit_bytes": NRF52840_FLASH_BYTES,
                           "ram_limit_bytes": NRF52840_RAM_BYTES}
    for path in ("f32", "q8"):
        weights = sum(size[t] * int(n) for t, p, n in arrays if p == path)
        code = _CODE_BYTES[path] + _CALL_BYTES * calls
        ram = sum(size[t] * int(n) for t, p, n in buffers if p == path) + _STACK_BYTES
        out[path] = {"weights_bytes": weights, "code_bytes_est": code,
                     "flash_bytes": weights + code + _LIBM_BYTES, "ram_bytes": ram}
    out["both"] = {k: out["f32"][k] + out["q8"][k] for k in ("flash_bytes", "ram_bytes")}
    out["both"]["flash_bytes"] -= _LIBM_BYTES                       # libm is linked once
    for entry in ("f32", "q8", "both"):
        out[entry]["flash_fraction"] = out[entry]["flash_bytes"] / NRF52840_FLASH_BYTES
        out[entry]["ram_fraction"] = out[entry]["ram_bytes"] / NRF52840_RAM_BYTES
    return out
