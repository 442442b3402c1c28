"""favbot_rl: simulate FAVbot, evaluate the paper's controller, train policies."""

__version__ = "0.1.0"
