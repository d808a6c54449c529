"""Run one experiment from a validated config: the pre-run report, the run with progress,
output, diagnostics' reports and the config's checks (measured vs expected)."""
from __future__ import annotations

import contextlib
import math
import signal
import sys
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np

from granflow import cost
from granflow.config.expressions import ExpressionError, evaluate
from granflow.config.loader import ConfigError, dump_yaml
from granflow.engine import health
from granflow.engine.constants import FIX_REMOVED
from granflow.engine.run_loop import STOP_SIGNALS, RunInterrupted
from granflow.engine.slot_simulation import SlotSimulation
from granflow.engine.threads import report_line
from granflow.interrupt import StartInterrupted, compile_interruptibly
from granflow.io import checkpoint, output_guard, plain
from granflow.io.hdf5 import RunWriter
from granflow.run_timing import RunTiming

MIN_STEPS_PER_CONTACT = 20


@dataclass
class CheckResult:
    label: str
    measured: float
    expected: float
    passed: bool
    detail: str


@dataclass
class RunResult:
    sim: SlotSimulation
    measured: dict[str, float]
    checks: list[CheckResult] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)


def slot_table(sim) -> tuple[list[str], list[str]]:
    """For a slot-engine run: the sub-models and their time-step hints against dt."""
    lines, warnings = [], []
    for key, h in sim.timestep_hints().items():
        lines.append(f"  {key}: time-step hint {h:.4g} s ({h / sim.dt:.3g} x dt)")
        if sim.dt > h:
            warnings.append(f"WARNING {key}: dt = {sim.dt:.4g} s exceeds its time-step hint "
                            f"{h:.4g} s; reduce dt or integration.safety")
    if not lines:
        lines.append("  (no sub-model gives a time-step hint)")
    t_c = sim.contact_duration()
    if t_c is not None:
        steps = t_c / sim.dt
        lines.append(f"  normal.{sim.submodels['normal'].name}: shortest contact t_c {t_c:.4g} s "
                     f"(undamped, at 1 m/s): {steps:.3g} steps per contact")
        if steps < MIN_STEPS_PER_CONTACT:
            warnings.append(f"WARNING a contact lasts only {steps:.3g} steps "
                            f"(< {MIN_STEPS_PER_CONTACT}); reduce dt or integration.safety")
    return lines, warnings


def _write_walls(writer, sim) -> None:
    writer.wall_shapes(sim.state.W.kind, sim.state.W.geo, sim.wall_ids)


def derived_values(sim: SlotSimulation) -> dict:
    st = sim.state
    return {"mass": sim.in_config_order(st.mass).tolist(),
            "inertia": sim.in_config_order(st.inertia).tolist(),
            "radius": sim.in_config_order(st.rad).tolist(),
            "dt": sim.dt, "n_steps": sim.n_steps, "duration": sim.n_steps * sim.dt,
            "t_crit": sim.critical_timestep(), "time": sim.time}


def final_state(sim: SlotSimulation) -> dict[str, float]:
    st = sim.state
    out = {}
    dim = st.pos.shape[1]
    axes = "xyz"[:dim]
    for k in range(min(len(st.pos), 100)):
        s = sim.slot(k)
        items = [(a, st.pos[s, n]) for n, a in enumerate(axes)]
        items += [(f"v{a}", st.vel[s, n]) for n, a in enumerate(axes)]
        spin = np.atleast_1d(st.omg[s])
        items += ([("spin", spin[0])] if len(spin) == 1
                  else [(f"spin_{a}", spin[n]) for n, a in enumerate("xyz")])
        for name, v in items:
            out[f"final.particle.{k}.{name}"] = float(v)
    out["final.time"] = sim.time
    out["final.kinetic_energy"] = sim.kinetic_energy()
    return out


