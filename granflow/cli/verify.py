"""``granflow verify thesis-ch4 [--out DIR] [--quick]``: regenerate the thesis' chapter 4 from
the engine (figures with theory lines and a numeric table; granflow.studies.thesis_ch4)."""
from __future__ import annotations

import math

SUITES = ("thesis-ch4",)


def add_parser(sub) -> None:
    p = sub.add_parser("verify", help="regenerate a validation suite (figures + tables)")
    p.add_argument("suite", choices=SUITES, help="which suite")
    p.add_argument("--out", default="docs/validation/ch4",
                   help="output folder (default docs/validation/ch4)")
    p.add_argument("--quick", action="store_true",
                   help="coarse subset of every study (about a minute; used by the tests)")
    p.set_defaults(func=main)


def main(args) -> int:
    from granflow.studies import thesis_ch4

    res = thesis_ch4.run(args.out, quick=args.quick)
    worst = {
        "e_n vs beta_n (finest dt, beta <= 0.9)": max(
            (abs(r["de_n"]) for r in res.restitution
             if r["dt"] == min(x["dt"] for x in res.restitution) and r["beta_n"] <= 0.9),
            default=math.nan),
        "local damping e_n (dt 1e-6)": max(
            (abs(r["de_n"]) for r in res.local if r["dt"] == 1e-6), default=math.nan),
        "local damping t_c rel (dt 1e-6)": max(
            (abs(r["dt_c_rel"]) for r in res.local if r["dt"] == 1e-6), default=math.nan),
        "Psi sliding slope rel": max(
            (abs(f["slope_dev"]) for f in res.fits if f["slope_dev"] == f["slope_dev"]),
            default=math.nan),
        "Psi sliding intercept rel": max(
            (abs(f["intercept_dev"]) for f in res.fits if f["intercept_dev"] == f["intercept_dev"]),
            default=math.nan),
    }
    for k, v in worst.items():
        print(f"  worst {k}: {v:.3g}")
    print(f"  {res.seconds:.0f} s")
    return 0
