"""Fuzz the whole conversion against the robustness contract (issue 6, docs/robustness.md).

Each input is built from one seed: a generated ASE scene (tests/support/ase_fuzz.py), a
byte- or token-level mutation of a real corpus file or of a tests/data/invalid case. The
oracle is tests/support/robust.py: convert() returns and the .ma parses with the strict
test reader (allowed commands only, legal names, escaped strings), or it raises
InputError with path:line:col and leaves the old output untouched. Never another
exception, never longer than --timeout seconds, never more than --memory-mb of address
space (a MemoryError is a violation).

    python fuzz/fuzz_convert.py --count 100000 --seed 1 --out /tmp/fuzz-out

Violations are saved as <out>/violation-<seed>.ase with the message in a .txt beside it;
a summary line is printed every --every inputs and at the end.
"""

from __future__ import annotations

import argparse
import random
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from support.ase_fuzz import gen_scene, mutate_bytes, mutate_text  # noqa: E402
from support.rig_fuzz import gen_rig, perturb_number  # noqa: E402
from support.robust import ContractViolation, run_contract  # noqa: E402

import sceneconv  # noqa: E402

CORPUS = ROOT.parent / "shared" / "corpus" / "ase"
INVALID = ROOT / "tests" / "data" / "invalid"


def seeds_files(corpus: Path, max_bytes: int) -> list[bytes]:
    files = [p for p in sorted(corpus.rglob("*")) if p.is_file() and p.stat().st_size <= max_bytes]
    files += sorted(INVALID.glob("*.ase")) if INVALID.is_dir() else []
    return [p.read_bytes() for p in files]


def make_input(rnd: random.Random, seeds: list[bytes]) -> tuple[str, bytes]:
    r = rnd.random()
    if r < 0.3 or not seeds:
        return "generated", gen_scene(rnd)
    if r < 0.4:  # a rig (bones, skin, Biped, shape, morph), one or two numbers damaged
        text = gen_rig(rnd)
        for _ in range(rnd.randint(0, 2)):
            text = perturb_number(rnd, text)
        return "rig", text.encode("utf-8")
    seed = rnd.choice(seeds)
    if r < 0.75:
        return "bytes", mutate_bytes(rnd, seed)
    text = seed.decode("utf-8", errors="replace")
    return "text", mutate_text(rnd, text).encode("utf-8", errors="surrogatepass")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("/tmp/sceneconv-fuzz"))
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--memory-mb", type=int, default=3072)
    ap.add_argument("--max-seed-bytes", type=int, default=300_000)
    ap.add_argument("--every", type=int, default=1000)
    ap.add_argument("--corpus", type=Path, default=CORPUS, help="real .ase files to mutate")
    args = ap.parse_args()
    limit = args.memory_mb * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    args.out.mkdir(parents=True, exist_ok=True)
    work = args.out / "work"
    seeds = seeds_files(args.corpus, args.max_seed_bytes)
    print(f"{len(seeds)} seed files; sceneconv from {Path(sceneconv.__file__).parent}", flush=True)
    pm = sceneconv.make_plugin_manager()
    started = time.perf_counter()
    stats = {"ok": 0, "error": 0, "violation": 0}
    kinds: dict[str, int] = {}
    slowest = (0.0, -1)
    for i in range(args.count):
        seed = args.seed * 1_000_000_007 + i
        rnd = random.Random(seed)
        kind, data = make_input(rnd, seeds)
        kinds[kind] = kinds.get(kind, 0) + 1
        options = {"strict": rnd.random() < 0.1, "up_axis": "z" if rnd.random() < 0.05 else "y"}
        t0 = time.perf_counter()
        try:
            outcome = run_contract(data, work, options=options, timeout=args.timeout,
                                   preexisting=rnd.random() < 0.5, pm=pm)
            stats["ok" if outcome.ok else "error"] += 1
        except ContractViolation as exc:
            stats["violation"] += 1
            (args.out / f"violation-{seed}.ase").write_bytes(data)
            (args.out / f"violation-{seed}.txt").write_text(f"{kind} {options}\n{exc}\n")
            print(f"VIOLATION seed={seed} kind={kind}: {str(exc)[:300]}", flush=True)
        dt = time.perf_counter() - t0
        if dt > slowest[0]:
            slowest = (dt, seed)
        if (i + 1) % args.every == 0 or i + 1 == args.count:
            rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
            print(f"{i + 1} inputs in {time.perf_counter() - started:.0f} s: {stats} "
                  f"kinds={kinds} slowest={slowest[0]:.2f}s (seed {slowest[1]}) "
                  f"max_rss={rss} MB", flush=True)
    return 1 if stats["violation"] else 0


if __name__ == "__main__":
    raise SystemExit(main())
