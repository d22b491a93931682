"""Converting a batch on a Dask cluster (``--scheduler``): one task per input file.

``--scheduler tcp://HOST:8786`` uses a running cluster, ``--scheduler local:N`` starts a
LocalCluster of N worker processes. Needs the ``farm`` extra (``dask[distributed]``).

Before anything is submitted every worker is asked (``Client.run``) for its sceneconv
version and its plugins, built from the same plugin flags, and whether it sees every
input and can write into every output folder: any difference is an error, not a silent
difference in the outputs. The workers convert; the client alone writes the manifest
and reports, in input order. A task whose worker dies is retried by Dask elsewhere;
outputs are renamed into place whole, so a retried file leaves no partial output.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sceneconv import __version__
from sceneconv.batch.runner import Result, Stopped, convert_one
from sceneconv.core.convert import failure_report
from sceneconv.core.errors import UsageError
from sceneconv.core.manager import make_plugin_manager

# Worker death is handled by Dask itself: a task whose worker dies runs again on another
# (distributed.scheduler.allowed-failures, 3 by default), then fails as KilledWorker.

if TYPE_CHECKING:
    from sceneconv.batch.steps import Steps
    from sceneconv.core.context import Options

INSTALL_HINT = "install it with: pip install 'sceneconv[farm]'"

def parse(spec: str) -> tuple[str, int]:
    """("tcp", 0) with the address, or ("local", N); UsageError for anything else."""
    m = re.fullmatch(r"local:(\d+)", spec)
    if m:
        n = int(m.group(1))
        if n < 1:
            raise UsageError(f"--scheduler {spec}: a local cluster needs 1 worker or more")
        return "local", n
    if re.fullmatch(r"(tcp|tls|ws|wss|inproc)://\S+", spec):
        return "address", 0
    raise UsageError(f"--scheduler {spec!r}: expected tcp://HOST:PORT or local:N")


def connect(spec: str) -> Any:
    """A ``distributed.Client`` for ``spec`` (the LocalCluster closes with the client)."""
    kind, n = parse(spec)
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UsageError(f"--scheduler needs dask.distributed; {INSTALL_HINT}") from None
    if kind == "local":
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        client._sceneconv_cluster = cluster  # closed with it: see close()
        return client
    try:
        return Client(spec, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise UsageError(f"--scheduler {spec}: cannot reach the scheduler ({exc})") from None


def close(client: Any) -> None:
    cluster = getattr(client, "_sceneconv_cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def probe(plugin_kwargs: dict[str, list[str]], inputs: list[str],
          out_dirs: list[str]) -> dict[str, Any]:
    """Run on each worker: what it has and what it sees."""
    try:
        pm = make_plugin_manager(**plugin_kwargs)
        plugins = {n: i.version for n, i in sorted(pm.infos.items()) if i.enabled}
        error = ""
    except Exception as exc:  # noqa: BLE001 - reported to the client as the reason
        plugins, error = {}, f"{type(exc).__name__}: {exc}"
    missing = [p for p in inputs if not os.path.isfile(p)]
    unwritable = [d for d in out_dirs if not _writable(d)]
    return {"sceneconv": __version__, "plugins": plugins, "error": error,
            "missing": missing[:5], "n_missing": len(missing), "unwritable": unwritable[:5]}


def _writable(folder: str) -> bool:
    """Whether a file can be made in ``folder`` (or in its nearest existing parent)."""
    p = Path(folder)
    while not p.exists() and p != p.parent:
        p = p.parent
    return os.access(p, os.W_OK)


def check_workers(client: Any, version: str, plugins: dict[str, str],
                  plugin_kwargs: dict[str, list[str]], pairs: list[tuple[Path, Path]]) -> int:
    """UsageError naming every worker that differs from this client; returns the number
    of workers."""
    inputs = [os.path.abspath(s) for s, _ in pairs]
    out_dirs = sorted({os.path.abspath(d.parent) for _, d in pairs})
    answers = client.run(probe, plugin_kwargs, inputs, out_dirs)
    if not answers:
        raise UsageError("the Dask cluster has no worker")
    problems = []
    for worker, a in sorted(answers.items()):
        if a["error"]:
            problems.append(f"{worker}: its plugins fail to load: {a['error']}")
            continue
        if a["sceneconv"] != version:
            problems.append(f"{worker}: sceneconv {a['sceneconv']}, this client {version}")
        for name in sorted(set(plugins) | set(a["plugins"])):
            mine, theirs = plugins.get(name), a["plugins"].get(name)
            if mine != theirs:
                problems.append(f"{worker}: plugin {name!r} "
                                + ("missing" if theirs is None else f"version {theirs!r}")
                                + (" (not used here)" if mine is None else f", here {mine!r}"))
        if a["n_missing"]:
            problems.append(f"{worker}: cannot see {a['n_missing']} input(s), e.g. "
                            + ", ".join(a["missing"]) + " (workers need shared storage)")
        if a["unwritable"]:
            problems.append(f"{worker}: cannot write into " + ", ".join(a["unwritable"]))
    if problems:
        raise UsageError("the Dask workers differ from this client; nothing was submitted:\n  "
                         + "\n  ".join(problems))
    return len(answers)


_PMS: dict[str, Any] = {}


def convert_task(src: str, dst: str, options: Options, steps: Steps,
                 plugin_kwargs: dict[str, list[str]], cwd: str) -> Result:
    """Run on a worker: convert one file. Paths are made absolute against the client's
    folder ``cwd`` and the report names them as the client gave them, so that reports
    are those of ``-j 1``."""
    key = json.dumps(plugin_kwargs, sort_keys=True)
    pm = _PMS.get(key)
    if pm is None:
        pm = _PMS[key] = make_plugin_manager(**plugin_kwargs)
    abs_src, abs_dst = os.path.join(cwd, src), os.path.join(cwd, dst)
    report, outcome, message = convert_one(Path(abs_src), Path(abs_dst), options, steps, pm)

    def given(text: str) -> str:
        return text.replace(abs_dst, dst).replace(abs_src, src)

    report.input = given(report.input)
    report.output = given(report.output) if report.output else report.output
    for p in [*report.problems, *([report.error] if report.error else [])]:
        p.path, p.message = given(p.path), given(p.message)
    return report, outcome, given(message)


def run_dask(client: Any, pairs: list[tuple[Path, Path]], options: Options, steps: Steps,
             plugin_kwargs: dict[str, list[str]], done: Callable[[int, Result], None]) -> None:
    """Submit one task per pair; ``done(index, result)`` in input order. On
    :class:`~sceneconv.batch.runner.Stopped` the tasks not finished are cancelled."""
    cwd = os.getcwd()
    futures = [client.submit(convert_task, str(s), str(d), options, steps, plugin_kwargs, cwd,
                             key=f"sceneconv-convert-{i}-{os.getpid()}-{id(pairs)}",
                             pure=False)
               for i, (s, d) in enumerate(pairs)]
    reported = 0
    try:
        for (src, _), fut in zip(pairs, futures):
            try:
                result = fut.result()
            except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker: the file failed
                message = f"{src}: the Dask task failed: {type(exc).__name__}: {exc}"
                result = (failure_report(src, RuntimeError(message)), "os", message)
            done(reported, result)
            reported += 1
    except Stopped:
        client.cancel(futures[reported:])
        raise
