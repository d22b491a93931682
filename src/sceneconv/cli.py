"""``sceneconv`` command line: convert, info, plugins, check, preview, report.

Only this module (with the verbs' own ``cli_check``, ``cli_preview``, ``cli_report`` and
``sceneconv.batch``) prints and chooses exit codes; everything else raises. Progress and
messages go to stderr (:mod:`sceneconv.console`), ``--json`` documents to stdout
(:mod:`sceneconv.jsonout`).

What only some runs need is imported when they need it, where that spares the others a
measurable start-up (docs/benchmarks.md): the plugin manager (and with it numpy and the
plugins) after ``--version`` is answered, the batch and the reader in their verbs, rich's
tables when one is printed.
"""

from __future__ import annotations

import argparse
import enum
import functools
import gc
import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from sceneconv import __version__, cli_check, cli_preview, cli_report
from sceneconv.console import Console, never_fail_on_encoding
from sceneconv.core.errors import InputError, PluginError, SceneconvError, UsageError
from sceneconv.jsonout import error_document, header, print_json

if TYPE_CHECKING:
    from sceneconv.core.manager import SceneconvPluginManager


class ExitCode(enum.IntEnum):
    OK = 0
    CONVERSION_FAILED = 1
    USAGE_ERROR = 2
    INTERNAL_ERROR = 3
    INTERRUPTED = 130


def _positive(text: str) -> int:
    """argparse type of -j: an integer of 1 or more."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{n}: must be 1 or more")
    return n


def _codes(text: str) -> list[str]:
    """argparse type of --ignore: one code or several, comma-separated."""
    return [c.strip() for c in text.split(",") if c.strip()]


def _encoding(text: str) -> str:
    """argparse type of --encoding: a text codec Python knows, by its canonical name."""
    from sceneconv.core.source import check_encoding  # (only when the option is given)

    try:
        return check_encoding(text)
    except LookupError:
        raise argparse.ArgumentTypeError(
            f"unknown encoding {text!r} (e.g. cp1252, cp949, cp932, cp936, cp1251)") from None


def _names(values: list[str] | None) -> list[str]:
    out: list[str] = []
    for v in values or ():
        out.extend(x.strip() for x in v.split(",") if x.strip())
    return out


def _debug() -> bool:
    return bool(os.environ.get("SCENECONV_DEBUG"))


def _print_error(err: Console, text: str, exc: BaseException | None = None) -> None:
    """One error line on stderr; with ``SCENECONV_DEBUG`` set, ``exc``'s traceback after it."""
    err.line(text)
    if exc is not None and _debug():
        import traceback  # (only with SCENECONV_DEBUG: its imports cost every run ~3 ms)

        sys.stderr.write("".join(traceback.format_exception(type(exc), exc, exc.__traceback__)))
        sys.stderr.flush()


def _plugin_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--enable", action="append", metavar="NAME",
                   help="turn on an opt-in plugin (repeatable, or comma-separated)")
    p.add_argument("--disable", action="append", metavar="NAME",
                   help="block a plugin before it loads (repeatable, or comma-separated)")
    p.add_argument("-p", "--plugin", action="append", metavar="MODULE", dest="modules",
                   help="import MODULE (a dotted name on the Python path) and load it as a "
                        "plugin named MODULE (repeatable, or comma-separated)")
    p.add_argument("--plugins-dir", action="append", metavar="DIR", dest="plugins_dirs",
                   help="load every *.py file directly in DIR not starting with _ as a plugin "
                        "named after the file (repeatable)")


class _PreParser(argparse.ArgumentParser):
    """Pass 1 of the command line: it never prints or exits; pass 2 reports every error."""

    def error(self, message: str):  # type: ignore[override]
        raise argparse.ArgumentError(None, message)


def _plugin_kwargs(ns: argparse.Namespace) -> dict[str, list[str]]:
    """The ``make_plugin_manager`` arguments the plugin-selecting flags give."""
    return {"disable": _names(ns.disable), "enable": _names(ns.enable),
            "modules": _names(ns.modules), "plugins_dirs": list(ns.plugins_dirs or ())}


