"""A cell's flat settings -> its typed configs (``resolve``): validation and running share it.

The evaluation env (every controller): the ``EnvConfig`` defaults (``configs/env/default``)
-- for ``policy`` / ``ppo`` with the policy's interface (``action_mode``, ``duration_s``,
``observation``, ``modes_table``), robot and camera taken from its training env -- then
the cell's ``env.<field>`` overrides, then the robot / camera derived from ``robot.*`` /
``camera.*`` (written as YAML under ``DIR/derived/`` and named by ``env.robot`` /
``env.camera``). So every controller of a grid is evaluated under the same conditions; a
train config's mission time limit and reward shaping apply to its training only.

The training env (``ppo``): the train config's env (``resolve_env_config``: its ``env_id``'s
env config with the config's scenario / max_time_s / reward_time / ... overrides), the
same ``env.<field>`` overrides and derived robot / camera, then ``train.env.<field>``
(training only, on top). The policy's interface cannot differ between the two.

The scenario: a cell is evaluated on ``scenario`` + ``env.scenario.*``; a ``ppo`` cell trains
on its train config's scenario (``train.scenario`` replaces it, ``train.env.scenario.*``
changes fields of it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any, Mapping

from favbot_rl.actuation import load_table
from favbot_rl.agents.config import PPOConfig, resolve_env_config
from favbot_rl.analysis.evaluate import load_scenario
from favbot_rl.camera import CameraConfig
from favbot_rl.config import ConfigError, deep_merge, from_dict, load, save, set_dotted, to_dict
from favbot_rl.control.learned import POLICY_ROOT, _load_configs, shipped_policies
from favbot_rl.control.table import table_actions
from favbot_rl.envs.config import EnvConfig, ScenarioConfig
from favbot_rl.envs.core import robot_configs
from favbot_rl.physics.dynamics import model_version
from favbot_rl.physics.params import SUBSTRATES, RobotConfig, load_robot, shift_resonances

#: dotted-key roots whose values may be nested mappings (flattened to dotted keys)
PREFIXES = ("env", "robot", "camera", "train")
#: default evaluation seed offset of a ppo cell (its training seed is the cell seed)
DEFAULT_PPO_EVAL_SEED = 1000

#: EnvConfig fields that define the policy's interface: the same for training and evaluation
INTERFACE_FIELDS = ("action_mode", "duration_s", "observation", "modes_table")
#: fields of a policy's training env its evaluation env keeps (before the cell's env.*)
FROM_TRAINING = INTERFACE_FIELDS + ("robot", "camera")
TRAIN_KEYS = ("config", "timesteps", "scenario", "ppo", "env")
#: camera fields a cell may not change (the CNN and the policy networks take 30 x 40 frames)
FIXED_CAMERA_FIELDS = ("rows", "cols")


@dataclasses.dataclass(frozen=True)
class Derived:
    """A robot or camera config derived from a cell's ``robot.*`` / ``camera.*`` keys."""
    kind: str           # "robot" | "camera"
    cfg: Any            # RobotConfig | CameraConfig
    ident: str          # "<kind>-<content hash>": the file DIR/derived/<ident>.yaml

    @property
    def placeholder(self) -> str:
        return f"derived:{self.ident}"

    def path(self, out: str | Path) -> Path:
        return Path(out).resolve() / "derived" / f"{self.ident}.yaml"


@dataclasses.dataclass(frozen=True)
class Resolved:
    controller: str
    episodes: int
    eval_seed: int               # the evaluation PRNG seed (eval_seed + cell seed)
    scenario: Any                # ScenarioConfig of the evaluation
    env: Any                     # EnvConfig of the evaluation
    table: Any                   # ActuationTable (fixed controllers: the scaled table driven)
    policy: str | None = None    # controller policy: its name or run directory
    ppo: Any = None              # PPOConfig (seed = the cell seed) of a ppo cell
    train_env: Any = None        # EnvConfig a ppo cell trains on
    derived: tuple = ()          # Derived configs, placeholders in env / train_env until written
    run_name: str | None = None  # ppo: DIR/runs/<run_name> (shared by cells training the same)

    def record(self) -> dict:
        """The resolved configs, plain (``config.json``)."""
        rec = {"controller": self.controller,
               "actuation": self.table.to_dict() if self.controller in ("table", "oracle")
               else "policy (no table)", "episodes": self.episodes, "eval_seed": self.eval_seed,
               "env": to_dict(self.env), "scenario": to_dict(self.scenario)}
        if self.policy is not None:
            rec["policy"] = self.policy
        for d in self.derived:
            rec[d.kind] = to_dict(d.cfg)
        if self.ppo is not None:
            rec["train"] = {"run": self.run_name, "config": to_dict(self.ppo),
                            "env": to_dict(self.train_env)}
        return rec

    def materialise(self, out: str | Path) -> "Resolved":
        """Write the derived configs under ``out/derived/`` (atomically, idempotent: named by
        content) and point the env configs at them."""

        def point(cfg, d, path):
            if cfg is not None and getattr(cfg, d.kind) == d.placeholder:
                return cfg.replace(**{d.kind: str(path)})
            return cfg

        env, train_env = self.env, self.train_env
        for d in self.derived:
            path = d.path(out)
            if not path.exists():
                save(d.cfg, path)
            env, train_env = point(env, d, path), point(train_env, d, path)
        return dataclasses.replace(self, env=env, train_env=train_env)


