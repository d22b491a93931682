#!/usr/bin/env python3
"""Benchmark `sceneconv convert` against `assimp export ... -f obj` on large .ASE files.

Without --files: every row of the speed table in one run (table.py: the synthetic shapes,
the corpus characters, a 12-triangle file against `import numpy`, a library of 200 corpus
files with -j 2, the streaming pair), as a Markdown table.

With --files NAME...: for each generated file (see generate.py) both tools are run --repeat
times in the same run; the best wall time and the peak RSS of the child process (os.wait4
rusage, ru_maxrss in KiB on Linux) are reported, plus user+sys CPU of the best run.

    python benchmarks/run.py                 # the whole table (2-3 minutes at scale 1, after generating ~1 GB of inputs once)
    python benchmarks/run.py --scale 0.1 --no-streaming    # quick run
    python benchmarks/run.py --files big_mesh many_objects many_animated character
    python benchmarks/run.py --json results.json
    python benchmarks/run.py --files objects10 objects100 --repeat 1   # the memory pair
    python benchmarks/run.py --files many_animated character --assimp-format assjson

sceneconv is run as `[sys.executable, "-m", "sceneconv", "convert", FILE, "-o", OUT.ma]`,
so it must be importable by the interpreter running this script (e.g. `pip install -e .`).
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import os
import platform
import shutil
import subprocess
import statistics
import sys
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
GENERATOR = HERE / "generate.py"
FILES = ("big_mesh", "many_objects", "many_animated", "character")  # must match FILES
ON_REQUEST = ("objects10", "objects100", "skinned_character",
              "mesh_animated")  # must match ON_REQUEST (only with --files)
ALL_FILES = FILES + ON_REQUEST
DEFAULT_SEED = 20240521  # must match DEFAULT_SEED
TOOLS = ("sceneconv", "assimp")

# NOTE on memory numbers: on Linux a child's ru_maxrss starts from the *parent's* peak RSS
# (subprocess uses vfork, and exec records the old mm's high-water mark).  This script
# therefore never imports numpy or generates files in-process (generate.py runs as a
# subprocess), and it reports that floor (`spawn_rss_floor_mib`, measured on /bin/true).


def generator_hash() -> str:  # same as generate.generator_hash()
    return hashlib.sha256(GENERATOR.read_bytes()).hexdigest()[:16]


def load_manifest(work: Path) -> dict:
    try:
        return json.loads((work / "manifest.json").read_text())
    except (OSError, ValueError):
        return {}


def is_up_to_date(work: Path, name: str, scale: float, seed: int) -> bool:
    info = load_manifest(work).get(name)
    path = work / f"{name}.ase"
    if not info or not path.exists():
        return False
    return (info.get("scale") == scale and info.get("seed") == seed
            and info.get("generator") == generator_hash()
            and info.get("bytes") == path.stat().st_size)


def run_generator(work: Path, scale: float, seed: int, names: list[str]) -> None:
    cmd = [sys.executable, str(GENERATOR), "--out-dir", str(work), "--scale", repr(scale),
           "--seed", str(seed)]
    for n in names:
        cmd += ["--only", n]
    subprocess.run(cmd, check=True)


_CHECK_SCENECONV = """
import importlib.util, sys
spec = importlib.util.find_spec("sceneconv")
if spec is None:
    raise ModuleNotFoundError("No module named 'sceneconv'")
