"""Reinforcement learning on the FAVbot env: the JAX PPO (``ppo``), its pure losses
(``losses``), network (``networks``), config (``config``) and checkpoints (``checkpoint``).

Import the submodules directly; this package imports nothing heavy by itself.
"""
