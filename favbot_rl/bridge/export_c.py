"""Export small feed-forward networks to ONE self-contained C99 header (float32 + int8).

A tuple of layer specs (``Conv2d`` valid, any stride, ``MaxPool2`` floor mode, ``ReLU``,
``Flatten`` in torch (C, H, W) order, ``Dense``) and a torch state dict give a header with
generic kernels (shapes are arguments), the weights, static buffers, and two entry points
returning the arg-max class: ``<p>_predict`` (float32) and ``<p>_predict_q8``: int8
weights (symmetric, per output channel), 8-bit activation codes with per-channel scales
calibrated on sample inputs (uint8 for input frames, used as they are, and after a fused
ReLU; int8 otherwise), int32 biases and accumulators, requantised by one float multiplier
per channel (the nRF52840's Cortex-M4F has an FPU) rounding half up; the last layer is
dequantised to float logits. Mixed precision: the last Dense layers can be marked
``precision="f32"``: on the int8 path they run on float32 weights (the float path's arrays,
shared) and float activations, fed by the int8 Dense before them dequantising its int32
accumulator (not requantised). ``build_network(bias_correction=True)`` shifts each layer's
bias by its mean output error on the calibration inputs (free at run time). Inputs:
``"u8"`` frames (the float net sees ``value / 255``) or ``"f32"`` vectors (a policy's
observation). ``forward(net, x, q8)`` mirrors the C code in numpy (the int8 layers
bit-exactly, float ones to float32 rounding, up to ``expf``). ``export_policy`` is one more
layer tuple through ``build_network``. A program pays only for the entry point it calls:
unused static inline code, and the data only it uses, are dropped by the compiler.
"""

from __future__ import annotations

import dataclasses
import functools
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from favbot_rl.bridge import c_runtime as _rt
from favbot_rl.io import atomic_write_text

#: the C side (kernels, footprint) lives in export_c_runtime; re-exported here
NRF52840_FLASH_BYTES, NRF52840_RAM_BYTES = _rt.NRF52840_FLASH_BYTES, _rt.NRF52840_RAM_BYTES
_LIBM_BYTES, _STACK_BYTES, footprint = _rt._LIBM_BYTES, _rt._STACK_BYTES, _rt.footprint


# LAYER SPECS
@dataclasses.dataclass(frozen=True)
class Layer:
    """"conv" (valid, ``stride``; weight (OC, IC, K, K)), "dense" (weight (OUT, IN) as
    torch.nn.Linear), "pool" (2x2 max, stride 2, floor), "relu" (fused into a directly
    preceding conv/dense), "flatten" ((C, H, W) -> C*H*W, torch order; free in C).
    ``name``: the state-dict prefix of a conv/dense layer's ``weight`` and ``bias``.
    ``precision``: on the int8 path, "q8" (int8) or "f32" (float32; the last Dense layers)."""

    kind: str
    name: str = ""
    stride: int = 1                 # conv only
    precision: str = "q8"           # conv/dense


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
    precision: str = "q8"           # on the int8 path: "q8" or "f32" (float weights, input)
    w: np.ndarray | None = None     # float32 weights, torch layout
    b: np.ndarray | None = None     # float32 bias
    wq: np.ndarray | None = None    # int8 weights acting on the input codes, scale ws[o]
    bq: np.ndarray | None = None    # int32 bias, scale ws[o] (float32 bias if "f32")
    m: np.ndarray | None = None     # float32 ws[o] / output code scale[o] (ws[o]: float out)
    qin: str = "s8"                 # int8-path type of the input: "u8", "s8" or "f32"
    qout: str = "s8"                # of the output ("u8" after a fused ReLU; last: logits)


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
            ops.append(Op(kind, layer.name, shape, out, stride=s, w=w, b=b,
                          precision=getattr(layer, "precision", "q8")))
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
    lin = [op for op in ops if op.kind in _LINEAR]
    n8 = sum(op.precision == "q8" for op in lin)
    if any(op.precision not in ("q8", "f32") for op in lin) or n8 == 0 \
            or any(op.precision != "q8" for op in lin[:n8]) \
            or (n8 < len(lin) and lin[n8 - 1].kind != "dense"):
        raise ValueError("precision must be 'q8' or 'f32', and 'f32' only on the last linear "
                         "layers after an int8 Dense (it hands them float32 activations)")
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


