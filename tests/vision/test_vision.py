"""Vision: synthetic generator, the paper's LeNet (torch), its JAX twin, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from favbot_rl.vision import cnn, synth

torch.set_num_threads(1)


def _scenes(cx, cy, radius, present, **over):
    """Clean, hand-placed scenes: flat grey, upright unskewed dark star, no optics."""
    n = len(cx)
    p = synth.sample_scenes(np.random.default_rng(0), n)
    f = lambda v: np.full(n, v, float)  # noqa: E731
    p.update(cx=np.asarray(cx, float), cy=np.asarray(cy, float), radius=np.asarray(radius, float),
             present=np.asarray(present, bool), card=np.zeros(n, bool), rot=f(0), squash=f(1),
             stretch_y=f(1), shear=f(0), persp=np.zeros((n, 2)), wall=f(0.8), floor=f(0.8),
             horizon=f(0), ink=f(0.1), grad=np.zeros((n, 2)), vignette=f(0), contrast=f(1),
             brightness=f(0), gamma=f(1), blur=f(0), noise=f(0), inner=f(0.382))
    p.update(over)
    return p, synth.render_scenes(p, np.random.default_rng(1))


# ---------------------------------------------------------------- SYNTHETIC DATA

def test_generate_shapes_dtypes_and_determinism():
    a, la = synth.generate(600, seed=7)
    b, lb = synth.generate(600, seed=7)
    c, lc = synth.generate(600, seed=8)
    assert a.shape == (600, 30, 40) and a.dtype == np.uint8
    assert la.shape == (600,) and la.dtype == np.int64
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(la, lb)
    assert not np.array_equal(a, c)
    assert set(np.unique(la)) == {0, 1, 2, 3}
    counts = np.bincount(la, minlength=4)
    assert counts.min() > 0.18 * 600            # balanced by construction
    assert a.std() > 20 and 0 < a.mean() < 255  # not blank


def test_generate_independent_of_worker_count():
    n = synth.CHUNK + 37                       # two chunks
    a, la = synth.generate(n, seed=3, workers=1)
    b, lb = synth.generate(n, seed=3, workers=2)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(la, lb)


@pytest.mark.parametrize("bad", [0, -5, 2.5, True])
def test_generate_rejects_bad_counts(bad):
    with pytest.raises(ValueError, match=str(bad)):
        synth.generate(bad, seed=0)


def test_label_of_thirds_and_borders():
    w, h = synth.WIDTH, synth.HEIGHT
    cx = [0.0, w / 3 - 1e-6, w / 3, 2 * w / 3 - 1e-6, 2 * w / 3, w - 1e-6, w, -1e-6, 20, 20, 20]
    cy = [15, 15, 15, 15, 15, 15, 15, 15, -0.1, h, 10]
    present = [True] * 10 + [False]
    assert synth.label_of(cx, cy, present).tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 3, 3, 3]


def test_constructed_scenes_draw_the_star_where_the_label_says():
    cx = [5.0, 20.0, 35.0, 20.0, -3.0, 44.0, 20.0]
    cy = [15.0, 12.0, 18.0, 15.0, 15.0, 15.0, -2.5]
    radius = [3.0, 4.0, 3.0, 4.0, 6.0, 6.0, 6.0]
    present = [True, True, True, False, True, True, True]
    p, img = _scenes(cx, cy, radius, present)
    assert synth.label_of(p["cx"], p["cy"], p["present"]).tolist() == [0, 1, 2, 3, 3, 3, 3]
    dark = 255 * 0.8 - img.astype(float)          # ink coverage x contrast, per pixel
    cols, rows = np.arange(40) + 0.5, np.arange(30) + 0.5
    for i in range(3):                             # fully visible: centroid at the centre
        m = dark[i] / dark[i].sum()
        assert abs((m.sum(0) * cols).sum() - cx[i]) < 0.35
        assert abs((m.sum(1) * rows).sum() - cy[i]) < 0.35
        star_area = dark[i].sum() / (255 * 0.7)
        r = radius[i]
        expected = 5 * r * r * 0.382 * np.sin(np.pi / 5)   # regular star: 10 triangles
        assert abs(star_area - expected) / expected < 0.3
    assert np.abs(dark[3]).max() < 1.0                     # absent: nothing drawn
    for i in (4, 5, 6):                                    # centre outside: tips cut off
        assert dark[i].max() > 100
    assert dark[4][:, :3].sum() > 0 and dark[4][:, 10:].sum() == 0
    assert dark[5][:, -3:].sum() > 0 and dark[5][:, :30].sum() == 0


def test_generated_labels_follow_sampled_centres():
    rng = np.random.default_rng(11)
    p = synth.sample_scenes(rng, 4000)
    labels = synth.label_of(p["cx"], p["cy"], p["present"])
    np.testing.assert_array_equal(labels, p["cls"])          # class drawn, then placed
    vis = labels < 3
    assert np.all(np.floor(p["cx"][vis] * 3 / 40) == labels[vis])
    out = (labels == 3) & p["present"]
    assert out.any() and ~p["present"].all()
    assert np.all((p["cx"][out] < 0) | (p["cx"][out] >= 40) | (p["cy"][out] < 0)
                  | (p["cy"][out] >= 30))


# ---------------------------------------------------------------- TORCH CNN

def test_lenet_architecture_is_the_papers():
    m = cnn.LeNet()
    assert isinstance(m.conv1, torch.nn.Conv2d) and m.conv1.weight.shape == (6, 1, 3, 3)
    assert isinstance(m.conv2, torch.nn.Conv2d) and m.conv2.weight.shape == (4, 6, 3, 3)
    assert m.conv1.padding == (0, 0) and m.conv2.padding == (0, 0)
    assert isinstance(m.fc1, torch.nn.Linear) and (m.fc1.in_features, m.fc1.out_features) == (192, 6)
    assert isinstance(m.fc2, torch.nn.Linear) and (m.fc2.in_features, m.fc2.out_features) == (6, 4)
    assert sum(p.numel() for p in m.parameters()) == 60 + 220 + 1158 + 28 == 1466
    shapes = {}
    for name in ("conv1", "conv2", "fc1"):
        getattr(m, name).register_forward_hook(
            lambda mod, i, o, name=name: shapes.update({name: (tuple(i[0].shape), tuple(o.shape))}))
    out = m(torch.rand(5, 1, 30, 40))
    assert out.shape == (5, 4)
    assert shapes["conv1"] == ((5, 1, 30, 40), (5, 6, 28, 38))
    assert shapes["conv2"] == ((5, 6, 14, 19), (5, 4, 12, 17))
    assert shapes["fc1"] == ((5, 192), (5, 6))
    prob = m.predict(torch.rand(3, 1, 30, 40))
    torch.testing.assert_close(prob.sum(1), torch.ones(3))


def test_conv2_is_linear_as_in_the_paper():
    """Negative conv2 outputs must survive pooling (a hidden ReLU would clamp them to 0)."""
    m = cnn.LeNet()
    feats = {}
    m.conv2.register_forward_hook(lambda mod, i, o: feats.update(c2=o))
    with torch.no_grad():
        m.conv2.bias.fill_(-5.0)
        m.fc1.weight.zero_()
        m.fc1.bias.zero_()
        m(torch.rand(2, 1, 30, 40))
    pooled = torch.nn.functional.max_pool2d(feats["c2"], 2)
    assert (pooled < 0).any()


def test_short_training_learns():
    spec = synth.SynthSpec(radius_px=(2.5, 9.0), noise_max=3.0, p_tilted=0.0, p_room=1.0)
    x, y = synth.generate(4000, seed=1, spec=spec)
    model, hist = cnn.train(x[:3500], y[:3500], epochs=3, batch_size=32, seed=0,
                            val_images=x[3500:], val_labels=y[3500:], threads=1)
    assert len(hist["loss"]) == 3 and hist["loss"][-1] < hist["loss"][0]
    acc = cnn.evaluate(model, x[3500:], y[3500:])
    assert acc == pytest.approx(hist["val_accuracy"][-1])
    assert acc > 0.7, hist


def test_training_is_seeded():
    x, y = synth.generate(400, seed=2)
    a, _ = cnn.train(x, y, epochs=1, seed=5, threads=1)
    b, _ = cnn.train(x, y, epochs=1, seed=5, threads=1)
    c, _ = cnn.train(x, y, epochs=1, seed=6, threads=1)
    for k, v in a.state_dict().items():
        torch.testing.assert_close(v, b.state_dict()[k], rtol=0, atol=0)
    assert not torch.equal(a.fc1.weight, c.fc1.weight)


@pytest.mark.parametrize("kw,word", [({"epochs": 0}, "epochs"), ({"batch_size": -1}, "batch_size")])
def test_train_rejects_bad_settings(kw, word):
    x, y = synth.generate(10, seed=0)
    with pytest.raises(ValueError, match=word):
        cnn.train(x, y, **kw)


def test_safetensors_round_trip(tmp_path):
    m = cnn.LeNet()
    path = cnn.save_weights(m, tmp_path / "w.safetensors")
    raw = path.read_bytes()
    header_len = int.from_bytes(raw[:8], "little")
    header = json.loads(raw[8:8 + header_len])            # safetensors, not a pickle
    assert {"conv1.weight", "conv2.weight", "fc1.weight", "fc2.bias"} <= set(header)
    m2 = cnn.load_weights(path)
    for k, v in m.state_dict().items():
        torch.testing.assert_close(v, m2.state_dict()[k], rtol=0, atol=0)
    x = torch.rand(4, 1, 30, 40)
    torch.testing.assert_close(m(x), m2(x), rtol=0, atol=0)
    with pytest.raises(FileNotFoundError):
        cnn.load_weights(tmp_path / "missing.safetensors")


def test_shipped_weights_are_accurate():
    """Fresh data (a seed not used in training) through the shipped weights."""
    model = cnn.load_shipped()
    x, y = synth.generate(2000, seed=424242)
    assert cnn.evaluate(model, x, y) > 0.93
    meta = json.loads((cnn.SHIPPED.parent / "metrics.json").read_text())
    assert meta["val_accuracy"] >= 0.945 and meta["rendered_accuracy"] >= 0.90   # paper: 0.96
    assert meta["setting"]["images"] == 100_000 and meta["setting"]["epochs"] == 20


# ---------------------------------------------------------------- JAX TWIN

def test_jax_twin_matches_torch():
    import jax
    import jax.numpy as jnp

    from favbot_rl.vision import cnn_jax

    x, _ = synth.generate(64, seed=9)
    torch.manual_seed(0)
    fresh = cnn.LeNet()
    with torch.no_grad():
        for layer in (fresh.conv1, fresh.conv2, fresh.fc1, fresh.fc2):
            layer.bias.normal_(0.0, 0.1)                      # zero biases would hide bugs
    for model in (cnn.load_shipped(), fresh):
        with torch.no_grad():
            ref = model(cnn.to_input(x)).numpy()
        assert np.abs(ref).max() > 0.5
        prob = torch.softmax(torch.from_numpy(ref), 1).numpy()
        params = cnn_jax.params_from_torch(model)
        # fp32 summation order differs: logits agree to ~1 ulp of their size (the trained
        # net's reach |70|), the softmax outputs (the paper's output layer) to 1e-5 absolute
        for impl in ("fused", "conv"):
            out = np.asarray(cnn_jax.logits(params, jnp.asarray(x), impl=impl))
            assert out.shape == (64, 4)
            np.testing.assert_allclose(out, ref, rtol=1e-6, atol=1e-5)
            np.testing.assert_allclose(
                np.asarray(cnn_jax.probabilities(params, jnp.asarray(x), impl=impl)), prob,
                rtol=0, atol=1e-5)
        single = np.asarray(jax.vmap(lambda f: cnn_jax.logits(params, f))(jnp.asarray(x)))
        np.testing.assert_allclose(single, ref, rtol=1e-6, atol=1e-5)
        assert np.asarray(cnn_jax.logits(params, jnp.asarray(x[0]))).shape == (4,)
        cls = np.asarray(cnn_jax.predict_class(params, jnp.asarray(x)))
        assert cls.dtype == np.int32
        np.testing.assert_array_equal(cls, ref.argmax(1))
    big, _ = synth.generate(2 * cnn_jax.CHUNK + 45, seed=10)        # the chunked path
    model = cnn.load_shipped()
    with torch.no_grad():
        ref = model(cnn.to_input(big)).numpy()
    out = np.asarray(cnn_jax.logits(cnn_jax.params_from_torch(model), jnp.asarray(big)))
    np.testing.assert_allclose(out, ref, rtol=1e-6, atol=1e-5)
    shipped = cnn_jax.load_shipped_params()
    np.testing.assert_allclose(np.asarray(shipped["fc2"]["kernel"]),
                               cnn.load_shipped().fc2.weight.detach().numpy().T)


def test_rendered_frames_are_classified():
    from favbot_rl.vision import cnn_jax

    frames, labels = cnn_jax.rendered_eval_set(600, seed=5)
    assert frames.shape == (600, 30, 40) and frames.dtype == np.uint8
    assert set(np.unique(labels)) == {0, 1, 2, 3}
    acc = cnn_jax.rendered_accuracy(cnn_jax.load_shipped_params(), n=600, seed=5)
    assert acc > 0.90


# ---------------------------------------------------------------- CLI

@pytest.fixture
def cli(monkeypatch):
    from favbot_rl import cli as cli_mod

    # only this module's sub-command: the others may not exist in this checkout yet
    monkeypatch.setattr(cli_mod, "COMMANDS", {"train-cnn": "favbot_rl.cli.train_cnn"})
    return cli_mod.main


@pytest.mark.parametrize("flag,value", [("--images", "0"), ("--images", "-3"),
                                        ("--epochs", "0"), ("--epochs", "-1")])
def test_cli_rejects_bad_values(cli, tmp_path, capsys, flag, value):
    rc = cli(["train-cnn", "--out", str(tmp_path / "o"), flag, value])
    err = capsys.readouterr().err
    assert rc == 2
    assert flag in err and value in err
    assert not (tmp_path / "o").exists()


def test_cli_end_to_end_tiny(cli, tmp_path):
    out = tmp_path / "run"
    rc = cli(["train-cnn", "--out", str(out), "--images", "300", "--epochs", "1",
              "--rendered", "64", "--quiet", "--workers", "1"])
    assert rc == 0
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("val_accuracy", "rendered_accuracy", "train_seconds", "images_per_s"):
        assert isinstance(metrics[key], float), key
    assert metrics["setting"]["val_images"] == 30
    assert 0.0 <= metrics["val_accuracy"] <= 1.0
    cnn.load_weights(out / "lenet.safetensors")
