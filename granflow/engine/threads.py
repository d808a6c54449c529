"""numba's threading layer and the kernel's thread count, chosen by granflow on purpose.

**Layer.** numba picks its threading layer at the first parallel launch, by default in the
order tbb, omp, workqueue. libtbb12 comes with VTK, ParaView and Yade, so on a DEM user's
machine numba silently takes TBB, which runs the cycle 3-30x slower than OpenMP here and can
wait minutes at exit in ``tbb::finalize``. granflow therefore sets the order itself, once, when
``granflow.engine`` is imported (``choose_layer``):

1. ``NUMBA_THREADING_LAYER`` set by the user (``omp``, ``workqueue``, ``tbb``, ``default``, ...):
   used as given (the documented override; ``tbb`` gets a warning in the run report);
2. otherwise ``omp`` when numba's OpenMP pool loads (it needs the OpenMP runtime, libgomp on
   Linux: checked here, at start);
3. otherwise ``workqueue`` (numba's own, always present; 2-6x slower than omp), with a note
   saying which library is missing;
4. ``tbb`` never, unless asked for by name.

The choice is written to numba's config and, as ``NUMBA_THREADING_LAYER_PRIORITY``, to the
environment (only when the user has not set that variable): numba re-reads its environment
before every compilation, and worker processes (sweeps) inherit the same order.

**Threads.** ``choose_threads`` takes the thread count asked for (config ``threads`` or
``--threads``; default all usable cores for systems of at least ``serial_below`` particles) and
caps it at the cores this process may use (``os.sched_getaffinity``). A parallel step ends in a
barrier, so a thread that shares its core with another busy process holds up all the others:
on a 2-core machine with one other CPU-bound process, two threads run slower than one. Before
a run with more than one thread, the busy fraction of the usable cores is measured over
``SAMPLE_SECONDS`` (``/proc/stat``, else the 1-minute load average) while this process sleeps;
the threads are reduced to the cores left free (at least one), and the reason is kept for the
run report. ``GRANFLOW_ADAPT_THREADS=0`` turns the reduction off (the count asked for is used
as long as the cores allow it). Results do not depend on the thread count.
"""
from __future__ import annotations

import importlib
import os
import time
from dataclasses import dataclass

ENV_LAYER = "NUMBA_THREADING_LAYER"
ENV_PRIORITY = "NUMBA_THREADING_LAYER_PRIORITY"
ENV_ADAPT = "GRANFLOW_ADAPT_THREADS"
FALLBACK_ORDER = ("omp", "workqueue")  # granflow's order; tbb only when named
PRIORITY = "omp workqueue tbb"         # numba's "default" then never reaches tbb (workqueue loads)
SAMPLE_SECONDS = 0.25                  # s, measuring the other processes' load before a run
_POOLS = {"omp": "numba.np.ufunc.omppool", "workqueue": "numba.np.ufunc.workqueue",
          "tbb": "numba.np.ufunc.tbbpool"}

_layer: dict[str, str] = {}  # what choose_layer decided: layer, how, note


def layer_loads(layer: str) -> tuple[bool, str]:
    """Whether numba's pool for ``layer`` loads here, and why not (the import error)."""
    try:
        importlib.import_module(_POOLS[layer])
    except (ImportError, OSError) as exc:
        return False, str(exc)
    return True, ""


def choose_layer() -> dict[str, str]:
    """Set numba's threading layer once per process (order in the module docstring); returns
    {"layer": the layer numba will launch ("default": numba's own order), "how": why,
    "note": a warning for the run report or ""}."""
    if _layer:
        return dict(_layer)
    import numba

    asked = os.environ.get(ENV_LAYER, "").strip()
    if asked:
        note = ("tbb was chosen by NUMBA_THREADING_LAYER: it can be several times slower than "
                "omp here and may wait at exit (tbb::finalize)") if asked.lower() == "tbb" else ""
        _layer.update(layer=asked.lower(), how=f"{ENV_LAYER}={asked}", note=note)
        return dict(_layer)
    note = ""
    for layer in FALLBACK_ORDER:
        ok, why = layer_loads(layer)
        if ok:
            break
        note = (f"numba's OpenMP layer does not load ({why}): using {FALLBACK_ORDER[1]}, "
                "2-6x slower; install the OpenMP runtime (libgomp1) for omp")
    numba.config.THREADING_LAYER = layer
    if not os.environ.get(ENV_PRIORITY):
        os.environ[ENV_PRIORITY] = PRIORITY
        numba.config.THREADING_LAYER_PRIORITY = PRIORITY.split()
    _layer.update(layer=layer, how="granflow's choice: omp, else workqueue; never tbb unasked",
                  note=note)
    return dict(_layer)


