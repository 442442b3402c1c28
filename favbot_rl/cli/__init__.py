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


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage mistake reported in one line (``--help`` shows the usage)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="favbot-rl", description=__doc__)
    parser.add_argument("--debug", action="store_true",
                        help="show the full traceback of an error (any position on the command line)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for module in COMMANDS.values():
        importlib.import_module(module).register(sub)
    return parser


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: list[str] | None = None) -> int:
    """Run one command. Every error a user can cause (a bad value or config: ``ValueError``,
    ``ConfigError``; a YAML syntax error; a missing or unreadable file: ``OSError``) is one
    line on stderr and exit code 2, Ctrl-C is one line and 130; ``--debug`` re-raises with
    the traceback instead."""
    import yaml

    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    args = build_parser().parse_args(argv)
    args.debug = debug
    where = f"favbot-rl {args.command}"
    try:
        code = args.func(args)
    except KeyboardInterrupt:
        if debug:
            raise
        print(f"{where}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, yaml.YAMLError, OSError) as exc:  # bad input: one clear line, no traceback
        if debug:
            raise
        what = "YAML error: " if isinstance(exc, yaml.YAMLError) else ""
        print(f"{where}: error: {what}{_one_line(exc)}", file=sys.stderr)
        return 2
    return int(code or 0)
