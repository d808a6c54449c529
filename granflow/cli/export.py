"""``granflow export``: a run's snapshots in formats other tools open as they are.

    granflow export RUN.h5 --format vtk|lammps-dump|csv [-o DIR]

``vtk``: ``RUN.pvd`` with ``.vtp`` particles and walls per snapshot (ParaView); ``lammps-dump``:
``RUN.dump``, a LAMMPS text dump with a frame per snapshot (OVITO); ``csv``: a table per
snapshot and ``RUN_times.csv``. Contact networks stored with the snapshots (the snapshots
diagnostic's ``contacts: true``) are written too (``--contacts`` insists on them: an error when
the file has none; ``--no-contacts`` leaves them out). The files go to DIR (default: ``RUN_<format>/`` beside
the output). Formats in docs/output-format.md and granflow/io/export.py.
Exit codes: 0 written, 2 bad input.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from granflow.cli import verbosity


def add_parser(sub) -> None:
    from granflow.io.export import FORMATS

    p = sub.add_parser("export", help="export a run's snapshots (ParaView .pvd/.vtp, LAMMPS "
                       "dump for OVITO, CSV)")
    p.add_argument("run", metavar="RUN.h5", help="HDF5 output with snapshots")
    p.add_argument("--format", "-f", required=True, choices=FORMATS, help="what to write")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="folder for the files (default: RUN_<format>/ beside RUN.h5)")
    p.add_argument("--contacts", action=argparse.BooleanOptionalAction, default=None,
                   help="write the contact network of each snapshot (default: when the file "
                   "stores one; --contacts: an error if it does not)")
    p.set_defaults(func=main)


def main(args) -> int:
    from granflow.io.export import export_run

    run = Path(args.run)
    out = Path(args.output) if args.output else run.with_name(
        f"{run.stem}_{args.format.replace('-', '_')}")
    try:
        files = export_run(run, args.format, out, with_contacts=args.contacts)
    except (OSError, ValueError) as exc:
        return verbosity.fail(args, f"granflow export: error: {exc}")
    print(f"{files[0]}: {args.format} export of {run} ({len(files)} files in {out})")
    return 0
