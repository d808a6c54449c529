"""Regenerate the shear-analysis figures and results table in docs/figures/shear/.

Run from anywhere (paths are relative to this file):

    python docs/scripts/make_shear_figures.py

It analyses the packaged thesis data (``granflow shear --example thesis``) with the default
linear yield-locus fit and writes the figures (analogues of thesis Figs. 26-29, 31 and 33-35)
and results.md; the tables in docs/shear-analysis.md are copied from its terminal output.
"""
from __future__ import annotations

from pathlib import Path

from granflow.studies import shear, shear_report

OUT = Path(__file__).resolve().parents[1] / "figures" / "shear"


def main() -> None:
    results = shear.analyse(shear.load_example("thesis"))
    written = shear_report.write_figures(results, OUT)
    tables = shear_report.write_tables(results, OUT)
    for extra in tables:  # keep only the Markdown table next to the figures
        if extra.name != "results.md":
            extra.unlink()
    print(shear_report.summary(results))
    print(f"\nwrote {len(written) + 1} files to {OUT}")


if __name__ == "__main__":
    main()
