"""Batched closed-loop evaluation: metrics, determinism, oracle behaviour, CLI errors."""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import cli
from favbot_rl.actuation import Mode
from favbot_rl.analysis import evaluate as ev
from favbot_rl.analysis.evaluate import evaluate, load_scenario
from favbot_rl.analysis.stats import mean_ci, wilson_ci
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.scenario import Scenario

N = 16
KEYS = {"episodes", "success_rate", "mission_time_s", "energy_j", "cycles", "search_cycles",
        "turn_reversals_per_episode", "final_distance_cm", "ci_method"}


@pytest.fixture(scope="module")
def static_set1():
    return evaluate("table", "set1", N, 0, "static", return_rollout=True)


@pytest.fixture(scope="module")
def two_worlds():
    """Half the episodes: star 12 cm dead ahead; the other half: 25 cm straight behind."""
    robot = FavbotEnv().nominal
    ahead = jnp.array([12.0, 0.0, np.pi])
    behind = jnp.array([-25.0, 0.0, 0.0])

    def gen(key, params):
        pick = jax.random.bernoulli(key)
        return Scenario(pose=jnp.zeros(3), targets=jnp.where(pick, ahead, behind)[None],
                        move_times=jnp.zeros((1,)), robot=robot)
    return evaluate("oracle", "set1", 8, 3, generator=gen, return_rollout=True)


def test_metrics_keys_and_sanity(static_set1):
    m, ro = static_set1
    assert KEYS <= set(m)
    assert m["episodes"] == N
    json.dumps(m)                                       # serialisable as is
    sr = m["success_rate"]
    assert 0.0 <= sr["ci95"][0] <= sr["mean"] <= sr["ci95"][1] <= 1.0
    assert m["cycle_cap_hit"] == 0
    # per-episode records agree with the summary
    assert ro.classes.shape[0] == N
    cycles = (ro.classes >= 0).sum(axis=1)
    assert np.array_equal(cycles, ro.cycles)
    assert m["cycles"]["mean"] == pytest.approx(cycles.mean())
    assert m["search_cycles"]["mean"] == pytest.approx((ro.modes == Mode.SEARCH).sum(1).mean())
    # the static scenario starts with the star out of view: the first decision is SEARCH
    assert (ro.modes[:, 0] == Mode.SEARCH).mean() > 0.8
    if sr["successes"]:
        t = ro.time_s[np.arange(N), ro.cycles][ro.success]
        assert m["mission_time_s"]["mean"] == pytest.approx(t.mean(), rel=1e-5)
        # the mission ends where the robot's path enters the success disc; first_hit takes an
        # arc turning < 0.05 rad as its tangent line, which misplaces the entry by up to ~0.3 cm
        # (experiments/first_hit_accuracy.py; env.exact_hit solves those arcs as arcs, off by default)
        d = ro.distance_cm[np.arange(N), ro.cycles][ro.success]
        assert (d <= 4.0 + 0.3).all() and np.median(np.abs(d - 4.0)) < 1e-2, d


def test_same_seed_same_metrics_other_seed_differs(static_set1):
    m, _ = static_set1
    again = evaluate("table", "set1", N, 0, "static")
    other = evaluate("table", "set1", N, 1, "static")
    assert again == m
    assert other["energy_j"]["mean"] != m["energy_j"]["mean"]


def test_set2_overcorrects_more_than_set1_on_the_same_worlds(static_set1):
    m1, _ = static_set1
    m2 = evaluate("table", "set2", N, 0, "static")       # same compile, same worlds
    assert m2["turn_reversals_per_episode"]["mean"] > m1["turn_reversals_per_episode"]["mean"]


def test_oracle_reaches_a_close_star_and_searches_one_behind(two_worlds):
    m, ro = two_worlds
    ahead = ro.target[:, 0, 0] > 0
    assert 0 < ahead.sum() < 8                           # both worlds drawn
    assert ro.success[ahead].all() and (ro.cycles[ahead] <= 3).all()
    assert (ro.modes[ahead, 0] == Mode.STRAIGHT).all()
    # behind: 180 deg off, SEARCH (57 kHz, ~10 deg/cycle clockwise) for many cycles first
    behind = ~ahead
    first_other = np.argmax((ro.modes[behind] != Mode.SEARCH), axis=1)
    assert (first_other >= 8).all()
    assert (ro.freq_khz[behind, :8] == 57.0).all()


def test_statistics_helpers():
    s = mean_ci([1.0, 2.0, 3.0, 4.0])
    assert s["mean"] == 2.5 and s["ci95"][0] < 2.5 < s["ci95"][1]
    assert s["ci95"][1] - 2.5 == pytest.approx(3.182446 * np.std([1, 2, 3, 4], ddof=1) / 2, rel=1e-5)
    lo, hi = wilson_ci(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-3) and hi == pytest.approx(0.9433, abs=1e-3)
    assert mean_ci([])["mean"] is None


def test_evaluate_rejects_bad_input():
    with pytest.raises(ValueError, match="episodes"):
        evaluate("oracle", "set1", 0, 0)
    with pytest.raises(ValueError, match="needs a policy"):
        evaluate("policy", "set1", 4, 0)
    with pytest.raises(ValueError, match="moving"):
        load_scenario("nowhere")


def test_cli_writes_metrics(tmp_path, capsys, static_set1):
    rc = cli.main(["evaluate", "--controller", "table", "--actuation", "set1", "--episodes", str(N),
                   "--seed", "0", "--scenario", "static", "--out", str(tmp_path)])
    assert rc == 0
    out = json.loads((tmp_path / "metrics.json").read_text())
    assert out["success_rate"] == static_set1[0]["success_rate"]
    assert "success" in capsys.readouterr().out


@pytest.mark.parametrize("argv, needle", [
    (["--actuation", "set9"], "set1"),
    (["--actuation", "set9"], "set2"),
    (["--episodes", "0"], "--episodes"),
    (["--episodes", "-3"], "--episodes"),
    (["--controller", "policy"], "--policy"),
    (["--controller", "policy", "--policy", "nope"], "shipped policies"),
    (["--controller", "mpc"], "oracle"),
    (["--scenario", "lunar"], "static"),
])
def test_cli_bad_values_exit_2(tmp_path, capsys, argv, needle):
    rc = cli.main(["evaluate", "--out", str(tmp_path), "--episodes", "2", *argv])
    assert rc == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not (tmp_path / "metrics.json").exists()


def test_an_ablation_over_env_numbers_compiles_once():
    """Cells that differ in numbers only (vision latency, radius, reward) share one compile."""
    cfgs = [EnvConfig(max_time_s=40.0, vision_s=v, success_radius_cm=r) for v, r in ((3.59, 4.0), (1.0, 6.0))]
    before = len(ev._ROLLOUTS)
    out = [evaluate("oracle", "set1", 6, seed=1, scenario="static", env_cfg=c, max_cycles=30) for c in cfgs]
    assert len(ev._ROLLOUTS) == before + 1
    (_, fn), = [v for k, v in ev._ROLLOUTS.items() if k[4:6] == (6, 30) and k[2] is ev.make_controller("oracle").classify]
    assert fn._cache_size() == 1
    assert out[0]["cycles"]["mean"] != out[1]["cycles"]["mean"] or out[0]["mission_time_s"] != out[1]["mission_time_s"]
