"""Before a run touches its output file: is the path usable, may it be replaced, and is no other
run writing it? (docs/reliability.md)

- ``check_path`` / ``check_new_output``: the path is not a directory, its folder can be
  written, and an existing file there is replaced only with ``overwrite`` -- and never when it is not an HDF5
  file (``-o config.yaml`` must not destroy the config).
- ``check_resume_output``: the output of the run to continue exists and is an HDF5 file.
- ``OutputLock``: an exclusive lock (``<output>.lock``, ``flock``) held for the whole run, so
  a second run on the same output stops at once with the first one's process id.

All of these run before the kernel is compiled, so a bad ``-o`` costs nothing.
"""
from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

import h5py

from granflow.io import checkpoint


class OutputError(ValueError):
    """An output path that cannot or must not be written (the message says why and what to do)."""


def _is_replaceable(path: Path, what: str) -> bool:
    """What a run may write over: an empty file, a granflow output (root attribute
    ``config_yaml``) or checkpoint (group ``/checkpoint``), or an HDF5 file too damaged to
    open (a run that died while writing it). Another program's HDF5 data is not."""
    if path.stat().st_size == 0:
        return True
    if not h5py.is_hdf5(path):
        return False
    try:
        with h5py.File(path, "r") as f:
            return "checkpoint" in f if what == "checkpoint" else "config_yaml" in f.attrs
    except Exception:  # noqa: BLE001 - unreadable: a damaged file, nothing left to keep
        return True


def _check_folder_writable(path: Path) -> None:
    folder = path.parent
    while not folder.exists():  # the run creates the missing folders
        folder = folder.parent
    if not folder.is_dir():
        raise OutputError(f"output {path}: '{folder}' is a file, not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"output {path}: folder '{folder}' is not writable (permissions); "
                          "choose another -o")
    try:  # permissions do not bind root, nor tell of a read-only or special file system
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".granflow-probe-")
    except OSError as exc:
        raise OutputError(f"output {path}: folder '{folder}' is not writable "
                          f"({exc.strerror or exc}); choose another -o") from None
    os.close(fd)
    os.unlink(probe)


def check_path(path: str | Path) -> None:
    """The output path names a file in a folder this process can write (or create)."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"output {path} is a directory; give a file name, e.g. -o "
                          f"{path / 'run.h5'}")
    _check_folder_writable(path)


def check_new_output(path: str | Path, overwrite: bool) -> None:
    """Refuse an output path a new run must not write (see the module doc). Call it holding
    the :class:`OutputLock` (after :func:`check_path`), so no other run is writing there."""
    path = Path(path)
    check_path(path)
    ckpt = checkpoint.path_for(path)
    for p, what in ((path, "output"), (ckpt, "checkpoint")):
        if not p.exists():
            continue
        if p.is_dir():
            raise OutputError(f"{what} {p} is a directory; choose another -o")
        if not _is_replaceable(p, what):
            kind = "an HDF5 file" if not h5py.is_hdf5(p) else f"a granflow {what}"
            raise OutputError(f"{what} {p} exists and is not {kind} (is it your config, or "
                              "other data?): granflow never writes over it, even with "
                              "--overwrite; choose another -o")
        if not overwrite:
            hint = (f"; if that run was interrupted, continue it with granflow run --resume "
                    f"{ckpt}" if ckpt.exists() else "")
            raise OutputError(f"{what} {p} exists (an earlier run's); give --overwrite to "
                              f"replace it and its checkpoint, or choose another -o{hint}")
        if not os.access(p, os.W_OK):
            raise OutputError(f"{what} {p} exists and is not writable (permissions)")


def check_resume_output(path: str | Path, ckpt: str | Path) -> None:
    """The output a resumed run continues must still be there, as an HDF5 file."""
    path = Path(path)
    if not path.exists():
        raise OutputError(f"output file {path} of the checkpointed run is missing (deleted or "
                          "moved?): the checkpoint alone does not hold the snapshots written so "
                          f"far. Put it back, or start a new run from the saved state with "
                          f"'start_from: {{checkpoint: {ckpt}}}' in a config")
    if path.is_dir() or not h5py.is_hdf5(path):
        raise OutputError(f"output file {path} of the checkpointed run is not an HDF5 file any "
                          "more; granflow does not write over it")
    if not os.access(path, os.W_OK):
        raise OutputError(f"output file {path} is not writable (permissions)")


class OutputLock:
    """``with OutputLock(out):`` -- an exclusive, non-blocking lock on ``<out>.lock`` (removed
    when released). Another holder makes it an :class:`OutputError` naming that process. Where
    the file system has no locks (or no ``fcntl``: Windows), it does nothing."""

    def __init__(self, output: str | Path):
        output = Path(output)
        self.path = output.with_name(output.name + ".lock")
        self.output = output
        self.fd: int | None = None

    def acquire(self) -> OutputLock:
        try:
            import fcntl
        except ImportError:  # Windows: no advisory locks here
            return self
        self.path.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 64).decode(errors="replace").strip() or "?"
                os.close(fd)
                raise OutputError(f"output {self.output} is being written by another granflow "
                                  f"run (process {holder}); wait for it to end or choose "
                                  "another -o") from None
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS):
                    return self  # a file system without locks
                raise
            # the previous holder may have removed the file between our open and flock
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd
        return self

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)
        finally:
            os.close(self.fd)
            self.fd = None

    def __enter__(self) -> OutputLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()
