"""The FAVbot environment as a brax ``Env``: one step is one control cycle of the robot.

Glue only: the physics is ``favbot_rl.physics`` (energy: ``physics.energy``), the
observation ``favbot_rl.camera`` (and ``vision.cnn_jax`` for class probabilities), the world
``favbot_rl.envs.scenario``, the numbers ``favbot_rl.envs.params``.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from favbot_rl import camera
from favbot_rl.actuation import ACTION_NVEC, decode_action
from favbot_rl.config import ConfigError
from favbot_rl.envs.batch import default_caps, where_compacted
from favbot_rl.envs.brax_base import Env, State
from favbot_rl.envs.config import OBS_VECTOR_SIZE, EnvConfig
from favbot_rl.envs.params import EnvParams, EnvStatic
from favbot_rl.envs.scenario import Generator, make_generator
from favbot_rl.physics import dynamics, energy, fastrng, model, passage, xla_cpu
from favbot_rl.physics.params import RobotParams, load_robot
from favbot_rl.vision import cnn_jax

# threefry (every key split of a step and of a fresh scenario) as straight-line code on CPU,
# not a 5-trip loop of tiny thunks: the same numbers, faster (favbot_rl/physics/xla_cpu.py)
xla_cpu.unroll_threefry()


def _pool_robot(entry: str):
    """A ``robot_pool`` entry: ``NAME`` or ``NAME:SUBSTRATE`` (that robot on another floor)."""
    name, _, substrate = entry.partition(":")
    robot = load_robot(name)
    return robot.replace(name=f"{robot.name}:{substrate}", substrate=substrate) if substrate else robot


def robot_configs(cfg: EnvConfig, robot=None) -> tuple:
    """The ``RobotConfig``s an env config draws from: ``robot``, then ``robot_pool``'s (what
    ``FavbotEnv.robot_cfgs`` holds and ``dynamics.model_version`` names), without building an
    env; ``robot``: a ``RobotConfig`` standing for ``cfg.robot`` (one not written yet)."""
    return (load_robot(cfg.robot) if robot is None else robot,) + tuple(_pool_robot(r) for r in cfg.pool_robots())


def hit_caps(num_envs: int) -> tuple[int, ...]:
    """Compacted batch sizes of ``FavbotEnv.transition_batch``'s swept-path test: 1/32, 1/8
    and 1/4 of the envs (random actions bring about 1 % of the drives near the star, the
    shipped ``ppo-freq-duration`` 18 %), none under 8 (not worth its compile)."""
    return tuple(sorted({c for c in (num_envs // 32, num_envs // 8, num_envs // 4) if c >= 8} - {num_envs}))


#: kick slots of ``transition_batch``'s first pass; the drives that use all of them run again with
#: ``kick_slots``: of 16,384 random drives, 0.54 % in duration mode and 0.05 % of the frequency
#: mode's 1-s drives (at 4 slots 0.23 % and 0.006 %, at 2 slots 1.1 % and 0.30 %); of 9 kHz drives
#: of 5 s, the kickiest (a Poisson number of kicks, mean 2.5), 46 % (4 slots: 24 %). Without the
#: camera, 3 slots ran at 1.06x / 1.09x 4 slots (frequency / duration mode) and 2 slots at 1.10x /
#: 1.11x, within the noise of each other (``benchmarks/first_kick_slots.py``, 12 paired rounds):
#: 3, which redoes fewer drives
FIRST_KICK_SLOTS = 3


@struct.dataclass
class Sim:
    """Everything that evolves in an episode (brax's ``pipeline_state``)."""
    pose: jnp.ndarray           # (3,) x, y (cm), theta (rad, CCW)
    noise: dynamics.NoiseState  # OU noise processes
    robot: RobotParams          # this episode's robot
    derived: model.Derived      # its per-episode constants
    cam: camera.CameraParams    # this episode's photometry
    targets: jnp.ndarray        # (M + 1, 3) star placements
    move_times: jnp.ndarray     # (M + 1,) when each placement becomes active
    time: jnp.ndarray           # () simulated seconds
    energy: jnp.ndarray         # () joules drawn from the battery
    steps: jnp.ndarray          # () int32 control cycles so far
    seed: jnp.ndarray           # () uint32 per-episode seed of the sensor noise
    key: jax.Array              # PRNG key of the episode
    params: EnvParams           # the env's numbers (kept across this env's episodes)


class Drive(NamedTuple):
    """One control cycle's drive before its success test (``FavbotEnv.drive``)."""
    freq: jnp.ndarray           # () kHz
    dur: jnp.ndarray            # () s commanded
    invalid: jnp.ndarray        # () bool: the action was clipped
    z_idle: jnp.ndarray         # () normal of the idle speed process
    z_vis: jnp.ndarray          # () normal of the vision time
    key: jax.Array              # the episode's key after this cycle
    k_next: jax.Array           # the key handed to whoever resets the episode
    star: jnp.ndarray           # (3,) the star this drive aims at
    end: jnp.ndarray            # (3,) pose at the drive's end
    noise: dynamics.NoiseState  # noise state at the drive's end
    path: dynamics.Path         # the drive's arcs


class Transition(NamedTuple):
    """One control cycle's outcome (``FavbotEnv.transition``)."""
    sim: Sim                    # the state after it
    metrics: dict               # float32 scalars (``FavbotEnv`` metrics)
    reward: jnp.ndarray         # () float32
    terminated: jnp.ndarray     # () bool: the star reached
    truncated: jnp.ndarray      # () bool: mission time or battery spent (and not reached)
    reset_key: jax.Array        # a fresh key for whoever resets the episode (``AutoReset``)


class FavbotEnv(Env):
    """FAVbot searching for and driving to a star, seen through its 30x40 camera.

    Observation (``cfg.observation``), taken after the action (vibration off):
    ``pixels`` (default) the ``uint8 (30, 40)`` grey frame; ``class`` ``float32 (4,)``, the
    softmax probabilities of the paper's CNN (``vision.cnn_jax``, shipped weights) on that
    frame, classes 0 star left, 1 middle, 2 right, 3 not in frame; ``bearing`` (privileged,
    from the true state, no camera) ``float32 (4,)`` = (cos b, sin b, in_view,
    distance / 100 cm) with b = ``camera.bearing`` of the active star from the robot centre
    (rad, CCW positive), in_view = 1.0 where ``camera.true_class`` != 3 (the star would be
    in frame, face on), distance robot centre -> star in cm.
    Action (``cfg.action_mode``): ``frequency`` int k in [0, 100) -> (k + 1) kHz for
    ``cfg.duration_s``; ``duration`` int (2,) (k, j) -> (k + 1) kHz for (j + 1) x 100 ms;
    ``duration_flat`` int in [0, 5000) -> (k, j) = divmod(a, 50); ``modes`` int i in [0, 4)
    -> the frequency and duration of ``actuation.Mode(i)`` (STRAIGHT, LEFT, RIGHT, SEARCH)
    in the table ``cfg.modes_table``. Out-of-range actions are
    clipped inside jit and flagged in ``metrics["invalid_action"]`` (the gymnasium and SB3
    adapters raise instead).
    Reward: ``reward_progress`` per cm gained, minus ``reward_time`` per simulated second,
    plus ``reward_success`` on arrival; terms in ``metrics["reward/<term>"]``.
    Termination: robot centre within ``success_radius_cm`` of the (last) star placement.
    Truncation (``info["truncation"]``): ``max_time_s`` of mission time or an empty battery.
    Numbers: ``reset(rng, params)`` takes an ``EnvParams`` (default ``default_params``, from
    the config) and the state carries it; shapes are ``static`` (``EnvStatic``).

    >>> env = FavbotEnv()
    >>> state = jax.jit(env.reset)(jax.random.PRNGKey(0))
    >>> state = jax.jit(env.step)(state, jnp.int32(4))   # 5 kHz for 1 s, then look
    >>> state.obs.shape, state.obs.dtype, float(state.metrics["time_s"]) > 4.0   # 1 s + vision (3.59 +- 0.12 s)
    ((30, 40), dtype('uint8'), True)
    >>> slow = env.default_params.replace(vision_s=jnp.float32(10.0))   # traced: no recompile
    >>> float(jax.jit(env.step)(jax.jit(env.reset)(jax.random.PRNGKey(0), slow), 4).metrics["time_s"]) > 10
    True
    """

    def __init__(self, cfg: EnvConfig = EnvConfig(), generator: Generator | None = None):
        self.cfg = cfg
        self.robot_cfgs = robot_configs(cfg)
        self.robot_cfg = self.robot_cfgs[0]
        if len({len(r.modes) for r in self.robot_cfgs}) > 1:
            raise ConfigError(f"env.robot_pool: every robot needs the same number of modes; got "
                              f"{ {r.name: len(r.modes) for r in self.robot_cfgs} }")
        self.cam_cfg = camera.load_camera(cfg.camera)
        self.static = EnvStatic.from_config(cfg, self.robot_cfgs, self.cam_cfg)
        self.cam_static = self.static.camera
        self.default_params = EnvParams.from_config(cfg, self.robot_cfgs, self.cam_cfg)
        self.nominal = self.default_params.robot
        self.generator = generator or make_generator(self.static.moves)
        self.cnn_params = None
        if cfg.observation == "class":
            if (self.cam_static.rows, self.cam_static.cols) != (cnn_jax.HEIGHT, cnn_jax.WIDTH):
                raise ValueError(f"observation 'class': the CNN takes {cnn_jax.HEIGHT}x{cnn_jax.WIDTH} "
                                 f"frames, the camera gives {self.cam_static.rows}x{self.cam_static.cols}")
            self.cnn_params = jax.tree_util.tree_map(np.asarray, cnn_jax.load_shipped_params())

    # ----------------------------------------------------------------- spaces
    @property
    def observation_size(self) -> tuple[int, ...]:
        """Shape of one observation: ``(rows, cols)`` for pixels, ``(4,)`` for vectors."""
        if self.static.observation == "pixels":
            return (self.cam_static.rows, self.cam_static.cols)
        return (OBS_VECTOR_SIZE[self.static.observation],)

    @property
    def observation_dtype(self):
        return np.dtype(np.uint8) if self.static.observation == "pixels" else np.dtype(np.float32)

    @property
    def action_size(self) -> int:
        return 2 if self.static.action_mode == "duration" else 1

    @property
    def backend(self) -> str:
        return "favbot"

    @property
    def action_nvec(self) -> tuple[int, ...]:
        """Number of choices per action component."""
        return ACTION_NVEC[self.static.action_mode]

    def decode_action(self, action, params: EnvParams | None = None):
        """(freq_khz, duration_s, invalid) from an action of ``action_mode``."""
        params = self.default_params if params is None else params
        return decode_action(self.static.action_mode, action, params.duration_s, params.modes_freq_khz,
                             params.modes_duration_s)

    # ----------------------------------------------------------------- dynamics
    def reset_sim(self, rng: jax.Array, params: EnvParams | None = None) -> Sim:
        params = self.default_params if params is None else params
        k_sc, k_noise, k_seed, k_ep = jax.random.split(rng, 4)
        sc = self.generator(k_sc, params)
        z = jax.random.normal(k_noise, (9,))
        jb, jc = 2.0 * jax.scipy.special.ndtr(z[7:]) - 1.0   # uniform in [-1, 1]
        s, c = params.scenario, params.camera
        cam = c.replace(brightness=c.brightness + s.brightness_jitter * jb,
                        contrast=c.contrast * (1.0 + s.contrast_jitter * jc))
        return Sim(pose=sc.pose, noise=dynamics.init_noise_from(z[:7], sc.robot), robot=sc.robot,
                   derived=model.derive(sc.robot), cam=cam, targets=sc.targets, move_times=sc.move_times,
                   time=jnp.float32(0.0), energy=jnp.float32(0.0), steps=jnp.int32(0),
                   seed=jax.random.bits(k_seed, (), jnp.uint32), key=k_ep, params=params)

    def target(self, sim: Sim) -> jnp.ndarray:
        idx = jnp.sum(sim.time >= sim.move_times) - 1
        return sim.targets[jnp.clip(idx, 0, sim.targets.shape[0] - 1)]

    def frame(self, sim: Sim) -> jnp.ndarray:
        """The camera's ``uint8 (rows, cols)`` frame of ``sim`` (the ``pixels`` observation)."""
        seed = fastrng.fmix32(sim.seed + sim.steps.astype(jnp.uint32) * jnp.uint32(0x9E3779B9))
        return camera.render(sim.pose, self.target(sim), sim.cam, seed, self.cam_static)

    def bearing_obs(self, sim: Sim) -> jnp.ndarray:
        """``float32 (4,)`` (cos b, sin b, in_view, distance / 100 cm) of the active star."""
        tgt = self.target(sim)
        b = camera.bearing(sim.pose, tgt)
        in_view = camera.true_class(sim.pose, tgt, sim.cam, self.cam_static) != 3
        dist = jnp.linalg.norm(sim.pose[:2] - tgt[:2])
        return jnp.stack([jnp.cos(b), jnp.sin(b), in_view.astype(jnp.float32),
                          dist * 0.01]).astype(jnp.float32)

    def observe(self, sim: Sim) -> jnp.ndarray:
        """The observation of ``cfg.observation`` (the branch is static, in Python)."""
        if self.static.observation == "pixels":
            return self.frame(sim)
        if self.static.observation == "bearing":
            return self.bearing_obs(sim)

        return cnn_jax.probabilities(self.cnn_params, self.frame(sim))

    def metrics_of(self, sim: Sim, **extra) -> dict:
        tgt = self.target(sim)
        dist = jnp.linalg.norm(sim.pose[:2] - tgt[:2])
        base = {"distance_cm": dist, "bearing_rad": camera.bearing(sim.pose, tgt), "time_s": sim.time,
                "energy_j": sim.energy, "success": (dist < sim.params.success_radius_cm) &
                (sim.time >= sim.move_times[-1]), "freq_khz": jnp.float32(0.0),
                "duration_s": jnp.float32(0.0), "invalid_action": jnp.bool_(False), "touched": jnp.bool_(False),
                "reward/progress": jnp.float32(0.0), "reward/time": jnp.float32(0.0),
                "reward/success": jnp.float32(0.0)}
        base.update(extra)
        return {k: jnp.asarray(v, jnp.float32) for k, v in base.items()}

    def draws(self, sim: Sim, slots: int | None = None) -> tuple[dynamics.Draws, jnp.ndarray, jnp.ndarray]:
        """This step's random numbers: the drive's (``dynamics.Draws``), the idle speed
        normal and the vision-time normal. A counter hash of (episode seed, step): the PRNG
        is the bound on CPU, so no key is split in the hot path. ``slots`` (static): only the
        first ``slots`` kicks of each piece, the same numbers as theirs among all ``kick_slots``."""
        n, k = self.static.pieces, self.static.kick_slots
        s = k if slots is None else min(slots, k)
        cut = np.cumsum([n * dynamics.N_PIECE_NORMALS, n * k, n * dynamics.N_CONTACT_NORMALS, 1])
        kick_at = (np.arange(n)[:, None] * k + np.arange(s)[None, :]).reshape(-1)
        at = np.concatenate([np.arange(cut[0]), cut[0] + kick_at, np.arange(cut[1], cut[3] + 1)])
        z = fastrng.normals(sim.seed, sim.steps, at)
        gaps = -jnp.log1p(-fastrng.uniforms(sim.seed, sim.steps, kick_at, stream=1))
        c0, c1 = int(cut[0]), int(cut[0]) + n * s
        c2 = c1 + n * dynamics.N_CONTACT_NORMALS
        draws = dynamics.Draws(normals=z[:c0].reshape(n, dynamics.N_PIECE_NORMALS),
                               gaps=gaps.reshape(n, s), kicks=z[c0:c1].reshape(n, s),
                               contacts=z[c1:c2].reshape(n, dynamics.N_CONTACT_NORMALS))
        return draws, z[c2], z[c2 + 1]

    def drive(self, sim: Sim, action, slots: int | None = None) -> Drive:
        """The drive of one control cycle, before the success test (``transition``).

        ``slots`` (static, default ``kick_slots``): draw only the first ``slots`` kicks of each
        piece, the others' draws unused. Where fewer kicks than that came (``saturated``
        is False) the drive is the full one, arc for arc, with its unused arcs left off."""
        prm = sim.params
        freq, dur, invalid = self.decode_action(action, prm)
        draws, z_idle, z_vis = self.draws(sim, slots)
        key, k_next = jax.random.split(sim.key)
        h, start = dynamics.drive_pieces(dur, self.static.substep_s, self.static.pieces)
        end, ns, _, path = dynamics.integrate(sim.pose, sim.noise, freq, h, start, sim.robot,
                                              sim.derived, draws)
        return Drive(freq, dur, invalid, z_idle, z_vis, key, k_next, self.target(sim), end, ns, path)

    def conclude(self, sim: Sim, d: Drive, hit) -> Transition:
        """The control cycle of ``drive`` ``d``, given its ``passage.first_hit`` of the star."""
        prm = sim.params
        freq, dur = d.freq, d.dur
        touched, t_hit, at_hit = hit
        success = touched & (sim.time >= sim.move_times[-1])
        pose = jnp.where(success | (touched & self.static.card), at_hit, d.end)   # the mission ends there
        driven = jnp.where(success, t_hit, dur)
        vision = jnp.where(success, 0.0, jnp.maximum(0.0, prm.vision_s + prm.vision_std_s * d.z_vis))
        ns = dynamics.idle(d.noise, d.z_idle, vision, sim.robot)
        used = energy.add_cycle_energy(sim.energy, freq, driven, vision, sim.robot)
        new = sim.replace(pose=pose, noise=ns, time=sim.time + driven + vision, energy=used,
                          steps=sim.steps + 1, key=d.key)
        tgt = self.target(new)  # progress is measured to the star as it stands now
        before = jnp.linalg.norm(sim.pose[:2] - tgt[:2])
        after = jnp.linalg.norm(pose[:2] - tgt[:2])
        r_prog = prm.reward_progress * (before - after)
        r_time = -prm.reward_time * (driven + vision)
        r_succ = prm.reward_success * success
        truncated = ((new.time >= prm.max_time_s) | (used >= sim.robot.power.battery_j)) & ~success
        metrics = self.metrics_of(new, freq_khz=freq, duration_s=dur, invalid_action=d.invalid,
                                  success=success, touched=touched,
                                  **{"reward/progress": r_prog, "reward/time": r_time,
                                     "reward/success": r_succ})
        return Transition(new, metrics, r_prog + r_time + r_succ, success, truncated, d.k_next)

    def transition(self, sim: Sim, action) -> Transition:
        """Physics of one control cycle: drive, then the vision pipeline runs.

        The robot reaches the star when its centre passes within ``success_radius_cm``
        of it at any moment of the drive (``passage.first_hit`` on the drive's arcs):
        an upright card stops it there, a floor star is driven over; the mission ends at
        that moment. A moving star counts once it is at its last placement.
        """
        d = self.drive(sim, action)
        return self.conclude(sim, d, passage.first_hit(d.path, d.star, sim.params.success_radius_cm,
                                                         exact=self.static.exact_hit))

    def transition_batch(self, sims: Sim, actions, live=None, caps: tuple[int, ...] | None = None) -> Transition:
        """``vmap(transition)`` over a batch of envs (leading axis), with the swept-path test
        run only on the drives that came near their star (``passage.may_hit``; and, with
        ``live`` (n,) bool, only on live envs: the others' cycles report no hit), compacted
        into ``caps`` (default ``hit_caps``; ``batch.where_compacted``). The same
        transitions as ``vmap(transition)`` (float32 rounding aside; tested). The test's
        arccos and atan2s were about a third of a step's time (``benchmarks/throughput.py``).

        The drives are integrated with ``FIRST_KICK_SLOTS`` kick slots, and those that used all
        of them (``passage.saturated``) again with ``kick_slots``, compacted (``default_caps``),
        with their success test: every drive is the full one (tested), and the batch pays for
        all ``kick_slots`` only where a drive had ``FIRST_KICK_SLOTS`` kicks or more."""
        slots = min(FIRST_KICK_SLOTS, self.static.kick_slots)
        two_tier = slots < self.static.kick_slots
        d = jax.vmap(functools.partial(self.drive, slots=slots))(sims, actions)
        radius = sims.params.success_radius_cm
        n = radius.shape[0]
        live = jnp.ones((n,), bool) if live is None else live
        near = jax.vmap(passage.may_hit)(d.path, d.star, radius) & live
        redo = jax.vmap(functools.partial(passage.saturated, slots=slots))(d.path) if two_tier else None
        caps = hit_caps(n) if caps is None else caps
        test = functools.partial(passage.first_hit, exact=self.static.exact_hit)
        none = (jnp.zeros((n,), bool), jnp.zeros((n,), d.end.dtype), d.end)
        hit = where_compacted(near & ~redo if two_tier else near, test, (d.path, d.star, radius), none, caps)
        d = d._replace(path=None)
        if two_tier:
            # the drives that used every slot: again with all of them, and their swept-path test
            def full(sim, action, live_i):
                e = self.drive(sim, action)
                r = sim.params.success_radius_cm
                got = test(e.path, e.star, r)
                near_i = passage.may_hit(e.path, e.star, r) & live_i
                hit_i = jax.tree_util.tree_map(lambda x, y: jnp.where(near_i, x, y), got,
                                               (jnp.bool_(False), jnp.zeros((), e.end.dtype), e.end))
                return e._replace(path=None), hit_i
            d, hit = where_compacted(redo, full, (sims, actions, live), (d, hit), default_caps(n))
        return jax.vmap(self.conclude)(sims, d, hit)

    # ----------------------------------------------------------------- brax API
    def reset(self, rng: jax.Array, params: EnvParams | None = None) -> State:
        sim = self.reset_sim(rng, params)
        return State(pipeline_state=sim, obs=self.observe(sim), reward=jnp.float32(0.0),
                     done=jnp.float32(0.0), metrics=self.metrics_of(sim),
                     info={"truncation": jnp.float32(0.0)})

    def step(self, state: State, action) -> State:
        tr = self.transition(state.pipeline_state, action)
        done = tr.terminated | tr.truncated
        return state.replace(pipeline_state=tr.sim, obs=self.observe(tr.sim),
                             reward=tr.reward.astype(jnp.float32), done=done.astype(jnp.float32),
                             metrics=tr.metrics, info={**state.info, "truncation": tr.truncated.astype(jnp.float32)})
