"""C export: the header compiles alone, and the compiled C agrees with torch and numpy."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import torch
import torch.nn.functional as F
from torch import nn

from favbot_rl.bridge import export_c as E

CC = shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc/gcc) on PATH")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2"]
SHIPPED = Path(E.__file__).parent / "data" / "cnn" / "lenet.safetensors"

from favbot_rl.vision.cnn import LeNet


def frames(n, seed):
    """Structured uint8 (n, 30, 40) frames: dim background with gradient and noise, a bright
    star-like blob (label = column third of its centre) or none (label 3)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:30, 0:40].astype(np.float64)
    imgs, labels = np.empty((n, 30, 40), np.uint8), np.full(n, 3)
    for i in range(n):
        img = rng.uniform(20, 90) + rng.uniform(-1, 1) * xx + rng.uniform(-1, 1) * yy
        if rng.random() < 0.75:
            cx, cy, r = rng.uniform(1, 39), rng.uniform(5, 25), rng.uniform(3, 7)
            ang = np.arctan2(yy - cy, xx - cx) * 5 + rng.uniform(0, 6.3)
            blob = np.hypot(xx - cx, yy - cy) < r * (0.7 + 0.3 * np.cos(ang))
            img = np.where(blob, rng.uniform(170, 250), img)
            labels[i] = int(cx * 3 // 40)
        imgs[i] = np.clip(img + rng.normal(0, rng.uniform(1, 10), img.shape), 0, 255)
    return imgs, labels


def random_frames(n, seed):
    return np.random.default_rng(seed).integers(0, 256, (n, 30, 40), dtype=np.uint8)


def torch_probs(model, imgs):
    with torch.no_grad():
        x = torch.from_numpy(imgs.astype(np.float32) / 255.0).unsqueeze(1)
        return torch.softmax(model(x), dim=1).numpy()


@pytest.fixture(scope="module")
def trained():
    """The shipped CNN if there is one, else a LeNet trained here (~1 s, one thread)."""
    if SHIPPED.exists():
        from favbot_rl.vision.cnn import load_shipped
        return load_shipped().eval(), "shipped"
    threads = torch.get_num_threads()
    torch.set_num_threads(1)           # tiny batches: threads only contend on a shared box
    try:
        torch.manual_seed(0)
        model, (x, y) = LeNet(), frames(2000, seed=1)
        x = torch.from_numpy(x.astype(np.float32) / 255.0).unsqueeze(1)
        y = torch.from_numpy(y)
        opt = torch.optim.Adam(model.parameters(), lr=1e-2)
        gen = torch.Generator().manual_seed(0)
        for _ in range(3):
            for idx in torch.randperm(len(x), generator=gen).split(32):
                opt.zero_grad()
                F.cross_entropy(model(x[idx]), y[idx]).backward()
                opt.step()
    finally:
        torch.set_num_threads(threads)
    return model.eval(), "trained in test"


def run_c(tmp_path, header, prefix, inputs, n_out, in_ctype="uint8_t", uses=("f32", "q8")):
    """Compile a driver including only ``header``; return per path (classes, probs)."""
    (tmp_path / f"{prefix}.h").write_text(header)
    n_in = int(np.prod(inputs.shape[1:]))
    calls = "".join(
        f"        c = {prefix}_predict{'_q8' if u == 'q8' else ''}(in, p);\n"
        f"        fwrite(&c, sizeof c, 1, fo); fwrite(p, sizeof p[0], {n_out}, fo);\n"
        for u in uses)
    (tmp_path / "main.c").write_text(
        f'#include <stdio.h>\n#include "{prefix}.h"\n'
        f"int main(int argc, char **argv) {{\n"
        f"    FILE *fi, *fo;\n    {in_ctype} in[{n_in}];\n    float p[{n_out}];\n"
        f"    int32_t c;\n    if (argc != 3) return 2;\n"
        f'    fi = fopen(argv[1], "rb"); fo = fopen(argv[2], "wb");\n'
        f"    if (!fi || !fo) return 3;\n"
        f"    while (fread(in, sizeof in[0], {n_in}, fi) == {n_in}) {{\n{calls}    }}\n"
        f"    fclose(fi); fclose(fo);\n    return 0;\n}}\n")
    exe = tmp_path / "driver"
    res = subprocess.run([CC, *FLAGS, "main.c", "-o", str(exe), "-lm"], cwd=tmp_path,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    inputs.tofile(tmp_path / "in.bin")
    subprocess.run([str(exe), "in.bin", "out.bin"], cwd=tmp_path, check=True)
    raw = np.fromfile(tmp_path / "out.bin", np.float32).reshape(len(inputs), len(uses),
                                                                 1 + n_out)
    classes = raw[:, :, 0].copy().view(np.int32)
    return {u: (classes[:, k], raw[:, k, 1:]) for k, u in enumerate(uses)}


def softmax(z):
    e = np.exp(z - z.max(axis=1, keepdims=True))
    return e / e.sum(axis=1, keepdims=True)


@needs_cc
@pytest.mark.parametrize("uses", [("f32", "q8"), ("f32",), ("q8",), ()])
def test_header_compiles_alone(tmp_path, uses):
    """-std=c99 -Wall -Werror (and -Wextra -pedantic), whichever entry points are used."""
    header = E.export_cnn(LeNet(), calib=frames(64, 5)[0])
    (tmp_path / "favbot_cnn.h").write_text(header)
    body = "".join(f"    c += favbot_cnn_predict{'_q8' if u == 'q8' else ''}(img, p);\n"
                   for u in uses)
    (tmp_path / "t.c").write_text('#include "favbot_cnn.h"\nint main(void) {\n'
                                  "    uint8_t img[30 * 40] = {0};\n    float p[4];\n"
                                  f"    int c = 0;\n    (void)img; (void)p;\n{body}"
                                  "    return c;\n}\n")
    for flags in (["-std=c99", "-Wall", "-Werror"], FLAGS):
        res = subprocess.run([CC, *flags, "t.c", "-o", "t", "-lm"], cwd=tmp_path,
                             capture_output=True, text=True)
        assert res.returncode == 0, res.stderr


@needs_cc
def test_lenet_c_agrees_with_torch(tmp_path, trained):
    model, origin = trained
    calib = np.concatenate([frames(500, seed=2)[0], random_frames(25, seed=9)])
    net = E.build_network(E.LENET_LAYERS, model, E.LENET_INPUT_SHAPE, calib)
    header = E.emit_header(net, "favbot_cnn")
    assert header == E.export_cnn(model, calib=calib)
    structured, labels = frames(1500, seed=3)
    imgs = np.concatenate([structured, random_frames(300, 4),
                           np.zeros((1, 30, 40), np.uint8), np.full((1, 30, 40), 255, np.uint8)])
    out = run_c(tmp_path, header, "favbot_cnn", imgs, 4)
    ref = torch_probs(model, imgs)

    cls, probs = out["f32"]                                    # float path == torch
    assert np.abs(probs - ref).max() < 1e-4
    assert (cls == ref.argmax(1)).mean() == 1.0
    accuracy = (ref[:1500].argmax(1) == labels).mean()
    assert origin == "shipped" or accuracy > 0.8, accuracy     # the model really is trained

    cls_q, probs_q = out["q8"]                                 # int8 C == its numpy mirror
    mirror = softmax(E.forward(net, imgs, q8=True).astype(np.float64))
    assert np.abs(probs_q - mirror).max() < 1e-5
    assert (cls_q == mirror.argmax(1)).all()
    agreement = (cls_q == ref.argmax(1)).mean()                # int8 class == torch class
    assert agreement >= 0.99, agreement
    assert (cls_q[:1500] == ref[:1500].argmax(1)).mean() >= 0.99
    print("int8 prob diff mean", np.abs(probs_q - ref).mean(), "max", np.abs(probs_q - ref).max())
    assert np.abs(probs_q - ref).mean() < 0.02                 # and probabilities are close on average


class Generic(nn.Module):
    """Exercises what LeNet does not: f32 input, C > 1, odd pooling, standalone ReLU."""

    def __init__(self):
        super().__init__()
        self.c, self.d1, self.d2 = nn.Conv2d(2, 3, 2), nn.Linear(3 * 4 * 5, 7), nn.Linear(7, 5)

    def forward(self, x):                                      # x (N, 2, 9, 11)
        x = F.relu(F.max_pool2d(self.c(x), 2))                 # (N, 3, 4, 5)
        return self.d2(F.relu(self.d1(torch.flatten(x, 1))))


GENERIC_LAYERS = (E.Conv2d("c"), E.MaxPool2(), E.ReLU(), E.Flatten(), E.Dense("d1"), E.ReLU(),
                  E.Dense("d2"))


@needs_cc
def test_generic_network_f32_input(tmp_path):
    torch.manual_seed(1)
    model = Generic().eval()
    rng = np.random.default_rng(0)
    calib = rng.normal(0, 2, (400, 2, 9, 11)).astype(np.float32)
    x = rng.normal(0, 2, (500, 2, 9, 11)).astype(np.float32)
    net = E.build_network(GENERIC_LAYERS, model.state_dict(), (2, 9, 11), calib, "f32")
    assert [op.kind for op in net.ops] == ["conv", "pool", "relu", "flatten", "dense", "dense"]
    header = E.emit_header(net, "pol", softmax=False)
    out = run_c(tmp_path, header, "pol", x, 5, in_ctype="float")
    with torch.no_grad():
        ref = model(torch.from_numpy(x)).numpy()
    np.testing.assert_allclose(E.forward(net, x), ref, atol=1e-5)
    cls, logits = out["f32"]
    assert np.abs(logits - ref).max() < 1e-4 and (cls == ref.argmax(1)).all()
    cls_q, logits_q = out["q8"]
    mirror = E.forward(net, x, q8=True)
    assert np.abs(logits_q - mirror).max() <= 1e-6 * max(1.0, np.abs(mirror).max())
    assert (cls_q == mirror.argmax(1)).all()
    assert np.abs(logits_q - ref).mean() < 0.01 * np.abs(ref).max()  # int8 is near float
    assert np.corrcoef(logits_q.ravel(), ref.ravel())[0, 1] > 0.999
    assert (cls_q == ref.argmax(1)).mean() > 0.95


@needs_cc
def test_strided_conv_matches_torch(tmp_path):
    """Conv2d(stride=s): the numpy mirror and the C kernels against torch."""
    torch.manual_seed(2)
    conv1, conv2 = nn.Conv2d(1, 3, 4, stride=2), nn.Conv2d(3, 4, 3, stride=3)
    fc = nn.Linear(4 * 4 * 6, 5)
    layers = (E.Conv2d("c1", stride=2), E.ReLU(), E.Conv2d("c2", stride=3), E.Flatten(),
              E.Dense("fc"))
    sd = {**{f"c1.{k}": v for k, v in conv1.state_dict().items()},
          **{f"c2.{k}": v for k, v in conv2.state_dict().items()},
          **{f"fc.{k}": v for k, v in fc.state_dict().items()}}
    imgs = random_frames(200, 11)
    net = E.build_network(layers, sd, (1, 30, 40), imgs)
    assert [op.out_shape for op in net.ops if op.kind == "conv"] == [(3, 14, 19), (4, 4, 6)]
    with torch.no_grad():
        x = torch.from_numpy(imgs.astype(np.float32) / 255.0).unsqueeze(1)
        ref = fc(torch.flatten(conv2(F.relu(conv1(x))), 1)).numpy()
    np.testing.assert_allclose(E.forward(net, imgs), ref, atol=1e-5)
    out = run_c(tmp_path, E.emit_header(net, "s", softmax=False), "s", imgs, 5)
    assert np.abs(out["f32"][1] - ref).max() < 1e-4
    assert np.abs(out["q8"][1] - E.forward(net, imgs, q8=True)).max() < 1e-5 * np.abs(ref).max()


def test_sources_and_errors(tmp_path):
    from safetensors.torch import save_file

    model, calib = LeNet(), frames(32, 6)[0]
    path = tmp_path / "w.safetensors"
    save_file({k: v.contiguous() for k, v in model.state_dict().items()}, str(path))
    text = E.export_cnn(model, calib=calib)
    assert E.export_cnn(path, calib=calib) == text                  # safetensors path
    assert E.export_cnn(model.state_dict(), tmp_path / "h" / "cnn.h", calib) == text
    assert (tmp_path / "h" / "cnn.h").read_text() == text           # written to a path
    assert "int favbot_cnn_predict(const uint8_t in[1200], float probs[4])" in text
    assert "int favbot_cnn_predict_q8(const uint8_t in[1200], float probs[4])" in text
    sd = model.state_dict()
    bad = {k: v for k, v in sd.items() if k != "fc1.bias"}
    with pytest.raises(ValueError, match="fc1.bias"):
        E.export_cnn(bad, calib=calib)
    with pytest.raises(ValueError, match=r"fc1: weight \(6, 190\)"):
        E.export_cnn({**sd, "fc1.weight": torch.zeros(6, 190)}, calib=calib)
    with pytest.raises(ValueError, match="finite"):
        E.export_cnn({**sd, "conv1.bias": torch.full((6,), float("nan"))}, calib=calib)
    with pytest.raises(ValueError, match="last layer must be a Dense"):
        E.build_network(E.LENET_LAYERS + (E.ReLU(),), sd, E.LENET_INPUT_SHAPE, calib)
    with pytest.raises(ValueError, match="Flatten"):
        E.build_network((E.Conv2d("conv1"), E.Dense("fc1")), sd, E.LENET_INPUT_SHAPE, calib)
    with pytest.raises(ValueError, match="calibration"):
        E.export_cnn(model, calib=np.zeros((0, 30, 40), np.uint8))
    with pytest.raises(ValueError, match="C identifier"):
        E.export_cnn(model, calib=calib, prefix="favbot-cnn")


def test_default_calibration_uses_training_distribution():
    text = E.export_cnn(LeNet())                     # calibrates on vision.synth frames
    assert "favbot_cnn_predict_q8" in text and text.count("static const int8_t") == 4


def test_footprint_lenet(tmp_path):
    fp = E.footprint(E.export_cnn(LeNet(), calib=frames(32, 7)[0]))
    n_params, n_channels = 1466, 6 + 4 + 6 + 4      # the paper's 1,466-parameter network
    assert fp["f32"]["weights_bytes"] == 4 * n_params
    assert fp["q8"]["weights_bytes"] == (n_params - n_channels) + 2 * 4 * n_channels
    act = (6 * 14 * 19, 6 * 28 * 38)                 # the two largest activations, ping-pong
    assert fp["f32"]["ram_bytes"] == 4 * sum(act) + E._STACK_BYTES
    assert fp["q8"]["ram_bytes"] == sum(act) + E._STACK_BYTES
    assert fp["both"]["ram_bytes"] == fp["f32"]["ram_bytes"] + fp["q8"]["ram_bytes"]
    for path in ("f32", "q8", "both"):
        assert 0 < fp[path]["flash_fraction"] < 0.05 and 0 < fp[path]["ram_fraction"] < 0.2
    assert fp["flash_limit_bytes"] == 1 << 20 and fp["ram_limit_bytes"] == 256 << 10


@needs_cc
def test_footprint_code_estimate_is_plausible(tmp_path):
    """The code estimate is within 3x of what this host's compiler emits at -Os."""
    header = E.export_cnn(LeNet(), calib=frames(32, 8)[0])
    fp = E.footprint(header)
    (tmp_path / "favbot_cnn.h").write_text(header)
    for suffix, path in (("", "f32"), ("_q8", "q8")):
        (tmp_path / "t.c").write_text('#include "favbot_cnn.h"\nint f(const uint8_t *i, float '
                                      f'*p) {{ return favbot_cnn_predict{suffix}(i, p); }}\n')
        subprocess.run([CC, "-std=c99", "-Os", "-c", "t.c"], cwd=tmp_path, check=True)
        sizes = subprocess.run(["size", "t.o"], cwd=tmp_path, capture_output=True, text=True)
        if sizes.returncode != 0:
            pytest.skip("no binutils `size`")
        text_bytes = int(sizes.stdout.splitlines()[1].split()[0])   # code + rodata
        code = text_bytes - fp[path]["weights_bytes"]
        estimate = fp[path]["code_bytes_est"]
        assert code / 3 < estimate < 3 * code, (path, code, estimate)


@needs_cc
def test_mixed_precision_and_bias_correction(tmp_path, trained):
    """precision="f32" on the last Dense: float32 weights (the float path's arrays, shared)
    on the int8 path, fed by the previous Dense's dequantised int32 accumulators; C == the
    numpy mirror; bias_correction zeroes the int8 path's mean logit error on ``calib``."""
    model, _ = trained
    layers = E.LENET_LAYERS[:-1] + (E.Dense("fc2", precision="f32"),)
    calib = np.concatenate([frames(500, seed=2)[0], random_frames(25, seed=9)])
    imgs = np.concatenate([frames(400, seed=3)[0], random_frames(40, 4)])
    for bc in (False, True):
        net = E.build_network(layers, model, E.LENET_INPUT_SHAPE, calib, bias_correction=bc)
        assert [(op.qin, op.qout) for op in net.ops if op.kind == "dense"] == \
            [("s8", "f32"), ("f32", "f32")] and net.ops[-1].wq is None
        header = E.emit_header(net, "mx", softmax=False)
        assert "mx_fc2_w_q8" not in header and "[f32 -> f32]" in header
        assert "mx_relu_f32(mx_buf2_q8, 6);\n    mx_dense_f32(mx_buf2_q8, 6, mx_fc2_w_f32, " \
               "mx_fc2_b_q8, NULL, 4, 0, NULL, logits);" in header
        out = run_c(tmp_path, header, "mx", imgs, 4)
        mirror = E.forward(net, imgs, q8=True)
        assert np.abs(out["q8"][1] - mirror).max() <= 1e-5 * max(1.0, np.abs(mirror).max())
        assert (out["q8"][0] == mirror.argmax(1)).all()
        assert np.abs(out["f32"][1] - E.forward(net, imgs)).max() < 1e-4
        bias = np.abs((E.forward(net, calib, True) - E.forward(net, calib)).mean(0)).max()
        assert (bias < 1e-5) == bc, bias              # f32 output layer: exact mean correction
        fp = E.footprint(header)
        assert fp["q8"]["weights_bytes"] == 54 + 216 + 1152 + 4 * (6 + 4 + 6) * 2 + 4 * 24 + 4 * 4
        assert fp["both"]["flash_bytes"] == fp["f32"]["flash_bytes"] + fp["q8"]["flash_bytes"] \
            - E._LIBM_BYTES - 4 * 24                  # fc2's float weights are stored once
        assert fp["q8"]["ram_bytes"] == 6 * 14 * 19 + 6 * 28 * 38 + 4 * 6 + E._STACK_BYTES
    torch.manual_seed(1)                              # f32 input, int8 Dense -> f32 Dense
    generic, rng = Generic().eval(), np.random.default_rng(0)
    calib = rng.normal(0, 2, (400, 2, 9, 11)).astype(np.float32)
    x = rng.normal(0, 2, (300, 2, 9, 11)).astype(np.float32)
    net = E.build_network(GENERIC_LAYERS[:-1] + (E.Dense("d2", precision="f32"),),
                          generic.state_dict(), (2, 9, 11), calib, "f32", bias_correction=True)
    out = run_c(tmp_path, E.emit_header(net, "g", softmax=False), "g", x, 5, in_ctype="float")
    mirror = E.forward(net, x, q8=True)
    assert np.abs(out["q8"][1] - mirror).max() <= 1e-5 * max(1.0, np.abs(mirror).max())
    with torch.no_grad():
        ref = generic(torch.from_numpy(x)).numpy()
    assert np.corrcoef(mirror.ravel(), ref.ravel())[0, 1] > 0.999


def test_mixed_precision_errors():
    sd, calib = LeNet().state_dict(), frames(16, 6)[0]
    bad = {"f32 not after an int8 Dense": (E.Conv2d("conv1"), E.ReLU(), E.MaxPool2(),
                                           E.Conv2d("conv2"), E.MaxPool2(), E.Flatten(),
                                           E.Dense("fc1", precision="f32"), E.ReLU(),
                                           E.Dense("fc2", precision="f32")),
           "int8 after f32": E.LENET_LAYERS[:6] + (E.Dense("fc1", precision="f32"), E.ReLU(),
                                                    E.Dense("fc2")),
           "conv": (E.Conv2d("conv1", precision="f32"),) + E.LENET_LAYERS[1:],
           "unknown": E.LENET_LAYERS[:-1] + (E.Dense("fc2", precision="f16"),)}
    for why, layers in bad.items():
        with pytest.raises(ValueError, match="precision"):
            E.build_network(layers, sd, E.LENET_INPUT_SHAPE, calib)


@needs_cc
def test_null_pointers_return_the_documented_error(tmp_path):
    """``favbot_cnn_predict(img, NULL)`` (and a NULL input) return FAVBOT_CNN_ERR_NULL, no crash;
    the header states the contract."""
    header = E.export_cnn(LeNet(), calib=frames(64, 5)[0])
    assert "are both required" in header and "FAVBOT_CNN_ERR_NULL" in header
    (tmp_path / "favbot_cnn.h").write_text(header)
    (tmp_path / "t.c").write_text(
        '#include "favbot_cnn.h"\n#include <stdio.h>\nint main(void) {\n'
        "    static uint8_t img[30 * 40];\n    float p[4];\n"
        '    printf("%d %d %d %d %d\\n", favbot_cnn_predict(img, NULL), favbot_cnn_predict_q8(img, NULL),\n'
        "           favbot_cnn_predict(NULL, p), favbot_cnn_predict_q8(NULL, p), favbot_cnn_predict(img, p));\n"
        "    return 0;\n}\n")
    res = subprocess.run([CC, *FLAGS, "t.c", "-o", "t", "-lm"], cwd=tmp_path, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    out = subprocess.run(["./t"], cwd=tmp_path, capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    vals = [int(v) for v in out.stdout.split()]
    assert vals[:4] == [-1, -1, -1, -1] and 0 <= vals[4] < 4
