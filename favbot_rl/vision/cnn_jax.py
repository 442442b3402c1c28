"""Pure-JAX twin of the torch ``LeNet`` (same weights; logits equal to fp32 rounding).

For use inside jitted, vmapped environments: ``logits(params, frames)`` takes uint8 frames
of shape (..., 30, 40) (one frame or any batch) and returns float32 (..., 4).

Params pytree (float32, torch layouts, so conversion is a plain copy)::

    {"conv1": {"kernel": (6, 1, 3, 3), "bias": (6,)},    # OIHW
     "conv2": {"kernel": (4, 6, 3, 3), "bias": (4,)},    # OIHW
     "fc1":   {"kernel": (192, 6),     "bias": (6,)},    # (in, out); in = (c, h, w) order
     "fc2":   {"kernel": (6, 4),       "bias": (4,)}}

Two implementations (``impl``), both channel-first like torch so the flatten order matches:

* ``"conv"`` (default): ``lax.conv_general_dilated`` (NCHW/OIHW).
* ``"fused"``: each 3x3 convolution as a sum of shifted slices times scalar weights (pure
  elementwise code), an independent cross-check.

Either way the batch runs as a ``lax.map`` over chunks of ``CHUNK`` frames. Measured on
this shared 2-core CPU (``benchmarks/vision_bench.py``): conv-in-a-loop ~90k frames/s from
batch 16 up, ~3x the fused variant and ~5x a top-level XLA convolution or NHWC im2col.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl import camera
from favbot_rl.config import CONFIG_ROOT, DATA_ROOT, load

HEIGHT, WIDTH, NUM_CLASSES = 30, 40, 4
CHUNK = 128   # frames per loop step of the batched forward pass


def params_from_torch(model) -> dict:
    """Convert a torch ``LeNet`` (or its state dict, torch or numpy) into the params pytree."""
    sd = model.state_dict() if hasattr(model, "state_dict") else model
    a = {k: np.asarray(v.detach().cpu().float().numpy() if hasattr(v, "detach") else v,
                       np.float32) for k, v in sd.items()}
    return {
        "conv1": {"kernel": jnp.asarray(a["conv1.weight"]), "bias": jnp.asarray(a["conv1.bias"])},
        "conv2": {"kernel": jnp.asarray(a["conv2.weight"]), "bias": jnp.asarray(a["conv2.bias"])},
        "fc1": {"kernel": jnp.asarray(a["fc1.weight"].T.copy()), "bias": jnp.asarray(a["fc1.bias"])},
        "fc2": {"kernel": jnp.asarray(a["fc2.weight"].T.copy()), "bias": jnp.asarray(a["fc2.bias"])},
    }


def load_params(path: str | Path) -> dict:
    """JAX params from a safetensors file written by ``cnn.save_weights`` (no torch needed)."""
    from safetensors.numpy import load_file

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no CNN weights at {path}")
    return params_from_torch(load_file(str(path)))


#: the shipped weights (the same file as ``favbot_rl.vision.cnn.SHIPPED``; no torch import)
SHIPPED = DATA_ROOT / "cnn" / "lenet.safetensors"


def load_shipped_params() -> dict:
    """JAX params of the weights shipped in ``favbot_rl/data/cnn/lenet.safetensors``."""
    return load_params(SHIPPED)


def _pool2(x: jnp.ndarray) -> jnp.ndarray:
    """2x2 max-pool, stride 2, floor mode, over the last two axes (strided-slice maxima)."""
    x = x[..., : x.shape[-2] // 2 * 2, : x.shape[-1] // 2 * 2]
    return jnp.maximum(jnp.maximum(x[..., 0::2, 0::2], x[..., 0::2, 1::2]),
                       jnp.maximum(x[..., 1::2, 0::2], x[..., 1::2, 1::2]))


def _conv_fused(x: jnp.ndarray, kernel: jnp.ndarray, bias: jnp.ndarray) -> jnp.ndarray:
    """Valid 3x3 convolution (N, C, H, W) * OIHW as a sum of shifted slices."""
    _, c_in, h, w = x.shape
    kh, kw = kernel.shape[2:]
    ho, wo = h - kh + 1, w - kw + 1
    acc = jnp.broadcast_to(bias[None, :, None, None], (x.shape[0], kernel.shape[0], ho, wo))
    for c in range(c_in):
        for i in range(kh):
            for j in range(kw):
                acc = acc + x[:, c, None, i:i + ho, j:j + wo] * kernel[None, :, c, i, j, None, None]
    return acc


def _conv_xla(x: jnp.ndarray, kernel: jnp.ndarray, bias: jnp.ndarray) -> jnp.ndarray:
    y = jax.lax.conv_general_dilated(x, kernel, (1, 1), "VALID",
                                     dimension_numbers=("NCHW", "OIHW", "NCHW"))
    return y + bias[None, :, None, None]


_CONVS = {"fused": _conv_fused, "conv": _conv_xla}


def _forward(params: dict, x: jnp.ndarray, conv) -> jnp.ndarray:
    """(N, 1, 30, 40) float in [0, 1] -> logits (N, 4)."""
    x = _pool2(jax.nn.relu(conv(x, params["conv1"]["kernel"], params["conv1"]["bias"])))
    x = _pool2(conv(x, params["conv2"]["kernel"], params["conv2"]["bias"]))   # linear conv2
    x = x.reshape(x.shape[0], -1)                                              # (N, 192) chw
    x = jax.nn.relu(x @ params["fc1"]["kernel"] + params["fc1"]["bias"])
    return x @ params["fc2"]["kernel"] + params["fc2"]["bias"]


@partial(jax.jit, static_argnames="impl")
def logits(params: dict, frames: jnp.ndarray, impl: str = "conv") -> jnp.ndarray:
    """Logits (..., 4) for uint8 (or 0..255 float) frames of shape (..., 30, 40)."""
    if frames.shape[-2:] != (HEIGHT, WIDTH):
        raise ValueError(f"expected frames of shape (..., {HEIGHT}, {WIDTH}), got {frames.shape}")
    if impl not in _CONVS:
        raise ValueError(f"impl must be one of {sorted(_CONVS)}, got {impl!r}")
    lead = frames.shape[:-2]
    x = frames.reshape((-1, 1, HEIGHT, WIDTH)).astype(jnp.float32) / 255.0
    n = x.shape[0]
    chunk = max(1, min(CHUNK, n))
    # Always a loop over chunks, even of one: XLA:CPU runs these convolutions faster inside
    # a loop body than as a top-level op (benchmarks/vision_bench.py), and chunks keep the
    # features in cache.
    x = jnp.pad(x, ((0, -n % chunk), (0, 0), (0, 0), (0, 0)))
    out = jax.lax.map(lambda c: _forward(params, c, _CONVS[impl]),
                      x.reshape((-1, chunk, 1, HEIGHT, WIDTH))).reshape(-1, NUM_CLASSES)[:n]
    return out.reshape(lead + (NUM_CLASSES,))


def probabilities(params: dict, frames: jnp.ndarray, impl: str = "conv") -> jnp.ndarray:
    """Softmax class probabilities (..., 4), the paper's output layer."""
    return jax.nn.softmax(logits(params, frames, impl=impl), axis=-1)


