"""Every row of the speed table in one run: `python benchmarks/run.py` (no `--files`).

The rows, each timed against Assimp on the same input in the same run, the tools taking
turns (sceneconv, Assimp `-f obj`, Assimp `-f assjson`, sceneconv, ...) so that each turn
sees the same moment of a host whose speed drifts:

* the synthetic shapes of generate.py at `--scale`: `big_mesh` (one huge mesh),
  `many_objects` (2 000 small static objects), `many_animated` (2 000 animated objects),
  `character` (three Biped skeletons sampled every frame);
* the two Biped takes of the corpus, `kgca/fbx/newMan.ASE` and
  `assimp/models/ASE/MotionCaptureROM.ase` (skipped, and said so, without the corpus);
* the 12-triangle box of startup.py against `python -c "import numpy"` (a conversion's
  floor: it cannot do without numpy) and against Assimp;
* a library: every corpus `.ase` copied into as many folders as give at least 200 files,
  `sceneconv convert LIB --out-dir OUT -j 2` (OUT removed before each run, so nothing is
  skipped as up to date) against the same files through two parallel `assimp export`
  processes;
* streaming: the RSS of `objects100` (100 equal meshes) against `objects10` (10 of them),
  one run each (`--no-streaming` leaves the 700 MB pair out).

Times are medians of `--repeat` turns; RSS is the child's peak (`ru_maxrss`, see run.py's
note on its floor). The *work ratio* of a character is each tool's time minus its own time
on the 12-triangle file (what the conversion itself costs, start-up aside), sceneconv's
over Assimp's. Animated inputs are judged against `-f assjson`, which writes every key as
sceneconv does; `-f obj` writes no animation.

Standard library only, as run.py: nothing here imports numpy (the children's RSS would
start from this process's peak).
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import run as bench
from startup import tiny_ase

CORPUS = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "ase"
CHARACTERS = ("kgca/fbx/newMan.ASE", "assimp/models/ASE/MotionCaptureROM.ase")
LIBRARY_MIN_FILES = 200
SYNTHETIC = (("one big mesh", "big_mesh", False), ("2 000 static objects", "many_objects", False),
             ("2 000 animated objects", "many_animated", True),
             ("synthetic character (3 Bipeds)", "character", True))
#: The floors of the speed issue, by row kind (what each ratio is held against).
FLOORS = {"big_mesh": 1.4, "many_objects": 1.6, "many_animated": 1.25, "character": 2.0,
          "corpus": 2.0, "tiny": 1.25, "library": 1.5, "streaming": 1.3}


@dataclass
class Times:
    """The runs of one command: wall seconds and peak RSS (MiB), and whether all passed."""

    walls: list[float] = field(default_factory=list)
    rss: list[float] = field(default_factory=list)
    ok: bool = True

    def add(self, result: dict) -> None:
        self.walls.append(result["wall_s"])
        self.rss.append(result["maxrss_mib"])
        self.ok = self.ok and result["returncode"] == 0

    @property
    def median(self) -> float:
        return statistics.median(self.walls)

    @property
    def peak(self) -> float:
        return max(self.rss)

    def to_dict(self) -> dict:
        return {"walls_s": self.walls, "median_s": self.median, "peak_rss_mib": self.peak,
                "ok": self.ok}


def sceneconv_cmd(src: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "sceneconv", "convert", str(src), "-o", str(out), "-q"]


def assimp_cmd(src: Path, out_dir: Path, fmt: str) -> list[str]:
    ext = "json" if fmt == "assjson" else fmt
    return ["assimp", "export", str(src), str(out_dir / f"{src.stem}.assimp.{ext}"), "-f", fmt]


def turns(commands: dict[str, Callable[[], dict]], repeat: int) -> dict[str, Times]:
    """Each command ``repeat`` times, taking turns."""
    times = {label: Times() for label in commands}
    for _ in range(repeat):
        for label, run_it in commands.items():
            times[label].add(run_it())
    return times


def measured(cmd: list[str], log: Path) -> Callable[[], dict]:
    return lambda: bench.measure(cmd, log, None)


def file_row(src: Path, out: Path, repeat: int, animated: bool) -> dict[str, Times]:
    commands = {"sceneconv": measured(sceneconv_cmd(src, out / f"{src.stem}.ma"),
                                      out / f"{src.stem}.sceneconv.log"),
                "obj": measured(assimp_cmd(src, out, "obj"), out / f"{src.stem}.obj.log")}
    if animated:
        commands["assjson"] = measured(assimp_cmd(src, out, "assjson"),
                                       out / f"{src.stem}.assjson.log")
    got = turns(commands, repeat)
    for p in out.glob(f"{src.stem}.*"):
        if p.suffix != ".log":
            p.unlink()
    return got


def tiny_row(work: Path, out: Path, repeat: int) -> dict[str, Times]:
    src = work / "tiny.ase"
    src.write_text(tiny_ase(), encoding="ascii", newline="\n")
    commands = {"sceneconv": measured(sceneconv_cmd(src, out / "tiny.ma"), out / "tiny.log"),
                "numpy": measured([sys.executable, "-c", "import numpy"], out / "numpy.log"),
                "obj": measured(assimp_cmd(src, out, "obj"), out / "tiny.obj.log"),
                "assjson": measured(assimp_cmd(src, out, "assjson"), out / "tiny.assjson.log")}
    for run_it in commands.values():  # a first run of each, untimed: caches
        run_it()
    return turns(commands, repeat)


def library(work: Path) -> tuple[Path, list[Path]]:
    """The corpus copied into as many folders as give ``LIBRARY_MIN_FILES`` files."""
    sources = sorted(p for p in CORPUS.rglob("*") if p.suffix.lower() == ".ase")
    copies = -(-LIBRARY_MIN_FILES // len(sources))
    lib = work / "library"
    files = []
    for k in range(copies):
        for src in sources:
            dst = lib / f"copy{k + 1}" / src.relative_to(CORPUS)
            if not dst.exists() or dst.stat().st_size != src.stat().st_size:
                dst.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(src, dst)
            files.append(dst)
    return lib, files


def library_row(work: Path, out: Path, repeat: int) -> tuple[dict[str, Times], int]:
    lib, files = library(work)
    ma_out, obj_out = out / "library-ma", out / "library-obj"

    def sceneconv() -> dict:
        shutil.rmtree(ma_out, ignore_errors=True)
        return bench.measure([sys.executable, "-m", "sceneconv", "convert", str(lib),
                              "--out-dir", str(ma_out), "-j", "2", "-q"],
                             out / "library.sceneconv.log", None)

    def assimp() -> dict:
        shutil.rmtree(obj_out, ignore_errors=True)
        obj_out.mkdir(parents=True)
        logs = out / "library-assimp-logs"
        logs.mkdir(exist_ok=True)

        def one(i_src: tuple[int, Path]) -> dict:
            i, src = i_src
            return bench.measure(["assimp", "export", str(src), str(obj_out / f"{i}.obj"),
                                  "-f", "obj"], logs / f"{i}.log", None)

        start = time.perf_counter()
        with ThreadPoolExecutor(2) as pool:
            results = list(pool.map(one, enumerate(files)))
        # Assimp refuses a few corpus files; the loop's time counts them as it ran them.
        return {"wall_s": time.perf_counter() - start, "returncode": 0,
                "maxrss_mib": max(r["maxrss_mib"] for r in results)}

    return turns({"sceneconv": sceneconv, "obj": assimp}, repeat), len(files)


def streaming_row(work: Path, out: Path) -> dict[str, Times]:
    got = {}
    for name in ("objects10", "objects100"):
        src = work / f"{name}.ase"
        got[name] = turns({name: measured(sceneconv_cmd(src, out / f"{name}.ma"),
                                          out / f"{name}.log")}, 1)[name]
        (out / f"{name}.ma").unlink(missing_ok=True)
    return got


def _ms(t: Times | None) -> str:
    if t is None:
        return "—"
    wall = f"{t.median:.3f} s" if t.median < 10 else f"{t.median:.1f} s"
    return f"{wall}, {t.peak:.0f} MiB" + ("" if t.ok else " (failed)")


def build(work: Path, scale: float, seed: int, repeat: int, streaming: bool) -> dict:
    """Generate what is missing, run every row, and return them (see the module doc)."""
    stale = [n for _, n, _ in SYNTHETIC if not bench.is_up_to_date(work, n, scale, seed)]
    if stale:
        print(f"generating {', '.join(stale)} (scale {scale}) into {work} ...", flush=True)
        bench.run_generator(work, scale, seed, stale)
    pair_dir = work / "streaming"  # (always at scale 1: the pair is about the object count)
    pair = ("objects10", "objects100")
    pair_stale = [n for n in pair if streaming and not bench.is_up_to_date(pair_dir, n, 1.0, seed)]
    if pair_stale:
        pair_dir.mkdir(parents=True, exist_ok=True)
        print(f"generating {', '.join(pair_stale)} into {pair_dir} ...", flush=True)
        bench.run_generator(pair_dir, 1.0, seed, pair_stale)
    out = work / "out"
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []

    def note(row: dict) -> None:
        rows.append(row)
        print(f"  {row['case']}: " + "; ".join(
            f"{k} {_ms(v)}" for k, v in row["times"].items()), flush=True)

    print("tiny file ...", flush=True)
    tiny = tiny_row(work, out, repeat)
    note({"case": "12-triangle file", "kind": "tiny", "times": tiny})
    for label, name, animated in SYNTHETIC:
        print(f"{name} ...", flush=True)
        note({"case": label, "kind": name, "times": file_row(work / f"{name}.ase", out, repeat,
                                                             animated)})
    if CORPUS.is_dir():
        for rel in CHARACTERS:
            print(f"{rel} ...", flush=True)
            note({"case": f"corpus {rel}", "kind": "corpus",
                  "times": file_row(CORPUS / rel, out, repeat, True)})
        print("library ...", flush=True)
        times, count = library_row(work, out, repeat)
        note({"case": f"library of {count} corpus files, -j 2", "kind": "library",
              "times": times})
    else:
        print(f"(no corpus at {CORPUS}: the corpus characters and the library are left out)")
    if streaming:
        print("streaming pair ...", flush=True)
        note({"case": "streaming: objects100 against objects10", "kind": "streaming",
              "times": streaming_row(pair_dir, out)})
    for row in rows:
        row["ratio"], row["judged"] = _ratio(row, tiny)
    return {"rows": rows, "tiny": tiny}


def _ratio(row: dict, tiny: dict[str, Times]) -> tuple[float | None, str]:
    t = row["times"]
    kind = row["kind"]
    if kind == "tiny":
        return t["sceneconv"].median / t["numpy"].median, "× `import numpy`"
    if kind == "streaming":
        return t["objects100"].peak / t["objects10"].peak, "× RSS at 1×"
    if kind in ("character", "corpus"):
        ours = t["sceneconv"].median - tiny["sceneconv"].median
        theirs = t["assjson"].median - tiny["assjson"].median
        return (ours / theirs if theirs > 0 else None), "work × assjson"
    against = "assjson" if "assjson" in t else "obj"
    return t["sceneconv"].median / t[against].median, f"× {against}"


def markdown(result: dict, repeat: int) -> str:
    lines = [f"Medians of {repeat} turns; RSS = the child's peak.", "",
             "| case | sceneconv | Assimp `-f obj` | Assimp `-f assjson` | ratio | floor |",
             "|---|---|---|---|---|---|"]
    for row in result["rows"]:
        t = row["times"]
        if row["kind"] == "tiny":
            cells = [_ms(t["sceneconv"]), _ms(t["obj"]),
                     f"{_ms(t['assjson'])}; `import numpy` {_ms(t['numpy'])}"]
        elif row["kind"] == "streaming":
            cells = [f"objects10 {_ms(t['objects10'])}; objects100 {_ms(t['objects100'])}",
                     "—", "—"]
        else:
            cells = [_ms(t["sceneconv"]), _ms(t.get("obj")), _ms(t.get("assjson"))]
        ratio = "n/a" if row["ratio"] is None else f"{row['ratio']:.2f} {row['judged']}"
        if row["kind"] in ("character", "corpus") and "obj" in t:
            ratio += f" ({t['sceneconv'].median / t['assjson'].median:.1f}× assjson wall)"
        elif "assjson" in t and row["kind"] != "tiny":
            ratio += f" ({t['sceneconv'].median / t['obj'].median:.2f}× obj)"
        lines.append(f"| {row['case']} | " + " | ".join(cells)
                     + f" | {ratio} | ≤ {FLOORS[row['kind']]} |")
    return "\n".join(lines)


def main(work: Path, scale: float, seed: int, repeat: int, streaming: bool,
         json_path: str | None) -> int:
    result = build(work, scale, seed, repeat, streaming)
    print()
    print(markdown(result, repeat))
    failed = sorted({r["case"] for r in result["rows"] for t in r["times"].values() if not t.ok})
    if json_path:
        doc = {"python": sys.version.split()[0], "cpus": os.cpu_count(), "repeat": repeat,
               "scale": scale, "assimp_version": bench.assimp_version(),
               "rows": [{**r, "times": {k: v.to_dict() for k, v in r["times"].items()}}
                        for r in result["rows"]]}
        text = json.dumps(doc, indent=2) + "\n"
        if json_path == "-":
            sys.stdout.write(text)
        else:
            Path(json_path).write_text(text)
    if failed:
        print(f"\nFAILED: {', '.join(failed)} (logs in {work / 'out'})")
    return 1 if failed else 0
