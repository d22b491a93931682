"""``sceneconv preview``: the command line of :mod:`sceneconv.preview`.

Exit 0 when every picture was written, 1 when a file could not be drawn (its message says
``path:line``), 2 for a usage error (no such file, a bad option value, Pillow missing).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sceneconv.cli_check import ma_files
from sceneconv.core.errors import InputError, UsageError

if TYPE_CHECKING:
    from sceneconv.console import Console


def _size(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of pixels: {text!r}") from None
    if not 16 <= value <= 8192:
        raise argparse.ArgumentTypeError("the size must be 16 to 8192 pixels")
    return value


def _view(text: str) -> str:
    from sceneconv.preview.view import VIEWS

    if text in VIEWS or (text.startswith("camera:") and len(text) > len("camera:")):
        return text
    raise argparse.ArgumentTypeError(f"unknown view {text!r}: front, side, top, persp or camera:NAME")


def _color(text: str) -> tuple[float, float, float]:
    from sceneconv.preview import parse_color

    try:
        return parse_color(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_parser(sub: Any, plugin_flags: Any) -> None:
    """The ``preview`` verb; its arguments are made when it parses (``later``: see
    ``sceneconv.cli._SubParser``)."""
    sub.add_parser("preview", help="draw a .ma (or an .ase, converted in memory) into a PNG"
                   ).later(lambda p: _arguments(p, plugin_flags))


def _arguments(p: argparse.ArgumentParser, plugin_flags: Any) -> None:
    p.add_argument("input", metavar="INPUT", help="a .ma or .ase file, or a folder with --sheet")
    p.add_argument("-o", "--output", metavar="OUT.png",
                   help="the picture (default: INPUT with .png, or .compare.png with --compare)")
    p.add_argument("--view", type=_view, default="persp", metavar="VIEW",
                   help="front, side, top, persp (default) or camera:NAME")
    p.add_argument("--size", type=_size, default=None, metavar="PX",
                   help="image side in pixels (default 512; 256 per thumbnail with --sheet)")
    p.add_argument("--frame", type=float, default=None, metavar="N",
                   help="pose animated transforms at frame N")
    p.add_argument("--wireframe", action="store_true", help="polygon edges instead of shaded faces")
    p.add_argument("--background", type=_color, default=None, metavar="COLOR",
                   help="background colour, #rrggbb or r,g,b (0-255)")
    p.add_argument("--no-gizmo", action="store_true", help="leave out the axis gizmo")
    p.add_argument("--compare", nargs="?", const=True, default=None, metavar="FILE.ma",
                   help="three panels: the source .ase as read, its conversion (made in memory, "
                        "or FILE.ma) and where they differ")
    p.add_argument("--sheet", metavar="SHEET.png",
                   help="a contact sheet of every .ma in the INPUT folder (.ase when it has none)")
    p.add_argument("--up-axis", choices=("y", "z"), default="y",
                   help="for an .ase input: as convert --up-axis")
    plugin_flags(p)


def run(args: argparse.Namespace, pm: Any, err: Console) -> int:
    # (imported here: the renderer, numpy and Pillow are for this verb alone)
    from sceneconv.preview import DEFAULT_BACKGROUND, Look, compare, load, picture
    from sceneconv.preview.image import pillow, save_png

    pillow()  # a usage error at once when Pillow is missing
    src = Path(args.input)
    if not src.exists():
        raise UsageError(f"no such file or folder: {src}")
    look = Look(view=args.view, size=args.size or (256 if args.sheet else 512), frame=args.frame,
                wireframe=args.wireframe, background=args.background or DEFAULT_BACKGROUND,
                gizmo=not args.no_gizmo)
    options = {"up_axis": args.up_axis}
    if args.sheet:
        return _sheet(src, Path(args.sheet), look, pm, options, err)
    if src.is_dir():
        raise UsageError(f"{src} is a folder: give a file, or --sheet SHEET.png for a contact sheet")
    try:
        if args.compare is not None:
            out = Path(args.output) if args.output else src.with_suffix(".compare.png")
            ma = None if args.compare is True else args.compare
            if ma is not None and not Path(ma).is_file():
                raise UsageError(f"no such file: {ma}")
            image, count = compare(src, look, ma, pm, options)
            save_png(image, out)
            err.line(("wrote", "green"), f" {out}  ({count} pixels differ)")
            return 0
        out = Path(args.output) if args.output else src.with_suffix(".png")
        (image,) = picture([load(src, look.frame, pm, options)], look)
        save_png(image, out)
    except InputError as exc:
        err.line(("error", "red"), f" {exc}")
        return 1
    err.line(("wrote", "green"), f" {out}")
    return 0


def _sheet(src: Path, out: Path, look: Any, pm: Any, options: Any, err: Console) -> int:
    from sceneconv.preview import load, picture
    from sceneconv.preview.image import contact_sheet, save_png

    if not src.is_dir():
        raise UsageError(f"--sheet needs a folder as INPUT, not {src}")
    try:
        files = ma_files([str(src)])
    except UsageError:
        files = ma_files([str(src)], ".ase")
    items: list[tuple[str, Any]] = []
    code = 0
    for f in files:
        try:
            (image,) = picture([load(f, look.frame, pm, options)], look)
        except InputError as exc:
            err.line(("error", "red"), f" {exc}")
            image, code = None, 1
        items.append((str(f.relative_to(src)), image))
    save_png(contact_sheet(items, look.size, look.background), out)
    failed = sum(1 for _, i in items if i is None)
    err.line(("wrote", "green"), f" {out}  ({len(items)} files"
             + (f", {failed} failed" if failed else "") + ")")
    return code
