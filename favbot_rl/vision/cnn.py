"""The paper's LeNet-like star classifier in torch, its training, and safetensors I/O.

Architecture (paper Sec. IV, Keras semantics): Conv2D 6@3x3 ReLU (valid) -> MaxPool 2 ->
Conv2D 4@3x3 (valid) -> MaxPool 2 -> Flatten -> Dense 6 ReLU -> Dense 4 softmax.

The paper names ReLU for the first convolution and the first dense layer only; its second
Conv2D is given no activation, and a Keras ``Conv2D`` without ``activation=`` is linear.
We follow the text: ``conv2`` is linear (the max-pool after it still makes the block
non-linear). Weights are initialised as Keras does (Glorot-uniform kernels, zero biases)
and Adam uses Keras' defaults (lr 1e-3, betas 0.9/0.999, eps 1e-7).

Input: float32 ``image / 255`` of shape (N, 1, 30, 40). Spatial sizes:
30x40 -> 28x38 -> 14x19 -> 12x17 -> 6x8, and 4 * 6 * 8 = 192 features, flattened in torch
(C, H, W) order. ``forward`` returns logits; ``predict`` the softmax probabilities.
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from favbot_rl.config import DATA_ROOT
from favbot_rl.io import atomic_write

HEIGHT, WIDTH, NUM_CLASSES = 30, 40, 4
SHIPPED = DATA_ROOT / "cnn" / "lenet.safetensors"


class LeNet(nn.Module):
    """The paper's 1,466-parameter network; ``forward(x (N,1,30,40)) -> logits (N,4)``."""

    def __init__(self) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(1, 6, 3)
        self.conv2 = nn.Conv2d(6, 4, 3)
        self.fc1 = nn.Linear(192, 6)
        self.fc2 = nn.Linear(6, 4)
        for layer in (self.conv1, self.conv2, self.fc1, self.fc2):
            nn.init.xavier_uniform_(layer.weight)       # Keras glorot_uniform
            nn.init.zeros_(layer.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.max_pool2d(F.relu(self.conv1(x)), 2)      # (N, 6, 14, 19)
        x = F.max_pool2d(self.conv2(x), 2)               # (N, 4, 6, 8), floor mode
        x = torch.flatten(x.contiguous(), 1)             # (N, 192) in C, H, W order
        return self.fc2(F.relu(self.fc1(x)))

    @torch.no_grad()
    def predict(self, x: torch.Tensor) -> torch.Tensor:
        """Softmax class probabilities (N, 4) (the paper's output layer)."""
        return torch.softmax(self.forward(x), dim=1)


def to_input(images: np.ndarray) -> torch.Tensor:
    """uint8 frames (N, 30, 40) -> float32 tensor (N, 1, 30, 40) scaled to [0, 1]."""
    images = np.asarray(images)
    if images.ndim != 3 or images.shape[1:] != (HEIGHT, WIDTH):
        raise ValueError(f"expected frames of shape (N, {HEIGHT}, {WIDTH}), got {images.shape}")
    return torch.from_numpy(images.astype(np.float32) / 255.0).unsqueeze(1)


def _autocast(bf16: bool):
    if bf16:
        return torch.autocast("cpu", dtype=torch.bfloat16)
    return contextlib.nullcontext()


@torch.no_grad()
def evaluate(model: LeNet, images: np.ndarray, labels: np.ndarray,
             batch_size: int = 4096) -> float:
    """Top-1 accuracy of ``model`` (fp32) on uint8 frames."""
    model.eval()
    x = to_input(images)
    y = torch.as_tensor(np.asarray(labels), dtype=torch.int64)
    correct = 0
    for s in range(0, len(x), batch_size):
        correct += int((model(x[s:s + batch_size]).argmax(1) == y[s:s + batch_size]).sum())
    return correct / max(len(x), 1)


@torch.no_grad()
def predict_classes(model: LeNet, images: np.ndarray, batch_size: int = 4096) -> np.ndarray:
    """Arg-max classes (int64 (N,)) for uint8 frames."""
    model.eval()
    x = to_input(images)
    return np.concatenate([model(x[s:s + batch_size]).argmax(1).numpy()
                           for s in range(0, len(x), batch_size)] or [np.zeros(0, np.int64)])


def _check_positive(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def train(images: np.ndarray, labels: np.ndarray, epochs: int = 20, batch_size: int = 64,
          seed: int = 0, lr: float = 1e-3, val_images: np.ndarray | None = None,
          val_labels: np.ndarray | None = None, bf16: bool = True, threads: int | None = 1,
          log=None) -> tuple[LeNet, dict]:
    """Train a fresh ``LeNet`` as the paper did: Adam, cross-entropy on logits (= Keras
    sparse categorical cross-entropy after softmax), mini-batches reshuffled each epoch.

    Seeded and deterministic for a given (data, seed, bf16, threads). ``bf16`` runs the
    forward/backward under CPU bf16 autocast (master weights and Adam stay fp32), which
    CPUs with AMX run faster (``benchmarks/vision_bench.py``); evaluation is always fp32. Returns the model (eval
    mode) and a history dict: per-epoch ``loss``, ``train_accuracy``, ``val_accuracy``
    (when validation data is given) and ``train_seconds``.
    """
    epochs = _check_positive("epochs", epochs)
    batch_size = _check_positive("batch_size", batch_size)
    images, labels = np.asarray(images), np.asarray(labels)
    if len(images) != len(labels) or len(images) == 0:
        raise ValueError(f"need as many labels as images (> 0), got {len(images)} and {len(labels)}")
    if labels.min() < 0 or labels.max() >= NUM_CLASSES:
        raise ValueError(f"labels must lie in 0..{NUM_CLASSES - 1}, got {labels.min()}..{labels.max()}")
    old_threads = torch.get_num_threads()
    if threads:
        torch.set_num_threads(threads)
    torch.manual_seed(seed)
    gen = torch.Generator().manual_seed(seed)
    det = torch.are_deterministic_algorithms_enabled()
    torch.use_deterministic_algorithms(True)
    try:
        model = LeNet()
        opt = torch.optim.Adam(model.parameters(), lr=lr, eps=1e-7)
        x = to_input(images).contiguous(memory_format=torch.channels_last)
        y = torch.as_tensor(labels, dtype=torch.int64)
        n = len(x)
        hist: dict = {"loss": [], "train_accuracy": []}
        if val_images is not None:
            hist["val_accuracy"] = []
        t0 = time.perf_counter()
        for epoch in range(epochs):
            model.train()
            perm = torch.randperm(n, generator=gen)
            xs, ys = x[perm], y[perm]          # one gather per epoch, then contiguous slices
            loss_sum = torch.zeros(())
            correct = torch.zeros((), dtype=torch.int64)
            for s in range(0, n, batch_size):
                xb, yb = xs[s:s + batch_size], ys[s:s + batch_size]
                with _autocast(bf16):
                    out = model(xb)
                    loss = F.cross_entropy(out.float(), yb)
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()
                with torch.no_grad():
                    loss_sum += loss.detach() * len(yb)
                    correct += (out.argmax(1) == yb).sum()
            hist["loss"].append(float(loss_sum) / n)
            hist["train_accuracy"].append(int(correct) / n)
            if val_images is not None:
                hist["val_accuracy"].append(evaluate(model, val_images, val_labels))
            if log is not None:
                msg = f"epoch {epoch + 1}/{epochs} loss {hist['loss'][-1]:.4f} " \
                      f"acc {hist['train_accuracy'][-1]:.4f}"
                if val_images is not None:
                    msg += f" val {hist['val_accuracy'][-1]:.4f}"
                log(msg + f" ({time.perf_counter() - t0:.1f} s)")
        hist["train_seconds"] = time.perf_counter() - t0
    finally:
        torch.use_deterministic_algorithms(det)
        torch.set_num_threads(old_threads)
    model.eval()
    return model, hist


def save_weights(model: LeNet, path: str | Path) -> Path:
    """Write the state dict as safetensors (fp32, contiguous), atomically."""
    from safetensors.torch import save_file

    tensors = {k: v.detach().float().contiguous().clone() for k, v in model.state_dict().items()}
    return atomic_write(path, lambda tmp: save_file(tensors, tmp, metadata={"format": "pt",
                                                                           "model": "LeNet"}))


def load_weights(path: str | Path) -> LeNet:
    """A ``LeNet`` (eval mode) from a safetensors file written by ``save_weights``."""
    from safetensors.torch import load_file

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no CNN weights at {path}")
    model = LeNet()
    model.load_state_dict(load_file(str(path)), strict=True)
    return model.eval()


def load_shipped() -> LeNet:
    """The trained weights shipped with the package (``favbot_rl/data/cnn``)."""
    return load_weights(SHIPPED)
