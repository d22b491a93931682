"""What the ``material`` plugin reads a ``*MATERIAL`` into: :class:`Material` and its
:class:`TexMap` slots (read by :mod:`.parse`, reported on by :mod:`.extras`, written by the
plugin)."""

from __future__ import annotations

from dataclasses import dataclass, field

from sceneconv.plugin import Block, Position


@dataclass(slots=True)
class TexMap:
    """One ``*MAP_*`` block of a material."""

    slot: str
    name: str = ""
    cls: str = ""
    bitmap: str | None = None
    amount: float = 1.0
    u_offset: float = 0.0
    v_offset: float = 0.0
    u_tiling: float = 1.0
    v_tiling: float = 1.0
    angle: float = 0.0  # radians
    invert: bool = False
    generic: list[TexMap] = field(default_factory=list)
    line: int = 0
    bitmap_at: Position | None = None  # where the *BITMAP row is
    #: Maya file filtering from BITMAP_FILTER / UVW_BLUR / UVW_BLUR_OFFSET
    #: (:mod:`.extras`): filterType enum, filter, filterOffset.
    filter_type: int | None = None
    blur: float = 1.0
    blur_offset: float = 0.0
    projection: str = ""  # MAP_TYPE as written
    block: Block | None = None  # the map's block, to report it

    def find_bitmap(self) -> TexMap | None:
        """This map if it is a bitmap, else the first bitmap among its sub-texmaps."""
        if self.bitmap:
            return self
        for sub in self.generic:
            found = sub.find_bitmap()
            if found is not None:
                return found
        return None


@dataclass(slots=True, eq=False)
class Material:
    """One ``*MATERIAL`` or ``*SUBMATERIAL`` as read."""

    path: str  # "3" or "3/1" (sub-material 1 of material 3)
    name: str = ""
    cls: str = "Standard"
    ambient: tuple[float, float, float] = (0.0, 0.0, 0.0)
    diffuse: tuple[float, float, float] = (0.5, 0.5, 0.5)
    specular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shine: float = 0.0
    shine_strength: float = 1.0  # EXP always writes it; AC3D does not (specular as is)
    transparency: float = 0.0
    selfillum: tuple[float, float, float] | float = 0.0
    shading: str = ""
    two_sided: bool = False
    facemap: bool = False
    maps: dict[str, TexMap] = field(default_factory=dict)
    num_subs: int | None = None
    subs: dict[int, Material] = field(default_factory=dict)
    line: int = 0
    #: Max keywords with no Maya equivalent: blocks kept to be reported (:mod:`.extras`).
    extra_blocks: dict[str, Block] = field(default_factory=dict)
    #: AC3D: the colour that tints the object's texture (the face material's diffuse),
    #: written as the diffuse file's colour gain.
    texture_tint: tuple[float, float, float] | None = None
    #: Filled by the plugin: Maya node names once the material is used.
    maya: dict[str, str] = field(default_factory=dict)

    @property
    def is_multi(self) -> bool:
        return bool(self.subs) or self.num_subs is not None and self.num_subs > 0
