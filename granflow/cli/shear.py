"""``granflow shear``: Jenike shear-test analysis (yield loci, flow function, wall friction).

    granflow shear DATA [--out DIR] [--json] [--method linear|linear-preshear|warren-spring]
    granflow shear --example thesis [--out DIR] [--json]

DATA is a YAML manifest, a single CSV table, or a folder of them (see docs/shear-analysis.md).
Exit codes: 0 success, 2 bad input (the message names the table/locus and row).
"""
from __future__ import annotations

import argparse
import json

from granflow.cli import verbosity


def add_parser(subparsers) -> argparse.ArgumentParser:
    from granflow.studies.shear_data import EXAMPLES
    from granflow.studies.shear_locus import METHODS

    p = subparsers.add_parser(
        "shear",
        help="analyse Jenike shear tests (yield loci, Mohr circles, flow function, wall friction)",
        description="Analyse Jenike shear-test data: yield loci and Mohr circles (sigma_c, "
        "sigma_1, sigma_2, phi_e, phi_i, ff_c), the flow function with the classes of thesis "
        "Table 1, wall friction and Roberts' criterion (thesis chapter 3).",
    )
    p.add_argument("data", nargs="?", metavar="DATA",
                   help="YAML manifest, CSV table or folder with shear-test data")
    p.add_argument("--example", choices=EXAMPLES,
                   help="analyse a packaged example dataset instead of DATA")
    p.add_argument("--out", metavar="DIR",
                   help="write figures, tables (CSV, Markdown) and results.json to DIR")
    p.add_argument("--json", action="store_true",
                   help="print the results as one JSON object instead of the text summary")
    p.add_argument("--method", choices=METHODS, default="linear",
                   help="yield-locus fit (default: linear least squares over the shear points)")
    p.add_argument("--frequency", type=float, default=50.0, metavar="HZ",
                   help="vibration frequency for v_peak = a/(2 pi f) when a folder/CSV has no "
                   "manifest (default: 50)")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    from granflow.studies import shear

    if (args.data is None) == (args.example is None):
        return verbosity.fail(args, "granflow shear: give either DATA or --example NAME")
    try:
        if args.example:
            dataset = shear.load_example(args.example)
        else:
            dataset = shear.load_dataset(args.data, frequency_hz=args.frequency)
        results = shear.analyse(dataset, args.method)
    except (shear.ShearDataError, OSError) as exc:
        return verbosity.fail(args, f"granflow shear: error: {exc}")

    from granflow.studies import shear_report

    written = []
    if args.out:
        try:
            written = shear_report.write_report(results, args.out)
        except OSError as exc:
            return verbosity.fail(args, f"granflow shear: cannot write report to {args.out}: "
                                  f"{exc}")
    if args.json:
        print(json.dumps(results.to_dict(), indent=2), file=verbosity.data_out())
    else:  # the results are the product: kept with -q; the note on the report is not
        print(shear_report.summary(results), file=verbosity.data_out())
        if written:
            print(f"\nReport ({len(written)} files) written to {args.out}")
    return 0
