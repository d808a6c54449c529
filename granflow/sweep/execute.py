"""Running a sweep on Dask distributed: validate every run up front, submit one task per run,
collect one summary row per run, write the summary table (CSV and HDF5) and an overlay plot.

Each run lives in ``<directory>/<run_id>/``: ``run.h5`` (its output), ``run.checkpoint.h5``
(``granflow.io.checkpoint.path_for``), ``run.log`` (everything the run printed, appended per
attempt), ``params.json`` and, once it finished, ``result.json`` (its summary row). A run whose
checkpoint says finished is skipped; one with an unfinished checkpoint is resumed from it;
anything else starts fresh. A run that raises is a ``failed`` row (the task returns it, so dask
does not retry a deterministic failure); a run whose worker dies is rescheduled by dask, at
most ``retries`` times more (scheduler setting ``allowed-failures``), then it is ``lost``.

Workers share one cache directory (``GRANFLOW_CACHE_DIR`` for the fused kernels,
``NUMBA_CACHE_DIR`` for numba's own), and the first worker to need a kernel compiles it while
the others wait for it under a file lock, so every plugin combination compiles once per
machine (once per cluster when the cache is on a shared file system).

Nothing here imports numba at import time: a worker imports this module to unpickle its task,
and ``run_one`` sets the cache variables before granflow's engine is imported.
"""
from __future__ import annotations

import contextlib
import csv
import difflib
import hashlib
import json
import math
import os
import socket
import sys
import time
import traceback
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from granflow.sweep.spec import (
    FILL_DIR,
    Run,
    Sweep,
    SweepError,
    adopt_existing,
    load_sweep,
    override,
)

OUTPUT = "run.h5"
LOG = "run.log"
PARAMS = "params.json"
RESULT = "result.json"
SUMMARY_CSV = "summary.csv"
SUMMARY_H5 = "summary.h5"
FILLS_CSV = "fills.csv"
COLUMNS = ("run_id", "status", "action")
TAIL_COLUMNS = ("checks", "wall_s", "error", "output", "worker")


@dataclass
class Plan:
    """A validated sweep, ready to run: every run's config (the base with its overrides) and
    what its directory holds (``new``, ``interrupted`` or ``finished``)."""

    sweep: Sweep
    directory: Path
    cache_dir: Path
    threads: int
    sets_threads: bool          # the sweep sets each run's ``threads`` (not a parameter)
    raws: dict[str, dict]       # run_id -> raw config (validated); fills included
    states: dict[str, str]      # run_id -> new | interrupted | finished; fills included
    fill_directory: Path | None = None   # where the fills live (fill.directory or directory)

    @property
    def runs(self) -> list[Run]:
        return self.sweep.runs

    @property
    def fills(self) -> list[Run]:
        """The fill stage's runs (empty without ``fill:``)."""
        return self.sweep.fills

    @property
    def spec(self):
        return self.sweep.spec

    def run_dir(self, run: Run) -> Path:
        if self.fill_directory is not None and run in self.fills:
            return self.fill_directory / run.run_id
        return self.directory / run.run_id

    def env(self) -> dict[str, str]:
        """Environment of the workers: the shared caches."""
        return {"GRANFLOW_CACHE_DIR": str(self.cache_dir / "granflow"),
                "NUMBA_CACHE_DIR": str(self.cache_dir / "numba")}

    def task(self, run: Run) -> dict:
        outputs = [] if run in self.fills else list(self.spec.outputs)
        return {"run_id": run.run_id, "dir": str(self.run_dir(run)), "raw": self.raws[run.run_id],
                "params": run.params, "overrides": run.overrides, "outputs": outputs,
                "threads": self.threads, "sets_threads": self.sets_threads, "env": self.env(),
                "fill": run.fill}


def describe(params: dict[str, Any]) -> str:
    return " ".join(f"{k}={_fmt(v)}" for k, v in params.items()) or "(the base config as is)"


def _fmt(v: Any) -> str:
    return v if isinstance(v, str) else json.dumps(v)


def _output_problems(spec, cfg) -> list[str]:
    """The sweep's ``outputs`` that no part of a run measures (a parameter's key may be an
    output too: the table shows it)."""
    from granflow.config.checks import measured_name_problem, measured_prefixes
    from granflow.plugin_api.registry import get_registry

    prefixes = measured_prefixes(cfg, get_registry())
    out = []
    for k, name in enumerate(spec.outputs):
        why = None if name in spec.parameters else measured_name_problem(name, prefixes)
        if why:
            out.append(f"outputs.{k}: {why}")
    return out


