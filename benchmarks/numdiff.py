#!/usr/bin/env python3
"""How far apart two .ma files are in their numbers: for reviewing an output (a golden)
that changed in its last digits only.

The files are compared line by line and token by token; two tokens that differ must both
be numbers, and two lines that differ must have the same tokens otherwise. It prints, per
pair of files, how many numbers changed and the largest change, relative (to the larger
magnitude of the two) and absolute, and the lines where the change is more than
``--rel`` (default 1e-9) relative *and* more than ``--abs`` (default 1e-9) absolute
(a value that is rounding noise around zero, 1e-8 instead of 1.2e-8, changes much more
than 1e-9 relative). An angle that moved by a whole 360 (180 written as -180: the same
rotation, on the branch cut) is counted apart. Exit code 1 if any line is beyond the
tolerances, has other text, or the files have different line counts.

    python3 benchmarks/numdiff.py OLD.ma NEW.ma
    python3 benchmarks/numdiff.py --tree OLD_DIR NEW_DIR      # every .ma under both

Standard library only.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _number(token: str) -> float | None:
    try:
        return float(token.rstrip(";"))
    except ValueError:
        return None


def compare(a: Path, b: Path, rel: float, absolute: float) -> tuple[bool, str]:
    la = a.read_text(encoding="utf-8", errors="replace").splitlines()
    lb = b.read_text(encoding="utf-8", errors="replace").splitlines()
    if len(la) != len(lb):
        return False, f"{b}: {len(la)} lines against {len(lb)}"
    changed = turns = 0
    worst_rel = worst_abs = 0.0
    bad: list[str] = []
    for n, (x, y) in enumerate(zip(la, lb), 1):
        if x == y:
            continue
        tx, ty = x.split(), y.split()
        if len(tx) != len(ty):
            bad.append(f"  line {n}: other text\n    - {x.strip()}\n    + {y.strip()}")
            continue
        for s, t in zip(tx, ty):
            if s == t:
                continue
            u, v = _number(s), _number(t)
            if u is None or v is None:
                bad.append(f"  line {n}: {s!r} -> {t!r}")
                continue
            d = abs(u - v)
            if abs(d - 360.0) <= 1e-9 * 360:
                turns += 1
                continue
            changed += 1
            r = d / max(abs(u), abs(v))
            worst_rel, worst_abs = max(worst_rel, r), max(worst_abs, d)
            if r > rel and d > absolute:
                bad.append(f"  line {n}: {s} -> {t} (relative {r:.2g}, absolute {d:.2g})")
    text = (f"{b}: {changed} number(s) changed, largest relative {worst_rel:.2g}, largest"
            f" absolute {worst_abs:.2g}; {turns} angle(s) by a whole turn")
    return not bad, "\n".join([text, *bad[:20]] + ([f"  ... {len(bad) - 20} more"]
                                                   if len(bad) > 20 else []))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--tree", action="store_true", help="compare every .ma under two folders")
    ap.add_argument("--rel", type=float, default=1e-9)
    ap.add_argument("--abs", type=float, default=1e-9, dest="absolute")
    args = ap.parse_args(argv)
    pairs = [(args.old, args.new)]
    if args.tree:
        pairs = [(p, args.new / p.relative_to(args.old)) for p in sorted(args.old.rglob("*.ma"))]
    ok = True
    for a, b in pairs:
        if not b.exists():
            print(f"{b}: missing")
            ok = False
            continue
        if a.read_bytes() == b.read_bytes():
            continue
        same, text = compare(a, b, args.rel, args.absolute)
        ok &= same
        print(text)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
