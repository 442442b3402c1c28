"""The ``favbot-rl`` command line: one sub-command per module in ``favbot_rl.cli``."""

from __future__ import annotations

import argparse
import importlib
import sys

#: sub-command name -> module defining ``register(subparsers)``; the module's parser sets
#: ``func`` (called with the parsed args, returns an exit code or None).
COMMANDS = {
    "demo": "favbot_rl.cli.demo",
    "sweep": "favbot_rl.cli.sweep",
    "train-cnn": "favbot_rl.cli.train_cnn",
    "replay": "favbot_rl.cli.replay",
    "calibrate": "favbot_rl.cli.calibrate",
    "export": "favbot_rl.cli.export",
    "train": "favbot_rl.cli.train",
    "evaluate": "favbot_rl.cli.evaluate",
    "policies": "favbot_rl.cli.policies",
    "compare": "favbot_rl.cli.compare",
    "ablate": "favbot_rl.cli.ablate",
    "make-table": "favbot_rl.cli.make_table",
    "tune-table": "favbot_rl.cli.tune_table",
    "benchmark": "favbot_rl.cli.benchmark",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="favbot-rl", description=__doc__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in COMMANDS.values():
        importlib.import_module(module).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        code = args.func(args)
    except ValueError as exc:  # bad input: one clear line, no traceback
        print(f"favbot-rl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return int(code or 0)