def env_model(env, derived=()) -> str:
    """The model (``dynamics.model_version``) an env config's episodes run on, its derived
    robot (a placeholder until written) taken from ``derived``: a cell's done only if its
    ``metrics.json`` names it, and a training run's name hashes it (a refitted robot of the
    same name trains afresh)."""
    stand_in = next((d.cfg for d in derived if d.kind == "robot" and env.robot == d.placeholder), None)
    return model_version(*robot_configs(env, stand_in))


def _hash(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:10]


def _split(flat: Mapping[str, Any]) -> tuple[dict, dict]:
    plain, nested = {}, {p: {} for p in PREFIXES}
    for k, v in flat.items():
        root = k.split(".")[0]
        if root in PREFIXES:
            set_dotted(nested, k, v)
        else:
            plain[k] = v
    return plain, nested


def _merge_env(base, over: Mapping, where: str):

    if not isinstance(over, Mapping):
        raise ConfigError(f"{where}: expected a mapping, got {over!r}")
    return from_dict(EnvConfig, deep_merge(to_dict(base), over), _where=where) if over else base


def _merge_scenario(base, over, where: str):

    if not isinstance(over, Mapping):
        raise ConfigError(f"{where}: expected a mapping of ScenarioConfig fields, got {over!r}")
    return from_dict(ScenarioConfig, deep_merge(to_dict(base), over), _where=where) if over else base


def load_table_checked(actuation: str, scale: float):
    """The cell's actuation table (``load_table`` then ``scaled``); ValueError if bad."""
    try:
        table = load_table(actuation)
    except OSError as exc:
        raise ValueError(f"actuation {actuation!r}: {exc}") from None
    table = table if scale == 1.0 else table.scaled(float(scale))
    table_actions(table)     # every duration must be drivable by the env (0.1..5 s)
    return table


def _scenario(name: str):

    try:
        return load_scenario(name)
    except OSError as exc:
        raise ValueError(f"scenario {name!r}: {exc}") from None


def _policy_env(name: str):
    """The training env config of a shipped policy or a run directory (without loading it)."""
    if name in shipped_policies():
        directory = POLICY_ROOT / name
    elif Path(name).is_dir() and (Path(name) / "config.yaml").exists():
        directory = Path(name)
    else:
        raise ValueError(f"policy {name!r} is not a shipped policy nor a run directory "
                         f"(config.yaml + checkpoints/); shipped policies: {shipped_policies()}")
    from favbot_rl.control.sb3_policy import is_sb3_policy_dir
    if is_sb3_policy_dir(directory):            # an SB3 policy: its env config only (no PPOConfig)
        from favbot_rl.envs.config import load_env_config
        return load_env_config(directory / "env_config.yaml")
    return _load_configs(directory)[1]


def _ppo_config(train: Mapping, seed: int):

    unknown = sorted(set(train) - set(TRAIN_KEYS))
    if unknown:
        raise ValueError(f"unknown key 'train.{unknown[0]}'; valid train keys: train.config, "
                         "train.timesteps, train.scenario, train.ppo.<PPOConfig field>, "
                         "train.env.<EnvConfig field>")
    name = train.get("config")
    if not isinstance(name, str) or not name:
        raise ValueError(f"train.config must be a configs/train/ name or a YAML path, got {name!r}")
    over = train.get("ppo", {})
    if not isinstance(over, Mapping):
        raise ValueError(f"train.ppo must be a mapping of PPOConfig fields, got {over!r}")
    hints = {"seed": "the training seed is the cell seed (seeds:)",
             "total_timesteps": "use train.timesteps",
             "scenario": "use train.scenario (a name or YAML path) or train.env.scenario.<field>"}
    for k, hint in hints.items():
        if k in over:
            raise ValueError(f"train.ppo.{k} is not a grid key: {hint}")
    over = dict(over)
    if "timesteps" in train:
        ts = train["timesteps"]
        if isinstance(ts, bool) or not isinstance(ts, int) or ts < 1:
            raise ValueError(f"train.timesteps must be an integer >= 1, got {ts!r}")
        over["total_timesteps"] = ts
    base = load(PPOConfig, name, "train")
    data = deep_merge(to_dict(base), over)
    data["seed"] = seed
    if "scenario" in train:
        if not isinstance(train["scenario"], str) or not train["scenario"]:
            raise ValueError(f"train.scenario must be a scenario name or YAML path, got "
                             f"{train['scenario']!r}")
        data["scenario"] = to_dict(_scenario(train["scenario"]))
    try:
        return from_dict(PPOConfig, data, _where="train.ppo")
    except ConfigError as exc:
        raise ConfigError(f"train (config {name!r}): {exc}") from None


