"""``omnicert tune``: search gains with the best certified objective (docs/howto/tune.md)."""

from __future__ import annotations

import argparse
import sys

from omnicert._version import __version__

__all__ = ["run"]


def run(args: argparse.Namespace) -> int:
    """Tune ``args.file`` into ``args.output``; the outcome's exit code."""
    from omnicert import tune

    options = tune.TuneOptions(
        file=args.file,
        output=args.output,
        objective=tune.Objective(args.maximize),
        structure=tune.Structure(args.structure),
        bounds=args.bounds,
        budget=args.budget,
        seed=args.seed,
        resume=args.resume,
        method=tune.Method(args.method),
        progress=not args.quiet,
    )
    outcome = tune.tune(options)
    sys.stdout.write(f"omnicert {__version__}: tune {args.file}: {outcome.message}\n")
    if outcome.exit_code == 130:
        sys.stderr.write(f"omnicert: tune interrupted; continue with --resume -o {args.output}\n")
    return outcome.exit_code
