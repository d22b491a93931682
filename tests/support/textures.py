"""Texture libraries for the texture tests: tiny images (1x1 PNG, BMP, TGA) named as the
corpus's ASE files name their BITMAPs, in mixed case and some under another extension,
spread over two search folders."""

from __future__ import annotations

import re
import struct
import zlib
from pathlib import Path

from sceneconv.plugins.material import search
from support.corpus import corpus_files

BITMAP = re.compile(r'\*BITMAP\s+"([^"]*)"')

RGB = tuple[int, int, int]
GREY: RGB = (128, 128, 128)


def png(rgb: RGB = GREY) -> bytes:
    """A 1x1 RGB PNG of the colour ``rgb``."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\x00" + bytes(rgb))) + chunk(b"IEND", b""))


def bmp(rgb: RGB = GREY) -> bytes:
    """A 1x1 24-bit BMP of the colour ``rgb``."""
    pixels = bytes(reversed(rgb)) + b"\x00"  # (BGR, the row padded to 4 bytes)
    return (b"BM" + struct.pack("<IHHI", 54 + len(pixels), 0, 0, 54)
            + struct.pack("<IiiHHIIiiII", 40, 1, 1, 1, 24, 0, len(pixels), 2835, 2835, 0, 0)
            + pixels)


def tga(rgb: RGB = GREY) -> bytes:
    """A 1x1 24-bit uncompressed TGA of the colour ``rgb``."""
    return (struct.pack("<BBBHHBHHHHBB", 0, 0, 2, 0, 0, 0, 0, 0, 1, 1, 24, 0)
            + bytes(reversed(rgb)))


IMAGE = {".png": png, ".bmp": bmp, ".tga": tga}


def image(path: Path, rgb: RGB = GREY) -> Path:
    """A 1x1 image at ``path`` in the format its extension names (PNG for the others)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(IMAGE.get(path.suffix.lower(), png)(rgb))
    return path


def textured_corpus() -> list[Path]:
    """The corpus files with a BITMAP."""
    return [p for p in corpus_files() if BITMAP.search(p.read_text(encoding="latin-1"))]


def bitmaps(path: Path) -> list[str]:
    """The BITMAP paths of an ASE file, as written, in file order, each once."""
    return list(dict.fromkeys(BITMAP.findall(path.read_text(encoding="latin-1"))))


def corpus_names(files: list[Path]) -> list[str]:
    """The file names the BITMAPs of ``files`` name (one spelling per name in any case)."""
    return sorted({search.file_name(raw).lower(): search.file_name(raw)
                   for p in files for raw in bitmaps(p) if search.file_name(raw)}.values())


def texture_library(names: list[str], folders: list[Path]) -> dict[str, tuple[str, str]]:
    """A tiny image for every name in ``folders``, by turns: the name itself in a subfolder,
    the name in another case, the stem (upper case) under another image extension; each
    image of its own colour (no two the same bytes). Returns lower-case name -> (the path
    --texture-path finds, absolute with ``/``; the rule it finds it by)."""
    expected: dict[str, tuple[str, str]] = {}
    for i, name in enumerate(names):
        stem, ext = Path(name).stem, Path(name).suffix
        kind = i % 3
        if kind == 0:  # the name itself, in a subfolder
            rel, rule = f"maps/{name}", search.EXACT
        elif kind == 1:  # another case
            rel, rule = name.swapcase(), search.CASE if name.swapcase() != name else search.EXACT
        else:  # another image extension (a converted .bmp saved as .tga, ...)
            other = ".tga" if ext.lower() != ".tga" else ".png"
            rel, rule = stem.upper() + other if "." in name else name + other, search.OTHER_EXTENSION
        target = image(folders[i % 2] / rel, (i % 256, (7 * i) % 256, 200))
        expected[name.lower()] = (target.as_posix(), rule)
    return expected
