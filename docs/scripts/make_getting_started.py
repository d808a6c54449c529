"""Regenerate the command output shown in docs/getting-started.md (``--check``: only compare).

Each output block of the page is a ``text`` block after a mark:

* ``<!-- output -->``: the block's ``$ COMMAND`` lines are run and the lines after each
  replaced by what it printed;
* ``<!-- output: COMMAND -->``: the whole block is what COMMAND (a shell line) printed;
  ``keep=A,B`` after it keeps the first A and the last B lines with ``...`` between;
* ``<!-- output: python -->``: the block is what the page's ``python`` block before it
  printed.

Commands run in an empty temporary folder holding a link to ``configs/``, one after the other
(an output file one writes, a later one reads), with this interpreter's ``granflow`` and
``python`` first on PATH. ``--check`` exits 1 and prints a diff when the page differs, after
masking what differs from run to run (compile and run times, rates, ETA).
"""
from __future__ import annotations

import argparse
import difflib
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "getting-started.md"
MARK = re.compile(r"<!-- output(?:: (?P<cmd>.*?))?(?: keep=(?P<head>\d+),(?P<tail>\d+))? -->\n"
                  r"(?P<indent> *)```text\n(?P<body>.*?)(?P=indent)```", re.S)
PYTHON = re.compile(r"```python\n(.*?)```", re.S)
VOLATILE = [  # (pattern, replacement): what changes from one run to the next
    (re.compile(r"kernel (compiled|loaded from cache) in [0-9.]+ s( \(cached for next time\))?"),
     "kernel ready"),
    (re.compile(r"done: .*"), "done: ..."),
    (re.compile(r"wall time [0-9.]+ s: .*"), "wall time ...: (split)"),
    (re.compile(r"cost estimate: (.*?); about .*"), r"cost estimate: \1; about ..."),
    (re.compile(r"^ *\[#*\s*\].*ETA.*$"), "[progress]"),
]


def run(command: str, cwd: Path) -> str:
    """What a shell command printed (stdout and stderr, in order), whatever its exit code."""
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env.pop("COLUMNS", None)
    r = subprocess.run(command, shell=True, cwd=cwd, env=env, text=True,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=1800)
    return r.stdout


def _keep(lines: list[str], head: int, tail: int) -> list[str]:
    if len(lines) <= head + tail:
        return lines
    return [*lines[:head], "...", *lines[len(lines) - tail:]]


def block_output(m: re.Match, text: str, cwd: Path) -> list[str]:
    """The regenerated lines of one marked block (without its indentation)."""
    cmd = m.group("cmd")
    if cmd == "python":
        code = PYTHON.findall(text, 0, m.start())[-1]
        (cwd / "page_block.py").write_text(code)
        return run(f"{sys.executable} page_block.py", cwd).splitlines()
    if cmd:
        lines = run(cmd, cwd).splitlines()
        if m.group("head"):
            lines = _keep(lines, int(m.group("head")), int(m.group("tail")))
        return lines
    out = []
    for line in m.group("body").splitlines():
        if line.startswith("$ "):
            out.append(line)
            out += run(line[2:], cwd).splitlines()
    return out


def regenerate(text: str) -> str:
    with tempfile.TemporaryDirectory(prefix="granflow-getting-started-") as tmp:
        cwd = Path(tmp)
        (cwd / "configs").symlink_to(ROOT / "configs")
        pieces, last = [], 0
        for m in MARK.finditer(text):
            indent = m.group("indent")
            lines = block_output(m, text, cwd)
            body = "".join(f"{indent}{line}".rstrip() + "\n" for line in lines)
            pieces += [text[last:m.start("body")], body]
            last = m.end("body")
        pieces.append(text[last:])
        return "".join(pieces)


def masked(text: str) -> list[str]:
    """The page's lines with what changes from run to run masked; progress lines (with the
    ``...`` of a kept excerpt next to them) are left out, since how many a run prints, none
    included, depends on the machine's speed and load."""
    out: list[str] = []
    after_progress = False
    for line in text.splitlines():
        for pattern, repl in VOLATILE:
            line = pattern.sub(repl, line)
        if line == "[progress]" or (line == "..." and after_progress):
            after_progress = True
            continue
        after_progress = False
        out.append(line)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    ap.add_argument("--check", action="store_true",
                    help="compare only (exit 1 with a diff when the page is not current)")
    args = ap.parse_args(argv)
    text = PAGE.read_text()
    if not MARK.search(text):
        print(f"{PAGE.name}: no output marks", file=sys.stderr)
        return 1
    new = regenerate(text)
    if args.check:
        diff = list(difflib.unified_diff(masked(text), masked(new), "page", "regenerated",
                                         lineterm=""))
        if diff:
            print("\n".join(diff))
            print(f"{PAGE.name} is not current: run python docs/scripts/"
                  "make_getting_started.py", file=sys.stderr)
            return 1
        print(f"{PAGE.name}: current")
        return 0
    PAGE.write_text(new)
    print(f"wrote {PAGE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