def predict_class(params: dict, frames: jnp.ndarray, impl: str = "conv") -> jnp.ndarray:
    """Arg-max class, int32 (...,): 0 left, 1 middle, 2 right, 3 no star in frame."""
    return jnp.argmax(logits(params, frames, impl=impl), axis=-1).astype(jnp.int32)


# ---------------------------------------------------------------- RENDERED EVALUATION

def camera_setup(name: str = "default"):
    """(params, static, source) of the environment camera: ``configs/camera/<name>.yaml``
    when it exists, else ``CameraConfig()``'s defaults (``source`` says which)."""

    if (CONFIG_ROOT / "camera" / f"{name}.yaml").exists():
        cfg, source = load(camera.CameraConfig, name, "camera"), f"configs/camera/{name}.yaml"
    else:
        cfg, source = camera.CameraConfig(), "CameraConfig() defaults"
    return cfg.params(), cfg.static(), source


def sample_view_poses(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Random robot poses around a star at the origin: (poses (n, 3), targets (n, 3)).

    Distance robot centre -> star log-uniform in [5, 100] cm; the star's bearing from the
    robot's heading uniform in [-60, 60] deg (85 %) or anywhere, behind included (15 %);
    the card's printed face turned towards the robot within +-40 deg.
    """
    d = np.exp(rng.uniform(np.log(5.0), np.log(100.0), n))
    phi = rng.uniform(-np.pi, np.pi, n)                      # direction star -> robot
    ahead = rng.uniform(0, 1, n) < 0.85
    off = np.where(ahead, rng.uniform(-np.pi / 3, np.pi / 3, n), rng.uniform(-np.pi, np.pi, n))
    poses = np.stack([d * np.cos(phi), d * np.sin(phi), phi + np.pi - off], 1)
    facing = phi + rng.uniform(-np.radians(40), np.radians(40), n)
    targets = np.stack([np.zeros(n), np.zeros(n), facing], 1)
    return poses.astype(np.float32), targets.astype(np.float32)


def _photometry(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """Per-frame grey levels, brightness, contrast and noise around the config's defaults
    (the episode randomisation the camera config suggests)."""
    u = lambda lo, hi: rng.uniform(lo, hi, n).astype(np.float32)  # noqa: E731
    return {"floor_level": u(0.2, 0.5), "background_level": u(0.45, 0.75),
            "card_level": u(0.75, 1.0), "star_level": u(0.0, 0.25),
            "brightness": u(-0.08, 0.08), "contrast": u(0.8, 1.2), "noise_std": u(0.01, 0.03)}


def rendered_eval_set(n: int = 5000, seed: int = 0, camera_name: str = "default",
                      randomise: bool = False, return_poses: bool = False):
    """Frames rendered by ``favbot_rl.camera`` at random poses and their true classes:
    (uint8 (n, 30, 40), int64 (n,)) [+ (poses, targets) if ``return_poses``].
    ``randomise`` also draws per-frame photometry (poses stay the same)."""

    params, static, _ = camera_setup(camera_name)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0xCA3,)))
    poses, targets = sample_view_poses(rng, n)
    seeds = rng.integers(0, 2**32, n, dtype=np.uint64).astype(np.uint32)
    light = _photometry(np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0x11,))),
                        n) if randomise else {}

    @jax.jit
    def frames_and_labels(p, t, s, lv):
        def one(a, b, c, d):
            prm = params.replace(**d)
            return camera.render(a, b, prm, c, static), camera.true_class(a, b, prm, static)
        return jax.vmap(one)(p, t, s, lv)

    frames, labels = frames_and_labels(jnp.asarray(poses), jnp.asarray(targets),
                                       jnp.asarray(seeds), {k: jnp.asarray(v) for k, v in light.items()})
    out = np.asarray(frames), np.asarray(labels).astype(np.int64)
    return out + ((poses, targets),) if return_poses else out


def rendered_accuracy(params: dict, n: int = 5000, seed: int = 0,
                      camera_name: str = "default", randomise: bool = False) -> float:
    """Accuracy of the JAX CNN on ``rendered_eval_set(n, seed, camera_name, randomise)``."""
    frames, labels = rendered_eval_set(n, seed, camera_name, randomise)
    pred = np.asarray(predict_class(params, jnp.asarray(frames)))
    return float((pred == labels).mean())