def prepare(path: str | Path, directory: str | Path | None = None,
            threads: int | None = None) -> Plan:
    """Read the sweep, build and validate every run's config and look at what each run's
    directory holds. Raises SweepError listing every problem (each invalid combination with
    its run id and problem lines), before anything runs."""
    from granflow.config.loader import ConfigError, read_yaml

    sweep = load_sweep(path)
    spec = sweep.spec
    threads = threads or spec.threads_per_worker
    try:
        base = read_yaml(sweep.base_path)
    except ConfigError as exc:
        raise SweepError([f"base: {p}" for p in exc.problems], str(path)) from None
    directory = Path(directory or spec.directory or f"{sweep.path.stem}_runs").resolve()
    cache = Path(spec.cache_dir).resolve() if spec.cache_dir else directory / ".cache"
    adopt_existing(sweep.runs, directory)
    sets_threads = "threads" not in spec.parameters and "threads" not in spec.fixed
    problems, invalid, raws, states = [], 0, {}, {}
    output_problems: list[str] = []
    fill_dir = directory
    if spec.fill is not None and spec.fill.directory:
        fill_dir = Path(spec.fill.directory).resolve()
    fill_problems, fill_invalid = _prepare_fills(sweep, fill_dir, threads, sets_threads, raws,
                                                 states)
    problems += fill_problems
    invalid += fill_invalid
    for run in sweep.runs:
        raw, cfg, why = _build(base, run, threads, sets_threads)
        if why:
            invalid += 1
            problems += why
            continue
        raws[run.run_id] = raw
        for problem in _output_problems(spec, cfg):
            if problem not in output_problems:
                output_problems.append(problem)
        states[run.run_id], stale = _saved_state(directory / run.run_id, cfg)
        if stale:
            problems.append(f"{run.run_id}: {stale}")
    if output_problems:
        raise SweepError(output_problems, f"{path}: outputs nothing measures, nothing was run",
                         counted=False)
    if problems:
        head = (f"{invalid} of {len(sweep.runs) + len(sweep.fills)} run(s) invalid, nothing was "
                "run" if invalid
                else "runs already in the directory do not match this sweep, nothing was run")
        raise SweepError(problems, f"{path}: {head}", counted=False)
    return Plan(sweep, directory, cache, threads, sets_threads, raws, states,
                fill_dir if sweep.fills else None)


def _build(base: dict, run: Run, threads: int, sets_threads: bool, what: str = ""):
    """(raw, cfg, problems) of one run's config: the base with its overrides, validated; on
    a ConfigError (None, None, the run's heading and problem lines)."""
    from granflow.config.loader import ConfigError, apply_overrides, validate

    try:
        raw = apply_overrides(base, run.overrides)
        if sets_threads:
            raw["threads"] = threads
        return raw, validate(raw, run.run_id), []
    except ConfigError as exc:
        return None, None, ([f"{run.run_id} ({what}{describe(run.params)}):"]
                            + [f"    {p}" for p in exc.problems])


def _prepare_fills(sweep: Sweep, directory: Path, threads: int, sets_threads: bool,
                   raws: dict, states: dict) -> tuple[list[str], int]:
    """Validate the fill stage's configs (into ``raws``/``states``) and link every run to its
    fill's checkpoint (an override at fill.link). Returns (problems, invalid fills)."""
    from granflow.config.loader import ConfigError, read_yaml
    from granflow.io import checkpoint

    if not sweep.fills:
        return [], 0
    spec = sweep.spec
    try:
        base = read_yaml(sweep.fill_path)
    except ConfigError as exc:
        return [f"fill.base: {p}" for p in exc.problems], 1
    before = {f.run_id: f for f in sweep.fills}
    adopt_existing(sweep.fills, directory, FILL_DIR)
    renamed = {old: f.run_id for old, f in before.items()}
    problems, invalid = [], 0
    for fill in sweep.fills:
        raw, cfg, why = _build(base, fill, threads, sets_threads, "fill: ")
        if why:
            invalid += 1
            problems += why
            continue
        raws[fill.run_id] = raw
        states[fill.run_id], stale = _saved_state(directory / fill.run_id, cfg)
        if stale:
            problems.append(f"{fill.run_id}: {stale}")
    for run in sweep.runs:
        run.fill = renamed[run.fill]
        ckpt = checkpoint.path_for(directory / run.fill / OUTPUT)
        run.overrides.append(override(spec.fill.link, str(ckpt)))
    return problems, invalid


