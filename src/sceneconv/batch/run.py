"""``sceneconv convert`` as a batch: plan, decide what is already done, convert the rest,
record it in the manifest, report.

With ``--out-dir OUT`` the folder keeps a manifest (:mod:`sceneconv.batch.manifest`): a
re-run converts only the inputs that are new, whose bytes or conversion settings changed,
or whose output is missing or was edited; the others are reported ``unchanged``. With
``--maya-project`` too, OUT is a Maya project (:mod:`sceneconv.batch.project`): the outputs
go to OUT/scenes, the textures they name to OUT/sourceimages.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sceneconv import __version__
from sceneconv.batch import inputs, runner
from sceneconv.batch.steps import Steps
from sceneconv.core.codes import check_ignored
from sceneconv.core.context import Options
from sceneconv.core.errors import UsageError
from sceneconv.core.report import ConversionReport

# The manifest and report records (--out-dir, --json: hashlib and json), the Maya project
# (--maya-project) and the Dask farm (--scheduler) are imported by the runs that use them:
# a plain `sceneconv convert a.ase` is spared their imports (~6 ms of its start-up).
if TYPE_CHECKING:
    from sceneconv.batch.manifest import Manifest
    from sceneconv.batch.project import MayaProject
    from sceneconv.batch.records import RecordStore
    from sceneconv.core.manager import SceneconvPluginManager

@dataclass(slots=True)
class Item:
    """One input of the batch and what became of it."""

    src: Path
    dst: Path
    #: "planned" (not yet converted, or what --dry-run would do), "converted", "unchanged",
    #: "skipped" (--skip-existing), "failed", "cancelled" (a signal stopped the batch)
    status: str = "planned"
    reason: str | None = None  # why it is (or would be) converted
    input_hash: str | None = None
    output_hash: str | None = None
    report: ConversionReport | None = None
    outcome: str = ""
    message: str = ""

    def to_dict(self) -> dict[str, Any]:
        report = self.report or ConversionReport(input=str(self.src), output=str(self.dst),
                                                 ok=self.status != "failed")
        doc = {"status": self.status, "reason": self.reason, **report.to_dict(),
               "input_hash": self.input_hash, "output_hash": self.output_hash}
        if self.status not in ("converted", "unchanged", "skipped"):
            doc["output"] = None if self.status == "failed" else str(self.dst)
        return doc


@dataclass(slots=True)
class Batch:
    """A batch's items and its totals."""

    items: list[Item]
    seconds: float = 0.0
    stopped: int = 0  # the signal that stopped it, 0 if none
    dry_run: bool = False
    manifest: Manifest | None = field(default=None)
    #: With ``--out-dir``: each converted or failed file's report record (the HTML
    #: report's data, sceneconv.batch.records).
    records: RecordStore | None = field(default=None)
    #: Hash inputs and outputs (for the manifest, for --json); a plain run has no use for
    #: the hashes and reads no file twice for them.
    hashes: bool = False
    #: With ``--maya-project``: the project, and what became of its workspace.mel
    #: ("written", "kept", or "planned" by --dry-run; "" before the batch got to it).
    project: MayaProject | None = None
    workspace: str = ""


def settings(pm: SceneconvPluginManager, options: Options) -> dict[str, Any]:
    """What, besides the input's bytes, decides an output's bytes: the manifest's record
    of a conversion's settings. A plugin loaded from a file (``-p``, ``--plugins-dir``)
    counts by its file's hash, since it may have no version."""
    from sceneconv.batch.manifest import file_hash

    plugins: dict[str, str] = {}
    for name, info in sorted(pm.infos.items()):
        if not info.enabled:
            continue
        version = info.version
        module = pm.get_plugin(name)
        where = getattr(module, "__file__", None)
        if info.source != "built-in" and where and Path(where).is_file():
            version = f"{version} {file_hash(Path(where))}".strip()
        plugins[name] = version
    conf = {"sceneconv": __version__, "plugins": plugins, "up_axis": options.up_axis,
            "strict": options.strict, "ignore": sorted(options.ignore),
            "plugin_options": {k: v for k, v in sorted(options.plugin.items())}}
    if options.encoding is not None:  # (only then: the manifests of runs without it hold)
        conf["encoding"] = options.encoding
    if options.project is not None:  # (the .ma names the project's copies: other bytes)
        conf["maya_project"] = True
    return conf


