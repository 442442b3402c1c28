"""The paper's fixed-table controller (Sec. V) as pure JAX policies, and its oracle twin.

The loop of the paper: take a frame, classify it (0 star left, 1 middle, 2 right, 3 not in
frame), map the class to a motion mode (``actuation.CLASS_TO_MODE``: LEFT, STRAIGHT,
RIGHT, SEARCH) and drive that mode's registered (frequency, duration) from the table.

Two classifiers, the same table:

* ``"table"``: the shipped CNN (``vision.cnn_jax``) on the env's 30x40 frame ``state.obs``;
* ``"oracle"``: ``camera.true_class`` of the true pose and star (no vision errors), to
  separate vision errors from actuation errors.

Both run on the env's ``action_mode="duration"``: a table setting (f kHz, d s) is the
action ``(f - 1, round(d / 0.1) - 1)``. A policy takes a brax ``State`` (one, or a batch
with leading axes) and a PRNG key and is pure, so it jits and vmaps::

    >>> from favbot_rl.envs.config import EnvConfig
    >>> from favbot_rl.envs.core import FavbotEnv
    >>> env = FavbotEnv(EnvConfig(action_mode="duration"))
    >>> policy = make_policy(Controller("oracle", oracle_classify), env, "set1")
    >>> state = env.reset(jax.random.PRNGKey(0))
    >>> policy(state, jax.random.PRNGKey(1)).shape
    (2,)
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl import camera
from favbot_rl.actuation import CLASS_TO_MODE, ActuationTable, Mode, encode_setting, load_table
from favbot_rl.vision import cnn_jax

#: CNN class -> ``Mode`` value (int32[4]), for use inside jit.
MODE_OF_CLASS = np.array([int(m) for m in CLASS_TO_MODE], np.int32)

Classifier = Callable[[Any, Any, Any, jax.Array], jnp.ndarray]


class Controller(NamedTuple):
    """A class-based controller: ``classify(env, state, params, key) -> int32 class (...)``.

    ``params`` is a pytree passed to ``classify`` as a traced argument (the CNN weights, or
    ``None`` for the oracle), so changing weights does not recompile.

    A learned policy (``favbot_rl.control.learned``) also has ``act(env, state, params, key) ->
    int32 (..., 2)``, the duration-mode env action it drives directly (no table); its
    ``classify`` then only records a class per cycle (the true class).

    A policy with memory (a recurrent one) also has ``init_memory(n) -> memory``, the state
    of ``n`` episodes at their start; its ``act`` is then ``act(env, state, params, key,
    memory) -> (action, memory)``, and whoever runs it carries ``memory`` from cycle to
    cycle of an episode (``favbot_rl.analysis.evaluate.make_rollout``).
    """
    name: str
    classify: Classifier
    params: Any = None
    act: Callable | None = None
    init_memory: Callable | None = None


# ---------------------------------------------------------------- CLASSIFIERS

def cnn_classify(env, state, params, key) -> jnp.ndarray:
    """The CNN's class of ``state.obs`` (uint8 (..., 30, 40)): the paper's vision pipeline."""
    return cnn_jax.predict_class(params, state.obs)


def oracle_classify(env, state, params, key) -> jnp.ndarray:
    """The true class of the current pose and star (``camera.true_class``), no CNN."""
    def one(sim):
        return camera.true_class(sim.pose, env.target(sim), sim.cam, env.cam_static)
    for _ in range(state.pipeline_state.pose.ndim - 1):   # leading batch axes
        one = jax.vmap(one)
    return one(state.pipeline_state)


# ---------------------------------------------------------------- TABLE -> ACTIONS

def table_actions(table: ActuationTable | str) -> np.ndarray:
    """int32 (4, 2): the ``duration``-mode env action ``(f - 1, j)`` for each CNN class
    (``actuation.encode_setting``: a duration above the env's 5 s maximum is a ``ValueError``)."""
    return load_table(table).class_actions()


def mode_actions(table: ActuationTable | str) -> np.ndarray:
    """int32 (4, 2): the duration-mode env action of each ``modes`` action (``Mode`` order:
    STRAIGHT, LEFT, RIGHT, SEARCH)."""
    return encode_setting(*load_table(table).mode_arrays())


def actions_of_classes(actions: jnp.ndarray, classes: jnp.ndarray) -> jnp.ndarray:
    """Env actions (..., 2) of CNN classes (...), from ``table_actions``' (4, 2) array."""
    return jnp.asarray(actions)[classes]


def modes_of_classes(classes: jnp.ndarray) -> jnp.ndarray:
    """``Mode`` values (...) of CNN classes (...); -1 stays -1 (padding)."""
    classes = jnp.asarray(classes)
    return jnp.where(classes >= 0, jnp.asarray(MODE_OF_CLASS)[jnp.clip(classes, 0, 3)], -1)


def make_policy(controller: Controller, env, table: ActuationTable | str) -> Callable:
    """A pure ``policy(state, key) -> int32 action (..., 2)`` (closes over the table).
    A controller with memory has no such stateless form: ``ValueError``."""
    if controller.init_memory is not None:
        raise ValueError(f"controller {controller.name!r} has memory (a recurrent policy): it has no "
                         "stateless policy(state, key); run it through analysis.evaluate.make_rollout")
    if controller.act is not None:
        def policy(state, key):
            return controller.act(env, state, controller.params, key)
        return policy
    actions = jnp.asarray(table_actions(table))

    def policy(state, key):
        return actions_of_classes(actions, controller.classify(env, state, controller.params, key))
    return policy


# ---------------------------------------------------------------- MODE SEQUENCES

def turn_reversals(modes: jnp.ndarray) -> jnp.ndarray:
    """Turn reversals per row of ``modes`` (..., T) (``Mode`` values, -1 = padding):
    cycles where LEFT is directly followed by RIGHT or RIGHT by LEFT."""
    m = jnp.asarray(modes)
    prev, cur = m[..., :-1], m[..., 1:]
    flip = ((prev == Mode.LEFT) & (cur == Mode.RIGHT)) | ((prev == Mode.RIGHT) & (cur == Mode.LEFT))
    return jnp.sum(flip, axis=-1).astype(jnp.int32)
