"""What a conversion may copy beside its output: the files a scene names (textures), into
the project the output is part of (``convert --maya-project``).

The core only carries the request: a plugin calls
:meth:`~sceneconv.core.context.ConvertContext.project_file`, which hands it to the
:class:`ProjectFiles` of the run's :class:`~sceneconv.core.context.Options` (the batch's
Maya project, :mod:`sceneconv.batch.project`: where files go and what they are named).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


@dataclass(frozen=True, slots=True)
class Placed:
    """A file placed in the project."""

    #: Where it is, relative to the project's root, with ``/`` (``sourceimages/a.bmp``):
    #: what the .ma names.
    path: str
    #: This call copied it (False: the project had it already).
    copied: bool
    #: The project had a file there already whose bytes are not the file's (edited in
    #: the project?): it was kept, not replaced.
    differs: bool = False


class ProjectFiles(Protocol):
    """Where a run's conversions put the files their scenes name. It travels inside the
    :class:`~sceneconv.core.context.Options` to worker processes: it pickles."""

    def place(self, path: str, owner: str | None) -> Placed:
        """Copy the file ``path`` (absolute) into the project, once, and say where it is.
        ``owner``: the file that by the caller's rules has the first claim on ``path``'s
        file name (None: no file has). Raises OSError when the file cannot be read or
        copied."""
        ...
