"""``sceneconv check FILE.ma...``: the command line of :mod:`sceneconv.maya.check`.

Exit 0 when every file is valid (warnings allowed), 1 when one has a problem (each printed
as ``path:line: error: message`` on stderr), 2 for a usage error (no such file).
"""

from __future__ import annotations

import argparse
from importlib.util import find_spec
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sceneconv.core.errors import UsageError
from sceneconv.jsonout import header, print_json

if TYPE_CHECKING:
    from sceneconv.console import Console


def add_parser(sub: Any) -> None:
    """The ``check`` verb; its arguments are made when it parses (``later``: see
    ``sceneconv.cli._SubParser``)."""
    sub.add_parser("check", help="validate .ma files (the command subset, node types, "
                                 "attributes, values, connections)").later(_arguments)


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", metavar="FILE.ma", help=".ma files or folders (searched recursively)")
    p.add_argument("--strict", action="store_true",
                   help="hold the files to what sceneconv writes: warnings are errors")
    p.add_argument("--json", action="store_true", help="one JSON document on stdout")
    p.add_argument("-q", "--quiet", action="store_true", help="only problems on stderr")


def add_convert_flags(conv: argparse.ArgumentParser) -> None:
    """``convert --check`` and ``convert --preview``."""
    conv.add_argument("--check", action="store_true",
                      help="check each output with 'sceneconv check --strict' before it is "
                           "written; a failed check writes nothing (exit 1)")
    conv.add_argument("--preview", action=NeedsPillow, nargs=0, default=False,
                      help="also draw each output into NAME.png next to it (needs Pillow: "
                           "pip install 'sceneconv[preview]')")


class NeedsPillow(argparse.Action):
    """A switch that is a usage error (exit 2) when Pillow is not installed."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        if find_spec("PIL") is None:
            raise argparse.ArgumentError(self, "needs Pillow: pip install 'sceneconv[preview]'")
        setattr(namespace, self.dest, True)


def ma_files(inputs: list[str], suffix: str = ".ma") -> list[Path]:
    """Files as given, folders searched recursively for ``*suffix`` (any case)."""
    out: list[Path] = []
    for arg in inputs:
        p = Path(arg)
        if p.is_dir():
            out.extend(sorted(f for f in p.rglob("*") if f.is_file() and f.suffix.lower() == suffix))
        elif p.is_file():
            out.append(p)
        else:
            raise UsageError(f"no such file or folder: {arg}")
    if not out:
        raise UsageError(f"no {suffix} files found in the given inputs")
    return out


def run(args: argparse.Namespace, err: Console) -> int:
    # (imported here: the .ma reader and its numpy are for this verb alone)
    from sceneconv.maya.check import CheckProblem, CheckResult, check_file

    results: list[CheckResult] = []
    code = 0
    for path in ma_files(args.inputs):
        try:
            result = check_file(path, strict=args.strict)
        except OSError as exc:
            result = CheckResult(str(path), [CheckProblem(str(path), 0, f"cannot read: {exc.strerror or exc}")])
        results.append(result)
        for p in result.problems:
            colour = "red" if p.severity == "error" else "yellow"
            err.line(f"{p.path}:{p.line}: ", (p.severity, colour), f": {p.message}")
        if not result.ok:
            code = 1
        elif not args.quiet:
            warnings = len(result.problems)
            err.line(("ok", "green"), f" {result.path}  ({result.nodes} nodes, "
                     f"{result.connections} connections"
                     + (f", {warnings} warning(s)" if warnings else "") + ")")
    if args.json:
        # (the header every document starts with: schema, format, sceneconv, command)
        print_json({**header("check"), "ok": code == 0, "exit_code": code, "strict": args.strict,
                    "files": [r.to_dict() for r in results]})
    return code
