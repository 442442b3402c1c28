"""Ablation grids: a YAML file of base settings, axes and seeds, expanded and run cell by cell.

A grid file (``configs/ablations/*.yaml``)::

    name: actuation                 # optional, used in the summary title
    base:                           # settings shared by every cell (all optional)
      controller: table             # table | oracle | policy | ppo
      actuation: set1               # table / oracle: table name (configs/actuation/) or YAML path
      table_scale: 1.0              # durations of the table x this (ActuationTable.scaled)
      scenario: static              # evaluation scenario: static | moving | a ScenarioConfig YAML
      episodes: 300                 # evaluation episodes per cell
      env:                          # EnvConfig overrides, nested (strictly checked)
        max_time_s: 300.0
    axes:                           # dotted key -> list of values; the grid is their product
      actuation: [set1, set2]
      env.vision_s: [3.59, 1.0, 0.3]
    seeds: [0, 1, 2]                # every grid point runs every seed

The axis ``cases`` is special: its values are mappings that set several keys together
(``- {actuation: set1, table_scale: 0.5}``), for comparisons that are not a full product;
a case may carry ``label: NAME``, its name in cell ids, tables and plots. Mappings under
``env`` / ``robot`` / ``camera`` / ``train`` may be nested or dotted, and an axis over one
of them may take mappings (``robot: [{f0_shift: -0.05}, {substrate: teflon}]``).

Keys (everything is validated by ``load_grid`` before anything runs: an unknown key, an
empty axis, a value of the wrong type or out of range -> ``ValueError`` naming the key,
the value and the valid choices):

* ``controller``: ``table`` (the paper's CNN + table) and ``oracle`` (true class + table) are
  evaluated only; ``policy`` evaluates ``policy`` (a shipped policy name or a run
  directory); ``ppo`` trains a policy, then evaluates it greedily.
* ``actuation``, ``table_scale``: the table / oracle controllers' table.
* ``scenario``, ``env.scenario.<ScenarioConfig field>``: the evaluation scenario.
* ``episodes``: evaluation episodes per cell.
* ``eval_seed`` (default 0; 1000 for ``ppo``): the evaluation PRNG seed is ``eval_seed +
  seed``. A ``ppo`` cell trains with seed ``seed`` and its evaluation seeds must not be
  training seeds; a grid mixing ``ppo`` and other controllers must set ``eval_seed`` (in
  ``base``) so that every cell meets the same evaluation episodes.
* ``env.<EnvConfig field>``: the cell's env (evaluation, and training for ``ppo``; every
  controller is evaluated on the ``EnvConfig`` defaults + these, a train config's own
  ``max_time_s`` / reward shaping being training-only), e.g.
  ``env.vision_s``, ``env.action_mode`` (frequency | duration | duration_flat | modes),
  ``env.observation`` (pixels | class | bearing), ``env.modes_table``.
* ``robot.f0_shift`` (every resonance x (1 + shift), in (-0.5, 0.5)), ``robot.substrate``
  (glass | teflon | silicon), ``robot.<RobotConfig field>``: a robot derived from
  ``env.robot``, written to ``DIR/derived/robot-<hash>.yaml`` and used by the cell's env.
* ``camera.<CameraConfig field>`` (e.g. ``camera.hfov_deg``, 0 < hfov < 170): likewise a
  camera derived from ``env.camera`` (``DIR/derived/camera-<hash>.yaml``).
* ``train.config`` (required for ``ppo``: a ``configs/train/`` name or YAML path),
  ``train.timesteps`` (total env steps), ``train.scenario`` (training scenario, replaces
  the config's), ``train.ppo.<PPOConfig field>`` (e.g. ``num_envs``), ``train.env.<EnvConfig
  field>`` and ``train.env.scenario.<field>``: training-only overrides, on top of the cell's
  env (e.g. ``train.env.robot: favbot`` trains on the nominal robot while ``robot.*``
  perturbs the evaluated one; ``train.env.scenario.robot_randomization: 0`` turns domain
  randomisation off in training). See ``favbot_rl.analysis.ablate.resolve`` for the layering.

Outputs under ``DIR``: ``cells/<id>/config.json`` (settings + every resolved config) and
``metrics.json`` (``favbot_rl.analysis.evaluate`` metrics, ``wall_s``; ``train``: run, wall time,
env steps) or ``error.txt``; ``runs/`` (training runs, shared between cells that train the
same thing, see ``favbot_rl.analysis.ablate.cells``); ``derived/``; ``summary.json``, ``summary.md``,
``summary.png``. A cell with ``metrics.json`` is skipped when the grid runs again.

Execution (``run_grid``): in-process, local ``spawn`` processes (``jobs``), or Ray tasks
(``address``; ``favbot_rl.analysis.ablate.ray_backend`` says why Ray).
"""

from favbot_rl.analysis.ablate.cells import run_cell
from favbot_rl.analysis.ablate.grid import (
                                   CASES,
                                   CONTROLLERS,
                                   DEFAULTS,
                                   Cell,
                                   Grid,
                                   expand,
                                   load_grid,
                                   parse_grid,
                                   point_id,
)
from favbot_rl.analysis.ablate.resolve import resolve
from favbot_rl.analysis.ablate.runner import run_grid
from favbot_rl.analysis.ablate.summary import markdown, plot, summarize, write_summary

__all__ = ["CASES", "CONTROLLERS", "DEFAULTS", "Cell", "Grid", "expand", "load_grid", "markdown",
           "parse_grid", "plot", "point_id", "resolve", "run_cell", "run_grid", "summarize",
           "write_summary"]