def _robot(base: str, over: dict) -> Derived:

    over = dict(over)
    shift = over.pop("f0_shift", None)
    if "substrate" in over and over["substrate"] not in SUBSTRATES:
        raise ValueError(f"robot.substrate {over['substrate']!r} is not one of {sorted(SUBSTRATES)}")
    robot = load_robot(base)
    if over:
        robot = from_dict(RobotConfig, deep_merge(to_dict(robot), over), _where="robot")
    if shift is not None:
        try:
            robot = shift_resonances(robot, shift)
        except ConfigError as exc:
            raise ValueError(f"robot.f0_shift: {exc}") from None
    return Derived("robot", robot, f"robot-{_hash(to_dict(robot))}")


def _camera(base: str, over: dict) -> Derived:

    for k in FIXED_CAMERA_FIELDS:
        if k in over:
            raise ValueError(f"camera.{k} cannot change: the CNN and the policy networks take "
                             "30 x 40 frames")
    if "hfov_deg" in over:
        v = over["hfov_deg"]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < 170:
            raise ValueError(f"camera.hfov_deg must be a number of degrees with 0 < hfov_deg < "
                             f"170 (the paper's camera: 60), got {v!r}")
    cam = load(CameraConfig, base, "camera")
    cam = from_dict(CameraConfig, deep_merge(to_dict(cam), over), _where="camera")
    return Derived("camera", cam, f"camera-{_hash(to_dict(cam))}")


def _check_refs(env, where: str) -> None:
    """The robot and camera an env config names must load (name or YAML path)."""
    if not env.robot.startswith("derived:"):
        try:
            load_robot(env.robot)
        except ConfigError as exc:
            raise ConfigError(f"{where}.robot: {exc}") from None
    if not env.camera.startswith("derived:"):
        try:
            load(CameraConfig, env.camera, "camera")
        except ConfigError as exc:
            raise ConfigError(f"{where}.camera: {exc}") from None


def resolve(flat: Mapping[str, Any], seed: int = 0, out: str | Path | None = None) -> Resolved:
    """The typed configs of a cell's flat settings (defaults filled) and seed. With ``out``
    the derived robot / camera YAMLs are written under ``out/derived/`` and named by path;
    else the env configs name them ``derived:<ident>``. ``ValueError`` names a bad key/value."""

    plain, nested = _split(flat)
    env_over = dict(nested["env"])
    sc_over = env_over.pop("scenario", {})
    controller = plain["controller"]
    ppo = train_env = policy = trained = None
    if controller == "ppo":

        ppo = _ppo_config(nested["train"], seed)
        trained = resolve_env_config(ppo)
    elif controller == "policy":
        policy = plain["policy"]
        trained = _policy_env(policy)
    # evaluation: the EnvConfig defaults for every controller, a policy's interface and
    # robot / camera from its training env, then env.* (the recipe's mission time limit and
    # reward shaping are training-only)
    base = EnvConfig()
    if trained is not None:
        base = base.replace(**{f: getattr(trained, f) for f in FROM_TRAINING if hasattr(trained, f)})
    env = _merge_env(base, env_over, "env")
    derived = []
    if nested["robot"]:
        derived.append(_robot(env.robot, nested["robot"]))
    if nested["camera"]:
        derived.append(_camera(env.camera, nested["camera"]))

    def with_derived(cfg):
        for d in derived:
            cfg = cfg.replace(**{d.kind: d.placeholder})
        return cfg
    env = with_derived(env)
    _check_refs(env, "env")
    scenario = _merge_scenario(_scenario(plain["scenario"]), sc_over, "env.scenario")
    run_name = None
    if ppo is not None:
        t_over = nested["train"].get("env", {})
        if not isinstance(t_over, Mapping):
            raise ValueError(f"train.env must be a mapping of EnvConfig fields, got {t_over!r}")
        t_over = dict(t_over)
        for k in INTERFACE_FIELDS:
            if k in t_over:
                raise ValueError(f"train.env.{k}: the policy's interface ({', '.join(INTERFACE_FIELDS)}) "
                                 f"is the same in training and evaluation; set env.{k} instead")
        t_sc = t_over.pop("scenario", {})
        # training: the recipe's env, env.*, the derived robot / camera, then train.env.*
        train_env = _merge_env(with_derived(_merge_env(trained, env_over, "env")), t_over, "train.env")
        train_env = train_env.replace(scenario=_merge_scenario(train_env.scenario, t_sc,
                                                               "train.env.scenario"))
        _check_refs(train_env, "train.env")
        key = _hash({"ppo": to_dict(ppo), "env": to_dict(train_env), "model": env_model(train_env, derived)})
        run_name = f"{Path(nested['train']['config']).stem}_seed={seed}_{key}"
    if controller in ("table", "oracle"):
        table = load_table_checked(plain["actuation"], plain["table_scale"])
    else:
        table = load_table(plain["actuation"])
    default_ev = DEFAULT_PPO_EVAL_SEED if controller == "ppo" else 0
    r = Resolved(controller=controller, episodes=plain["episodes"],
                 eval_seed=plain.get("eval_seed", default_ev) + seed, scenario=scenario, env=env,
                 table=table, policy=policy, ppo=ppo, train_env=train_env, derived=tuple(derived),
                 run_name=run_name)
    return r.materialise(out) if out is not None else r

