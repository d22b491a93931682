#!/usr/bin/env python3
"""Start-up time: `sceneconv --version` and the conversion of a tiny file, against assimp.

A batch of thousands of small files (and every `-j` worker) pays sceneconv's start-up
again and again, so this times what a run costs before and around the work itself:

* `python3 -m sceneconv --version` (no file read, no plugin loaded);
* `python3 -m sceneconv convert tiny.ase -o tiny.ma` (one 8-vertex, 12-triangle box);
* `assimp export tiny.ase tiny.obj -f obj` (package assimp-utils), for scale;
* `python3 -c pass`, the interpreter's own start, the floor under both sceneconv rows;
* `python3 -c 'import numpy'`, the floor under a conversion (which cannot do without numpy).

The runs use cached bytecode, as an installed sceneconv does: when the environment turns
bytecode writing off (PYTHONDONTWRITEBYTECODE, as some sandboxes do), every run would
compile sceneconv's sources again, so the commands get a PYTHONPYCACHEPREFIX of their own
(in the temporary folder, filled by the first, untimed run of each) instead.

The commands take turns, run after run, so each sees the same moments of a host whose
speed drifts; the table gives the median and the best of --repeat runs (default 10) and
each median's ratio to assimp's.

    python3 benchmarks/startup.py
    python3 benchmarks/startup.py --repeat 30
    python3 benchmarks/startup.py --file src/sceneconv/samples/sample_scene.ase
    python3 benchmarks/startup.py --python venv/bin/python --also old-venv/bin/python

Standard library only. sceneconv must be importable by the interpreter that runs this
script (`pip install -e .`); --python names another one.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# One box, as 3ds Max's exporter writes it (tabs, %.4f, the MESH_FACE layout).
_CORNERS = [(x, y, z) for z in (0.0, 10.0) for y in (0.0, 10.0) for x in (0.0, 10.0)]
_FACES = [(0, 2, 3), (3, 1, 0), (4, 5, 7), (7, 6, 4), (0, 1, 5), (5, 4, 0),
          (1, 3, 7), (7, 5, 1), (3, 2, 6), (6, 7, 3), (2, 0, 4), (4, 6, 2)]


def tiny_ase() -> str:
    """An .ASE file of one box GEOMOBJECT: 8 vertices, 12 triangles, one material."""
    rows = "".join(f"\t\t\t*MESH_VERTEX {i:4d}\t{x:.4f}\t{y:.4f}\t{z:.4f}\n"
                   for i, (x, y, z) in enumerate(_CORNERS))
    faces = "".join(
        f"\t\t\t*MESH_FACE {i:4d}:    A: {a:4d} B: {b:4d} C: {c:4d} AB:    1 BC:    1 CA:    0"
        f"\t *MESH_SMOOTHING {2 + i // 2} \t*MESH_MTLID 0\n"
        for i, (a, b, c) in enumerate(_FACES))
    return (
        "*3DSMAX_ASCIIEXPORT\t200\n"
        '*COMMENT "AsciiExport Version  2,00 - benchmarks/startup.py"\n'
        "*SCENE {\n"
        '\t*SCENE_FILENAME "tiny.max"\n\t*SCENE_FIRSTFRAME 0\n\t*SCENE_LASTFRAME 100\n'
        "\t*SCENE_FRAMESPEED 30\n\t*SCENE_TICKSPERFRAME 160\n"
        "}\n"
        "*MATERIAL_LIST {\n\t*MATERIAL_COUNT 1\n\t*MATERIAL 0 {\n"
        '\t\t*MATERIAL_NAME "Box"\n\t\t*MATERIAL_CLASS "Standard"\n'
        "\t\t*MATERIAL_DIFFUSE 0.5882\t0.5882\t0.5882\n\t}\n}\n"
        "*GEOMOBJECT {\n"
        '\t*NODE_NAME "Box01"\n'
        "\t*NODE_TM {\n"
        '\t\t*NODE_NAME "Box01"\n'
        "\t\t*TM_ROW0 1.0000\t0.0000\t0.0000\n\t\t*TM_ROW1 0.0000\t1.0000\t0.0000\n"
        "\t\t*TM_ROW2 0.0000\t0.0000\t1.0000\n\t\t*TM_ROW3 0.0000\t0.0000\t0.0000\n"
        "\t}\n"
        "\t*MESH {\n"
        "\t\t*TIMEVALUE 0\n\t\t*MESH_NUMVERTEX 8\n\t\t*MESH_NUMFACES 12\n"
        f"\t\t*MESH_VERTEX_LIST {{\n{rows}\t\t}}\n"
        f"\t\t*MESH_FACE_LIST {{\n{faces}\t\t}}\n"
        "\t}\n"
        "\t*PROP_MOTIONBLUR 0\n\t*PROP_CASTSHADOW 1\n\t*PROP_RECVSHADOW 1\n"
        "\t*MATERIAL_REF 0\n"
        "}\n"
    )


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None) -> float:
    """Wall seconds of one run; exits the script if it fails."""
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          env=env)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        sys.stderr.write(f"startup.py: {' '.join(cmd)} exited {proc.returncode}\n")
        sys.stderr.write(proc.stderr.decode(errors="replace")[-2000:])
        sys.exit(1)
    return wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", "-n", type=int, default=10, metavar="N",
                    help="runs of each command (default 10); the table shows their median")
    ap.add_argument("--file", type=Path, metavar="ASE",
                    help="convert this file instead of the generated 12-triangle box")
    ap.add_argument("--python", default=sys.executable, metavar="EXE",
                    help="the interpreter that runs sceneconv (default: this one)")
    ap.add_argument("--also", action="append", default=[], metavar="EXE",
                    help="also time the sceneconv rows with this interpreter (another install, "
                         "e.g. the code before a change), in the same turns (repeatable)")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")

    with tempfile.TemporaryDirectory(prefix="sceneconv-startup-") as tmp:
        work = Path(tmp)
        src = work / "tiny.ase"
        if args.file is not None:
            shutil.copyfile(args.file, src)
        else:
            src.write_text(tiny_ase(), encoding="ascii", newline="\n")
        py = args.python
        env = None
        if os.environ.get("PYTHONDONTWRITEBYTECODE"):
            env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
            env["PYTHONPYCACHEPREFIX"] = str(work / "pycache")
        commands: dict[str, list[str]] = {
            "python3 -c pass  (interpreter start)": [py, "-c", "pass"],
            "python3 -c 'import numpy'": [py, "-c", "import numpy"],
            "sceneconv --version": [py, "-m", "sceneconv", "--version"],
            f"sceneconv convert {src.name}": [py, "-m", "sceneconv", "convert", str(src),
                                              "-o", str(work / "tiny.ma")],
        }
        for n, other in enumerate(args.also, 1):
            commands[f"sceneconv --version  (--also {n})"] = [other, "-m", "sceneconv",
                                                               "--version"]
            commands[f"sceneconv convert {src.name}  (--also {n})"] = [
                other, "-m", "sceneconv", "convert", str(src), "-o", str(work / f"also{n}.ma")]
        assimp = shutil.which("assimp")
        if assimp:
            commands[f"assimp export {src.name} -f obj"] = [
                assimp, "export", str(src), str(work / "tiny.obj"), "-f", "obj"]
        for cmd in commands.values():  # a first run of each, untimed: caches, .pyc files
            _run(cmd, work, env)
        times: dict[str, list[float]] = {label: [] for label in commands}
        for _ in range(args.repeat):
            for label, cmd in commands.items():
                times[label].append(_run(cmd, work, env))

    medians = {label: statistics.median(t) for label, t in times.items()}
    base = medians[next(iter(medians))] if not assimp else medians[list(medians)[-1]]
    ratio_head = "x assimp" if assimp else "x python"
    width = max(len(label) for label in times)
    print(f"{args.repeat} runs each, {py} (Python {sys.version.split()[0]}), "
          f"{os.cpu_count()} CPUs; file: {args.file or 'generated box, 12 triangles'}")
    if env is not None:
        print("(PYTHONDONTWRITEBYTECODE is set: the runs used a bytecode cache of their own)")
    print(f"{'command':<{width}}  {'median ms':>9}  {'best ms':>8}  {ratio_head:>8}")
    print(f"{'-' * width}  {'-' * 9}  {'-' * 8}  {'-' * 8}")
    for label, t in times.items():
        print(f"{label:<{width}}  {medians[label] * 1e3:9.1f}  {min(t) * 1e3:8.1f}  "
              f"{medians[label] / base:8.1f}")
    for n, other in enumerate(args.also, 1):
        print(f"(--also {n}: {other})")
    if not assimp:
        print("(assimp not found: install assimp-utils for its row)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
