"""brax's env base classes, imported without console noise.

Importing ``brax.envs.base`` imports ``mujoco.mjx``, whose optional GPU backend prints
"Failed to import warp" twice on machines without it; that is not an error for a CPU
simulator, so its stdout is swallowed here, once, and every module takes the classes
from this one.
"""

import contextlib
import io

with contextlib.redirect_stdout(io.StringIO()):
    from brax.envs.base import Env, State, Wrapper

__all__ = ["Env", "State", "Wrapper"]