def evaluate_checks(sim: SlotSimulation, measured: dict[str, float]) -> list[CheckResult]:
    names = dict(sim.cfg.as_written().model_dump(mode="json"))
    names["derived"] = derived_values(sim)
    results = []
    for c in sim.cfg.checks:
        if c.measured not in measured:
            near = [k for k in measured if k.split(".")[0] == c.measured.split(".")[0]][:8]
            results.append(CheckResult(c.label, math.nan, math.nan, False,
                                       f"no measured quantity '{c.measured}' (some that exist: "
                                       f"{', '.join(near) or ', '.join(list(measured)[:8])})"))
            continue
        try:
            expected = float(evaluate(c.expected, names))
        except (ExpressionError, TypeError, ValueError, ZeroDivisionError) as exc:
            results.append(CheckResult(c.label, measured[c.measured], math.nan, False, str(exc)))
            continue
        got = measured[c.measured]
        tol = c.atol + c.rtol * abs(expected)
        ok = abs(got - expected) <= tol
        rel = abs(got - expected) / abs(expected) if expected else math.inf
        results.append(CheckResult(c.label, got, expected, ok,
                                   f"|diff| {abs(got - expected):.3g} (rel {rel:.2e}), "
                                   f"allowed {tol:.3g}"))
    return results


class Progress:
    """Progress on stderr: simulated time, steps/s and ETA. On a terminal one line redrawn in
    place at every call (the run loop calls it every ``output.progress_every`` s); elsewhere
    (a log file, a batch job) a line only every ``LOG_EVERY`` s of wall time or each further
    ``LOG_FRACTION`` of the run, so an hour-long job logs tens of lines, not thousands."""

    LOG_EVERY = 60.0     # s of wall time between progress lines off a terminal
    LOG_FRACTION = 0.1   # ... or this fraction of the run, whichever comes first

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.t0 = time.perf_counter()
        self.step0 = 0
        self.logged_at = self.t0
        self.logged_frac = 0.0

    def __call__(self, sim: SlotSimulation) -> None:
        frac = sim.step / sim.n_steps
        now = time.perf_counter()
        if not self.tty:
            if (now - self.logged_at < self.LOG_EVERY
                    and frac - self.logged_frac < self.LOG_FRACTION - 1e-9):
                return
            self.logged_at, self.logged_frac = now, frac
        elapsed = now - self.t0
        rate = (sim.step - self.step0) / elapsed if elapsed > 0 else 0.0
        eta = (sim.n_steps - sim.step) / rate if rate > 0 else math.inf
        bar = "#" * int(30 * frac)
        line = (f"[{bar:<30}] {100 * frac:5.1f}%  t = {sim.time:.5g} / "
                f"{sim.n_steps * sim.dt:.5g} s  {rate:.3g} steps/s  "
                f"{rate * len(sim.state.pos):.3g} particle-steps/s  ETA {_hms(eta)}")
        self.stream.write(("\r" + line) if self.tty else line + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")


def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    s = int(seconds)
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}"


def threads_line(sim) -> str:
    """Which threading layer ran the cycle, on how many threads (engine/threads.py)."""
    return report_line(sim.threads, sim.selection.parallel, getattr(sim, "thread_choice", None))


def build_simulation(cfg, registry=None, restore=None) -> SlotSimulation:
    """The slot engine (``SlotSimulation``, 2D or 3D) for ``cfg``, with the checkpoint named by
    the config's ``start_from`` loaded and passed in (the engine reads no files); ``restore``,
    a loaded checkpoint of this config, continues that run instead. A short-form config
    (``contact_model:``) runs as the sub-model slots ``granflow.config.validate`` translated it
    into; one validated with ``preset=False`` has no slots and is refused."""
    if cfg.contact is None:
        raise ConfigError(["contact: missing; this config gives its law only in the short form "
                           "(`contact_model:`) and was validated with preset=False, which keeps "
                           "it untranslated: validate it with the preset (the default) or give "
                           "the law as sub-model slots"], "config")
    start = None
    if cfg.start_from is not None and restore is None:
        start = checkpoint.load(cfg.start_from.checkpoint)
    return SlotSimulation(cfg, registry=registry, restore=restore, start=start)


