#!/usr/bin/python3
"""Runs every command of a page (README.md, docs/*.md, results/README.md) the way a reader would.

Usage: test_doc_commands.py PAGE [PAGE ...]   (paths relative to the source tree)

A page's `sh` blocks run in order, one command at a time (a trailing backslash joins lines; a `#`
outside quotes starts a comment), in one scratch folder per page whose entries link to the
source tree's top-level folders, so a command writes where the reader's would and later commands
see what earlier ones wrote. A command whose comment is `# exit N` must exit with N; any other
must exit 0. A `python` block runs as one script with PYTHONPATH=build/python.

A command is checked instead of run when a long run already covers it: `scripts/test.sh` (CI's
command), `scripts/reproduce.sh [flags]`, or a command that scripts/reproduce.sh,
scripts/train_models.sh or .ci/run contains word for word. Every other command must be quick.
"""
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.environ.get("ORTAMP_SOURCE_DIR") or os.path.dirname(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LINKED = ["agents", "baselines", "bench", "build", "docs", "examples", "python", "results",
          "scenes", "scripts", "sim", "tests"]
COVERING = ["scripts/reproduce.sh", "scripts/train_models.sh", ".ci/run"]
TIMEOUT_S = 300


def fenced_blocks(text):
    """(info string, first line number, body lines) of every fenced block."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        m = re.match(r"^(\s*)```(\S*)", lines[i])
        if not m:
            i += 1
            continue
        info, start, body = m.group(2), i + 1, []
        i += 1
        while i < len(lines) and not re.match(r"^\s*```\s*$", lines[i]):
            body.append(lines[i])
            i += 1
        if i == len(lines):
            raise ValueError(f"line {start}: a fenced block is never closed")
        yield info, start, body
        i += 1


def strip_comment(line):
    """The line without its comment, and the comment (None if none)."""
    quote = None
    for k, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (k == 0 or line[k - 1].isspace()):
            return line[:k].rstrip(), line[k + 1:].strip()
    return line.rstrip(), None


def commands(body, first_line):
    """(line number, command, expected exit status) for every command of an sh block."""
    out, pending, start = [], "", None
    for k, raw in enumerate(body):
        code, comment = strip_comment(raw)
        if start is None:
            start = first_line + 1 + k
        if code.endswith("\\"):
            pending += code[:-1] + " "
            continue
        cmd = (pending + code).strip()
        pending = ""
        if cmd:
            m = re.fullmatch(r"exit (\d+)", comment or "")
            out.append((start, cmd, int(m.group(1)) if m else 0))
        start = None
    if pending.strip():
        raise ValueError(f"line {first_line}: a block ends in a continued line")
    return out


def normalised(cmd):
    return " ".join(cmd.split())


def covered(cmd, covering):
    words = cmd.split()
    if words[0] == "scripts/reproduce.sh" or words == ["scripts/test.sh"]:
        return True
    return normalised(cmd) in covering


def run_page(page):
    path = os.path.join(ROOT, page)
    text = open(path).read()
    covering = {normalised(cmd) for f in COVERING
                for _, cmd, _ in commands(open(os.path.join(ROOT, f)).read().split("\n"), 0)}
    failures, ran, checked = [], 0, 0
    with tempfile.TemporaryDirectory(prefix="ortamp_doc_") as scratch:
        for entry in LINKED:
            source = os.path.join(ROOT, entry)
            if entry == "build":  # the build tree CTest runs from, whatever its name
                source = os.environ.get("ORTAMP_BUILD_DIR", source)
            if os.path.exists(source):
                os.symlink(source, os.path.join(scratch, entry))
        env = dict(os.environ, PYTHONPATH=os.path.join(scratch, "build", "python"))
        for info, first, body in fenced_blocks(text):
            if info == "sh":
                jobs = [(line, ["bash", "-o", "pipefail", "-c", cmd], cmd, status)
                        for line, cmd, status in commands(body, first)]
            elif info == "python":
                script = os.path.join(scratch, f"block_{first}.py")
                open(script, "w").write("\n".join(body) + "\n")
                jobs = [(first + 1, ["/usr/bin/python3", script], "python block", 0)]
            else:
                continue
            for line, argv, cmd, status in jobs:
                where = f"{page}:{line}"
                if info == "sh" and covered(cmd, covering):
                    checked += 1
                    print(f"{where}: covered by a long run: {cmd}", flush=True)
                    continue
                t0 = time.monotonic()
                try:
                    r = subprocess.run(argv, cwd=scratch, env=env, capture_output=True, text=True,
                                       timeout=TIMEOUT_S)
                    got, tail = r.returncode, (r.stderr or r.stdout).strip().splitlines()[-3:]
                except subprocess.TimeoutExpired:
                    got, tail = "timeout", [f"still running after {TIMEOUT_S} s"]
                ran += 1
                print(f"{where}: exit {got} in {time.monotonic() - t0:.1f} s: {cmd}", flush=True)
                if got != status:
                    failures.append(f"{where}: expected exit {status}, got {got}: {cmd}\n    " +
                                    "\n    ".join(tail))
    return failures, ran, checked


def main(pages):
    if not pages:
        print("usage: test_doc_commands.py PAGE [PAGE ...]", file=sys.stderr)
        return 2
    failures = []
    for page in pages:
        if not os.path.isfile(os.path.join(ROOT, page)):
            print(f"error: no page {page} under {ROOT}", file=sys.stderr)
            return 2
        f, ran, checked = run_page(page)
        failures += f
        print(f"{page}: {ran} run, {checked} covered by long runs, {len(f)} failed", flush=True)
    for f in failures:
        print("FAIL " + f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
