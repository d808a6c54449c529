"""Where a run's wall time went: the cycle, each diagnostic, the output, the rest.

``Simulation.run`` adds each diagnostic's ``start`` and ``sample`` time to
``sim.diagnostic_seconds`` (by diagnostic name); ``run_experiment`` adds checkpoints, the
diagnostics' ``write``/``finish`` and the output file here. The cycle is ``sim.wall_seconds``
(the kernel chunks, with buffer growth and re-sorts); ``other`` is what remains of the run's
wall time (progress, event draining, the Python between chunks). The split is printed in the
run report and stored in the output's ``/summary`` attributes (``time_cycle``,
``time_diagnostic.<name>``, ``time_output``, ``time_other``, ``time_total``; s).
"""
from __future__ import annotations

import contextlib
import time


class RunTiming:
    """Wall-time buckets (s) filled during one run."""

    def __init__(self) -> None:
        self.t0 = time.perf_counter()
        self.diagnostics: dict[str, float] = {}
        self.output = 0.0

    @contextlib.contextmanager
    def output_time(self):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.output += time.perf_counter() - t0

    @contextlib.contextmanager
    def diagnostic_time(self, name: str):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.diagnostics[name] = self.diagnostics.get(name, 0.0) + time.perf_counter() - t0

    def split(self, sim) -> dict[str, float]:
        """{"time_cycle", "time_diagnostic.<name>", ..., "time_output", "time_other",
        "time_total"} (s) up to now."""
        total = time.perf_counter() - self.t0
        diag = dict(getattr(sim, "diagnostic_seconds", {}))
        for k, v in self.diagnostics.items():
            diag[k] = diag.get(k, 0.0) + v
        out = {"time_cycle": float(sim.wall_seconds)}
        out.update({f"time_diagnostic.{k}": v for k, v in diag.items()})
        out["time_output"] = self.output
        out["time_other"] = max(0.0, total - sum(out.values()))
        out["time_total"] = total
        return out

    @staticmethod
    def report_line(split: dict[str, float]) -> str:
        total = split["time_total"] or 1.0

        def part(label, v):
            return f"{label} {v:.2f} s ({100 * v / total:.0f} %)"

        diag = [(k.split(".", 1)[1], v) for k, v in split.items()
                if k.startswith("time_diagnostic.")]
        parts = [part("cycle", split["time_cycle"])]
        parts += [part(name, v) for name, v in sorted(diag, key=lambda kv: -kv[1])]
        parts += [part("output and checkpoints", split["time_output"]),
                  part("other", split["time_other"])]
        return f"wall time {split['time_total']:.2f} s: " + ", ".join(parts)