def launched_layer() -> str | None:
    """The layer numba launched in this process (None: no parallel kernel has run yet)."""
    import numba

    try:
        return numba.threading_layer()
    except ValueError:
        return None


def usable_cores() -> int:
    """Cores this process may run on (its affinity mask; os.cpu_count() where there is none)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _cpu_times(cpus: set[int]) -> tuple[float, float] | None:
    """(busy, total) jiffies of the given CPUs from /proc/stat; None where it is not there."""
    try:
        with open("/proc/stat") as f:
            lines = f.readlines()
    except OSError:
        return None
    busy = total = 0.0
    for line in lines:
        name, *fields = line.split()
        if not (name.startswith("cpu") and name[3:].isdigit() and int(name[3:]) in cpus):
            continue
        v = [float(x) for x in fields[:8]]  # user nice system idle iowait irq softirq steal
        total += sum(v)
        busy += sum(v) - v[3] - v[4]
    return (busy, total) if total > 0 else None


def other_load(seconds: float = SAMPLE_SECONDS) -> tuple[float, str]:
    """How many of this process' usable cores other processes keep busy (0..cores), measured
    over ``seconds`` while this one sleeps, and how it was measured."""
    try:
        cpus = os.sched_getaffinity(0)
    except (AttributeError, OSError):
        cpus = set(range(os.cpu_count() or 1))
    before = _cpu_times(cpus)
    if before is not None:
        time.sleep(seconds)
        after = _cpu_times(cpus)
        if after is not None and after[1] > before[1]:
            frac = (after[0] - before[0]) / (after[1] - before[1])
            return frac * len(cpus), f"/proc/stat over {seconds:g} s"
    try:
        return min(float(os.getloadavg()[0]), float(len(cpus))), "1-minute load average"
    except (AttributeError, OSError):
        return 0.0, "no load measurement on this system"


@dataclass(frozen=True)
class ThreadChoice:
    """The kernel's thread count and how it came about (for the run report)."""

    count: int
    requested: int
    note: str = ""


def adapt_enabled() -> bool:
    return os.environ.get(ENV_ADAPT, "1").strip().lower() not in ("0", "no", "false", "off")


def free_cores(cores: int, load: float) -> int:
    """Cores left to this process when others keep ``load`` cores busy (rounded: a core more
    than half taken by others is not free), at least one."""
    return max(1, min(cores, int(cores - load + 0.5)))


def choose_threads(wanted: int | None, n_particles: int, serial_below: int,
                   measure=other_load) -> ThreadChoice:
    """The threads a run uses: ``wanted`` (None: every usable core, or one for fewer than
    ``serial_below`` particles), refused above numba's ``NUMBA_NUM_THREADS``, capped at the
    usable cores and, unless ``GRANFLOW_ADAPT_THREADS=0``, at the cores other processes leave
    free (``measure()`` -> (busy cores, how), called only when more than one thread would
    run)."""
    import numba

    available = numba.config.NUMBA_NUM_THREADS
    if wanted is not None and wanted > available:
        raise ValueError(f"threads: {wanted} requested, but numba has {available} "
                         f"(set NUMBA_NUM_THREADS to allow more)")
    cores = usable_cores()
    if wanted is None:
        wanted = min(available, cores) if n_particles >= serial_below else 1
    count, notes = wanted, []
    if count > cores:
        count = cores
        notes.append(f"{wanted} threads requested, but this process may use {cores} core(s)")
    if count > 1 and adapt_enabled():
        load, how = measure()
        free = free_cores(cores, load)
        if free < count:
            notes.append(f"other processes keep {load:.1f} of {cores} cores busy ({how}): "
                         f"{free} thread(s) instead of {count}, as a parallel step waits for "
                         f"its slowest thread ({ENV_ADAPT}=0 keeps {count})")
            count = free
    return ThreadChoice(count, wanted, "; ".join(notes))


def report_line(threads: int, parallel: bool, choice: ThreadChoice | None = None) -> str:
    """The run report's line: which threading layer ran the cycle, on how many threads."""
    if not parallel:
        text = f"threads: 1 (serial cycle, no threading layer){_requested(choice, 1)}"
    else:
        info = choose_layer()
        used = launched_layer() or info["layer"]
        text = (f"threads: {threads} on numba's '{used}' threading layer ({info['how']})"
                f"{_requested(choice, threads)}")
        if info["note"]:
            text += f"; {info['note']}"
    if choice is not None and choice.note:
        text += f"; {choice.note}"
    return text


def _requested(choice: ThreadChoice | None, ran: int) -> str:
    if choice is None or choice.requested == ran:
        return ""
    return f" ({choice.requested} requested)"
