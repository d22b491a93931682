#!/usr/bin/env python3
"""Two installs of sceneconv taking turns on the same files: what a change bought.

On a shared host whose speed drifts by 2x within minutes, a table of ratios against Assimp
(`run.py`) cannot resolve a change of 5-10 %; two installs that take turns can, since each
pair of runs sees the same moment of the host. Typically the code before a change is an
install of its own:

    git worktree add /tmp/before HEAD~3
    python3 -m venv --system-site-packages /tmp/before-venv
    /tmp/before-venv/bin/pip install --no-deps -e /tmp/before
    python3 benchmarks/installs.py --before /tmp/before-venv/bin/python FILE.ase ...
    python3 benchmarks/installs.py --before /tmp/before-venv/bin/python --library DIR

Each FILE is converted (`python -m sceneconv convert FILE -o OUT -q`) --repeat times by each
interpreter in turn; `--library DIR` converts the folder as a batch (`--out-dir OUT -j 2`,
OUT removed before each run). The table gives, per file and install, the best and the median
wall time, the median CPU time (user + sys, the batch's workers included) and the peak RSS,
and after/before of the best and of the medians.

Standard library only; the interpreters given must each import their own sceneconv (the
script byte-compiles both packages first, as pip does on install: see run.py).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import run as bench


def _compile(python: str) -> str:
    """Byte-compile the sceneconv that ``python`` imports; return where it is."""
    where = subprocess.run([python, "-c", "import sceneconv, os; "
                            "print(os.path.dirname(sceneconv.__file__))"],
                           capture_output=True, text=True, check=True).stdout.strip()
    subprocess.run([python, "-m", "compileall", "-q", where], check=False)
    return where


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*", type=Path, help=".ASE files to convert")
    ap.add_argument("--before", required=True, metavar="PYTHON",
                    help="the interpreter of the install before the change")
    ap.add_argument("--after", default=sys.executable, metavar="PYTHON",
                    help="the interpreter of the install after it (default: this one)")
    ap.add_argument("--library", type=Path, metavar="DIR",
                    help="also convert DIR as a batch: --out-dir OUT -j 2")
    ap.add_argument("--repeat", "-n", type=int, default=5, help="turns of each (default 5)")
    args = ap.parse_args(argv)
    if not args.files and args.library is None:
        ap.error("nothing to convert: give FILEs or --library DIR")
    installs = {"before": args.before, "after": args.after}
    for name, python in installs.items():
        print(f"{name}: {python} -> {_compile(python)}", flush=True)
    work = Path(tempfile.mkdtemp(prefix="sceneconv-installs-"))
    jobs = [(f.name, [str(f), "-o", str(work / "out.ma")]) for f in args.files]
    if args.library is not None:
        jobs.append((f"{args.library.name}/ (-j 2)",
                     [str(args.library), "--out-dir", str(work / "lib"), "-j", "2"]))
    print("\n| file | before best / median | after best / median | after/before best, median "
          "| CPU before / after | RSS before / after |\n|---|---|---|---|---|---|")
    try:
        for label, convert in jobs:
            runs: dict[str, list[dict]] = {name: [] for name in installs}
            for _ in range(args.repeat):
                for name, python in installs.items():
                    shutil.rmtree(work / "lib", ignore_errors=True)
                    runs[name].append(bench.measure(
                        [python, "-m", "sceneconv", "convert", *convert, "-q"],
                        work / f"{name}.log", None))
            got = {}
            for name, rs in runs.items():
                failed = [r for r in rs if r["returncode"] != 0]
                if failed:
                    print(f"{label}: the {name} install failed (see {work / (name + '.log')})",
                          file=sys.stderr)
                    return 1
                walls = [r["wall_s"] for r in rs]
                got[name] = (min(walls), statistics.median(walls),
                             statistics.median(r["user_s"] + r["sys_s"] for r in rs),
                             max(r["maxrss_mib"] for r in rs))
            b, a = got["before"], got["after"]
            print(f"| {label} | {b[0]:.3f} / {b[1]:.3f} s | {a[0]:.3f} / {a[1]:.3f} s "
                  f"| {a[0] / b[0]:.2f}, {a[1] / b[1]:.2f} | {b[2]:.2f} / {a[2]:.2f} s "
                  f"| {b[3]:.0f} / {a[3]:.0f} MiB |", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"\n{args.repeat} turns each, the installs alternating; RSS: the child's peak "
          "(ru_maxrss: a batch's main process)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