def plan(args: argparse.Namespace, project: MayaProject | None) -> list[Item]:
    """The batch's (input, output) pairs; UsageError for anything wrong with them. In a
    Maya project the outputs are the tree --out-dir writes, under its scenes folder."""
    out_dir = str(project.scenes) if project is not None else args.out_dir
    pairs = inputs.plan_outputs(inputs.expand_inputs(args.inputs), args.output, out_dir)
    pairs = inputs.shard(pairs, getattr(args, "shard", None))
    if not pairs:
        raise UsageError(f"--shard {args.shard}: this shard has no input")
    return [Item(src, dst) for src, dst in pairs]


def options_of(args: argparse.Namespace, project: MayaProject | None) -> Options:
    # the options plugins added (the parser lists their dests in ``plugin_dests``)
    plugin_opts = {k: v for k, v in vars(args).items()
                   if k in getattr(args, "plugin_dests", ())}
    return Options(up_axis=args.up_axis, strict=args.strict,
                   ignore=frozenset(c for group in args.ignore or () for c in group),
                   plugin=plugin_opts, encoding=getattr(args, "encoding", None),
                   replace_read_only=getattr(args, "replace_read_only", False),
                   project=project)


def decide(batch: Batch, args: argparse.Namespace, conf: dict[str, Any]) -> None:
    """Mark what needs no conversion (unchanged, skipped) and why the rest needs one."""
    digest = ""
    if batch.manifest is not None:
        from sceneconv.batch.manifest import settings_hash

        digest = settings_hash(conf)
    for item in batch.items:
        if args.skip_existing and item.dst.exists():
            item.status, item.reason = "skipped", "output exists (--skip-existing)"
        elif batch.manifest is None:
            item.reason = "no manifest (only --out-dir keeps one)"
        else:
            d = batch.manifest.decide(item.src, item.dst, digest, conf)
            item.input_hash = d.input_hash
            if args.force:
                item.reason = "--force"
            elif d.reason is None:
                item.status = "unchanged"
                item.output_hash = batch.manifest.records[batch.manifest.key(item.dst)][
                    "output_hash"]
            else:
                item.reason = d.reason


