"""What a batch does around each file's write besides converting: ``--check`` and
``--preview``, passed to :func:`~sceneconv.core.convert.convert_file` as steps (the core
knows neither Maya's checker nor the preview)."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from sceneconv.core.errors import CheckError


@dataclass(frozen=True, slots=True)
class Steps:
    """``check``: each output passes ``sceneconv check --strict`` before it replaces the
    target (else the file fails and the target is left as it was). ``preview``: each
    output is drawn into ``NAME.png`` beside it (needs Pillow), or in a Maya project into
    its images folder (``pictures``)."""

    check: bool = False
    preview: bool = False
    #: In a Maya project: (its scenes folder, its images folder). The preview of
    #: ``scenes/sub/a.ma`` is ``images/sub/a.png``, where a Maya project keeps pictures.
    pictures: tuple[Path, Path] | None = None

    def verify(self) -> Callable[[Path, Path], None] | None:
        return check_output if self.check else None

    def then(self) -> Callable[[Path], None] | None:
        if not self.preview:
            return None
        return lambda dst: draw_preview(dst, self.preview_path(dst))

    def preview_path(self, dst: Path) -> Path:
        """Where the preview of the output ``dst`` goes."""
        if self.pictures is None:
            return dst.with_suffix(".png")
        scenes, images = self.pictures
        return images / Path(os.path.relpath(dst, scenes)).with_suffix(".png")


def check_output(tmp: Path, dst: Path) -> None:
    """Raise :class:`~sceneconv.core.errors.CheckError` at the first problem
    ``sceneconv check --strict`` finds in the finished temporary file ``tmp``, located
    in ``dst``."""
    from sceneconv.maya.check import check_file

    errors = check_file(tmp, strict=True).errors
    if errors:
        first = errors[0]
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise CheckError(f"the output fails sceneconv check: {first.message}{more}",
                         str(dst), first.line)


def draw_preview(dst: Path, png: Path | None = None) -> None:
    """Draw the written ``dst`` into ``png`` (default: ``dst`` with the suffix ``.png``)."""
    from sceneconv.preview import write_preview

    write_preview(dst, png if png is not None else dst.with_suffix(".png"))
