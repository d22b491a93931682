"""Pictures to files: PNG through Pillow (the optional ``sceneconv[preview]`` extra), the
``--compare`` panels and the contact sheet."""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from sceneconv.core.atomic import plain_mode
from sceneconv.core.errors import UsageError

#: Colours of the difference panel: pixels that differ, and the rest (the source, dimmed).
DIFF = (1.0, 0.1, 0.6)
#: A channel differing by more than this (0..1) marks the pixel as different.
TOLERANCE = 0.1


def pillow() -> Any:
    try:
        from PIL import Image, ImageDraw, ImageFont
    except ImportError:
        raise UsageError("drawing a PNG needs Pillow: pip install 'sceneconv[preview]'") from None
    return Image, ImageDraw, ImageFont


def to_uint8(image: np.ndarray) -> np.ndarray:
    return np.clip(np.rint(image * 255), 0, 255).astype(np.uint8)


def save_png(image: np.ndarray | Any, path: str | Path) -> None:
    """Write ``image`` (floats 0..1, or a Pillow image) as a PNG, atomically."""
    Image, _, _ = pillow()
    pic = Image.fromarray(to_uint8(image)) if isinstance(image, np.ndarray) else image
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, plain_mode(target))  # (mkstemp's 0600 would hide it from colleagues)
        with os.fdopen(fd, "wb") as f:
            pic.save(f, format="PNG")
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def difference(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, int]:
    """The third ``--compare`` panel: pixels where ``a`` and ``b`` differ in magenta over a
    dimmed ``a``; and how many there are."""
    differ = (np.abs(a - b) > TOLERANCE).any(axis=2)
    out = a * 0.35 + 0.65 * a.mean(axis=2, keepdims=True) * 0.35
    out[differ] = DIFF
    return out, int(differ.sum())


def labelled(panels: list[tuple[np.ndarray, str]], background: tuple[float, float, float]) -> Any:
    """Panels side by side, each with its caption above it."""
    Image, ImageDraw, ImageFont = pillow()
    size = panels[0][0].shape[0]
    bar = 18
    sheet = Image.new("RGB", (size * len(panels), size + bar), tuple(to_uint8(np.array(background))))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default()
    for k, (image, caption) in enumerate(panels):
        sheet.paste(Image.fromarray(to_uint8(image)), (k * size, bar))
        draw.text((k * size + 4, 3), caption, fill=(235, 235, 235), font=font)
    return sheet


def contact_sheet(items: list[tuple[str, np.ndarray | None]], thumb: int,
                  background: tuple[float, float, float]) -> Any:
    """A grid of thumbnails with their file names; ``None`` (a file that failed) is a red
    cross with "failed" under its name."""
    Image, ImageDraw, ImageFont = pillow()
    cols = max(1, math.ceil(math.sqrt(len(items))))
    rows = max(1, math.ceil(len(items) / cols))
    bar = 16
    sheet = Image.new("RGB", (cols * thumb, rows * (thumb + bar)), (30, 30, 30))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default()
    for k, (name, image) in enumerate(items):
        x, y = (k % cols) * thumb, (k // cols) * (thumb + bar)
        if image is None:
            draw.rectangle((x, y, x + thumb - 1, y + thumb - 1), fill=tuple(to_uint8(np.array(background))))
            draw.line((x + 8, y + 8, x + thumb - 9, y + thumb - 9), fill=(220, 30, 30), width=4)
            draw.line((x + 8, y + thumb - 9, x + thumb - 9, y + 8), fill=(220, 30, 30), width=4)
            name = f"FAILED {name}"
        else:
            sheet.paste(Image.fromarray(to_uint8(image)), (x, y))
        text = name if len(name) * 6 <= thumb - 4 else name[:max(1, (thumb - 4) // 6 - 1)] + "~"
        draw.text((x + 2, y + thumb + 2), text, fill=(255, 90, 90) if image is None else (230, 230, 230),
                  font=font)
    return sheet
