"""Frames rendered in a worker process while the run goes on.

The ``pictures`` diagnostic hands each frame's data (copies of the arrays: positions, radii,
colours, walls, force chains) to a ``FrameQueue``; one worker process (``spawn``: a fresh
interpreter with matplotlib's Agg backend and no numba threads, never a fork of the running
kernel's process) draws them in order at a lower priority (``nice`` +10, so the kernel's
threads keep their cores). The run never waits for a frame unless ``max_pending`` frames are
queued, at a checkpoint (``drain``: every frame taken so far is on disk) and at the end.

A renderer that fails does not lose the run: a frame whose drawing raised is left out with a
note; if the worker process itself dies (killed, out of memory), the frames it had not written
are drawn here, in the run's process, as are all later ones (``inline``), with a note. The
pictures are the same as drawn in the run's process: one ``render_frame``, same inputs.
"""
from __future__ import annotations

import multiprocessing
import os
import time
from collections import deque
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

WORKER_NICE = 10


def draw(path: str, job: dict) -> str:
    """Render one frame (``granflow.viz.frames.render_frame`` with ``job`` as keywords)."""
    from granflow.viz.frames import render_frame

    return str(render_frame(Path(path), **job))


def _lower_priority() -> None:
    try:
        os.nice(WORKER_NICE)
    except OSError:
        pass


class FrameQueue:
    """Frames drawn in order by ``render`` (a module-level function (path, job) -> path), in a
    worker process when ``background``, else at once in this process. ``seconds`` is the wall
    time the run spent here (drawing inline, or waiting for the worker)."""

    def __init__(self, background: bool = True, max_pending: int = 8, render=draw):
        self.render = render
        self.max_pending = max_pending
        self.inline = not background
        self.pool: ProcessPoolExecutor | None = None
        self.pending: deque[tuple[str, dict, Future]] = deque()
        self.notes: list[str] = []
        self.failed: list[str] = []
        self.seconds = 0.0

    def submit(self, path: str | Path, job: dict) -> None:
        t0 = time.perf_counter()
        path = str(path)
        if not self.inline:
            try:
                if self.pool is None:
                    self.pool = ProcessPoolExecutor(
                        1, mp_context=multiprocessing.get_context("spawn"),
                        initializer=_lower_priority)
                self.pending.append((path, job, self.pool.submit(self.render, path, job)))
            except (BrokenProcessPool, RuntimeError, OSError) as exc:
                self._go_inline(exc)
            while len(self.pending) > self.max_pending:
                self._collect_oldest()
        if self.inline:
            self._draw_here(path, job)
        self.seconds += time.perf_counter() - t0

    def drain(self) -> None:
        """Wait until every frame submitted so far is written (or has failed)."""
        t0 = time.perf_counter()
        while self.pending:
            self._collect_oldest()
        self.seconds += time.perf_counter() - t0

    def close(self) -> None:
        self.drain()
        if self.pool is not None:
            self.pool.shutdown(wait=True)
            self.pool = None

    def _collect_oldest(self) -> None:
        path, job, fut = self.pending.popleft()
        try:
            fut.result()
        except BrokenProcessPool as exc:
            # the worker died: this frame and the queued ones are drawn here
            lost = [(path, job)] + [(p, j) for p, j, _ in self.pending]
            self.pending.clear()
            self._go_inline(exc)
            for p, j in lost:
                self._draw_here(p, j)
        except Exception as exc:  # noqa: BLE001 - a frame that cannot be drawn is left out
            self._failed(path, exc)

    def _go_inline(self, exc: BaseException) -> None:
        self.inline = True
        self.notes.append(f"the background renderer stopped ({type(exc).__name__}: {exc}); "
                          "the remaining frames were drawn in the run's process")
        if self.pool is not None:
            self.pool.shutdown(wait=False, cancel_futures=True)
            self.pool = None

    def _draw_here(self, path: str, job: dict) -> None:
        try:
            draw(path, job)
        except Exception as exc:  # noqa: BLE001
            self._failed(path, exc)

    def _failed(self, path: str, exc: BaseException) -> None:
        self.failed.append(path)
        if len(self.failed) <= 3:
            self.notes.append(f"frame {Path(path).name} was not drawn "
                              f"({type(exc).__name__}: {exc})")
