"""What a batch does around each file's write besides converting: ``--check`` and
``--preview``, passed to :func:`~sceneconv.core.convert.convert_file` as steps (the core
knows neither Maya's checker nor the preview)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from sceneconv.core.errors import CheckError


@dataclass(frozen=True, slots=True)
class Steps:
    """``check``: each output passes ``sceneconv check --strict`` before it replaces the
    target (else the file fails and the target is left as it was). ``preview``: each
    output is drawn into ``NAME.png`` beside it (needs Pillow)."""

    check: bool = False
    preview: bool = False

    def verify(self) -> Callable[[Path, Path], None] | None:
        return check_output if self.check else None

    def then(self) -> Callable[[Path], None] | None:
        return draw_preview if self.preview else None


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


def draw_preview(dst: Path) -> None:
    """Draw the written ``dst`` into ``dst`` with the suffix ``.png``."""
    from sceneconv.preview import write_preview

    write_preview(dst, dst.with_suffix(".png"))
