"""``convert --out-dir OUT --maya-project``: the output folder as a Maya project.

Layout (Maya's own folder names, as its Project Window makes them)::

    OUT/workspace.mel          the project definition (written when absent, never replaced)
    OUT/scenes/...             the .ma tree --out-dir writes without the option
    OUT/sourceimages/...       the textures the scenes name, copied
    OUT/images/...             --preview pictures, in the scenes' tree
    OUT/report.html, OUT/.sceneconv/   the batch's report and records, as without it

A file node names its texture by the project-relative path ``sourceimages/NAME``: Maya
resolves a relative ``fileTextureName`` against the project's root (its File Path Editor
shows it so, and Maya itself writes ``setAttr ".ftn" -type "string" "sourceimages/grid.png";``
for a texture of its project).

**Names.** A texture goes to ``sourceimages/NAME``, ``NAME`` the file name of the file that
has the first claim on that name (its *owner*: for the material plugin the file its
``--texture-path`` search gives for the name, docs/plugins/materials-uv.md), when it has the
owner's bytes. Any other texture, another content under a name the owner holds, or a
texture without an owner (found as the .ase wrote it, or under ``--texture-root``), goes to
``sourceimages/HASH/NAME``, ``HASH`` the first 8 hex digits of the SHA-256 of its bytes,
its own name kept. So each name in ``sourceimages`` holds one content, and which name a
texture gets depends only on its bytes and on the owner of its name, never on the order the
files are converted in: ``-j 2`` makes the tree ``-j 1`` makes, and a re-run the names the
first run chose. (The file name itself is never changed, no hash is appended to it: Maya may
take digits before the extension for a frame or UV-tile number.)

**Copies.** A texture is copied once: a file already at its place is kept, never replaced
(it may have been edited in the project; delete it to copy again), and said to differ when
its bytes are not the texture's. A copy goes through a temporary file and ``os.replace``
(:func:`~sceneconv.core.atomic.copy_atomic`): worker processes placing the same texture at
once copy the same bytes, and no reader sees half a file. Two textures with the same bytes
under two names are two files: to the artist they are two textures.
"""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
from pathlib import Path

from sceneconv.batch.manifest import file_hash
from sceneconv.core import mel
from sceneconv.core.atomic import copy_atomic, write_atomic
from sceneconv.core.errors import UsageError
from sceneconv.core.projectfiles import Placed

#: The project's folders, relative to its root.
SCENES, SOURCEIMAGES, IMAGES = "scenes", "sourceimages", "images"
WORKSPACE = "workspace.mel"
#: Hex digits of the SHA-256 naming the folder of a texture that is not its name's owner.
HASH_DIGITS = 8

#: The file rules of the workspace.mel written: the usual ones of Maya 2018's default
#: project (its Project Window's "Primary Project Locations" and the caches), in Maya's
#: names. Maya gives a rule the file leaves out its default.
WORKSPACE_RULES: tuple[tuple[str, str], ...] = (
    ("scene", SCENES),
    ("mayaAscii", SCENES),
    ("mayaBinary", SCENES),
    ("sourceImages", SOURCEIMAGES),
    ("images", IMAGES),
    ("3dPaintTextures", f"{SOURCEIMAGES}/3dPaintTextures"),
    ("renderData", "renderData"),
    ("depth", "renderData/depth"),
    ("iprImages", "renderData/iprImages"),
    ("shaders", "renderData/shaders"),
    ("clips", "clips"),
    ("sound", "sound"),
    ("audio", "sound"),
    ("scripts", "scripts"),
    ("mel", "scripts"),
    ("movie", "movies"),
    ("sceneAssembly", "sceneAssembly"),
    ("offlineEdit", "scenes/edits"),
    ("autoSave", "autosave"),
    ("templates", "assets"),
    ("timeEditor", "Time Editor"),
    ("fileCache", "cache/nCache"),
    ("fluidCache", "cache/nCache/fluid"),
    ("particles", "cache/particles"),
    ("alembicCache", "cache/alembic"),
    ("bifrostCache", "cache/bifrost"),
    ("diskCache", "data"),
    ("translatorData", "data"),
    ("eps", "data"),
)

#: Absolute path -> (size, mtime_ns, "sha256:HEX"): each file hashed once per process
#: while its size and time stay (a batch names the same textures again and again).
_DIGESTS: dict[str, tuple[int, int, str]] = {}


