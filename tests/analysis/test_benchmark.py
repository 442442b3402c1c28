"""The benchmark: registered tasks equal the leaderboard's test sets, the random baseline,
leaderboard.json's schema and its determinism for a seed."""

import json

import gymnasium as gym
import jax
import numpy as np
import pytest

from favbot_rl import cli
from favbot_rl.actuation import N_DURATION, N_FREQ
from favbot_rl.analysis.benchmark import KINDS, ROW_KEYS, TestSet, expand, load_benchmark, test_set_env
from favbot_rl.analysis.evaluate import evaluate
from favbot_rl.control.learned import load_policy
from favbot_rl.control.registry import make_controller
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.registration import BENCHMARK_TASKS, register_envs
from favbot_rl.physics.dynamics import model_version

register_envs()
TEST_SET_NAMES = {"in_distribution", "far", "other_side", "in_view", "moving", "f0_-5", "f0_+5",
                  "f0_-10", "teflon", "silicon"}


def test_default_benchmark_lists_the_issue_test_sets_and_kinds():
    cfg = load_benchmark("default")
    test_sets, fixed, learned = expand(cfg)
    assert TEST_SET_NAMES <= {t.name for t in test_sets}
    assert {c.kind for c in fixed} | {"learned"} == set(KINDS)
    for c in fixed:   # every table it names loads
        make_controller(c.controller)
    assert all(len(k.policies) >= 1 for k in learned)


@pytest.mark.parametrize("env_id", sorted(BENCHMARK_TASKS))
def test_registered_task_is_the_test_set_config(env_id):
    env = gym.make(env_id)
    cfg = env.unwrapped.cfg
    assert cfg == test_set_env(TestSet("x", BENCHMARK_TASKS[env_id]))
    assert env.action_space == gym.spaces.MultiDiscrete([100, 50])
    env.close()


def test_test_sets_use_their_tasks_config():
    cfg = load_benchmark("default")
    by = {t.name: t for t in cfg.test_sets}
    ref = gym.make("favbot/Bench-Static-v0").unwrapped.cfg
    for name in ("in_distribution", "f0_-5", "teflon"):
        env = test_set_env(by[name])
        assert env.replace(robot=ref.robot) == ref, name      # only the robot differs
    assert gym.make("favbot/Bench-Far-v0").unwrapped.cfg == test_set_env(by["far"])
    assert gym.make("favbot/Bench-Moving-v0").unwrapped.cfg.scenario.moves == 2


def test_random_controller_actions_are_uniform_and_in_range():
    env = FavbotEnv(EnvConfig(action_mode="duration"))
    state = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), 4000))
    ctrl = make_controller("random")
    a = np.asarray(ctrl.act(env, state, ctrl.params, jax.random.PRNGKey(1)))
    assert a.shape == (4000, 2) and a.dtype == np.int32
    assert a[:, 0].min() == 0 and a[:, 0].max() == N_FREQ - 1
    assert a[:, 1].min() == 0 and a[:, 1].max() == N_DURATION - 1
    assert abs(a[:, 0].mean() - (N_FREQ - 1) / 2) < 3 and abs(a[:, 1].mean() - (N_DURATION - 1) / 2) < 1.5


TINY = """
episodes: 6
seed: 11
shipped_policies: false
ensemble: false
test_sets:
  - {name: in_distribution, task: static}
  - {name: f0_-5, task: static, set: [robot.f0_scale=0.95]}
controllers:
  - {name: random, kind: random, controller: random}
  - {name: set1, kind: paper_table, controller: table, table: set1}
  - {name: set2, kind: paper_table, controller: table, table: set2}
learned:
  - {name: ppo-freq, policies: [ppo-freq, ppo-freq-seed1]}
"""


@pytest.mark.slow
def test_benchmark_schema_and_same_seed_same_file(tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(TINY)
    a, b = tmp_path / "a", tmp_path / "b"
    assert cli.main(["benchmark", "--config", str(cfg), "--out", str(a)]) == 0
    assert cli.main(["benchmark", "--config", str(cfg), "--out", str(b)]) == 0
    assert (a / "leaderboard.json").read_bytes() == (b / "leaderboard.json").read_bytes()
    for f in ("leaderboard.md", "leaderboard.png", "details.json", "meta.json"):
        assert (a / f).exists()
    rows = json.loads((a / "leaderboard.json").read_text())["rows"]
    assert len(rows) == 4 * 2
    for r in rows:
        assert tuple(r) == ROW_KEYS
        assert r["kind"] in KINDS and r["test_set"] in TEST_SET_NAMES and r["episodes"] == 6
        assert isinstance(r["seeds"], list) and all(isinstance(s, int) for s in r["seeds"])
        for key in ("success", "mission_time_s", "time_with_failures_s"):
            assert set(r[key]) == {"mean", "ci95"} and len(r[key]["ci95"]) == 2
        assert 0.0 <= r["success"]["mean"] <= 1.0
        assert r["time_with_failures_s"]["mean"] <= 300.0
        if r["mission_time_s"]["mean"] is not None:   # failures count at the limit: never shorter
            assert r["time_with_failures_s"]["mean"] >= r["mission_time_s"]["mean"] - 1e-6
    learned = [r for r in rows if r["kind"] == "learned"]
    assert learned and all(r["seeds"] == [0, 1] for r in learned)
    # the same episodes for every controller: the fixed rows equal evaluate with that seed
    set1 = next(r for r in rows if r["controller"] == "set1" and r["test_set"] == "in_distribution")
    env = test_set_env(TestSet("in_distribution", "static"))
    m = evaluate("table", "set1", 6, 11, env.scenario, env)
    assert set1["success"]["mean"] == m["success_rate"]["mean"]
    assert set1["time_with_failures_s"]["mean"] == pytest.approx(m["time_with_failures_s"]["mean"])
    md = (a / "leaderboard.md").read_text()
    assert "## in_distribution" in md and "## f0_-5" in md and "favbot-rl benchmark" in md
    # every row names the model its episodes ran on; learned rows, the one their policies were trained on
    nominal = model_version(*FavbotEnv(env).robot_cfgs)
    assert set1["model"] == m["model"] == nominal and set1["trained_on"] is None
    shifted = next(r for r in rows if r["test_set"] == "f0_-5")["model"]
    assert shifted != nominal and shifted.startswith("dynamics-")
    trained = {load_policy(p).info["model"] for p in ("ppo-freq", "ppo-freq-seed1")}
    assert len(trained) == 1 and {r["trained_on"] for r in learned} == trained
    meta = json.loads((a / "meta.json").read_text())
    assert meta["models"]["in_distribution"] == {"model": [nominal], "trained_on": list(trained)}
    assert f"Model `{nominal}`." in md
    # another seed: other episodes
    assert cli.main(["benchmark", "--config", str(cfg), "--out", str(tmp_path / "c"), "--seed", "12",
                     "--controller", "set1", "--test-set", "in_distribution"]) == 0
    rows_c = json.loads((tmp_path / "c" / "leaderboard.json").read_text())["rows"]
    assert [r["controller"] for r in rows_c] == ["set1"]


def test_benchmark_rejects_unknown_names(tmp_path, capsys):
    assert cli.main(["benchmark", "--out", str(tmp_path), "--test-set", "mars"]) == 2
    assert "mars" in capsys.readouterr().err
