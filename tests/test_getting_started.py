"""docs/getting-started.md shows what the commands print now: its output blocks are run again
(docs/scripts/make_getting_started.py --check) and compared, run-to-run timings masked."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "docs" / "scripts" / "make_getting_started.py"


def test_getting_started_output_is_current():
    r = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True,
                       timeout=1800)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_check_notices_a_changed_excerpt(monkeypatch):
    """The masks hide timings only: a changed number in a report line is a difference."""
    sys.path.insert(0, str(SCRIPT.parent))
    try:
        import make_getting_started as page
    finally:
        sys.path.remove(str(SCRIPT.parent))
    shown = "  kernel compiled in 5.94 s (cached for next time)\n  mu 0; expected e_n 0.37233\n"
    now = "  kernel loaded from cache in 0.31 s\n  mu 0; expected e_n 0.37233\n"
    assert page.masked(shown) == page.masked(now)
    assert page.masked(shown) != page.masked(now.replace("0.37233", "0.37234"))
    fast = "[##   ]  50.0%  t = 1 / 2 s  ETA 0:00:01\n  done: 9 steps\n"
    slow = ("[#    ]  10.0%  t = 1 / 2 s  ETA 0:00:09\n...\n"
            "[#### ]  90.0%  t = 1 / 2 s  ETA 0:00:01\n  done: 9 steps\n")
    assert page.masked(fast) == page.masked(slow) == page.masked("  done: 9 steps\n")  # none:
    # a fast run prints no progress line, the same run under load one or more