def digest(path: str | Path) -> str:
    """``sha256:HEX`` of the file, remembered while its size and time are unchanged."""
    key = os.path.abspath(path)
    st = os.stat(key)
    known = _DIGESTS.get(key)
    if known is not None and known[:2] == (st.st_size, st.st_mtime_ns):
        return known[2]
    value = file_hash(Path(key))
    _DIGESTS[key] = (st.st_size, st.st_mtime_ns, value)
    return value


def workspace_text() -> str:
    """The workspace.mel written: the header Maya writes, then one rule a line."""
    rules = "".join(f"workspace -fr {mel.quote(rule)} {mel.quote(folder)};\n"
                    for rule, folder in WORKSPACE_RULES)
    return f"//Maya 2018 Project Definition\n\n{rules}"


@dataclass(frozen=True, slots=True)
class MayaProject:
    """The Maya project at ``root`` (the ``--out-dir``). It pickles: worker processes get
    it inside the conversion :class:`~sceneconv.core.context.Options`, and place the
    textures themselves (:meth:`place`)."""

    root: Path

    @property
    def scenes(self) -> Path:
        return self.root / SCENES

    @property
    def sourceimages(self) -> Path:
        return self.root / SOURCEIMAGES

    @property
    def images(self) -> Path:
        return self.root / IMAGES

    @property
    def workspace(self) -> Path:
        return self.root / WORKSPACE

    def prepare(self) -> str:
        """Make the project's folders, and its workspace.mel when it has none (one there
        is the user's: it is kept as it is, whatever its rules say; a relative texture
        path resolves against the root all the same). Returns ``"written"`` or
        ``"kept"``. UsageError when the folder cannot be written."""
        try:
            kept = self.workspace.is_file()
            if not kept:
                if os.path.lexists(self.workspace):
                    raise UsageError(f"--maya-project: {self.workspace} exists and is not a "
                                     "file")
                write_atomic(self.workspace, workspace_text())
            self.scenes.mkdir(parents=True, exist_ok=True)
            self.sourceimages.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"--maya-project: cannot make the project in {self.root}: "
                             f"{exc.strerror or exc}") from None
        return "kept" if kept else "written"

    def name_of(self, path: str, owner: str | None) -> str:
        """The place of the texture ``path`` in the project, relative to its root (the
        rule in the module's docstring). Reads ``path`` and ``owner`` (OSError when
        ``path`` cannot be read; an owner that cannot be read is one whose bytes differ)."""
        own = digest(path)
        if owner is not None:
            try:
                same = owner == path or digest(owner) == own
            except OSError:
                same = False
            if same:
                # (the owner's name, not this file's: the same bytes under a name in
                # another case would be a second file where case counts, one elsewhere)
                return f"{SOURCEIMAGES}/{_file_name(owner)}"
        hex_digits = own.partition(":")[2][:HASH_DIGITS]
        return f"{SOURCEIMAGES}/{hex_digits}/{_file_name(path)}"

    def place(self, path: str, owner: str | None) -> Placed:
        """Copy the texture ``path`` to its place (:meth:`name_of`) unless a file is there
        already; raises OSError when it cannot be read or copied."""
        rel = self.name_of(path, owner)
        target = self.root / rel
        if target.is_file():
            try:
                differs = digest(target) != digest(path)
            except OSError:
                differs = True
            return Placed(rel, copied=False, differs=differs)
        copy_atomic(path, target)
        return Placed(rel, copied=True)


def _file_name(path: str) -> str:
    return path.replace("\\", "/").rsplit("/", 1)[-1]


def maya_project(args: argparse.Namespace) -> MayaProject | None:
    """The project ``--maya-project`` asks for, or None; UsageError without ``--out-dir``."""
    if not getattr(args, "maya_project", False):
        return None
    if not args.out_dir:
        raise UsageError("--maya-project needs --out-dir: the project is that folder "
                         f"(OUT/{WORKSPACE}, the .ma files in OUT/{SCENES}/, the textures in "
                         f"OUT/{SOURCEIMAGES}/)")
    root = Path(args.out_dir)
    if root.exists() and not root.is_dir():  # (its scenes/ would not say so)
        raise UsageError(f"--out-dir {args.out_dir} exists and is not a folder")
    return MayaProject(root)