def _input(net: Network, x: np.ndarray, q8: bool) -> np.ndarray:
    """The first kernel's input as (exact) float64: the int8 path's codes, or float32."""
    x = np.asarray(x)
    if q8 and net.input_kind == "f32":
        x = _sat(x.astype(np.float32) * np.float32(1.0 / net.in_scale), "s8")
    elif not q8 and net.input_kind == "u8":
        x = x.astype(np.float32) / np.float32(255.0)
    return x.astype(np.float32).astype(np.float64).reshape(len(x), *net.input_shape)


def _apply(op: Op, h: np.ndarray, q8: bool, last: bool) -> np.ndarray:
    """One op; on the int8 path an int8 op's codes (or float output) as float64."""
    if op.kind not in _LINEAR:
        return _shape_op(op, h)
    if q8 and op.precision == "q8":   # int32 accumulator -> float32, times the multiplier
        y = (_linear(op, h, op.wq) + _per_channel(op, op.bq)).astype(np.float32) \
            * _per_channel(op, op.m)
        if last:
            return y
        if op.qout == "f32":    # dequantised for float layers, ReLU in float
            return np.maximum(y, 0).astype(np.float64) if op.relu else y.astype(np.float64)
        return _sat(y, op.qout).astype(np.float64)
    h = _linear(op, h, op.w) + _per_channel(op, op.bq if q8 else op.b)
    return np.maximum(h, 0) if op.relu else h


def forward(net: Network, x: np.ndarray, q8: bool = False) -> np.ndarray:
    """Logits (N, out): float path (float64 arithmetic), or the int8 path as in C."""
    h = _input(net, x, q8)
    for i, op in enumerate(net.ops):
        h = _apply(op, h, q8, i == len(net.ops) - 1)
    return h.astype(np.float32)


