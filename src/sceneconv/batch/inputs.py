"""The inputs of a batch (files, folders, globs) and the outputs they get.

Everything here is checked before any file is converted: a glob that matches nothing, a
path that is not a regular file, two inputs that would write the same output (on any OS:
names that differ only in case or Unicode form are one file on Windows and macOS).
"""

from __future__ import annotations

import glob
import os
import re
import stat
import unicodedata
from collections.abc import Sequence
from pathlib import Path

from sceneconv.core.errors import UsageError

_MAGIC = re.compile(r"[*?[]")


def is_ase(path: Path) -> bool:
    return path.suffix.lower() == ".ase"


def _any_case(component: str) -> str:
    """A glob component whose letters match in any case (``*.ase`` -> ``*.[aA][sS][eE]``);
    letters inside ``[...]`` are left as written."""
    out, in_set = [], False
    for ch in component:
        if in_set:
            in_set = ch != "]"
            out.append(ch)
        elif ch == "[":
            in_set = True
            out.append(ch)
        elif ch.isalpha() and ch.lower() != ch.upper():
            out.append(f"[{ch.lower()}{ch.upper()}]")
        else:
            out.append(ch)
    return "".join(out)


def glob_root(pattern: str) -> Path:
    """The folder a glob searches from: its components before the first wildcard. The
    outputs of its matches keep their paths relative to it, as a folder's do."""
    parts = Path(pattern).parts
    fixed: list[str] = []
    for part in parts[:-1]:
        if _MAGIC.search(part):
            break
        fixed.append(part)
    return Path(*fixed) if fixed else Path(".")


def describe(path: Path) -> str | None:
    """What ``path`` is when it exists but is neither a regular file nor a folder."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    for test, what in ((stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return what
    return None


def one_file(arg: str) -> Path:
    """The one input file ``arg`` names (``sceneconv info``); UsageError if it is missing,
    a folder, or not a regular file."""
    p = Path(arg)
    if p.is_file():
        return p
    if p.is_dir():
        raise UsageError(f"{arg} is a folder: give one .ase file")
    what = describe(p)
    if what is not None:
        raise UsageError(f"{arg} is {what}, not a regular file")
    raise UsageError(f"no such file: {arg}")


def expand_inputs(inputs: Sequence[str]) -> list[tuple[Path, Path]]:
    """Files, folders and globs -> sorted unique (file, path relative to its root).

    A folder is searched recursively, a glob's last component matches in any case; both
    keep only files ending in ``.ase`` (any case). A file named explicitly is read
    whatever its name (its header decides). Raises UsageError for a missing path, a path
    that is no regular file or folder (``/dev/null``, a FIFO), a glob matching nothing.
    """
    found: dict[Path, Path] = {}
    for arg in inputs:
        p = Path(arg)
        if p.is_dir():
            for f in sorted(p.rglob("*")):
                if f.is_file() and is_ase(f):
                    found.setdefault(f, f.relative_to(p))
        elif p.is_file():
            found.setdefault(p, Path(p.name))
        elif describe(p) is not None:
            raise UsageError(f"{arg} is {describe(p)}, not a regular file: sceneconv reads "
                             "files it can seek in and read again")
        elif _MAGIC.search(arg):
            head, tail = os.path.split(arg)
            pattern = os.path.join(head, _any_case(tail)) if tail else arg
            matches = [Path(m) for m in sorted(glob.glob(pattern, recursive=True))]
            root = glob_root(arg)
            for f in matches:
                if f.is_file() and is_ase(f):
                    found.setdefault(f, f.relative_to(root) if f.is_relative_to(root)
                                     else Path(f.name))
            if not matches:
                raise UsageError(f"no file matches {arg!r}")
        elif os.path.lexists(p):
            raise UsageError(f"{arg} is a broken symbolic link")
        else:
            raise UsageError(f"no such file or folder: {arg}")
    if not found:
        raise UsageError("no .ase files found in the given inputs")
    return sorted(found.items())


def plan_outputs(files: list[tuple[Path, Path]], output: str | None,
                 out_dir: str | None) -> list[tuple[Path, Path]]:
    """(input, output) pairs; UsageError for contradictory options or colliding outputs."""
    if output and out_dir:
        raise UsageError("-o/--output and --out-dir contradict each other: give one")
    if output:
        if len(files) != 1:
            raise UsageError("-o/--output takes one input; use --out-dir for several")
        pairs = [(files[0][0], Path(output))]
    elif out_dir:
        root = Path(out_dir)
        if root.exists() and not root.is_dir():
            raise UsageError(f"--out-dir {out_dir} exists and is not a folder")
        pairs = [(f, root / rel.with_suffix(".ma")) for f, rel in files]
    else:
        pairs = [(f, f.with_suffix(".ma")) for f, _ in files]
    check_collisions(pairs)
    return pairs


def same_file_key(path: Path) -> str:
    """The key under which two output paths are one file on some OS sceneconv runs on:
    absolute, NFC-normalised and case-folded. Windows (NTFS) and macOS (APFS, HFS+) ignore
    case, and macOS also the Unicode normal form (``é`` composed or not), so a batch that
    would overwrite one output with another there is refused everywhere, Linux included:
    the same command gives the same outputs on every OS. (Case folding is a little wider
    than either file system's: ``ß`` and ``ss`` count as one name. Refusing is the safe
    side: nothing is ever lost.)"""
    text = unicodedata.normalize("NFC", os.path.abspath(path))
    return unicodedata.normalize("NFC", text.casefold())


def check_collisions(pairs: list[tuple[Path, Path]]) -> None:
    """UsageError listing every output two or more inputs would write (an output is never
    overwritten by another input of the same run), or that would replace an input, by
    :func:`same_file_key`: names that differ only in case or Unicode form collide."""
    by_key: dict[str, list[tuple[Path, Path]]] = {}
    for src, dst in pairs:
        by_key.setdefault(same_file_key(dst), []).append((src, dst))
    inputs = {same_file_key(src) for src, _ in pairs}
    lines = []
    for key, group in by_key.items():
        if len(group) > 1:
            spellings = list(dict.fromkeys(str(dst) for _, dst in group))
            where = " = ".join(spellings) + (
                " (one file where case or Unicode form is ignored: Windows, macOS)"
                if len(spellings) > 1 else "")
            lines.append(f"  {where}: " + ", ".join(str(src) for src, _ in group))
        if key in inputs:
            lines.append(f"  {group[0][1]}: would replace an input")
    if lines:
        raise UsageError("outputs collide (give the inputs distinct names or folders, or "
                         "convert them in separate runs):\n" + "\n".join(lines))


def shard(pairs: list[tuple[Path, Path]], spec: str | None) -> list[tuple[Path, Path]]:
    """``--shard I/N``: every N-th pair of the sorted list, starting at the I-th (1-based)."""
    if not spec:
        return pairs
    m = re.fullmatch(r"(\d+)/(\d+)", spec.strip())
    if not m or not 1 <= int(m.group(1)) <= int(m.group(2)):
        raise UsageError(f"--shard {spec!r}: expected I/N with 1 <= I <= N (e.g. 2/8)")
    i, n = int(m.group(1)), int(m.group(2))
    return pairs[i - 1::n]
