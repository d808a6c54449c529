"""The 3D beds (``beds3d.py``, ``lammps/in.bench_bed3d``) in granflow's slot engine and LAMMPS
side by side: ``vs_lammps.py --dim 3`` (see there for the options and what is printed).

    python benchmarks/vs_lammps3d.py [--beds static,agitated,vibrated] [--sizes 10k] ...
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from vs_lammps import main  # noqa: E402

if __name__ == "__main__":
    main(["--dim", "3", *sys.argv[1:]])