def build_network(layers: Sequence[Layer], params: Any, input_shape: Sequence[int],
                  calib: np.ndarray, input_kind: str = "u8",
                  bias_correction: bool = False) -> Network:
    """Resolve shapes and quantise; ``calib``: sample inputs (N, *input_shape) for scales.

    Code scales are per channel: a linear op's multipliers are per output channel, so each
    output channel gets its own scale (peak over ``calib`` / 255 or 127), folded into the
    next linear op's weights (ReLU and max-pool commute with positive channel scales).
    ``bias_correction``: layer by layer, each linear op's int8-path bias is shifted by the
    mean (over ``calib``, per channel) of its pre-activation error against the float net,
    given the int8 path's own inputs, so upstream errors' mean is removed too. Ops with
    precision "f32" keep the float weights; their int8-path bias is float32.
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
    hf, hq, n_ops = _input(net, calib, False), _input(net, calib, True), len(net.ops)
    lin = [op for op in net.ops if op.kind in _LINEAR]
    to_f32 = next((a for a, b in zip(lin, lin[1:]) if b.precision == "f32" != a.precision), None)
    for i, op in enumerate(net.ops):
        op.qin = op.qout = q
        if op.kind == "flatten":
            scale = np.repeat(scale, int(np.prod(op.in_shape[1:])))
        pre = _linear(op, hf, op.w) + _per_channel(op, op.b) if op.kind in _LINEAR else None
        err = functools.partial(np.mean, axis=tuple(k for k in range(hf.ndim) if k != 1))
        if op.kind in _LINEAR and op.precision == "f32":     # float32 bias on the int8 path
            op.bq = (op.b - (err(_linear(op, hq, op.w) + _per_channel(op, op.b) - pre)
                             if bias_correction else 0.0)).astype(np.float32)
        elif op.kind in _LINEAR:
            w = op.w * scale.reshape(1, -1, *[1] * (op.w.ndim - 2))   # weights on the codes
            ws = np.abs(w.reshape(len(w), -1)).max(axis=1) / 127
            ws[ws == 0] = 1.0
            op.wq = np.clip(np.round(w / ws.reshape(-1, *[1] * (w.ndim - 1))), -127, 127)
            op.wq, bq = op.wq.astype(np.int8), np.round(op.b / ws)
            if bias_correction:
                y = (_linear(op, hq, op.wq) + _per_channel(op, bq)) * _per_channel(op, ws)
                bq -= np.round(err(y - pre) / ws)
            if np.abs(bq).max() + 255 * 127 * op.w[0].size >= 2 ** 31:
                raise ValueError(f"{op.name}: its int32 accumulator could overflow")
            op.bq, op.qout = bq.astype(np.int32), "f32" if op is to_f32 else \
                "u8" if op.relu else "s8"
            act = np.maximum(pre, 0) if op.relu else pre
            peak = np.abs(act).max(axis=tuple(k for k in range(act.ndim) if k != 1))
            scale = np.where(peak > 0, peak, peak.max() or 1.0) / _RANGE.get(op.qout, (0, 1))[1]
            op.m = (ws / (1.0 if i == n_ops - 1 or op.qout == "f32" else scale)).astype(np.float32)
        q = op.qout
        hf = _apply(op, hf, False, False) if pre is None else np.maximum(pre, 0) if op.relu \
            else pre
        hq = _apply(op, hq, True, i == n_ops - 1)
    return net


# C EMISSION


def _array(ctype: str, name: str, values: np.ndarray) -> str:
    flat = np.asarray(values).ravel()
    items = [str(int(v)) for v in flat] if ctype != "float" else [  # C float literals
        (t if any(ch in t for ch in ".e") else t + ".0") + "f"
        for t in (f"{v:.9g}" for v in flat.astype(np.float32).tolist())]
    rows = ",\n    ".join(", ".join(items[i:i + 10]) for i in range(0, len(items), 10))
    return f"static const {ctype} {name}[{len(flat)}] = {{\n    {rows}\n}};\n"


def _schedule(net: Network, q8: bool) -> tuple[list[tuple[Op, int, int]], list[int]]:
    """Kernel calls ``(op, src, dst)`` on ping-pong buffers 0/1 (the path's type) and 2/3
    (float, for the int8 path's float layers), -1: the caller's input, -2: the logits, and
    the four buffer sizes. The int8 path reads uint8 frames in place; ReLU runs in place;
    Flatten, and ReLU of uint8 codes, need no call."""
    cur = -1 if q8 and net.input_kind == "u8" else 0
    sizes, steps = [0 if cur else int(np.prod(net.input_shape)), 0, 0, 0], []
    for k, op in enumerate(net.ops):
        if op.kind in ("flatten", "relu"):
            steps += [(op, cur, cur)] if op.kind == "relu" and not (q8 and op.qin == "u8") else []
            continue
        bank = 2 if q8 and op.qout == "f32" else 0
        dst = -2 if k == len(net.ops) - 1 else bank + (1 - cur % 2) if cur // 2 == bank // 2 \
            else bank
        steps.append((op, cur, dst))
        if dst >= 0:
            sizes[dst] = max(sizes[dst], int(np.prod(op.out_shape)))
        if q8 and op.precision == "q8" and op.qout == "f32" and op.relu:   # ReLU in float
            steps.append((Op("relu", op.name, op.out_shape, op.out_shape, qin="f32"), dst, dst))
        cur = dst
    return steps, [max(n, 1) for n in sizes[:2]] + sizes[2:]


def _predict(net: Network, p: str, q8: bool, softmax: bool) -> str:
    steps, size = _schedule(net, q8)
    suf, t = ("q8", "uint8_t") if q8 else ("f32", "float")
    n_out, n_in = net.ops[-1].out_shape[0], int(np.prod(net.input_shape))
    bufs = [f"{p}_buf{i}_{suf}" for i in range(4)]

    def ref(i: int, q: str) -> str:   # a buffer, as the code type the kernel expects
        name = {-1: "in", -2: "logits"}.get(i) or bufs[i]
        return f"((int8_t *){name})" if q8 and q == "s8" and i in (0, 1) else name

    fill = {(True, "f32"): f"(int8_t){p}_sat(in[i] * {1.0 / net.in_scale:.9g}f, -128, 127)",
            (False, "u8"): "(float)in[i] / 255.0f", (False, "f32"): "in[i]"}
    body = [f"    float logits[{n_out}];"] + (["    int i;"] if (q8, net.input_kind) in fill else [])
    body += [f"    if (in == NULL || probs == NULL) return {p.upper()}_ERR_NULL;"]
    if (q8, net.input_kind) in fill:
        body += [f"    for (i = 0; i < {n_in}; ++i) "
                 f"{ref(0, 's8')}[i] = {fill[q8, net.input_kind]};"]
    for op, src, dst in steps:
        c, n, a, z = op.in_shape, f"{p}_{op.name}", ref(src, op.qin), ref(dst, op.qout)
        kern = {"conv": "conv2d", "dense": "dense", "pool": "maxpool2"}.get(op.kind, op.kind)
        i8 = q8 and op.qin != "f32"     # the int8 kernels (suffix: input, output code type)
        kern += (f"_{op.qin}{op.qout.replace('f32', 's8')}" if op.kind in _LINEAR
                 else f"_{op.qin}") if i8 else "_f32"
        lin = [f"{n}_w_{'q8' if i8 else 'f32'}", f"{n}_b_{suf}", f"{n}_m_q8" if i8 else "NULL"]
        if op.kind == "conv":
            args = [*c, *lin, op.out_shape[0], op.w.shape[2], op.stride, int(op.relu), z]
        elif op.kind == "dense":
            out = ["NULL", "logits"] if dst == -2 else ["NULL", z] if i8 and op.qout == "f32" \
                else [z, "NULL"]
            args = [c[0], *lin, op.out_shape[0], int(op.relu), *out]
        else:
            args = [*c, z] if op.kind == "pool" else [int(np.prod(c))]
        body.append(f"    {p}_{kern}({', '.join(map(str, [a, *args]))});")
    in_t = "uint8_t" if net.input_kind == "u8" else "float"
    decl = "".join(f"static {t if i < 2 else 'float'} {bufs[i]}[{size[i]}];\n"
                   for i in range(4) if size[i])
    return (decl + f"static inline int {p}_predict{'_q8' if q8 else ''}(const {in_t} in[{n_in}], "
            f"float probs[{n_out}]) {{\n" + "\n".join(body)
            + f"\n    return {p}_finish(logits, {n_out}, {int(softmax)}, probs);\n}}\n")


def emit_header(net: Network, prefix: str, softmax: bool = True) -> str:
    """The C99 header text for ``net``; every symbol starts with ``prefix``."""
    if not re.fullmatch(r"[A-Za-z_]\w*", prefix):
        raise ValueError(f"prefix {prefix!r} is not a C identifier")
    guard = prefix.upper() + "_H"
    mixed = "" if all(op.precision == "q8" for op in net.ops) else (
        "\n * [u8 -> f32]: an int8 layer whose int32 accumulators are dequantised (x its weight"
        "\n * scale) to float32, not requantised; [f32 -> f32]: float32 weights (the _f32 arrays"
        "\n * of _predict, shared) and activations on the int8 path too.\n *")
    desc = "\n".join(f" *   {op.kind:7s} {op.name:7s} {op.in_shape} -> {op.out_shape}"
                     + (f" stride {op.stride}" if op.stride > 1 else "")
                     + (" + ReLU" if op.relu else "") + f"  [{op.qin} -> {op.qout}]"
                     for op in net.ops)
    parts = [f"/* {prefix}: generated by favbot_rl.bridge.export_c -- do not edit.\n"
             f" * Input {net.input_kind} {net.input_shape}, row-major. Layers [int8-path codes]:"
             f"\n{desc}\n * {prefix}_predict: float32. {prefix}_predict_q8: int8 weights, "
             f"8-bit activations,\n * int32 accumulators.{mixed} Not reentrant (static "
             f"buffers).\n *\n * Contract: int {prefix}_predict[_q8](in, probs): `in` (the input above) "
             f"and `probs`\n * (room for {net.ops[-1].out_shape[0]} floats, written with the "
             f"{'softmax probabilities' if softmax else 'logits'}) are both required;\n"
             f" * returns the arg-max class 0..{net.ops[-1].out_shape[0] - 1}, or {guard[:-2]}_ERR_NULL "
             f"(-1) if either pointer is NULL\n * (nothing is computed or written then).\n */\n"
             f"#ifndef {guard}\n#define {guard}\n\n#include <math.h>\n#include <stddef.h>\n"
             f"#include <stdint.h>\n\n#define {guard[:-2]}_ERR_NULL (-1)  /* a required pointer is NULL */\n",
             _rt.KERNELS.replace("PFX_", prefix + "_")]
    for op in (op for op in net.ops if op.kind in _LINEAR):
        n = f"{prefix}_{op.name}"
        parts += [_array("float", f"{n}_w_f32", op.w), _array("float", f"{n}_b_f32", op.b)]
        parts += [_array("float", f"{n}_b_q8", op.bq)] if op.precision == "f32" else [
            _array("int8_t", f"{n}_w_q8", op.wq), _array("int32_t", f"{n}_b_q8", op.bq),
            _array("float", f"{n}_m_q8", op.m)]
    parts += [_predict(net, prefix, q8, softmax) for q8 in (False, True)]
    return "\n".join(parts) + f"\n#endif /* {guard} */\n"


def export_network(layers: Sequence[Layer], params: Any, input_shape: Sequence[int],
                   calib: np.ndarray, prefix: str, input_kind: str = "u8",
                   softmax: bool = True, path: str | Path | None = None,
                   bias_correction: bool = False) -> str:
    """Build, quantise and emit; write ``path`` atomically if given; return the text."""
    net = build_network(layers, params, input_shape, calib, input_kind, bias_correction)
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
