"""``sceneconv report OUT`` and ``convert --report``: the command line of
:mod:`sceneconv.htmlreport` (``OUT/report.html``).

Exit 0 when the page was written (files that could not be drawn are marked on it and
counted here), 2 for a usage error (no such folder, a folder without conversion records,
``--report`` without ``--out-dir``, Pillow missing).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sceneconv.cli_check import NeedsPillow
from sceneconv.core.errors import UsageError

if TYPE_CHECKING:
    from sceneconv.console import Console
    from sceneconv.htmlreport.build import Built


def add_convert_flags(conv: argparse.ArgumentParser) -> None:
    """``convert --report``."""
    conv.add_argument("--report", action=NeedsPillow, nargs=0, default=False,
                      help="with --out-dir: then write OUT/report.html, a page of every output "
                           "of the folder with its picture (needs Pillow)")


def check_convert(args: argparse.Namespace) -> None:
    """Usage errors of ``--report``, before anything is converted."""
    if getattr(args, "report", False) and not args.out_dir:
        raise UsageError("--report needs --out-dir: the report is OUT/report.html, made from "
                         "the records the batch keeps in OUT/.sceneconv")


def add_parser(sub: Any) -> None:
    """The ``report`` verb (its arguments made when it parses: ``cli._SubParser``)."""
    sub.add_parser("report", help="rebuild OUT/report.html from an output folder's records "
                   "(nothing is converted)").later(_arguments)


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("out_dir", metavar="OUT", help="an output folder of convert --out-dir")
    p.add_argument("-j", "--jobs", type=int, default=1, metavar="N",
                   help="draw N pictures at a time in worker processes (default 1)")
    p.add_argument("-q", "--quiet", action="store_true", help="only errors on stderr")


def _said(built: Built, err: Console) -> None:
    drawn = f"{built.drawn} picture(s) drawn"
    if built.not_drawn:
        drawn += f", {built.not_drawn} could not be drawn (marked in the page)"
    err.line(("wrote", "green"), f" {built.path}  ({built.files} files, {drawn}, "
             f"{built.seconds:.2f} s)")


def after_convert(args: argparse.Namespace, stopped: bool, err: Console) -> None:
    """``convert --report``: rebuild the page once the batch is done (not after
    ``--dry-run``, which changes nothing, nor after a stop: Ctrl-C means stop now)."""
    if not getattr(args, "report", False) or args.dry_run:
        return
    if stopped:
        err.line(f"report not rebuilt (stopped): sceneconv report {args.out_dir} rebuilds it")
        return
    from sceneconv.htmlreport.build import build

    built = build(Path(args.out_dir), jobs=args.jobs or 1)
    if not args.quiet:
        _said(built, err)


def run(args: argparse.Namespace, err: Console) -> int:
    """``sceneconv report OUT``."""
    from sceneconv.preview.image import pillow
    from sceneconv.htmlreport.build import build

    if args.jobs < 1:
        raise UsageError(f"-j {args.jobs}: must be 1 or more")
    pillow()  # (a usage error at once when Pillow is missing)
    built = build(Path(args.out_dir), jobs=args.jobs)
    if not args.quiet:
        _said(built, err)
    return 0
