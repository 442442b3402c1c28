"""experiments/blank_frame_actions.py: a memoryless policy's search action; a recurrent or SB3
policy is refused by name (its action on a blank frame depends on its memory / is not JAX's)."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("policy", ["ppo-gru-duration", "ppo-sb3"])
def test_policies_with_memory_or_sb3_are_refused(load_script, policy):
    bfa = load_script("experiments/blank_frame_actions.py")
    with pytest.raises(SystemExit, match=f"--policy {policy}: only memoryless JAX policies"):
        bfa.blank_frame_actions(policy, frames=2)


@pytest.mark.slow
def test_counts_one_action_per_frame(load_script):
    bfa = load_script("experiments/blank_frame_actions.py")
    counts = bfa.blank_frame_actions("ppo-freq", frames=4, seed=0)
    assert sum(counts.values()) == 4
    assert all(1 <= f <= 100 and d == 1.0 for f, d in counts)   # the frequency-only kind: 1 s
    assert counts == bfa.blank_frame_actions("ppo-freq", frames=4, seed=0)   # same seed, same result
