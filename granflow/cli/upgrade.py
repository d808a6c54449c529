"""``granflow upgrade``: an output file of an earlier granflow in the current (H5MD) layout.

    granflow upgrade OLD.h5 NEW.h5

Writes NEW.h5 (and its XDMF sidecar) with the snapshots of OLD.h5 in ``/particles/all``
(granflow/io/upgrade.py); OLD.h5 is left as it is. Exit codes: 0 written, 2 bad input.
"""
from __future__ import annotations

from granflow.cli import verbosity


def add_parser(sub) -> None:
    p = sub.add_parser("upgrade", help="convert an output of an earlier granflow (one group per "
                       "snapshot) to the current H5MD layout")
    p.add_argument("old", metavar="OLD.h5", help="output file in the earlier layout")
    p.add_argument("new", metavar="NEW.h5", help="file to write (must not exist)")
    p.set_defaults(func=main)


def main(args) -> int:
    from granflow.io.upgrade import upgrade

    try:
        new = upgrade(args.old, args.new)
    except (OSError, ValueError) as exc:
        return verbosity.fail(args, f"granflow upgrade: error: {exc}")
    print(f"{new}: {args.old} in the H5MD layout")
    return 0