def run(args: argparse.Namespace, pm: SceneconvPluginManager,
        plugin_kwargs: dict[str, list[str]], on_done: Any, on_start: Any = None,
        on_bytes: Any = None) -> Batch:
    """Plan, decide and convert; ``on_done(item, total)`` is called for each file in input
    order as soon as it is finished (``plugin_kwargs``: how worker processes make their
    plugin manager); ``on_start(todo)`` once the files to convert are known;
    ``on_bytes(item, bytes read, total)`` as each file is read, when the files are
    converted in this process (``-j 1``, no ``--scheduler``). Raises UsageError before
    converting anything."""
    started = time.perf_counter()
    check_ignored((c for group in args.ignore or () for c in group),
                  (n for n, i in pm.infos.items() if i.source != "built-in"))
    farm = getattr(args, "scheduler", None)
    if farm:
        from sceneconv.batch import farm as dask_farm

        dask_farm.parse(farm)  # (usage errors before anything else)
        if args.jobs and args.jobs > 1:
            raise UsageError("-j/--jobs and --scheduler contradict each other: the Dask "
                             "cluster has its own workers")
    project = None
    if getattr(args, "maya_project", False):
        from sceneconv.batch.project import maya_project

        project = maya_project(args)
    items = plan(args, project)
    batch = Batch(items, dry_run=args.dry_run, hashes=bool(args.out_dir or args.json),
                  project=project)
    options = options_of(args, project)
    conf: dict[str, Any] = {}
    if args.out_dir:
        from sceneconv.batch.manifest import Manifest
        from sceneconv.batch.records import RecordStore

        batch.manifest = Manifest(Path(args.out_dir))
        batch.manifest.load(compact=not args.dry_run)
        batch.records = RecordStore(Path(args.out_dir))
        if not args.dry_run:
            batch.records.sweep()
        conf = settings(pm, options)
    decide(batch, args, conf)
    todo = [item for item in items if item.status == "planned"]
    jobs = max(1, min(args.jobs or 1, len(todo) or 1))
    steps = Steps(check=getattr(args, "check", False), preview=getattr(args, "preview", False),
                  pictures=None if batch.project is None else (batch.project.scenes,
                                                                batch.project.images))
    if args.dry_run:
        if batch.project is not None:
            batch.workspace = "kept" if batch.project.workspace.is_file() else "planned"
        batch.seconds = time.perf_counter() - started
        return batch
    if batch.project is not None:
        batch.workspace = batch.project.prepare()
    if batch.hashes:
        from sceneconv.batch.manifest import settings_hash

        digest = settings_hash(conf)

    shown = 0  # items[:shown] were passed to on_done: in input order, each once
    report = bool(getattr(args, "report", False))

    def show() -> None:
        nonlocal shown
        while shown < len(items) and items[shown].status != "planned":
            on_done(items[shown], len(items))
            shown += 1

    def done(i: int, result: runner.Result) -> None:
        # A signal between the status and the manifest line would count a file converted
        # that the next run converts again: both happen, or neither.
        with runner.signals_deferred():
            record(i, result)

    def record(i: int, result: runner.Result) -> None:
        item = todo[i]
        item.report, item.outcome, item.message = result
        journal = batch.manifest is not None and item.input_hash is not None
        if item.outcome == "ok":
            item.status = "converted"
            if journal or batch.hashes:
                from sceneconv.batch.manifest import file_hash

                item.output_hash = file_hash(item.dst)
                item.input_hash = item.input_hash or file_hash(item.src)
        else:
            item.status = "failed"
        # The report record first, then the manifest line, which is what makes the file
        # done: a run killed between the two converts the file again (and writes its
        # record again) instead of leaving it done without a record.
        if batch.records is not None and (item.status == "converted" or report
                                          or batch.records.dir.parent.is_dir()):
            # (a failure is recorded where the folder has records, or a report wants it:
            # a batch all of whose files fail leaves a new folder as empty as it was)
            batch.records.write(item.dst, item.to_dict())
        if item.status == "converted" and journal:
            placed = sorted({t.project_path for t in item.report.textures if t.project_path})
            batch.manifest.record(item.src, item.dst, item.input_hash, digest, conf,  # type: ignore[union-attr]
                                  placed, output_hash=item.output_hash)
        show()

    if on_start is not None:
        on_start(todo)
    pairs = [(t.src, t.dst) for t in todo]
    client = None
    try:
        with runner.stop_on_signals():
            if farm and todo:
                client = dask_farm.connect(farm)
                versions = {n: i.version for n, i in sorted(pm.infos.items()) if i.enabled}
                dask_farm.check_workers(client, __version__, versions, plugin_kwargs, pairs)
                dask_farm.run_dask(client, pairs, options, steps, plugin_kwargs, done)
            else:
                bytes_of = None if on_bytes is None or jobs > 1 else (
                    lambda i, read, total: on_bytes(todo[i], read, total))
                runner.run_local(pairs, options, steps, pm, jobs, plugin_kwargs, done, bytes_of)
    except runner.Stopped as stop:
        batch.stopped = stop.signum
        for item in todo:
            if item.status == "planned":
                item.status = "cancelled"
    finally:
        if client is not None:
            dask_farm.close(client)
    show()
    batch.seconds = time.perf_counter() - started
    return batch

