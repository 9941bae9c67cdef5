"""The ``peel`` command line: one entry point, one module per subcommand.

Each module ``peel_ros.cli.<name>`` defines ``add_parser(subparsers)`` which registers its
subcommand and sets ``func`` (called with the parsed args, returning an exit code).
Modules are imported lazily so that ``peel simulate`` never imports rclpy or OpenCV.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys

from peel_ros.config import ConfigError

SUBCOMMANDS = ("simulate", "sweep", "optimize", "estimate", "vision", "gap", "conformance", "bag")


class UserError(Exception):
    """Bad input from the user: printed as one clear line, exit code 2."""


def emit_json(obj) -> None:
    """Print a JSON object (the --json contract) on stdout."""
    json.dump(obj, sys.stdout, indent=2, sort_keys=False, default=float)
    sys.stdout.write("\n")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="peel", description="Pizza-peel manipulator tools (ROS-free core).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in SUBCOMMANDS:
        if only is not None and name != only:
            continue
        mod = importlib.import_module(f"peel_ros.cli.{name}")
        mod.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    only = argv[0] if argv and argv[0] in SUBCOMMANDS else None
    parser = build_parser(only)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ConfigError, UserError) as e:
        print(f"peel {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"peel {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
