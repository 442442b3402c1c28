"""The ``favbot-rl`` command line: one sub-command per module in ``favbot_rl.commands``."""

from __future__ import annotations

import argparse
import importlib
import sys

#: sub-command name -> module defining ``register(subparsers)``; the module's parser sets
#: ``func`` (called with the parsed args, returns an exit code or None).
COMMANDS = {
    "demo": "favbot_rl.commands.demo",
    "sweep": "favbot_rl.commands.sweep",
    "train-cnn": "favbot_rl.commands.train_cnn",
    "replay": "favbot_rl.commands.replay",
    "calibrate": "favbot_rl.commands.calibrate",
    "export": "favbot_rl.commands.export",
    "train": "favbot_rl.commands.train",
    "evaluate": "favbot_rl.commands.evaluate",
    "policies": "favbot_rl.commands.policies",
    "compare": "favbot_rl.commands.compare",
    "ablate": "favbot_rl.commands.ablate",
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


if __name__ == "__main__":
    sys.exit(main())
