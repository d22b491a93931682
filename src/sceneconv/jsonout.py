"""What every ``--json`` document of the command line shares: its version, the document
of a run that stopped before its verb wrote one, and how a document is printed.

The verbs' own documents are made where their data is (``sceneconv.cli``,
``sceneconv.cli_check``, ``sceneconv.batch.summary``); the schema of ``convert``'s ships as
``sceneconv/batch/convert.schema.json``.
"""

from __future__ import annotations

from typing import Any

from sceneconv import __version__

#: The version of the ``--json`` documents (their ``"schema"``, and ``"format"``, its
#: former name); it changes only when a field changes meaning or disappears (docs/cli.md).
JSON_VERSION = 2


def header(command: str | None) -> dict[str, Any]:
    """The fields every document starts with."""
    return {"schema": JSON_VERSION, "format": JSON_VERSION, "sceneconv": __version__,
            "command": command}


def error_document(command: str | None, code: int, message: str) -> dict[str, Any]:
    """The document of a run that stopped before doing anything (a usage error, a plugin
    that failed to load): stdout still holds one JSON document."""
    return {**header(command), "ok": False, "exit_code": code,
            "error": {"kind": {2: "usage", 3: "internal"}.get(code, "error"),
                      "message": message}}


def print_json(doc: dict[str, Any]) -> None:
    import json  # (here: a run without --json has no use for it)

    print(json.dumps(doc, indent=2))
