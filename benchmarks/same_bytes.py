#!/usr/bin/env python3
"""Same bytes everywhere: the sha256 of every conversion of the corpus, to diff interpreters.

The same input must give the same .ma bytes whatever Python (3.10-3.13) and numpy (1.24 to
2.x) run sceneconv, so that golden files hold for every dependency pyproject allows. This
converts every ASE file of the shared corpus (``../shared/corpus/ase``, beside the checkout),
``tests/data/**/*.ase`` and the packaged sample scene with the interpreter running it (all
plugins, default options, :func:`sceneconv.core.convert.convert_file`, the CLI's path) and
writes one line per input, sorted by path::

    <sha256 of the .ma, or "error:<ExceptionType>">  <input path relative to its root>

Lines starting with ``#`` name the interpreter and numpy. Each output is written under the
same name (``<stem>.ma``) in every run, since the header's ``//Name`` line carries it.

    # one list per interpreter (each venv has sceneconv installed: pip install -e .)
    venv-a/bin/python benchmarks/same_bytes.py -o a.txt --keep /tmp/a
    venv-b/bin/python benchmarks/same_bytes.py -o b.txt --keep /tmp/b
    # how many outputs, how many equal, which differ
    python3 benchmarks/same_bytes.py --compare a.txt b.txt
    # then, per differing input, look at the lines themselves
    diff /tmp/a/<input>.ma /tmp/b/<input>.ma

``--keep DIR`` keeps the outputs (``DIR/<input path>/<stem>.ma``) for that diff; without it they go
to a temporary folder. ``--only SUBSTRING`` (repeatable) converts only the inputs whose
path contains one of them. ``--compare`` needs neither sceneconv nor numpy and exits 1 when
the lists differ.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT.parent / "shared" / "corpus" / "ase"
TESTS = ROOT / "tests" / "data"
SAMPLE = ROOT / "src" / "sceneconv" / "samples" / "sample_scene.ase"


def inputs() -> list[tuple[str, Path]]:
    """(label, path) of every input: corpus files, test data, the sample scene."""
    found: list[tuple[str, Path]] = []
    if CORPUS.is_dir():
        found += [(f"corpus/{p.relative_to(CORPUS)}", p) for p in sorted(CORPUS.rglob("*"))
                  if p.is_file() and (p.suffix.lower() == ".ase"
                                      or p.name == "TestFormatDetection")]
    found += [(f"tests/data/{p.relative_to(TESTS)}", p) for p in sorted(TESTS.rglob("*"))
              if p.is_file() and p.suffix.lower() == ".ase"]
    found.append(("samples/sample_scene.ase", SAMPLE))
    return found


def hashes(keep: Path, only: list[str]) -> list[str]:
    import numpy as np

    from sceneconv.core.convert import convert_file
    from sceneconv.core.manager import make_plugin_manager

    pm = make_plugin_manager()
    lines = [f"# python {sys.version.split()[0]}, numpy {np.__version__}"]
    for label, src in inputs():
        if only and not any(s in label for s in only):
            continue
        out = keep / label
        out = out.parent / out.name / f"{Path(label).stem}.ma"  # the same //Name everywhere
        try:
            convert_file(src, out, pm)
        except Exception as exc:  # noqa: BLE001 - an input that fails is a result too
            lines.append(f"error:{type(exc).__name__}  {label}")
            continue
        lines.append(f"{hashlib.sha256(out.read_bytes()).hexdigest()}  {label}")
    return lines


def _read(path: Path) -> dict[str, str]:
    rows = [line.split("  ", 1) for line in path.read_text(encoding="utf-8").splitlines()
            if line and not line.startswith("#")]
    return {label: digest for digest, label in rows}


def compare(a: Path, b: Path) -> int:
    left, right = _read(a), _read(b)
    both = sorted(set(left) & set(right))
    differ = [label for label in both if left[label] != right[label]]
    for label in differ:
        print(f"differs: {label}")
    for label in sorted(set(left) ^ set(right)):
        print(f"only in {'the first' if label in left else 'the second'}: {label}")
    print(f"{len(both)} outputs in both, {len(both) - len(differ)} equal, {len(differ)} differ")
    return 1 if differ or set(left) != set(right) else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output", type=Path, help="write the list here (default stdout)")
    ap.add_argument("--keep", type=Path, help="keep the .ma outputs under this folder")
    ap.add_argument("--only", action="append", default=[], metavar="SUBSTRING")
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("A", "B"))
    args = ap.parse_args(argv)
    if args.compare:
        return compare(*args.compare)
    with tempfile.TemporaryDirectory() as tmp:
        lines = hashes(args.keep or Path(tmp), args.only)
    text = "\n".join(lines) + "\n"
    if args.output:
        args.output.write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
