"""Ctrl-C before the cycle starts: while particles are generated or packed and while the
kernel is compiled (docs/reliability.md).

Nothing is written before the kernel is compiled (the output file is created after it), so a
run stopped then leaves nothing half written: :class:`StartInterrupted` says so, and the CLI
exits with 130. Generation is Python between short numba batches, so Ctrl-C stops it at once.
Compiling spends long stretches inside LLVM, where Python's signal handler cannot run; the
compilation therefore runs in a helper thread while the main thread waits, so Ctrl-C is
answered within 0.1 s. The helper thread is then abandoned: the CLI leaves with ``os._exit``
(numba writes its cache files under a temporary name and renames them when complete, so an
abandoned compilation leaves no broken cache entry).
"""
from __future__ import annotations

import signal
import threading

from granflow.engine.run_loop import RunInterrupted


class StartInterrupted(RunInterrupted):
    """Ctrl-C before the first step. ``abandoned_thread``: a compilation is still running in
    its helper thread, so the process should end at once (``os._exit``)."""

    def __init__(self, phase: str, abandoned_thread: bool = False):
        super().__init__(f"interrupted (SIGINT) while {phase}: nothing was written; run the "
                         "command again to start over", signal.SIGINT)
        self.abandoned_thread = abandoned_thread


def compile_interruptibly(sim) -> None:
    """``sim.compile()``, answering Ctrl-C at once (:class:`StartInterrupted`). Off the main
    thread (where no signal arrives) it simply compiles."""
    if threading.current_thread() is not threading.main_thread():
        sim.compile()
        return
    failure: list[BaseException] = []

    def work():
        try:
            sim.compile()
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            failure.append(exc)

    helper = threading.Thread(target=work, name="granflow-compile", daemon=True)
    helper.start()
    try:
        while helper.is_alive():
            helper.join(0.1)
    except KeyboardInterrupt:
        raise StartInterrupted("compiling the kernel", abandoned_thread=True) from None
    if failure:
        raise failure[0]
