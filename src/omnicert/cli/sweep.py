"""``omnicert sweep``: check a grid of variants of a gains.yaml (docs/howto/sweeps.md)."""

from __future__ import annotations

import argparse
import os
import sys

from omnicert._version import __version__
from omnicert.errors import InputError

__all__ = ["run"]


def run(args: argparse.Namespace) -> int:
    """Run the sweep into ``args.output``; its exit code, or 130 when interrupted."""
    from omnicert import sweeps as sweep

    if args.jobs is not None and args.jobs < 1:
        raise InputError("--jobs", None, None, "", f"{args.jobs} workers", "a whole number ≥ 1")
    plan = sweep.plan_sweep(args.file, args.vary, args.metric, strict=args.strict)
    workers = args.jobs or os.cpu_count() or 1
    if args.dask:
        executor: sweep.Executor = sweep.dask_executor(args.dask, workers)
    else:
        executor = sweep.local_executor(workers)
    try:
        with sweep.interrupt_on_sigterm(), sweep.progress_display(not args.quiet) as bar:
            outcome = sweep.run_sweep(
                plan, args.output, executor=executor, resume=args.resume, progress=bar
            )
    except sweep.SweepInterrupted as exc:
        sys.stderr.write(
            f"omnicert: sweep interrupted after {exc.done} of {exc.total} points; "
            f"continue with: omnicert sweep ... -o {exc.folder} --resume\n"
        )
        return 130
    finally:
        executor.close()
    counts = ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in outcome.counts.items() if n)
    shape = " x ".join(str(n) for n in plan.shape)
    sys.stdout.write(
        f"omnicert {__version__}: sweep of {plan.size} points ({shape}) of {plan.file}, "
        f"metric {plan.metric}\n"
        f"{counts}; {outcome.computed} computed in {outcome.seconds:.3g} s\n"
        f"wrote {os.path.join(outcome.folder, sweep.FILES['parquet'])}, "
        f"{sweep.FILES['csv']}, {sweep.FILES['meta']}, {sweep.FILES['report']}\n"
        f"EXIT {outcome.exit_code}\n"
    )
    return outcome.exit_code