def run_experiment(cfg, out_path: str | Path | None = None, echo=print,
                   progress: bool = True, resume=None, overwrite: bool = True,
                   confirm=None) -> RunResult:
    """Run (or, with ``resume`` = a loaded checkpoint of this config, continue) one experiment.

    With an output file, the complete state is checkpointed beside it (<stem>.checkpoint.h5) a
    first time after a minute of wall time, then every ``output.checkpoint_every`` s, on
    Ctrl-C / SIGTERM / SIGHUP and at the end; the final one is what ``start_from`` and
    ``--resume`` read. At each checkpoint the time series, tables and summary gathered so far
    are written into the output too, so a run killed outright keeps them up to there.

    Before anything is built or compiled, the output path is checked (``overwrite=False``: an
    existing output is refused; a file that is not a granflow output is never written over)
    and locked against a second run (docs/reliability.md). ``confirm(estimate)``
    (``granflow.cost.confirmation``) is asked about a large run's cost before any work."""
    lock = None
    if out_path:
        out_path = Path(out_path)
        output_guard.check_path(out_path)
        lock = output_guard.OutputLock(out_path).acquire()
    try:
        # under the lock: no other run is writing the files being checked
        if out_path and resume is None:
            output_guard.check_new_output(out_path, overwrite)
            checkpoint.path_for(out_path).unlink(missing_ok=True)  # an earlier run's (replaced)
        elif out_path:
            output_guard.check_resume_output(out_path, resume.path)
            _same_run(resume, out_path, resume.path)
        return _run(cfg, out_path, echo, progress, resume, confirm)
    finally:
        if lock is not None:
            lock.release()


def _clear_partial(writer) -> None:
    """Remove what ``_flush_partial`` wrote, before it is written again."""
    writer.clear_results()


def measured_quantities(sim) -> dict[str, float]:
    """What a run has measured so far: the final state (``final.*``), ``run.steps``,
    ``run.stopped_early``, ``run.removed`` and every diagnostic's ``measured()``: the names
    that config ``checks`` and sweep outputs refer to."""
    st = sim.state
    measured = final_state(sim)
    measured["run.steps"] = float(sim.step)
    measured["run.stopped_early"] = float(sim.stop_reason is not None)
    measured["run.removed"] = float(((st.fix & FIX_REMOVED) != 0).sum())
    for d in sim.diagnostics:
        measured.update(d.measured())
    if "energy.balance_error_relative" in measured:  # flagged above health.DRIFT_WARN
        measured["run.energy_drift_flagged"] = float(health.drift_warning(measured) is not None)
    return measured


def _flush_partial(writer, sim) -> None:
    """The time series, tables and summary gathered so far, into the output (at a checkpoint;
    the summary says ``partial``), flushed to disk."""
    _clear_partial(writer)
    for d in sim.diagnostics:
        d.write(sim, writer)
    writer.summary(measured_quantities(sim), wall_seconds=sim.wall_seconds,
                   stop_reason=sim.stop_reason or "", interrupted=False, partial=True,
                   step=sim.step)
    writer.f.flush()