def _saved_state(run_dir: Path, cfg) -> tuple[str, str | None]:
    """(state, problem): what an existing checkpoint of this run says, and whether it was
    made from another config than this sweep's (base or fixed values edited since)."""
    from granflow.config.loader import dump_yaml, parse_yaml
    from granflow.io import checkpoint

    ckpt = checkpoint.path_for(run_dir / OUTPUT)
    if not ckpt.exists():
        return "new", None
    try:
        saved = checkpoint.load(ckpt)
        old = parse_yaml(saved.meta["config_yaml"])
    except Exception:  # noqa: BLE001 - an unreadable checkpoint: the run starts over
        return "new", None
    diff = _diff(old, parse_yaml(dump_yaml(cfg)))
    if diff:
        return "new", (f"its saved config differs from this sweep's at {', '.join(diff)} (base "
                       f"config or fixed: edited since it ran?): move {run_dir} away, or give "
                       "the sweep another directory, to run it again")
    return ("finished" if saved.finished else "interrupted"), None


def _diff(a: Any, b: Any, where: str = "", limit: int = 5) -> list[str]:
    """Dotted keys where two configs differ (``threads`` is not part of a run's identity)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in [*a, *(k for k in b if k not in a)]:
            if not where and k == "threads":
                continue
            out += _diff(a.get(k), b.get(k), f"{where}{k}.", limit)
            if len(out) >= limit:
                return out[:limit]
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = []
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            out += _diff(x, y, f"{where}{k}.", limit)
        return out[:limit]
    return [] if a == b else [where.rstrip(".") or "(top level)"]


# -- in the worker ------------------------------------------------------------------------------
_WARM: set[str] = set()


def run_one(task: dict) -> dict:
    """Run, resume or skip one run in this (worker) process; returns its summary row.

    A failing run is a row with status ``failed`` and the exception text (traceback in
    run.log), not an exception: only a lost worker makes dask try again."""
    t0 = time.time()
    _set_env(task["env"])
    run_dir = Path(task["dir"])
    run_dir.mkdir(parents=True, exist_ok=True)
    worker = f"{socket.gethostname()}:{os.getpid()}"
    row: dict[str, Any] = {"status": "failed", "action": "", "checks": "", "error": "",
                           "worker": worker, "outputs": {}, "missing": {}}
    (run_dir / PARAMS).write_text(json.dumps(
        {"run_id": task["run_id"], "params": task["params"], "overrides": task["overrides"]},
        indent=1, default=str) + "\n")
    with open(run_dir / LOG, "a") as log:
        def echo(*parts):
            log.write(" ".join(str(p) for p in parts) + "\n")
            log.flush()

        echo(f"=== {time.strftime('%Y-%m-%d %H:%M:%S')} run {task['run_id']} on {worker}: "
             f"{describe(task['params'])}")
        try:
            result, action = _execute(task, run_dir, echo)
        except Exception as exc:  # noqa: BLE001 - every failure becomes the run's row
            row["error"] = f"{type(exc).__name__}: {exc}".strip()[:2000]
            echo(traceback.format_exc())
            echo(f"=== failed: {row['error']}")
            row["wall_s"] = time.time() - t0
            return row
        if result is None:  # finished meanwhile (another sweep process ran it)
            row.update(finished_row(run_dir, task["outputs"]))
            row["action"] = "skipped"
            return row
        measured = result.measured
        row.update(status="ok", action=action, wall_s=time.time() - t0,
                   checks=("pass" if result.passed else "fail") if result.checks else "")
        for name in task["outputs"]:
            if name in measured:
                row["outputs"][name] = float(measured[name])
            else:
                row["outputs"][name] = math.nan
                row["missing"][name] = difflib.get_close_matches(name, list(measured), n=4,
                                                                 cutoff=0.5)
        echo(f"=== {action if action != 'started' else 'ran'} to the end in "
             f"{row['wall_s']:.2f} s")
    (run_dir / RESULT).write_text(json.dumps(row, indent=1) + "\n")
    return row


def _set_env(env: dict[str, str]) -> None:
    for k, v in env.items():
        os.environ[k] = v
        Path(v).mkdir(parents=True, exist_ok=True)
    numba = sys.modules.get("numba")
    if numba is not None and "NUMBA_CACHE_DIR" in env:
        # imported before (a reused worker): kernels built from now on cache there
        numba.config.CACHE_DIR = env["NUMBA_CACHE_DIR"]


def _execute(task: dict, run_dir: Path, echo):
    import numba

    from granflow.config.loader import validate
    from granflow.experiment import resume_experiment, run_experiment
    from granflow.io import checkpoint

    threads = max(1, min(int(task["threads"]), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(threads)
    out = run_dir / OUTPUT
    ckpt = checkpoint.path_for(out)
    state = _worker_state(ckpt, out)
    if state == "finished":
        return None, "skipped"
    if state == "interrupted":
        echo(f"=== resuming from {ckpt.name}")
        return resume_experiment(ckpt, echo=echo, progress=False,
                                 threads=threads if task["sets_threads"] else None), "resumed"
    ckpt.unlink(missing_ok=True)
    raw = dict(task["raw"])
    if task["sets_threads"]:
        raw["threads"] = threads
    cfg = validate(raw, task["run_id"])
    _warm(cfg, echo)
    return run_experiment(cfg, out, echo=echo, progress=False), "started"


def _worker_state(ckpt: Path, out: Path) -> str:
    """finished / interrupted (checkpoint and output both readable) / new."""
    import h5py

    from granflow.io import checkpoint

    if not ckpt.exists():
        return "new"
    try:
        saved = checkpoint.load(ckpt)
        if saved.finished:
            return "finished"
        with h5py.File(out, "r"):
            pass
    except Exception:  # noqa: BLE001 - unreadable (a worker killed while writing): start over
        return "new"
    return "interrupted"


def _warm(cfg, echo) -> None:
    """Compile this config's kernel once per cache: the first worker to need it compiles under
    a file lock, the others wait and then load it from the cache."""
    from granflow._version import __version__
    from granflow.engine.kernel_cache import cache_dir

    sig = hashlib.sha256(warm_key(cfg, __version__).encode()).hexdigest()[:16]
    root = cache_dir()
    if sig in _WARM:
        return
    marker = root / f"sweep-warm-{sig}"
    if not marker.exists():
        t_wait = time.perf_counter()
        with _file_lock(root / "sweep-compile.lock"):
            waited = time.perf_counter() - t_wait
            if waited > 1.0:
                echo(f"  waited {waited:.1f} s for another worker to compile the kernel")
            if not marker.exists():
                from granflow.experiment import build_simulation

                t0 = time.perf_counter()
                sim = build_simulation(cfg)
                sim.compile()
                echo(f"  kernel {sim.selection.describe()} {'loaded' if sim.compile_cached else 'compiled'}"
                     f" for the sweep's workers in {time.perf_counter() - t0:.2f} s")
                marker.write_text(sim.selection.describe() + "\n")
    _WARM.add(sig)


def warm_key(cfg, version: str) -> str:
    """What decides a config's kernel, as text: its plugin kinds, and the engine's switches (the
    dimension and contact options)."""
    dump = cfg.model_dump(mode="json")
    kinds = sorted(_kinds(dump))
    switches = [cfg.dimension, {k: v for k, v in (dump.get("contact") or {}).items()
                                if isinstance(v, str)}]
    return json.dumps([kinds, switches, version])


def _kinds(node: Any) -> set[str]:
    """Every plugin ``kind`` named in a config (what decides which kernel it needs)."""
    out: set[str] = set()
    if isinstance(node, dict):
        if isinstance(node.get("kind"), str):
            out.add(node["kind"])
        for v in node.values():
            out |= _kinds(v)
    elif isinstance(node, list):
        for v in node:
            out |= _kinds(v)
    return out


@contextlib.contextmanager
def _file_lock(path: Path):
    try:
        import fcntl
    except ImportError:  # no flock (Windows): concurrent first compiles are only slower
        yield
        return
    with open(path, "a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX)
        except OSError:  # a file system without locks
            yield
            return
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def finished_row(run_dir: Path, outputs: list[str]) -> dict:
    """The row of a run that finished earlier: outputs from its output file's /summary (all
    measured quantities are there, so outputs added to the sweep since are found too), the
    rest from its result.json."""
    import h5py

    row: dict[str, Any] = {"status": "ok", "action": "skipped", "outputs": {}, "missing": {}}
    try:
        prev = json.loads((run_dir / RESULT).read_text())
        row.update({k: prev[k] for k in ("checks", "wall_s", "worker") if k in prev})
    except (OSError, ValueError):
        pass
    try:
        with h5py.File(run_dir / OUTPUT, "r") as f:
            measured = {}
            for k, v in f["summary"].attrs.items():
                with contextlib.suppress(TypeError, ValueError):
                    if not isinstance(v, str | bytes):
                        measured[k] = float(v)
    except (OSError, KeyError) as exc:
        row["error"] = f"finished, but its output is unreadable: {exc}"
        measured = {}
    for name in outputs:
        row["outputs"][name] = measured.get(name, math.nan)
        if name not in measured and measured:
            row["missing"][name] = difflib.get_close_matches(name, list(measured), n=4, cutoff=0.5)
    return row


# -- in the client ------------------------------------------------------------------------------
@dataclass
class Outcome:
    rows: list[dict]            # one flat row per run, in run order
    csv: Path
    h5: Path
    plot: Path | None
    executed: int               # tasks submitted this time

    def count(self, **match) -> int:
        return sum(all(r.get(k) == v for k, v in match.items()) for r in self.rows)


DASK_MISSING = ("granflow sweep runs on Dask, which is not installed: pip install "
                "'granflow[sweep]' (or dask[distributed]); --dry-run works without it")


def require_dask() -> None:
    """Raise SweepError with the install command when Dask (dask.distributed) is missing: it
    is an optional extra, ``granflow[sweep]``."""
    import importlib.util

    if importlib.util.find_spec("dask") is None or importlib.util.find_spec("distributed") is None:
        raise SweepError([DASK_MISSING], source="granflow sweep", counted=False)


def run_sweep(plan: Plan, client=None, scheduler: str | None = None, workers: int | None = None,
              stream=None) -> Outcome:
    """Execute the plan's runs that are not finished yet: on ``client``, or a Client of
    ``scheduler``, or a LocalCluster of ``workers`` (default: spec, else cores //
    threads_per_worker) processes with one task at a time each. Returns the summary."""
    require_dask()
    stream = stream or sys.stderr
    spec = plan.spec
    plan.directory.mkdir(parents=True, exist_ok=True)
    rows = {r.run_id: _pending(plan, r) for r in plan.runs}
    todo = []
    for run in plan.runs:
        if plan.states[run.run_id] == "finished":
            _merge(rows[run.run_id], finished_row(plan.run_dir(run), spec.outputs))
        else:
            todo.append(run)
    summary = Summary(plan)
    summary.write_csv(rows)
    fills = FillTable(plan, todo)
    progress = Progress(stream, total=len(plan.runs), skipped=len(plan.runs) - len(todo))
    try:
        if todo:
            with _connect(plan, client, scheduler, workers, len(todo) + len(fills.todo),
                          stream) as c:
                _loop(plan, c, todo, rows, summary, progress, fills)
        else:
            progress.show(force=True)
    finally:
        progress.close()
        fills.write_csv()
        summary.write_csv(rows)
        summary.write_h5(rows)
        png = summary.plot(rows, stream)
    out = Outcome([rows[r.run_id] for r in plan.runs], summary.csv_path, summary.h5_path, png,
                  len(todo))
    _report(out, plan, stream)
    return out


def _pending(plan: Plan, run: Run) -> dict:
    row = {"run_id": run.run_id, "status": "pending", "action": "", **run.params}
    row.update({name: math.nan for name in plan.spec.outputs})
    row.update({"checks": "", "wall_s": math.nan, "error": "", "worker": "",
                "output": f"{run.run_id}/{OUTPUT}", "missing": {}})
    return row


def _merge(row: dict, result: dict) -> None:
    for k, v in result.items():
        if k == "outputs":
            row.update(v)
        elif k != "run_id":
            row[k] = v


@contextlib.contextmanager
def _connect(plan: Plan, client, scheduler, workers, n_todo: int, stream):
    if client is not None:
        yield client
        return
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler, timeout="30s") as c:
            n = sum(c.nthreads().values())
            print(f"sweep: scheduler {scheduler}, {len(c.nthreads())} worker(s), {n} task slot(s)",
                  file=stream)
            yield c
        return
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    n = workers or plan.spec.workers or max(1, (cores or 1) // plan.threads)
    n = max(1, min(n, n_todo))
    env = plan.env()
    if plan.sets_threads:
        env["NUMBA_NUM_THREADS"] = str(plan.threads)
    try:  # the dashboard needs bokeh; the scheduler's HTTP server runs anyway (on a free port)
        import bokeh  # noqa: F401
        dashboard = True
    except ImportError:
        dashboard = False
    with dask.config.set({"distributed.scheduler.allowed-failures": plan.spec.retries}):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, env=env,
                          dashboard_address=":0") as cluster, Client(cluster) as c:
            print(f"sweep: LocalCluster of {n} worker process(es) x {plan.threads} numba "
                  f"thread(s)" + (f", dashboard {c.dashboard_link}" if dashboard else ""),
                  file=stream)
            yield c


def _loop(plan: Plan, client, todo: list[Run], rows: dict, summary: Summary,
          progress: Progress, fills: FillTable) -> None:
    from dask.distributed import as_completed

    token = uuid.uuid4().hex[:8]
    futures = {}
    fill_futures = {}
    for fill in fills.todo:  # first: the runs below wait for them
        fill_futures[fill.run_id] = client.submit(
            run_one, plan.task(fill), key=f"granflow-sweep-{fill.run_id}-{token}", pure=False,
            retries=plan.spec.retries)
    for run in todo:
        key = f"granflow-sweep-{run.run_id}-{token}"
        if run.fill is None:
            fut = client.submit(run_one, plan.task(run), key=key, pure=False,
                                retries=plan.spec.retries)
        else:  # after its fill: dask hands over the fill's row when it has finished
            fut = client.submit(run_after_fill, plan.task(run),
                                fill_futures.get(run.fill, fills.rows[run.fill]), key=key,
                                pure=False, retries=plan.spec.retries)
        futures[fut] = run
    progress.start(len(todo))
    ac = as_completed([*futures, *fill_futures.values()])
    fill_of = {f: fid for fid, f in fill_futures.items()}
    try:
        while not ac.is_empty():
            batch = ac.next_batch(block=False)
            for fut in batch:
                if fut in fill_of:
                    fills.done(fill_of[fut], _collect(fut, plan.spec.retries), progress)
                    continue
                run = futures[fut]
                row = rows[run.run_id]
                _merge(row, _collect(fut, plan.spec.retries))
                fut.release()
                summary.write_csv(rows)
                progress.done(row, plan.run_dir(run))
            if batch:
                progress.show(running=lambda: _running(client, futures), force=True)
            else:
                progress.show(running=lambda: _running(client, futures))
                time.sleep(0.2)
    finally:
        for fut in [*futures, *fill_futures.values()]:
            if not fut.done():
                fut.cancel()


class FillTable:
    """The fill stage's rows (``fills.csv``: run id, status, action, its parameters, wall
    time, error, output) and the fills still to run for the runs to do."""

    def __init__(self, plan: Plan, todo: list[Run]):
        self.plan = plan
        self.path = plan.directory / FILLS_CSV
        needed = {r.fill for r in todo if r.fill is not None}
        self.rows: dict[str, dict] = {}
        self.todo: list[Run] = []
        for fill in plan.fills:
            row = {"run_id": fill.run_id, "status": "pending", "action": "", **fill.params,
                   "wall_s": math.nan, "error": "", "output": str(plan.run_dir(fill) / OUTPUT)}
            if plan.states[fill.run_id] == "finished":
                row.update(status="ok", action="skipped")
            elif fill.run_id in needed:
                self.todo.append(fill)
            self.rows[fill.run_id] = row

    def done(self, fill_id: str, result: dict, progress: Progress) -> None:
        row = self.rows[fill_id]
        row.update({k: result.get(k, row.get(k)) for k in ("status", "action", "wall_s", "error")})
        if row["status"] != "ok":
            progress._write(f"sweep: fill {fill_id} {row['status']}: {row['error']} (log: "
                            f"{self.plan.fill_directory / fill_id / LOG}); the runs that start "
                            "from it fail",
                            newline=True)
        self.write_csv()

    def write_csv(self) -> None:
        if not self.plan.fills:
            return
        params = list(dict.fromkeys(k for f in self.plan.fills for k in f.params))
        columns = ["run_id", "status", "action", *params, "wall_s", "error", "output"]
        with open(self.path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(columns)
            for fill in self.plan.fills:
                w.writerow([_cell(self.rows[fill.run_id].get(c)) for c in columns])


def run_after_fill(task: dict, fill_row: dict) -> dict:
    """A run of a chained sweep, once its fill is done: runs it when the fill is ``ok``,
    else returns a failed row naming the fill (nothing to start from)."""
    if fill_row.get("status") != "ok":
        return {"status": "failed", "action": "", "checks": "", "worker": "", "outputs": {},
                "missing": {}, "wall_s": 0.0,
                "error": f"its fill {task['fill']} did not finish ({fill_row.get('status')}: "
                         f"{fill_row.get('error', '')}); see {task['fill']}/{LOG}"}
    return run_one(task)


def _collect(fut, retries: int) -> dict:
    from distributed import KilledWorker

    if fut.status == "finished":
        return fut.result()
    try:
        exc = fut.exception()
    except Exception as e:  # noqa: BLE001 - cancelled futures raise here
        exc = e
    if isinstance(exc, KilledWorker):
        return {"status": "lost", "error": f"its worker died {retries + 1} time(s) while running "
                f"it (retries: {retries}); see its run.log"}
    return {"status": "failed", "error": f"{type(exc).__name__}: {exc}"}


def _running(client, futures) -> int:
    """Runs in progress: tasks the scheduler has handed to workers, at most one per task slot
    of each worker."""
    try:
        processing = client.processing()
        slots = client.nthreads()
    except Exception:  # noqa: BLE001 - a scheduler busy or gone: no count this time
        return -1
    keys = {f.key for f in futures if not f.done()}
    return sum(min(len(keys.intersection(ks)), slots.get(w, 1)) for w, ks in processing.items())


class Progress:
    """One progress line on stderr: runs done (ok, failed, skipped), running, queued, ETA."""

    def __init__(self, stream, total: int, skipped: int):
        self.stream = stream
        self.tty = getattr(stream, "isatty", lambda: False)()
        self.total, self.skipped = total, skipped
        self.ok = self.failed = 0
        self.to_run = 0
        self.t0 = time.time()
        self.last = 0.0
        self.running = 0

    def start(self, to_run: int) -> None:
        self.to_run = to_run
        self.t0 = time.time()

    def done(self, row: dict, run_dir: Path) -> None:
        if row["status"] == "ok":
            self.ok += 1
        else:
            self.failed += 1
            self._write(f"sweep: {row['run_id']} {row['status']}: {row['error']} "
                        f"(log: {run_dir / LOG})", newline=True)

    def line(self) -> str:
        finished = self.ok + self.failed
        left = self.to_run - finished
        elapsed = time.time() - self.t0
        eta = elapsed / finished * left if finished else math.inf
        running = f"{self.running} running, " if self.running >= 0 else ""
        queued = f"{max(0, left - max(self.running, 0))} queued, " if left else ""
        return (f"sweep: {finished + self.skipped}/{self.total} done ({self.ok} ok, "
                f"{self.failed} failed, {self.skipped} skipped), {running}{queued}"
                f"ETA {_hms(eta if left else 0.0)}")

    def show(self, running=None, force: bool = False) -> None:
        now = time.time()
        if not force and now - self.last < (1.0 if self.tty else 60.0):
            return
        self.last = now
        if running is not None:
            self.running = running()
        self._write(self.line())

    def _write(self, text: str, newline: bool = False) -> None:
        if self.tty:
            self.stream.write("\r\x1b[K" + text + ("\n" if newline else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    s = int(round(seconds))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}"


class Summary:
    """The sweep's summary table (CSV, rewritten after every run, and HDF5) and plot."""

    def __init__(self, plan: Plan):
        self.plan = plan
        self.csv_path = plan.directory / SUMMARY_CSV
        self.h5_path = plan.directory / SUMMARY_H5
        params = list(dict.fromkeys(k for r in plan.runs for k in r.params))
        outputs = [o for o in plan.spec.outputs if o not in params]
        self.columns = [*COLUMNS, *params, *outputs, *TAIL_COLUMNS]
        self.params, self.outputs = params, outputs

    def _ordered(self, rows: dict) -> list[dict]:
        return [rows[r.run_id] for r in self.plan.runs]

    def write_csv(self, rows: dict) -> None:
        tmp = self.csv_path.with_name(self.csv_path.name + f".tmp{os.getpid()}")
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns)
            for row in self._ordered(rows):
                w.writerow([_cell(row.get(c)) for c in self.columns])
        os.replace(tmp, self.csv_path)

    def write_h5(self, rows: dict) -> None:
        import h5py
        import numpy as np

        ordered = self._ordered(rows)
        tmp = self.h5_path.with_name(self.h5_path.name + f".tmp{os.getpid()}")
        with h5py.File(tmp, "w") as f:
            g = f.create_group("runs")
            for c in self.columns:
                vals = [row.get(c) for row in ordered]
                present = [v for v in vals if v is not None and v != ""]
                if present and all(isinstance(v, bool) for v in present):
                    g.create_dataset(c, data=np.array([bool(v) for v in vals]))
                elif c in self.outputs or c == "wall_s" or (present and all(
                        isinstance(v, int | float) and not isinstance(v, bool) for v in present)):
                    g.create_dataset(c, data=np.array(
                        [math.nan if v is None or v == "" else float(v) for v in vals], float))
                else:
                    g.create_dataset(c, data=[_cell(v) for v in vals], dtype=h5py.string_dtype())
            a = f.attrs
            a["columns"] = json.dumps(self.columns)
            a["parameters"] = json.dumps(self.params)
            a["outputs"] = json.dumps(self.outputs)
            a["sweep_file"] = str(self.plan.sweep.path)
            a["sweep_yaml"] = self.plan.sweep.path.read_text()
            a["base_config"] = str(self.plan.sweep.base_path)
            a["created"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        os.replace(tmp, self.h5_path)

    def plot(self, rows: dict, stream) -> Path | None:
        """Overlay of the chosen time series of every finished run, labelled by the
        parameters that vary."""
        p = self.plan.spec.plot
        if p is None:
            return None
        import h5py
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        ok = [(r, rows[r.run_id]) for r in self.plan.runs if rows[r.run_id]["status"] == "ok"]
        varying = [k for k in self.params
                   if len({json.dumps(r.params.get(k), default=str) for r in self.plan.runs}) > 1]
        names = _labels(varying)
        fig = Figure(figsize=(7.5, 4.8))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        import matplotlib

        cmap = matplotlib.colormaps["viridis"]
        units, problems, drawn = "", [], 0
        for k, (run, _row) in enumerate(ok):
            path = self.plan.run_dir(run) / OUTPUT
            try:
                with h5py.File(path, "r") as f:
                    g = f[f"timeseries/{p.timeseries}"]
                    x, y = g[p.x][()], g[p.column][()]
                    units = g.attrs.get("units", "")
            except (OSError, KeyError) as exc:
                problems.append(f"{run.run_id}: no /timeseries/{p.timeseries} columns {p.x}, "
                                f"{p.column} ({exc})")
                continue
            label = ", ".join(f"{names[k_]}={_fmt(run.params[k_])}" for k_ in varying)
            ax.plot(x, y, lw=1.3, color=cmap(k / max(1, len(ok) - 1) * 0.9),
                    label=label or run.run_id)
            drawn += 1
        for line in problems[:5]:
            print(f"sweep plot: {line}", file=stream)
        if not drawn:
            print("sweep plot: nothing to draw (no finished run has that time series)",
                  file=stream)
            return None
        ax.set_xlabel(f"{p.x} (s)" if p.x == "t" else p.x)
        u = _column_unit(units.decode() if isinstance(units, bytes) else str(units), p.column)
        ax.set_ylabel(f"{p.timeseries} {p.column}" + (f" ({u})" if u and u != "SI" else ""))
        ax.set_title(f"{self.plan.sweep.path.stem}: {drawn} run(s)")
        ax.grid(alpha=0.3)
        if drawn <= 16:
            ax.legend(fontsize=7)
        fig.tight_layout()
        out = self.plan.directory / f"plot_{p.timeseries}_{p.column}.png"
        fig.savefig(out, dpi=120)
        return out


def _labels(keys: list[str]) -> dict[str, str]:
    """Legend names of parameters: the last part of the dotted key where that is unique."""
    last = [k.rpartition(".")[2] for k in keys]
    return {k: (n if last.count(n) == 1 and not n.isdigit() else k) for k, n in zip(keys, last, strict=True)}


def _cell(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    if isinstance(v, str | int | bool):
        return v
    return json.dumps(v, default=str)


def _report(out: Outcome, plan: Plan, stream) -> None:
    missing: dict[str, list[str]] = {}
    for row in out.rows:
        for name, near in (row.get("missing") or {}).items():
            missing.setdefault(name, near)
    for name, near in missing.items():
        print(f"sweep: output '{name}' is not measured by the runs"
              + (f" (close: {', '.join(near)})" if near else "")
              + " (names: RunResult.measured, the /summary attributes of run.h5)", file=stream)
    bad = [r for r in out.rows if r["status"] != "ok"]
    for r in bad:
        print(f"sweep: FAILED {r['run_id']} ({r['status']}): {r['error']}", file=stream)
    print(f"sweep: {out.count(status='ok')} ok, {len(bad)} not; summary {out.csv} and "
          f"{out.h5.name}" + (f", plot {out.plot.name}" if out.plot else ""), file=stream)


def _column_unit(units: str, column: str) -> str:
    """A time series' ``units`` attribute is one unit for all columns ("J") or per column
    ("t: s, count: 1, rate: 1/s"); the unit of ``column``."""
    if ":" not in units:
        return units
    for part in units.split(","):
        name, _, unit = part.partition(":")
        if name.strip() == column:
            return unit.strip()
    return ""
