"""Run the real ``granflow`` command in a subprocess (``python -m granflow``, from the
repository root so that ``tests.reliability.hooks`` imports) and check how it ended."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]


def granflow_cmd(*args) -> list[str]:
    return [sys.executable, "-m", "granflow", *map(str, args)]


def env(**extra) -> dict:
    e = dict(os.environ)
    e.setdefault("NUMBA_NUM_THREADS", "1")
    e.update(extra)
    return e


def granflow(*args, timeout=300, **extra_env) -> subprocess.CompletedProcess:
    """Run to the end, off a terminal (stdin is empty, as in a batch job)."""
    return subprocess.run(granflow_cmd(*args), cwd=ROOT, env=env(**extra_env),
                          capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


def _default_interrupt() -> None:
    """In the child before it starts: Ctrl-C with its default meaning, as a terminal's Ctrl-C
    reaches a command in the foreground. A process that inherits SIGINT ignored (the test
    worker's may be, after other tests in it) keeps ignoring it, as Python and POSIX say."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(*args, stdin=subprocess.DEVNULL, **extra_env) -> subprocess.Popen:
    return subprocess.Popen(granflow_cmd(*args), cwd=ROOT, env=env(**extra_env), stdin=stdin,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_interrupt if os.name != "nt" else None)


def assert_ended(r, code: int, *names: str) -> str:
    """Exit code ``code``, every one of ``names`` in stderr, and no Python traceback."""
    text = r.stdout + r.stderr
    assert r.returncode == code, f"exit {r.returncode}, expected {code}:\n{text}"
    assert "Traceback" not in text, text
    for n in names:
        assert str(n) in r.stderr, f"'{n}' not in stderr:\n{r.stderr}"
    return r.stderr


def write_config(path: Path, raw: dict) -> Path:
    """A config dict (numpy numbers allowed) as a YAML file."""
    path.write_text(yaml.safe_dump(json.loads(json.dumps(raw, default=float)), sort_keys=False))
    return path