def _run(cfg, out_path, echo, progress, resume, confirm=None) -> RunResult:
    plan = cost.planned(cfg, cfg.threads or numba.config.NUMBA_NUM_THREADS)
    confirmed = False
    if plan is not None and resume is None:  # a packed bed: said (and asked) before packing
        echo(f"  {plan.line()}")
        confirmed = bool(confirm and confirm(plan))
        echo(f"  packing {plan.generate} spheres ...")
    try:
        sim = build_simulation(cfg, restore=resume)
    except KeyboardInterrupt:
        raise StartInterrupted("generating the particles") from None
    st = sim.state
    echo(f"granflow run: {cfg.title or 'untitled'}" + (f" (resumed at step {sim.step}, "
                                                       f"t = {sim.time:.6g} s)" if resume else ""))
    if not out_path:
        echo("  no output file: nothing is saved (give -o OUT.h5, or output.path in the config)")
    nw = len(st.W.kind)
    walls = f"{nw} wall{'s' if nw != 1 else ''}"
    echo(f"  {len(st.pos)} particles, {walls}; kernel {sim.selection.describe()}")
    if sim.generation is not None:
        echo(f"  generated: {sim.generation.summary()}")
    if cfg.start_from is not None and resume is None:
        echo(f"  started from {cfg.start_from.checkpoint}: contacts with history "
             f"{'kept' if sim.adopted_contacts else 'reset (another contact model)'}, walls "
             f"{'as saved' if sim.adopted_walls else 'from this config (segments differ)'}")
    t_crit = sim.critical_timestep()
    how = "fixed" if cfg.integration.dt != "auto" else f"auto = {cfg.integration.safety} x t_crit"
    crit = "smallest sub-model dt hint"
    echo(f"  dt {sim.dt:.4g} s ({how}; {crit} = {t_crit:.4g} s), "
         f"{sim.n_steps} steps = {sim.n_steps * sim.dt:.5g} s")
    lines, warnings = slot_table(sim)
    unstable = health.check_timestep(sim)  # a dt above the stability limit, unless forced
    warnings += [unstable] if unstable else []
    echo("  resolved contact parameters (worst case: lightest particles):")
    for line in lines + warnings:
        echo(line)
    if out_path:  # a diagnostic whose state a checkpoint cannot store: say so before compiling
        for d in sim.diagnostics:
            try:
                plain.encode(d.save_state())
            except TypeError as exc:
                raise ValueError(f"diagnostic '{d.name}': {exc}") from None
    choice = getattr(sim, "thread_choice", None)
    if choice is not None and choice.note:
        echo(f"  threads: {choice.note}")
    estimate = cost.of_simulation(sim)
    echo(f"  {estimate.line()}")
    if confirm is not None and resume is None and not confirmed:
        confirm(estimate)
    t0 = time.perf_counter()
    echo("  compiling the kernel (or loading it from the cache) ...")
    compile_interruptibly(sim)
    echo(f"  kernel {'loaded from cache' if sim.compile_cached else 'compiled'} in "
         f"{time.perf_counter() - t0:.2f} s"
         + ("" if sim.compile_cached else " (cached for next time)"))
    writer = None
    ckpt_path = None
    run_id = resume.meta.get("run_id", "") if resume is not None else uuid.uuid4().hex
    if out_path:
        if resume is not None:
            writer = RunWriter.reopen(out_path, resume.python["snapshots"])
        else:
            writer = RunWriter(out_path, dump_yaml(cfg), sim.registry.manifest(),
                               kernel=sim.selection.describe(), dt=sim.dt, n_steps=sim.n_steps)
            writer.f.attrs["run_id"] = run_id
            _write_walls(writer, sim)
        ckpt_path = checkpoint.path_for(out_path)
    sim.out = writer

    timing = RunTiming()

    def save_checkpoint(s: SlotSimulation, finished: bool = False) -> None:
        if ckpt_path is None:
            return
        with timing.output_time():
            if not finished:
                _flush_partial(writer, s)
            checkpoint.save(s, ckpt_path, finished=finished, output=out_path, run_id=run_id)

    bar = Progress() if progress else None
    if bar and resume is not None:
        bar.step0 = sim.step
        bar.logged_frac = sim.step / sim.n_steps
    t_run = time.perf_counter()
    step0 = sim.step
    interrupted = None
    failed: BaseException | None = None
    try:
        sim.run(progress=bar, progress_every=cfg.output.progress_every,
                checkpoint=save_checkpoint if ckpt_path else None,
                checkpoint_every=cfg.output.checkpoint_every,
                monitor=health.HealthMonitor(sim))
    except RunInterrupted as exc:
        interrupted = exc
    except BaseException as exc:  # a failing diagnostic, a full disk, a second Ctrl-C, ...
        failed = exc
    finally:
        if bar:
            bar.close()
    if failed is not None:
        _close_after_failure(sim, writer, failed, echo, ckpt_path)
        if isinstance(failed, Exception):  # where it happened, for the CLI's message
            failed.granflow_run_step = (sim.step, sim.time)
        raise failed
    try:
        with _signals_deferred():  # a SIGTERM now waits until the output is complete
            measured = measured_quantities(sim)
            if writer is not None:
                _clear_partial(writer)
            for d in sim.diagnostics:  # also without an output file (e.g. pictures' animation)
                with timing.diagnostic_time(d.name):
                    d.finish(sim, writer)
            if writer is not None:
                with timing.output_time():
                    _write_walls(writer, sim)
                    writer.summary(measured, wall_seconds=sim.wall_seconds,
                                   stop_reason=sim.stop_reason or "",
                                   interrupted=interrupted is not None,
                                   partial=interrupted is not None, step=sim.step,
                                   threads=sim.threads, threads_report=threads_line(sim),
                                   **timing.split(sim))
                    writer.close()
            if interrupted is None:
                save_checkpoint(sim, finished=True)
    except Exception as exc:  # e.g. a user's on_finish raised, or the disk filled up
        _close_after_failure(sim, writer, exc, echo, ckpt_path)
        exc.granflow_run_step = (sim.step, sim.time)
        raise
    if interrupted is not None:
        echo(f"  {interrupted}")
        if ckpt_path is not None:
            echo(f"  checkpoint written: {ckpt_path}")
            echo(f"  resume with: granflow run --resume {ckpt_path}")
        else:
            echo("  no output file, so no checkpoint: give -o OUT.h5 to be able to resume")
        raise interrupted
    total = time.perf_counter() - t_run
    steps = sim.step - step0
    rate = steps / sim.wall_seconds if sim.wall_seconds else math.inf
    echo(f"  done: {steps} steps in {total:.2f} s wall time ({steps / total:.3g} "
         f"steps/s overall); kernel {sim.wall_seconds:.2f} s ({rate:.3g} steps/s, "
         f"{rate * len(st.pos):.3g} particle-steps/s on {sim.threads} thread(s))")
    echo("  " + threads_line(sim))
    echo("  " + RunTiming.report_line(timing.split(sim)))
    if measured["run.removed"]:
        key = "sink_z" if cfg.domain.sink_z is not None else "sink_y"
        echo(f"  {measured['run.removed']:.0f} particles fell below domain.{key} = "
             f"{cfg.domain.sink:g} m and were removed")
    if sim.stop_reason is not None:
        echo(f"  stopped before the time limit: {sim.stop_reason}")
    elif any(getattr(d.params, "stop_below", None) is not None for d in sim.diagnostics):
        echo(f"  time limit reached (t = {sim.time:.6g} s) before the stop criterion was met")
    for d in sim.diagnostics:
        for line in d.report():
            echo("  " + line)
    drift = health.drift_warning(measured)
    if drift:
        echo(f"  {drift}")
    result = RunResult(sim, measured, evaluate_checks(sim, measured))
    if result.checks:
        echo("  checks (measured vs expected):")
        for c in result.checks:
            echo(f"    [{'PASS' if c.passed else 'FAIL'}] {c.label}: measured {c.measured:.6g}, "
                 f"expected {c.expected:.6g}; {c.detail}")
    if out_path:
        echo(f"  output: {out_path}" + (f" (final state: {ckpt_path})" if ckpt_path else ""))
    return result