class _ArgumentParser(argparse.ArgumentParser):
    """argparse's parser, remembering its last error message (for the --json error
    document; it prints the message and exits as usual)."""

    last_error = ""

    def error(self, message: str):  # type: ignore[override]
        _ArgumentParser.last_error = f"{self.prog}: error: {message}"
        super().error(message)


class _SubParser(_ArgumentParser):
    """A verb's parser that can get its arguments when it is first used.

    A run uses one verb, and making a parser's arguments is a good part of the CLI's own
    start-up (argparse formats and translates as it goes): :meth:`later` keeps ``fill``
    until this parser parses, or runs it at once when the parser is not ``lazy``. The
    top-level help needs none of it (it shows each verb's ``help``).
    """

    def __init__(self, *args: Any, lazy: bool = False, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._lazy = lazy
        self._fill: Any = None

    def later(self, fill: Any) -> None:
        """Add the arguments: ``fill(self)``, now or before the first parse."""
        if self._lazy:
            self._fill = fill
        else:
            fill(self)

    def parse_known_args(self, args: Any = None, namespace: Any = None) -> Any:
        fill, self._fill = self._fill, None
        if fill is not None:
            fill(self)
        return super().parse_known_args(args, namespace)


def _build_parser(pm: SceneconvPluginManager | None, lazy: bool = False) -> argparse.ArgumentParser:
    """The command line's parser; with ``lazy``, the verbs other than ``convert`` get their
    arguments when they parse (``convert``'s are made at once: a plugin's
    ``sceneconv_add_options`` that fails is an error whatever the verb)."""
    parser = _ArgumentParser(
        prog="sceneconv", description="Convert 3ds Max ASCII Scene Export (.ase) to Maya ASCII (.ma).")
    parser.add_argument("--version", action="version", version=f"sceneconv {__version__}")
    sub = parser.add_subparsers(dest="verb", required=True, metavar="{convert,info,plugins,check,preview,report}",
                                parser_class=functools.partial(_SubParser, lazy=lazy))

    conv = sub.add_parser("convert", help="convert .ase files to .ma")
    conv.add_argument("inputs", nargs="+", metavar="INPUT",
                      help=".ase files, folders (searched recursively) or glob patterns")
    conv.add_argument("-o", "--output", metavar="FILE.ma", help="output file (one input only)")
    conv.add_argument("--out-dir", metavar="DIR", help="write outputs here (folder trees mirrored)")
    conv.add_argument("--maya-project", action="store_true",
                      help="with --out-dir: make DIR a Maya project: DIR/workspace.mel, the .ma "
                           "files in DIR/scenes, the textures found copied into "
                           "DIR/sourceimages and named by that relative path")
    conv.add_argument("--up-axis", choices=("y", "z"), default="y",
                      help="y (default): rotate Max's Z-up scene to Maya's Y-up; z: keep Max axes")
    conv.add_argument("--strict", action="store_true",
                      help="treat every repaired or skipped problem as an error")
    conv.add_argument("--ignore", action="append", metavar="CODE", type=_codes,
                      help="with --strict, let problems of this code through (repeatable, "
                           "or comma-separated; codes: docs/problems.md)")
    conv.add_argument("--encoding", metavar="NAME", type=_encoding,
                      help="the code page of inputs without byte-order mark (cp949, cp932, "
                           "cp936, cp1251, ...); default: UTF-8, other bytes read as cp1252")
    conv.add_argument("--skip-existing", action="store_true", help="leave existing outputs alone")
    conv.add_argument("--replace-read-only", action="store_true",
                      help="replace outputs that are read-only (by default such a file, e.g. a"
                           " Perforce file not checked out, is left alone and that input fails)")
    conv.add_argument("--force", action="store_true",
                      help="convert every input, even those the --out-dir manifest says "
                           "are up to date")
    conv.add_argument("--dry-run", action="store_true",
                      help="list what would be converted and why; convert nothing")
    conv.add_argument("--shard", metavar="I/N",
                      help="convert only every N-th input, starting at the I-th (farm jobs)")
    conv.add_argument("-j", "--jobs", type=_positive, default=1, metavar="N",
                      help="convert N files at a time in worker processes (default 1)")
    conv.add_argument("--scheduler", metavar="ADDRESS",
                      help="convert on a Dask cluster: tcp://HOST:8786 (a running scheduler) "
                           "or local:N (N local worker processes); needs sceneconv[farm]")
    conv.add_argument("--json", action="store_true", help="one JSON document on stdout")
    conv.add_argument("-q", "--quiet", action="store_true", help="only errors on stderr")
    _plugin_flags(conv)
    cli_check.add_convert_flags(conv)
    cli_report.add_convert_flags(conv)
    plugin_dests: set[str] = set()
    if pm is not None:
        for impl in pm.hook.sceneconv_add_options.get_hookimpls():
            group = conv.add_argument_group(f"plugin {impl.plugin_name}")
            try:
                impl.function(group=group)
            except Exception as exc:  # a clashing option name, a crash: the plugin's fault
                raise PluginError(f"plugin {impl.plugin_name!r} failed to add its options: "
                                  f"{type(exc).__name__}: {exc}") from exc
            plugin_dests.update(a.dest for a in group._group_actions)
    # Options.plugin holds exactly these (whatever other options convert has).
    conv.set_defaults(plugin_dests=frozenset(plugin_dests))

    sub.add_parser("info", help="what an .ase file holds and which plugin reads what").later(
        _info_arguments)
    sub.add_parser("plugins", help="list plugins").later(_plugins_arguments)
    cli_check.add_parser(sub)
    cli_preview.add_parser(sub, _plugin_flags)
    cli_report.add_parser(sub)
    return parser


def _info_arguments(info: argparse.ArgumentParser) -> None:
    info.add_argument("input", metavar="INPUT")
    info.add_argument("--json", action="store_true")
    _plugin_flags(info)


def _plugins_arguments(plugins: argparse.ArgumentParser) -> None:
    plugins.add_argument("--json", action="store_true")
    _plugin_flags(plugins)


def _convert(args: argparse.Namespace, pm: SceneconvPluginManager, err: Console,
             out: Console) -> int:
    """``sceneconv convert``: the batch (sceneconv.batch), its messages and exit code."""
    from sceneconv.batch import progress, run, summary

    hint = "" if _debug() else " (set SCENECONV_DEBUG=1 for a traceback)"

    bar = None
    if progress.wanted(args):
        bar = progress.Bar(err.rich())
        err = Console(stderr=True, rich_console=bar.console)  # (lines above the bars)

    cli_report.check_convert(args)

    def on_done(item: run.Item, total: int) -> None:
        if bar is not None:
            bar.advance()
        summary.print_item(item, err, args.quiet, batch=total > 1, debug_hint=hint)

    try:
        batch = run.run(args, pm, _plugin_kwargs(args), on_done,
                        on_start=bar.start if bar is not None else None,
                        on_bytes=bar.on_bytes if bar is not None else None)
    finally:
        if bar is not None:
            bar.stop()
    code = ExitCode.OK
    for item in batch.items:
        if item.status == "failed":
            code = max(code, ExitCode.INTERNAL_ERROR if item.outcome == "plugin"
                       else ExitCode.CONVERSION_FAILED)
    if batch.stopped:
        code = 128 + batch.stopped
    if args.dry_run and not args.json:
        summary.print_plan(batch, out)
    elif not args.quiet and (len(batch.items) > 1 or batch.stopped):
        summary.print_summary(batch, err)
    elif batch.stopped:
        err.line("interrupted")
    cli_report.after_convert(args, bool(batch.stopped), err)
    if args.json:
        print_json(summary.document(batch, int(code)))
    return int(code)


def _info(args: argparse.Namespace, pm: SceneconvPluginManager, out: Console) -> int:
    from sceneconv.batch.inputs import one_file
    from sceneconv.core.convert import read_scene

    ctx = read_scene(one_file(args.input), pm)
    scene = ctx.scene
    nodes = [{"name": n.name, "maya_name": n.maya_name, "kind": n.kind,
              "parent": n.parent.name if n.parent else None, "shape": n.shape_type,
              "vertices": len(n.mesh.points) if n.mesh else 0,
              "faces": int(n.mesh.face_valid.sum()) if n.mesh else 0} for n in scene.nodes]
    claims = pm.handler_registry().claims()
    report = ctx.report
    doc: dict[str, Any] = {
        **header("info"), "input": args.input,
        "scene": {"first_frame": scene.info.first_frame, "last_frame": scene.info.last_frame,
                  "frame_speed": scene.info.frame_speed,
                  "ticks_per_frame": scene.info.ticks_per_frame},
        "nodes": nodes, "stats": report.stats,
        "handled": [{"path": p, "plugin": pl} for p, pl in claims],
        "unhandled": report.to_dict()["unhandled"],
        "problems": [p.to_dict() for p in report.problems],
    }
    if args.json:
        print_json(doc)
        return 0
    from rich.table import Table
    from rich.text import Text

    # Cells and titles are Text: a node name or a path is never read as rich markup.
    table = Table(title=Text(f"{args.input}: {len(nodes)} nodes"))
    for col in ("node", "kind", "parent", "shape", "vertices", "faces"):
        table.add_column(col)
    for n in nodes:
        table.add_row(Text(n["name"]), n["kind"], Text(n["parent"] or ""), n["shape"] or "",
                      str(n["vertices"]), str(n["faces"]))
    out.table(table)
    t2 = Table(title="keyword paths and their plugins")
    t2.add_column("path")
    t2.add_column("plugin")
    for p, pl in claims:
        t2.add_row(Text(p), Text(pl))
    out.table(t2)
    if report.unhandled:
        t3 = Table(title="not handled by any plugin")
        for col in ("path", "count", "first line"):
            t3.add_column(col)
        for u in report.unhandled.values():
            t3.add_row(Text(u.path), str(u.count), Text(f"{args.input}:{u.first_line}"))
        out.table(t3)
    return 0


def _plugins(args: argparse.Namespace, pm: SceneconvPluginManager, out: Console) -> int:
    pm.handler_registry()
    infos = sorted(pm.infos.values(), key=lambda i: i.name)
    if args.json:
        print_json({**header("plugins"), "plugins": [i.to_dict() for i in infos]})
        return 0
    from rich.table import Table
    from rich.text import Text

    table = Table(title="sceneconv plugins")
    for col in ("name", "source", "version", "status", "keyword paths"):
        table.add_column(col)
    for i in infos:
        status = "enabled" if i.enabled else i.reason or "disabled"
        table.add_row(Text(i.name), Text(i.source), Text(i.version), status,
                      Text("\n".join(i.claims)))
    out.table(table)
    return 0


def _version_only(argv: list[str]) -> bool:
    """``sceneconv --version ...``: argparse prints the version and exits at the first
    argument, before reading the others, and the version needs no plugin; so none is
    loaded and nothing imported for it."""
    return bool(argv) and argv[0] == "--version"


# run() pauses the cyclic garbage collector while the CLI starts: importing numpy, pluggy
# and the plugins makes tens of thousands of objects and, with them, dozens of collections
# that find next to nothing.
_GC_PAUSED = False


def _resume_gc() -> None:
    """End run()'s pause: the start-up's objects go to the collector's permanent
    generation (gc.freeze: later collections of a big conversion skip them, and so do
    forked workers' copy-on-write pages), then collection resumes, before any file is read."""
    global _GC_PAUSED
    if _GC_PAUSED:
        _GC_PAUSED = False
        gc.freeze()
        gc.enable()


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    never_fail_on_encoding()
    if _version_only(argv):
        try:
            _build_parser(None, lazy=True).parse_args(argv)
        except SystemExit as stop:
            return int(stop.code or 0)
    err = Console(stderr=True)
    out = Console()
    hint = "" if _debug() else " (set SCENECONV_DEBUG=1 for a traceback)"
    # With --json, stdout holds one JSON document whatever happens: an error document
    # when the run stops before its verb could write one.
    json_mode = "--json" in argv
    verb = next((a for a in argv if not a.startswith("-")), None)

    def fail(code: ExitCode, text: str, exc: BaseException | None = None) -> int:
        if text:
            _print_error(err, text, exc)
        if json_mode:
            print_json(error_document(verb, int(code), text or _ArgumentParser.last_error))
        return int(code)

    # Pass 1: only the plugin-selecting flags, so plugins can add their own options.
    pre = _PreParser(add_help=False)
    _plugin_flags(pre)
    try:
        known, _ = pre.parse_known_args(argv)
    except argparse.ArgumentError:  # e.g. --disable without a name: pass 2 reports it
        known = pre.parse_known_args([])[0]
    try:
        # (imported here: --version, answered above, needs no plugin, nor numpy)
        from sceneconv.core.manager import make_plugin_manager

        pm = make_plugin_manager(**_plugin_kwargs(known))
        parser = _build_parser(pm, lazy=True)
    except SceneconvError as exc:
        if "--version" in argv:  # the version needs no plugin
            try:
                _build_parser(None, lazy=True).parse_args(argv)
            except SystemExit as stop:
                return int(stop.code or 0)
        if isinstance(exc, UsageError):
            return fail(ExitCode.USAGE_ERROR, f"sceneconv: error: {exc}")
        return fail(ExitCode.INTERNAL_ERROR, f"sceneconv: plugin error: {exc}{hint}", exc)
    except Exception as exc:  # noqa: BLE001 - a bug while loading: exit 3, as below
        return fail(ExitCode.INTERNAL_ERROR,
                    f"sceneconv: internal error: {type(exc).__name__}: {exc}{hint}", exc)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2, printed)
        if exc.code == 2:
            return fail(ExitCode.USAGE_ERROR, "")
        return int(exc.code or 0)
    _resume_gc()
    try:
        if args.verb == "convert":
            return _convert(args, pm, err, out)
        if args.verb == "info":
            return _info(args, pm, out)
        if args.verb == "check":
            return cli_check.run(args, err)
        if args.verb == "preview":
            return cli_preview.run(args, pm, err)
        if args.verb == "report":
            return cli_report.run(args, err)
        return _plugins(args, pm, out)
    except UsageError as exc:
        return fail(ExitCode.USAGE_ERROR, f"sceneconv: error: {exc}")
    except InputError as exc:
        err.line(("error", "red"), f" {exc}")
        if json_mode:
            print_json(error_document(verb, int(ExitCode.CONVERSION_FAILED), str(exc)))
        return int(ExitCode.CONVERSION_FAILED)
    except PluginError as exc:
        return fail(ExitCode.INTERNAL_ERROR, f"sceneconv: plugin error: {exc}{hint}", exc)
    except KeyboardInterrupt:
        err.line("interrupted")
        return fail(ExitCode.INTERRUPTED, "")
    except Exception as exc:  # noqa: BLE001 - the CLI's last line: a traceback only on request
        return fail(ExitCode.INTERNAL_ERROR,
                    f"sceneconv: internal error: {type(exc).__name__}: {exc}{hint}", exc)


def run() -> None:
    """The console script: :func:`main`, then exit without the interpreter's teardown.

    Everything is written and flushed by then; freeing a big scene object by object at
    exit only costs time, so the process ends at once. The garbage collector waits until
    the start-up is done (see _resume_gc). Inside a host application's Python (Maya: its
    ``maya`` package is loaded) the process is the host's: :func:`run` only returns, and
    the code is :func:`main`'s; ``sceneconv.convert`` is the library's call.
    """
    if "maya" in sys.modules:
        main()
        return
    global _GC_PAUSED
    if gc.isenabled():
        gc.disable()
        _GC_PAUSED = True
    code = main()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):  # a closed or broken pipe: nothing more can be said
        pass
    os._exit(code)
