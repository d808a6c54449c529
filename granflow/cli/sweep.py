"""``granflow sweep SWEEP.yaml [--scheduler ADDRESS] [--workers N] [--threads-per-worker T]
[--directory DIR] [--dry-run]``: a parameter study on Dask distributed (docs/sweeps.md)."""
from __future__ import annotations

import sys

from granflow.cli import verbosity


def add_parser(sub) -> None:
    p = sub.add_parser("sweep", help="run a parameter study (a base config, parameters varied) "
                       "on Dask: a LocalCluster, or an existing scheduler")
    p.add_argument("sweep", help="sweep file (YAML, see docs/sweeps.md)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="an existing Dask scheduler, e.g. tcp://host:8786 (default: a LocalCluster "
                   "on this machine)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="LocalCluster worker processes (default: sweep file, else cores // T)")
    p.add_argument("--threads-per-worker", type=int, metavar="T",
                   help="numba threads of each run (default: sweep file, else 1)")
    p.add_argument("--directory", metavar="DIR",
                   help="where the runs and the summary go (default: sweep file's directory: "
                   "entry, else <sweep stem>_runs)")
    p.add_argument("--dry-run", action="store_true",
                   help="validate every run and list them with ids and parameters; run nothing")
    p.set_defaults(func=main)


def main(args) -> int:
    from granflow.sweep.execute import describe, prepare, run_sweep
    from granflow.sweep.spec import SweepError

    for name in ("workers", "threads_per_worker"):
        v = getattr(args, name)
        if v is not None and v < 1:
            return verbosity.fail(args, f"error: --{name.replace('_', '-')} must be at least 1")
    try:
        plan = prepare(args.sweep, args.directory, args.threads_per_worker)
    except SweepError as exc:
        return verbosity.fail(args, f"error: {exc}")
    if args.dry_run:
        what = {"new": "to run", "interrupted": "to resume", "finished": "finished (skip)"}
        for fill in plan.fills:
            print(f"{fill.run_id}  {what[plan.states[fill.run_id]]:<15}  fill: "
                  f"{describe(fill.params)}")
        for run in plan.runs:
            print(f"{run.run_id}  {what[plan.states[run.run_id]]:<15}  {describe(run.params)}"
                  + (f"  (from {run.fill})" if run.fill else ""))
        n = {s: sum(v == s for v in plan.states.values()) for s in what}
        fills = f" (with {len(plan.fills)} fill(s) they start from)" if plan.fills else ""
        print(f"{len(plan.runs) + len(plan.fills)} run(s){fills}, all valid: {n['new']} to run, "
              f"{n['interrupted']} to resume, {n['finished']} finished; directory "
              f"{plan.directory}")
        return 0
    if args.scheduler and args.workers:
        print("note: --workers sizes a LocalCluster; with --scheduler the cluster's workers "
              "are used", file=sys.stderr)
    try:
        out = run_sweep(plan, scheduler=args.scheduler, workers=args.workers,
                        stream=verbosity.report_stream(args, sys.stderr))
    except SweepError as exc:
        return verbosity.fail(args, f"error: {exc}")
    except (OSError, TimeoutError) as exc:
        if not args.scheduler:
            raise
        return verbosity.fail(args, f"error: cannot use the scheduler {args.scheduler}: {exc}")
    except KeyboardInterrupt:
        print(f"\ninterrupted: {plan.directory / 'summary.csv'} holds the runs done so far; "
              "run the sweep again to continue (finished runs are skipped)", file=sys.stderr)
        return 130
    return 0 if all(r["status"] == "ok" for r in out.rows) else 1