@contextlib.contextmanager
def _signals_deferred():
    """Hold Ctrl-C, SIGTERM and SIGHUP back while the output and the final checkpoint are
    written, so that a signal at the very end cannot leave them half written: a signal that
    arrives meanwhile is only noted, and delivered (with the handler that was there before)
    once they are complete. (A handler, not a signal mask: a process-directed signal may be
    delivered to any thread, e.g. a kernel worker.) Main thread only, as Python's handlers."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: pending.append(signum))
                for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if pending:
            signal.raise_signal(pending[0])


def _close_after_failure(sim, writer, failed: BaseException, echo, ckpt_path) -> None:
    """A run that stopped on an error: keep what was gathered (``write``, not ``finish``: no
    closing work after a failure), mark the summary failed, close the file; a second error
    here (e.g. the disk is still full) is reported, never raised over the first."""
    if writer is not None and writer.f is not None:
        try:
            _clear_partial(writer)
            for d in sim.diagnostics:
                d.write(sim, writer)
            writer.summary(measured_quantities(sim), wall_seconds=sim.wall_seconds,
                           stop_reason=sim.stop_reason or "", interrupted=False, partial=True,
                           step=sim.step, failed=f"{type(failed).__name__}: {failed}")
        except Exception as exc:  # noqa: BLE001 - the first error is the one to report
            echo(f"  the output could not be completed either ({type(exc).__name__}: {exc})")
        finally:
            try:
                writer.close()
            except Exception as exc:  # noqa: BLE001
                echo(f"  closing the output failed ({type(exc).__name__}: {exc})")
    if ckpt_path is not None and ckpt_path.exists():
        try:
            step = checkpoint.load(ckpt_path).meta["step"]
            echo(f"  the last checkpoint (step {step}) is kept: {ckpt_path}")
            echo(f"  after fixing the cause, resume with: granflow run --resume {ckpt_path}")
        except checkpoint.CheckpointError:
            pass


def resume_output(saved, checkpoint_path: str | Path) -> Path | None:
    """The output file a checkpoint continues: the one beside it with the stored name (a
    checkpoint is always written beside its output, so a moved run folder still resumes)."""
    stored = saved.meta.get("output") or ""
    if not stored:
        return None
    return Path(checkpoint_path).parent / Path(stored).name


def _same_run(saved, out: Path, checkpoint_path) -> None:
    """Refuse to continue into an output that another run wrote (another config, or another
    run id), before anything is compiled."""
    import h5py

    from granflow.config.loader import parse_yaml

    with h5py.File(out, "r") as f:
        attrs = dict(f.attrs)
    theirs = attrs.get("run_id", "")
    ours = saved.meta.get("run_id", "")
    if isinstance(theirs, bytes):
        theirs = theirs.decode()
    if ours and theirs and ours != theirs:
        raise checkpoint.CheckpointError(
            f"{checkpoint_path}: {out} was written by another run (run id {theirs}, the "
            f"checkpoint's is {ours}); it was probably overwritten since. Resuming would mix "
            "two runs: start again, or start a new run from the checkpoint with start_from")
    yaml_text = attrs.get("config_yaml")
    if yaml_text is None:
        raise checkpoint.CheckpointError(f"{checkpoint_path}: {out} is not a granflow output "
                                         "file (no config_yaml); granflow does not continue it")

    def plain(text):
        cfg = parse_yaml(text.decode() if isinstance(text, bytes) else text)
        cfg.pop("threads", None)  # --threads may change on resume; results do not depend on it
        return cfg

    if plain(yaml_text) != plain(saved.meta["config_yaml"]):
        raise checkpoint.CheckpointError(
            f"{checkpoint_path}: {out} holds another run's config than the checkpoint (not "
            "this run's output); resuming into it would mix two runs. Resume the checkpoint "
            "that belongs to it, or start a new run")


def resume_experiment(checkpoint_path: str | Path, echo=print, progress: bool = True,
                      threads: int | None = None) -> RunResult:
    """Continue an interrupted run from its checkpoint, into the same output file. The
    checkpoint, its output (present, HDF5, written by the same run, locked) and its config are
    checked before anything is compiled (``run_experiment`` with ``resume``)."""
    from granflow.config.loader import parse_yaml, validate

    saved = checkpoint.load(checkpoint_path)
    if saved.finished:
        raise checkpoint.CheckpointError(f"{checkpoint_path}: this run finished (step "
                                         f"{saved.meta['step']}); nothing to resume")
    out = resume_output(saved, checkpoint_path)
    raw = parse_yaml(saved.meta["config_yaml"])
    if threads is not None:
        raw["threads"] = threads
    cfg = validate(raw, str(checkpoint_path))
    return run_experiment(cfg, out, echo=echo, progress=progress, resume=saved)