print(", ".join(spec.submodule_search_locations or [spec.origin or "?"]))
print(importlib.util.find_spec("sceneconv.__main__") is not None)
"""


def check_sceneconv() -> str | None:
    """Return an error message if `python -m sceneconv` cannot work, else None.

    Checked in a child interpreter: finding ``sceneconv.__main__`` imports the package
    (and whatever it imports, e.g. numpy), which would raise this process's peak RSS and
    so the floor of every child's ru_maxrss (see the note above)."""
    hint = ("Install the project first, e.g. `pip install -e .` from the repository root, "
            "or benchmark only assimp with `--tools assimp`.")
    try:
        res = subprocess.run([sys.executable, "-c", _CHECK_SCENECONV], capture_output=True,
                             text=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as exc:
        return f"cannot run {sys.executable}: {exc.__class__.__name__}: {exc}. {hint}"
    if res.returncode != 0:  # ImportError, or an error raised while importing the package
        lines = res.stderr.strip().splitlines()
        return (f"cannot import 'sceneconv' with {sys.executable}: "
                f"{lines[-1] if lines else f'exit {res.returncode}'}. {hint}")
    where, has_main = (res.stdout.strip().splitlines() + ["?", "False"])[:2]
    if has_main != "True":
        return (f"found a 'sceneconv' package at {where} but it has no __main__ module, "
                f"so `{sys.executable} -m sceneconv` cannot run (not implemented/installed "
                f"yet?). {hint}")
    return None


def check_assimp() -> str | None:
    if shutil.which("assimp") is None:
        return "the `assimp` binary is not on PATH (Debian/Ubuntu: apt-get install assimp-utils)"
    return None


def assimp_version() -> str | None:
    try:
        out = subprocess.run(["assimp", "version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    for line in out.stdout.splitlines():
        if "Version" in line:
            return line.strip()
    return None


def measure(cmd: list[str], log_path: Path, timeout: float | None) -> dict:
    """Run cmd once; return wall time, child rusage and exit status."""
    with open(log_path, "wb") as log:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
        timed_out = threading.Event()

        def _kill():
            timed_out.set()
            try:
                proc.kill()
            except ProcessLookupError:
                pass

        timer = threading.Timer(timeout, _kill) if timeout else None
        if timer:
            timer.start()
        try:
            _, status, ru = os.wait4(proc.pid, 0)
        finally:
            if timer:
                timer.cancel()
        wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)  # keep Popen from re-waiting
    return {
        "wall_s": wall,
        "user_s": ru.ru_utime,
        "sys_s": ru.ru_stime,
        "maxrss_mib": ru.ru_maxrss / 1024.0,  # KiB on Linux
        "returncode": proc.returncode,
        "timed_out": timed_out.is_set(),
    }


#: The format `assimp export` writes (`--assimp-format`): obj by default, as the issues'
#: targets are stated; assjson also writes the animation channels, which obj drops, so on
#: animated files it times a comparable amount of work.
ASSIMP_FORMATS = ("obj", "assjson")
ASSIMP_FORMAT = "obj"


def tool_cmd(tool: str, src: Path, out_dir: Path) -> tuple[list[str], Path]:
    stem = src.stem
    if tool == "sceneconv":
        out = out_dir / f"{stem}.sceneconv.ma"
        return [sys.executable, "-m", "sceneconv", "convert", str(src), "-o", str(out)], out
    ext = "json" if ASSIMP_FORMAT == "assjson" else ASSIMP_FORMAT
    out = out_dir / f"{stem}.assimp.{ext}"
    return ["assimp", "export", str(src), str(out), "-f", ASSIMP_FORMAT], out


def run_once(tool: str, src: Path, out_dir: Path, k: int, repeat: int,
             timeout: float | None) -> dict:
    cmd, out = tool_cmd(tool, src, out_dir)
    if out.exists():
        out.unlink()
    log = out_dir / f"{src.stem}.{tool}.{k}.log"
    r = measure(cmd, log, timeout)
    r["output_bytes"] = out.stat().st_size if out.exists() else None
    status = ("TIMEOUT" if r["timed_out"] else
              "ok" if r["returncode"] == 0 else f"exit {r['returncode']}")
    print(f"  {tool:9s} run {k + 1}/{repeat}: {r['wall_s']:8.2f} s  "
          f"{r['maxrss_mib']:8.1f} MiB  {status}", flush=True)
    if r["returncode"] != 0:
        tail = log.read_text(errors="replace").strip().splitlines()[-15:]
        print("    " + "\n    ".join(tail) if tail else "    (no output)", flush=True)
    return r


def bench_file(tools: list[str], src: Path, out_dir: Path, repeat: int,
               timeout: float | None) -> dict[str, dict]:
    """Each tool ``repeat`` times, *interleaved* (a, b, a, b, ...): on a shared or
    throttling machine the speed drifts over minutes, and interleaving exposes both
    tools to the same drift, so their ratio stays meaningful."""
    for tool in tools:
        for old in out_dir.glob(f"{src.stem}.{tool}.*.log"):
            old.unlink()
    runs: dict[str, list[dict]] = {tool: [] for tool in tools}
    for k in range(repeat):
        for tool in tools:
            if runs[tool] and runs[tool][-1]["returncode"] != 0:
                continue  # a failing tool is not retried
            runs[tool].append(run_once(tool, src, out_dir, k, repeat, timeout))
    return {tool: summarize(tool_cmd(tool, src, out_dir)[0], runs[tool]) for tool in tools}


def summarize(cmd: list[str], runs: list[dict]) -> dict:
    ok = [r for r in runs if r["returncode"] == 0]
    best = min(ok, key=lambda r: r["wall_s"]) if ok else None
    return {
        "command": cmd,
        "ok": bool(ok) and len(ok) == len(runs),
        "best_wall_s": best["wall_s"] if best else None,
        "best_cpu_s": (best["user_s"] + best["sys_s"]) if best else None,
        "peak_rss_mib": max(r["maxrss_mib"] for r in runs),
        "output_bytes": best["output_bytes"] if best else None,
        "runs": runs,
    }


def _pair_ratios(tools: dict) -> list[float]:
    """sceneconv / assimp for each interleaved pair of runs (the same moment of the host)."""
    sc = tools.get("sceneconv", {}).get("runs", [])
    aa = tools.get("assimp", {}).get("runs", [])
    return [s["wall_s"] / a["wall_s"] for s, a in zip(sc, aa)
            if s.get("returncode") == 0 and a.get("returncode") == 0 and a["wall_s"] > 0]


def _fmt(v, spec: str, width: int) -> str:
    return (format(v, spec) if v is not None else "n/a").rjust(width)


def print_table(results: list[dict], floor: float) -> None:
    hdr = ["file", "MB", "objects", "faces", "sceneconv s", "assimp s", "ratio",
           "sceneconv MiB", "assimp MiB"]
    widths = [18, 7, 8, 8, 12, 10, 7, 14, 11]
    print()
    print("  ".join(h.rjust(w) if i else h.ljust(w) for i, (h, w) in enumerate(zip(hdr, widths))))
    print("  ".join("-" * w for w in widths))
    for res in results:
        sc = res["tools"].get("sceneconv", {})
        aa = res["tools"].get("assimp", {})
        s_t, a_t = sc.get("best_wall_s"), aa.get("best_wall_s")
        ratio = res.get("ratio_sceneconv_over_assimp")
        cells = [
            res["file"].ljust(widths[0]),
            _fmt(res["bytes"] / 1e6, ".1f", widths[1]),
            _fmt(res["objects"], "d", widths[2]),
            _fmt(res["faces"], "d", widths[3]),
            _fmt(s_t, ".2f", widths[4]),
            _fmt(a_t, ".2f", widths[5]),
            _fmt(ratio, ".2f", widths[6]),
            _fmt(sc.get("peak_rss_mib"), ".1f", widths[7]),
            _fmt(aa.get("peak_rss_mib"), ".1f", widths[8]),
        ]
        print("  ".join(cells))
    for res in results:
        pairs = res.get("pair_ratios") or []
        if len(pairs) > 1:
            print(f"{res['file']}: ratio of each interleaved pair {min(pairs):.2f}-{max(pairs):.2f}"
                  f" (median {statistics.median(pairs):.2f})")
    print("\n(best wall time of --repeat runs; ratio = sceneconv / assimp; MiB = max ru_maxrss"
          f" of the child over runs, which cannot go below the {floor:.1f} MiB spawn floor)")


def main(argv=None) -> int:
    global ASSIMP_FORMAT
    ap = argparse.ArgumentParser(description="Benchmark sceneconv vs assimp on large .ASE files.")
    ap.add_argument("--work-dir", default=str(HERE / "_work"),
                    help="where inputs and outputs go (default: benchmarks/_work)")
    ap.add_argument("--scale", type=float, default=1.0,
                    help="input size multiplier (1.0 = ~70 MB per file; 0.1 for a quick run)")
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--repeat", type=int, default=3, help="runs per tool and file (best is kept)")
    ap.add_argument("--files", nargs="+", choices=ALL_FILES, default=None, metavar="NAME",
                    help=f"time only these generated inputs, one table row each (any of "
                         f"{' '.join(ALL_FILES)}); without it, every row of the speed table")
    ap.add_argument("--no-streaming", action="store_true",
                    help="the whole table without its streaming pair (objects10 / objects100, "
                         "~70 MB and ~700 MB)")
    ap.add_argument("--tools", default=",".join(TOOLS),
                    help="comma-separated subset of: sceneconv,assimp (default: both)")
    ap.add_argument("--timeout", type=float, default=900.0,
                    help="kill a single run after this many seconds (0 = no limit)")
    ap.add_argument("--regenerate", action="store_true", help="regenerate inputs even if up to date")
    ap.add_argument("--keep-outputs", action="store_true",
                    help="keep converted .ma/.obj outputs (deleted by default, inputs are kept)")
    ap.add_argument("--json", metavar="PATH", help="also write results as JSON ('-' = stdout)")
    ap.add_argument("--assimp-format", choices=ASSIMP_FORMATS, default=ASSIMP_FORMAT,
                    help="what assimp exports: obj (default; no animation) or assjson "
                         "(writes the animation channels too)")
    args = ap.parse_args(argv)
    ASSIMP_FORMAT = args.assimp_format

    tools = [t.strip() for t in args.tools.split(",") if t.strip()]
    unknown = sorted(set(tools) - set(TOOLS))
    if unknown or not tools:
        ap.error(f"--tools: unknown tool(s) {unknown}; choose from {list(TOOLS)}")
    table = args.files is None
    args.files = list(dict.fromkeys(args.files or FILES))  # in order, without repeats
    if args.repeat < 1:
        ap.error("--repeat must be >= 1")
    if args.scale <= 0:
        ap.error("--scale must be > 0")

    errors = []
    if "sceneconv" in tools and (msg := check_sceneconv()):
        errors.append(f"sceneconv: {msg}")
    if "assimp" in tools and (msg := check_assimp()):
        errors.append(f"assimp: {msg}")
    if errors:
        print("run.py: cannot benchmark:\n  " + "\n  ".join(errors), file=sys.stderr)
        return 2

    if "sceneconv" in tools:
        # pip byte-compiles an installed package; an editable install under
        # PYTHONDONTWRITEBYTECODE (set in some sandboxes) would otherwise recompile every
        # module on every run (~0.08 s), which no user pays.
        subprocess.run([sys.executable, "-m", "compileall", "-q",
                        str(Path(importlib.util.find_spec("sceneconv").origin).parent)],
                       check=False)
    work = Path(args.work_dir)
    if table:
        if tools != list(TOOLS) or check_assimp():
            ap.error("the whole table needs both tools (assimp-utils installed); "
                     "--files NAME... times one tool")
        sys.path.insert(0, str(HERE))
        import table as speed_table

        return speed_table.main(work, args.scale, args.seed, args.repeat,
                                not args.no_streaming, args.json)
    out_dir = work / "out"
    out_dir.mkdir(parents=True, exist_ok=True)
    stale = [f for f in args.files
             if args.regenerate or not is_up_to_date(work, f, args.scale, args.seed)]
    if stale:
        print(f"generating {', '.join(stale)} (scale {args.scale}) into {work} ...", flush=True)
        run_generator(work, args.scale, args.seed, stale)
    manifest = load_manifest(work)

    timeout = args.timeout or None
    floor = measure(["/bin/true"], out_dir / "true.log", timeout)["maxrss_mib"]
    print(f"spawn RSS floor (ru_maxrss of /bin/true started by this script): {floor:.1f} MiB")
    results = []
    for name in args.files:
        info = manifest[name]
        src = work / info["file"]
        keys = f", {info['keys']} animation keys" if info.get("keys") else ""
        print(f"\n{src.name}: {info['bytes'] / 1e6:.1f} MB, {info['objects']} objects, "
              f"{info['vertices']} vertices, {info['faces']} faces{keys}", flush=True)
        res = {"file": src.name, **{k: info[k] for k in
                                    ("bytes", "objects", "vertices", "faces", "scale", "seed")},
               **({"keys": info["keys"]} if "keys" in info else {}), "tools": {}}
        res["tools"] = bench_file(list(tools), src, out_dir, args.repeat, timeout)
        if not args.keep_outputs:
            for p in out_dir.glob(f"{src.stem}.*"):
                if p.suffix != ".log":
                    p.unlink()
        s_t = res["tools"].get("sceneconv", {}).get("best_wall_s")
        a_t = res["tools"].get("assimp", {}).get("best_wall_s")
        res["ratio_sceneconv_over_assimp"] = s_t / a_t if s_t is not None and a_t else None
        res["pair_ratios"] = _pair_ratios(res["tools"])
        results.append(res)

    print_table(results, floor)
    failed = [f"{r['file']}:{t}" for r in results for t, v in r["tools"].items() if not v["ok"]]
    if failed:
        print(f"\nFAILED: {', '.join(failed)} (logs in {out_dir})")

    if args.json:
        doc = {
            "python": sys.version.split()[0],
            "platform": platform.platform(),
            "repeat": args.repeat,
            "scale": args.scale,
            "spawn_rss_floor_mib": floor,
            "assimp_version": assimp_version() if "assimp" in tools else None,
            "assimp_format": ASSIMP_FORMAT,
            "results": results,
        }
        text = json.dumps(doc, indent=2) + "\n"
        if args.json == "-":
            sys.stdout.write(text)
        else:
            Path(args.json).write_text(text)
            print(f"results written to {args.json}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
