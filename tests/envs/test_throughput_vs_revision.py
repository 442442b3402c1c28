"""``benchmarks/throughput_vs_revision.py``: its refusals (the timing itself is a benchmark, not a
test: it compiles two trees' envs and times them)."""

from __future__ import annotations

import subprocess

import pytest


def test_a_bad_revision_or_round_count_is_refused(load_script, capsys):
    bench = load_script("benchmarks/throughput_vs_revision.py")
    with pytest.raises(SystemExit):
        bench.main(["--rev", "no-such-commit-xyz"])
    assert "--rev 'no-such-commit-xyz' is not a commit" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        bench.main(["--rounds", "0"])
    assert "--rounds must be >= 1, got 0" in capsys.readouterr().err


def test_the_sign_test_counts_faster_rounds_and_gives_their_tail_probability(load_script):
    bench = load_script("benchmarks/throughput_vs_revision.py")
    assert bench.sign_test([1.1, 0.9, 1.0, 1.2]) == {"above": 2, "sign_p": 11 / 16}    # a tie is not above
    r = bench.sign_test([1.01] * 20 + [0.99] * 10)
    assert r["above"] == 20 and abs(r["sign_p"] - 0.0494) < 1e-4
    assert bench.sign_test([0.9] * 5) == {"above": 0, "sign_p": 1.0}


def test_the_default_revision_is_a_commit_before_the_step_size_free_drives(load_script):
    """The default ``--rev`` names a commit of this repository whose env config has no
    ``substep_s`` yet (dynamics revision 1)."""
    bench = load_script("benchmarks/throughput_vs_revision.py")
    have = subprocess.run(["git", "cat-file", "-e", f"{bench.DEFAULT_REV}^{{commit}}"], cwd=bench.ROOT,
                          capture_output=True, text=True)
    if have.returncode != 0:
        pytest.skip(f"{bench.DEFAULT_REV} is not in this checkout (not a git clone, or a shallow one)")
    res = subprocess.run(["git", "show", f"{bench.DEFAULT_REV}:favbot_rl/envs/config.py"], cwd=bench.ROOT,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "substep_s" not in res.stdout and "class EnvConfig" in res.stdout


def test_the_step_ablation_refuses_bad_sizes(load_script, capsys):
    bench = load_script("benchmarks/step_ablation.py")
    for flag in ("--batch", "--steps", "--rounds"):
        with pytest.raises(SystemExit):
            bench.main([flag, "0"])
        assert f"{flag} must be >= 1, got 0" in capsys.readouterr().err


@pytest.mark.slow
def test_the_rollout_without_the_camera_observes_a_constant_frame(load_script):
    """``make_rollout(camera=False)`` (``throughput_vs_revision.py --no-camera``) times the step
    with every observation a constant frame of the step count: its final frames sum to
    rows x cols x (every env's step count), where the camera's do not."""
    import jax

    from favbot_rl.envs.config import EnvConfig

    bench = load_script("benchmarks/throughput.py")
    n, steps = 4, 3
    key = jax.random.PRNGKey(5)
    done, blank, _ = bench.make_rollout(EnvConfig(), n, steps, 1, camera=False)(key)
    _, frames, _ = bench.make_rollout(EnvConfig(), n, steps, 1)(key)
    assert int(done[0]) == 0                           # no episode ends in 3 steps from a reset
    assert int(blank[0]) == 30 * 40 * n * steps
    assert int(frames[0]) != int(blank[0])


def test_the_harness_actions_are_uniform_in_range_and_seeded(load_script):
    """``throughput.random_actions`` (the rollouts' actions, drawn without ``jax.random``): every
    action in range, each value about equally often, a new key new actions, a key the same."""
    import jax
    import numpy as np

    bench = load_script("benchmarks/throughput.py")
    draw = jax.jit(lambda k: bench.random_actions(k, 20_000, (100, 50)))
    a, b = np.asarray(draw(jax.random.PRNGKey(3))), np.asarray(draw(jax.random.PRNGKey(4)))
    np.testing.assert_array_equal(a, np.asarray(draw(jax.random.PRNGKey(3))))
    assert a.shape == (20_000, 2) and a.min() == 0 and a[:, 0].max() == 99 and a[:, 1].max() == 49
    for col, k in ((0, 100), (1, 50)):
        counts = np.bincount(a[:, col], minlength=k)
        expect = 20_000 / k
        assert np.all(np.abs(counts - expect) < 5 * np.sqrt(expect)), counts
    assert (a[:, 0] == b[:, 0]).mean() < 0.02           # independent of the other key's: 1 in 100


def test_the_first_pass_slot_benchmark_refuses_bad_slot_lists_and_sizes(load_script, capsys):
    bench = load_script("benchmarks/first_kick_slots.py")
    for bad in ("0,3", "4,4", "three", ""):
        with pytest.raises(SystemExit):
            bench.main(["--slots", bad])
        assert f"--slots {bad!r}: distinct integers >= 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        bench.main(["--rounds", "0"])
    assert "--rounds 0: must be >= 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        bench.main(["--mode", "modes"])
    assert "invalid choice: 'modes'" in capsys.readouterr().err
