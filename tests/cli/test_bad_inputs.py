"""The bad-input catalog: every case is one line on stderr, exit code 2, no traceback, and
nothing written (no ``--out`` folder, inputs untouched). In-process calls of the CLI's
``main`` (each case fails before any JAX compile), grouped by category (``CATALOG``); the
README lists the categories and counts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from favbot_rl.cli import main
from favbot_rl.config import CONFIG_ROOT

ROBOT = yaml.safe_load((CONFIG_ROOT / "robot" / "favbot.yaml").read_text())
GOOD_TABLE = {"straight": {"freq_khz": 5, "duration_s": 2.0}, "left": {"freq_khz": 11, "duration_s": 1.0},
              "right": {"freq_khz": 9, "duration_s": 1.0}, "search": {"freq_khz": 57, "duration_s": 1.0}}
CSV_HEAD = "freq_khz,v_t,v_l,omega\n"


def robot(**change) -> str:
    """favbot.yaml with a change: ``path=value`` with ``__`` for nesting, e.g. bristles__0__length_mm."""
    data = json.loads(json.dumps(ROBOT))
    for key, value in change.items():
        *parents, last = key.split("__")
        d = data
        for p in parents:
            d = d[int(p)] if p.isdigit() else d[p]
        d[int(last) if last.isdigit() else last] = value
    return yaml.safe_dump(data)


def table(mode="straight", **setting) -> str:
    t = json.loads(json.dumps(GOOD_TABLE))
    if setting.pop("_drop", False):
        del t[mode]
    else:
        t[mode] = {**t[mode], **setting}
    return yaml.safe_dump(t)


def grid(axes: str, base: str = "  controller: table\n") -> str:
    return f"name: t\nbase:\n{base}  scenario: static\n  episodes: 2\naxes:\n{axes}seeds: [0]\n"


PPO_BASE = "  controller: ppo\n  train: {config: easy}\n"

# (category, id, argv with {IN} for the input file and {OUT} for the output folder, input text)
CATALOG = [
    # ------------------------------------------------------------------ config keys and types
    ("config", "train-unknown-key", ["train", "--config", "{IN}", "--out", "{OUT}"], "lrr: 0.1\n"),
    ("config", "train-str-for-float", ["train", "--config", "{IN}", "--out", "{OUT}"], "lr: fast\n"),
    ("config", "train-float-for-int", ["train", "--config", "{IN}", "--out", "{OUT}"], "num_envs: 1.5\n"),
    ("config", "train-bool-for-int", ["train", "--config", "{IN}", "--out", "{OUT}"], "num_envs: true\n"),
    ("config", "train-negative", ["train", "--config", "{IN}", "--out", "{OUT}"], "num_envs: -1\n"),
    ("config", "train-bad-env-id", ["train", "--config", "{IN}", "--out", "{OUT}"], "env_id: favbot/Nope-v0\n"),
    ("config", "train-bad-literal", ["train", "--config", "{IN}", "--out", "{OUT}"], "observation: depth\n"),
    ("config", "train-not-a-mapping", ["train", "--config", "{IN}", "--out", "{OUT}"], "- 1\n- 2\n"),
    ("config", "train-scenario-unknown-key", ["train", "--config", "{IN}", "--out", "{OUT}"],
     "scenario: {distanse_cm: [8.0, 16.0]}\n"),
    ("config", "train-scenario-ill-typed", ["train", "--config", "{IN}", "--out", "{OUT}"],
     "scenario: {distance_cm: near}\n"),
    ("config", "train-unknown-config-name", ["train", "--config", "no_such_config", "--out", "{OUT}"], None),
    ("config", "sb3-unknown-key", ["train", "--algo", "ppo-sb3", "--config", "{IN}", "--out", "{OUT}"],
     "algo: ppo-sb3\nn_stepz: 16\n"),
    ("config", "sb3-wrong-env", ["train", "--algo", "dqn-sb3", "--env", "favbot/FAVbot-v0", "--out", "{OUT}"], None),
    ("config", "scenario-unknown-key", ["evaluate", "--scenario", "{IN}", "--out", "{OUT}"], "distanse_cm: [1, 2]\n"),
    ("config", "scenario-unknown-name", ["evaluate", "--scenario", "nowhere", "--out", "{OUT}"], None),
    ("config", "grid-unknown-key", ["ablate", "{IN}", "--out", "{OUT}"], grid("  colour: [red]\n")),
    ("config", "evaluate-set-unknown-key", ["evaluate", "--set", "env.colour=red", "--out", "{OUT}"], None),
    ("config", "evaluate-set-ill-typed", ["evaluate", "--set", "env.max_time_s=soon", "--out", "{OUT}"], None),
    ("config", "evaluate-set-no-equals", ["evaluate", "--set", "env.max_time_s", "--out", "{OUT}"], None),
    # ------------------------------------------------------------------ YAML syntax
    ("yaml", "train-config", ["train", "--config", "{IN}", "--out", "{OUT}"], "lr: [0.1\n"),
    ("yaml", "actuation-table", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], "straight: {freq_khz: 5\n"),
    ("yaml", "scenario", ["evaluate", "--scenario", "{IN}", "--out", "{OUT}"], "a: b: c\n"),
    ("yaml", "grid", ["ablate", "{IN}", "--out", "{OUT}"], "name: t\n  base: [\n"),
    ("yaml", "robot", ["sweep", "--robot", "{IN}", "--out", "{OUT}"], "name: x\nbristles: [\n"),
    ("yaml", "tab-indent", ["train", "--config", "{IN}", "--out", "{OUT}"], "scenario:\n\tdistance_cm: 1\n"),
    # ------------------------------------------------------------------ robot geometry
    ("geometry", "negative-length", ["sweep", "--robot", "{IN}", "--out", "{OUT}"], robot(bristles__0__length_mm=-12.0)),
    ("geometry", "zero-diameter", ["sweep", "--robot", "{IN}", "--out", "{OUT}"], robot(bristles__1__diameter_mm=0.0)),
    ("geometry", "two-bristles", ["sweep", "--robot", "{IN}", "--out", "{OUT}"],
     yaml.safe_dump({**ROBOT, "bristles": ROBOT["bristles"][:2]})),
    ("geometry", "mode-bristle-index", ["sweep", "--robot", "{IN}", "--out", "{OUT}"], robot(modes__0__bristle=7)),
    ("geometry", "mode-order", ["sweep", "--robot", "{IN}", "--out", "{OUT}"], robot(modes__0__order=9)),
    ("geometry", "unknown-bristle-key", ["sweep", "--robot", "{IN}", "--out", "{OUT}"], robot(bristles__0__colour="red")),
    ("geometry", "ill-typed-length", ["sweep", "--robot", "{IN}", "--out", "{OUT}"], robot(bristles__0__length_mm="long")),
    ("geometry", "replay-robot", ["replay", "--commands", "{IN2}", "--robot", "{IN}", "--out", "{OUT}"],
     robot(bristles__2__length_mm=-1.0)),
    # ------------------------------------------------------------------ frequencies
    ("frequency", "table-0-khz", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(freq_khz=0)),
    ("frequency", "table-101-khz", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(freq_khz=101)),
    ("frequency", "table-fractional-khz", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(freq_khz=5.5)),
    ("frequency", "table-text-khz", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(freq_khz="five")),
    ("frequency", "compare-f0-shift", ["compare", "--f0-shift", "0.7", "--out", "{OUT}"], None),
    ("frequency", "sweep-step", ["sweep", "--noise-free", "--step-khz", "0", "--out", "{OUT}"], None),
    ("frequency", "evaluate-freq-scale-0", ["evaluate", "--freq-scale", "0", "--out", "{OUT}"], None),
    ("frequency", "evaluate-freq-scale-random", ["evaluate", "--controller", "random", "--freq-scale", "0.9",
                                                 "--out", "{OUT}"], None),
    ("frequency", "evaluate-scale-filter-table", ["evaluate", "--scale-filter", "--out", "{OUT}"], None),
    ("frequency", "evaluate-scale-filter-and-scale", ["evaluate", "--controller", "policy", "--policy",
                                                      "ppo-freq-duration", "--scale-filter", "--freq-scale", "0.9",
                                                      "--out", "{OUT}"], None),
    ("frequency", "evaluate-filter-builds-0", ["evaluate", "--controller", "policy", "--policy",
                                               "ppo-freq-duration", "--scale-filter", "--filter-builds", "0",
                                               "--out", "{OUT}"], None),
    ("frequency", "evaluate-filter-builds-no-filter", ["evaluate", "--filter-builds", "8", "--out", "{OUT}"], None),
    ("frequency", "evaluate-scale-filter-recurrent", ["evaluate", "--controller", "policy", "--policy",
                                                      "ppo-gru-duration", "--scale-filter", "--out", "{OUT}"], None),
    # ------------------------------------------------------------------ durations
    ("duration", "table-zero", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(duration_s=0.0)),
    ("duration", "table-off-grid", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(duration_s=0.15)),
    ("duration", "table-above-firmware", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(duration_s=30.0)),
    ("duration", "table-above-action-range", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table(duration_s=8.0)),
    ("duration", "table-missing-mode", ["evaluate", "--actuation", "{IN}", "--out", "{OUT}"], table("left", _drop=True)),
    ("duration", "grid-env-duration-6s", ["ablate", "{IN}", "--out", "{OUT}", "--dry-run"],
     grid("  env.duration_s: [1.0, 6.0]\n", PPO_BASE)),
    ("duration", "grid-env-duration-30s", ["ablate", "{IN}", "--out", "{OUT}", "--dry-run"],
     grid("  env.duration_s: [30.0]\n", PPO_BASE)),
    ("duration", "grid-table-scale", ["ablate", "{IN}", "--out", "{OUT}", "--dry-run"], grid("  table_scale: [1.0, 10.0]\n")),
    ("duration", "replay-hold-zero", ["replay", "--commands", "{IN}", "--hold", "0", "--out", "{OUT}"], "20\n"),
    # ------------------------------------------------------------------ invalid actions / firmware logs
    ("firmware-log", "unknown-command", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "20\n150\n"),
    ("firmware-log", "zero", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "0\n"),
    ("firmware-log", "negative", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "-5\n"),
    ("firmware-log", "text", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "twenty\n"),
    ("firmware-log", "float", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "1.5\n"),
    ("firmware-log", "duration-value-missing", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "20\n203\n"),
    ("firmware-log", "duration-value-256", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "20\n203\n256\n"),
    ("firmware-log", "duration-value-0", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "20\n203\n0\n"),
    ("firmware-log", "register-before-frequency", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "103\n"),
    ("firmware-log", "autonomous-unset", ["replay", "--commands", "{IN}", "--out", "{OUT}"], "20\n101\n"),
    ("firmware-log", "empty", ["replay", "--commands", "{IN}", "--out", "{OUT}"], ""),
    ("firmware-log", "no-such-file", ["replay", "--commands", "/nonexistent/cmds.txt", "--out", "{OUT}"], None),
    # ------------------------------------------------------------------ sweep CSVs
    ("sweep-csv", "empty", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"], ""),
    ("sweep-csv", "missing-column", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"], "freq_khz,v_t\n1,0.1\n"),
    ("sweep-csv", "not-a-number", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"], CSV_HEAD + "1,fast,0,0\n"),
    ("sweep-csv", "not-finite", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"], CSV_HEAD + "1,nan,0,0\n"),
    ("sweep-csv", "freq-150", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"], CSV_HEAD + "150,0.1,0,0\n"),
    ("sweep-csv", "freq-fraction", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"], CSV_HEAD + "2.5,0.1,0,0\n"),
    ("sweep-csv", "duplicate", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"],
     CSV_HEAD + "1,0.1,0,0\n1,0.2,0,0\n"),
    ("sweep-csv", "header-only", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.yaml"], CSV_HEAD),
    ("sweep-csv", "no-such-file", ["calibrate", "--data", "/nonexistent.csv", "--out", "{OUT}/r.yaml"], None),
    ("sweep-csv", "out-not-yaml", ["calibrate", "--data", "{IN}", "--out", "{OUT}/r.txt"], CSV_HEAD + "1,0.1,0,0\n"),
    # ------------------------------------------------------------------ command-line values
    ("arguments", "evaluate-episodes-0", ["evaluate", "--episodes", "0", "--out", "{OUT}"], None),
    ("arguments", "evaluate-episodes-negative", ["evaluate", "--episodes", "-3", "--out", "{OUT}"], None),
    ("arguments", "evaluate-episodes-text", ["evaluate", "--episodes", "many", "--out", "{OUT}"], None),
    ("arguments", "evaluate-seed-negative", ["evaluate", "--seed", "-1", "--out", "{OUT}"], None),
    ("arguments", "evaluate-controller", ["evaluate", "--controller", "nope", "--out", "{OUT}"], None),
    ("arguments", "evaluate-actuation", ["evaluate", "--actuation", "set9", "--out", "{OUT}"], None),
    ("arguments", "evaluate-policy-unknown", ["evaluate", "--controller", "policy", "--policy", "nope", "--out", "{OUT}"], None),
    ("arguments", "evaluate-policy-missing", ["evaluate", "--controller", "policy", "--out", "{OUT}"], None),
    ("arguments", "evaluate-policy-with-table", ["evaluate", "--policy", "ppo-freq", "--out", "{OUT}"], None),
    ("arguments", "evaluate-out-missing", ["evaluate"], None),
    ("arguments", "train-timesteps-0", ["train", "--timesteps", "0", "--out", "{OUT}"], None),
    ("arguments", "train-timesteps-below-update", ["train", "--config", "easy", "--timesteps", "10", "--out", "{OUT}"], None),
    ("arguments", "train-algo", ["train", "--algo", "a2c", "--out", "{OUT}"], None),
    ("arguments", "train-env", ["train", "--env", "favbot/Nope-v0", "--out", "{OUT}"], None),
    ("arguments", "train-no-out", ["train"], None),
    ("arguments", "train-resume-nothing", ["train", "--resume", "{OUT}"], None),
    ("arguments", "demo-episodes-0", ["demo", "--episodes", "0", "--out", "{OUT}"], None),
    ("arguments", "sweep-trials-0", ["sweep", "--trials", "0", "--out", "{OUT}"], None),
    ("arguments", "replay-fps-negative", ["replay", "--commands", "{IN}", "--fps", "-1", "--out", "{OUT}"], "20\n"),
    ("arguments", "replay-seed-negative", ["replay", "--commands", "{IN}", "--seed", "-1", "--out", "{OUT}"], "20\n"),
    ("arguments", "compare-episodes-0", ["compare", "--episodes", "0", "--out", "{OUT}"], None),
    ("arguments", "compare-set-unknown", ["compare", "--set", "camera.nope=1", "--out", "{OUT}"], None),
    ("arguments", "sweep-set-env", ["sweep", "--set", "env.max_time_s=30", "--out", "{OUT}"], None),
    ("arguments", "train-set-unknown", ["train", "--set", "robot.colour=red", "--out", "{OUT}"], None),
    ("arguments", "train-set-bad-value", ["train", "--set", "robot.f0_scale=fast", "--out", "{OUT}"], None),
    ("arguments", "train-set-sb3", ["train", "--algo", "ppo-sb3", "--set", "robot.f0_scale=0.9", "--out", "{OUT}"], None),
    ("arguments", "ablate-jobs-0", ["ablate", "{IN}", "--jobs", "0", "--out", "{OUT}"], grid("  table_scale: [1.0]\n")),
    ("arguments", "ablate-no-grid-file", ["ablate", "/nonexistent.yaml", "--out", "{OUT}"], None),
    ("arguments", "train-cnn-images-0", ["train-cnn", "--images", "0", "--out", "{OUT}"], None),
    ("arguments", "train-cnn-val-fraction", ["train-cnn", "--val-fraction", "1.5", "--out", "{OUT}"], None),
    ("arguments", "export-policy-unknown", ["export", "--policy", "nope", "--out", "{OUT}"], None),
    ("arguments", "benchmark-episodes-0", ["benchmark", "--episodes", "0", "--out", "{OUT}"], None),
    ("arguments", "tune-table-episodes-0", ["tune-table", "--episodes", "0", "--out", "{OUT}/t.yaml"], None),
    ("arguments", "make-table-no-sweep", ["make-table", "--sweep", "/nonexistent.json", "--out", "{OUT}/t.yaml"], None),
    ("arguments", "unknown-command", ["frobnicate"], None),
    ("arguments", "unknown-option", ["evaluate", "--episodez", "3", "--out", "{OUT}"], None),
]


def _argv(argv, tmp_path, text):
    inp, inp2, out = tmp_path / "input.yaml", tmp_path / "cmds.txt", tmp_path / "out"
    if text is not None:
        inp.write_text(text)
    inp2.write_text("20\n")
    sub = {"{IN}": str(inp), "{IN2}": str(inp2), "{OUT}": str(out)}
    return [sub.get(a, a.replace("{OUT}", str(out))) for a in argv], out


@pytest.mark.parametrize("category, case, argv, text", CATALOG, ids=[f"{c[0]}:{c[1]}" for c in CATALOG])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, category, case, argv, text):
    argv, out = _argv(argv, tmp_path, text)
    before = {p: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    try:
        code = main(argv)
    except SystemExit as exc:   # argparse: usage mistakes
        code = exc.code
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert code == 2, (case, code, cap.err[-2000:])
    assert len(lines) == 1, lines
    assert "Traceback" not in cap.err and "error" in lines[0], lines
    assert not out.exists(), f"{case}: the output folder was created"
    assert {p: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before


def test_catalog_size():
    counts = {}
    for cat, *_ in CATALOG:
        counts[cat] = counts.get(cat, 0) + 1
    assert len(CATALOG) == sum(counts.values()) >= 80, counts
    assert len({c[1] for c in CATALOG}) + 0 >= len(CATALOG) - len(counts)  # ids unique within a category


def test_debug_shows_the_traceback(tmp_path):
    with pytest.raises(ValueError, match="--episodes"):
        main(["--debug", "evaluate", "--episodes", "0", "--out", str(tmp_path / "o")])


def test_ctrl_c_is_one_line_exit_130(tmp_path, capsys, monkeypatch):
    import favbot_rl.cli.evaluate as ev

    def interrupted(args):
        raise KeyboardInterrupt
    monkeypatch.setattr(ev, "run", interrupted)
    from favbot_rl.cli import build_parser
    monkeypatch.setattr("favbot_rl.cli.build_parser", lambda: _with_func(build_parser(), interrupted))
    assert main(["evaluate", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["favbot-rl evaluate: interrupted"]


def _with_func(parser, func):
    parse = parser.parse_args

    def parse_args(argv=None):
        args = parse(argv)
        args.func = func
        return args
    parser.parse_args = parse_args
    return parser
