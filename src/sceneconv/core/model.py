"""The intermediate scene that handlers fill and emitters read.

Names here are ASE names; Maya names are assigned once (``Node.maya_name``) by the
hierarchy plugin. Matrices are Max world matrices (row vectors) until emit time, where
:mod:`sceneconv.core.axes` converts them. Bulk data are numpy arrays.

Per-face and per-corner arrays of a :class:`Mesh` are indexed like the ASE face list
(by the face's own index) and stay aligned: faces found invalid are only *masked*
(``face_valid``), so plugins that add UVs, colours or normals never have to re-index.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from sceneconv.core import smallmat

_State = TypeVar("_State")
_IDENTITY = np.eye(4)  # (a node's default world is a copy: np.eye costs 8x a copy, per node)


@dataclass(slots=True)
class SceneInfo:
    """The ``*SCENE`` block: frame range and speed, ticks per frame, file name, colours."""

    first_frame: int = 0
    last_frame: int = 100
    frame_speed: int = 30
    ticks_per_frame: int = 160
    file_name: str = ""
    comment: str = ""
    ambient: tuple[float, float, float] | None = None
    background: tuple[float, float, float] | None = None


@dataclass(slots=True)
class UVSet:
    """One UV set: coordinates (N, 2) and per-face corner indices (F, 3) into them (-1 = none)."""

    name: str
    uvs: np.ndarray
    faces: np.ndarray


@dataclass(slots=True)
class ColorSet:
    """One vertex-colour set: colours (N, 3) or (N, 4) and per-face corner indices (F, 3)."""

    name: str
    colors: np.ndarray  # (N, 3) or (N, 4)
    faces: np.ndarray  # (F, 3) indices into colors (-1 = none)


@dataclass(slots=True)
class FaceGroup:
    """Faces of one mesh assigned to one shading engine (``faces`` None = the whole mesh)."""

    shading_engine: str
    faces: np.ndarray | None = None


@dataclass(slots=True, eq=False)
class Mesh:
    """One ``*MESH``: arrays in Max world space and file order, as the plugins read them."""

    points: np.ndarray  # (V, 3) Max WORLD space, as the file gives them
    faces: np.ndarray  # (F, 3) vertex indices, file corner order
    face_valid: np.ndarray  # (F,) bool
    smoothing: np.ndarray  # (F,) uint64 smoothing-group bit mask
    material_ids: np.ndarray  # (F,) int64 MESH_MTLID
    uv_sets: list[UVSet] = field(default_factory=list)
    color_sets: list[ColorSet] = field(default_factory=list)
    normals: np.ndarray | None = None  # (F, 3, 3) per corner, Max OBJECT space
    face_groups: list[FaceGroup] = field(default_factory=list)
    #: False: every material of the mesh is single-sided (Maya's ``.ds``; set by the
    #: material plugin in ``sceneconv_scene_built``, written by the geometry plugin).
    double_sided: bool = True

    @property
    def num_faces(self) -> int:
        return int(self.face_valid.shape[0])

    def release(self) -> None:
        """Drop the bulk arrays once the shape is written (points, faces, UV and colour
        sets, normals, smoothing): what is left (material ids, ``face_valid``, face
        groups) is what whole-scene fix-ups use."""
        # New empty arrays, not slices: a view would keep the whole array alive. The kept
        # arrays are copied for the same reason (they may be views of a parse's table).
        self.points = np.empty((0, 3))
        self.faces = np.empty((0, 3), dtype=np.int64)
        self.smoothing = np.empty(0, dtype=np.uint64)
        self.material_ids = np.array(self.material_ids)
        self.face_valid = np.array(self.face_valid)
        self.uv_sets = []
        self.color_sets = []
        self.normals = None


#: A value :meth:`Node.set_attr` takes: numbers and booleans, or one string.
AttrValue = float | int | bool | str


@dataclass(frozen=True, slots=True)
class PendingAttr:
    """An attribute a plugin set on a node before the node was written."""

    attr: str
    values: tuple[AttrValue, ...]
    type: str | None = None
    #: The long name of a dynamic attribute to add (``addAttr``) before setting it, or
    #: None for an attribute the node type has.
    declare: str | None = None


@dataclass(slots=True, eq=False)
class Node:
    """A Max node: GEOMOBJECT, HELPEROBJECT, CAMERAOBJECT, LIGHTOBJECT, SHAPEOBJECT, GROUP."""

    name: str
    kind: str  # the ASE block keyword, e.g. "GEOMOBJECT"
    line: int
    path: str = ""
    parent_name: str | None = None
    world: np.ndarray = field(default_factory=_IDENTITY.copy)  # Max NODE_TM (row vectors)
    target_world: np.ndarray | None = None  # the "<name>.Target" NODE_TM, if any
    target: Node | None = None  # the node made from it (kind "TARGET", a scene root)
    has_tm: bool = False
    native_axes: bool = False  # True: keep Max's local axes (cameras, lights look down -Z)
    parent: Node | None = None
    children: list[Node] = field(default_factory=list)
    maya_name: str = ""
    #: The Maya DAG node type the hierarchy plugin creates for the node ("transform"; a
    #: plugin may make it e.g. "joint" in ``sceneconv_scene_built``).
    dag_type: str = "transform"
    shape_type: str | None = None  # Maya shape created under the transform, if any
    shape_name: str = ""
    mesh: Mesh | None = None
    #: Maya channels (short names, "rx") a plugin drives through a connection, claimed in
    #: ``sceneconv_scene_built``. A plug takes one input: others must leave these alone.
    driven: set[str] = field(default_factory=set)
    extras: dict[str, Any] = field(default_factory=dict)  # "plugin.key" -> data, shared
    #: Each plugin's own typed state (:meth:`state`), by its class.
    _states: dict[type, Any] = field(default_factory=dict, init=False, repr=False)
    #: Attributes plugins set from handlers on the node's transform / its shape
    #: (:meth:`set_attr`, :meth:`set_shape_attr`), written by the core once every plugin
    #: has emitted, onto whichever node the conversion wrote.
    attrs: list[PendingAttr] = field(default_factory=list)
    shape_attrs: list[PendingAttr] = field(default_factory=list)

    def state(self, kind: type[_State]) -> _State:
        """The node's instance of ``kind``, a plugin's own state class, made by ``kind()``
        on first use: what a plugin keeps about a node between its hooks, typed
        (``node.state(LightState).shadows``) rather than string keys in :attr:`extras`,
        which stay for data shared with other plugins."""
        found = self._states.get(kind)
        if found is None:
            found = self._states[kind] = kind()
        return found

    def move_mesh_states(self, to: Node) -> list[type]:
        """Move to ``to`` every state whose class says it belongs to the node's mesh (a
        class attribute ``follows_mesh = True``), for a plugin that gives the mesh to
        another node (the skeleton plugin puts a bone's mesh on a child). Each state
        class decides for itself, since the plugin moving the mesh cannot know the
        others' classes; a class without the attribute stays with the node. Returns the
        kinds moved."""
        moved = [kind for kind in self._states if getattr(kind, "follows_mesh", False)]
        for kind in moved:
            to._states[kind] = self._states.pop(kind)
        return moved

    @property
    def col(self) -> int:
        """Column of the node's block (1): with :attr:`line`, a node locates a problem."""
        return 1

    def set_attr(self, attr: str, *values: AttrValue, type: str | None = None,
                 declare: str | None = None) -> None:
        """Set ``attr`` (``".v"``) on this node's Maya transform, from a handler or hook:
        no need to wait for the plugin that writes the transform. ``declare``: the long
        name of a dynamic attribute to add first (short name: ``attr`` without its dot)."""
        self.attrs.append(PendingAttr(attr, values, type, declare))

    def set_shape_attr(self, attr: str, *values: AttrValue, type: str | None = None,
                       declare: str | None = None) -> None:
        """Set ``attr`` (``".csh"``, ``".col"``) on this node's Maya shape (its mesh,
        camera, light or curve shape), whichever plugin writes it and whenever: the value
        follows the shape where a plugin moves it (a Biped part's mesh goes to a child
        node). A shape that is never written gets the problem ``output.no-such-node``.
        ``declare``: as for :meth:`set_attr`."""
        self.shape_attrs.append(PendingAttr(attr, values, type, declare))

    def local_max(self) -> np.ndarray:
        """Parent-relative Max matrix: world @ parent_world^-1 (row vectors)."""
        if self.parent is None:
            return self.world
        return smallmat.mul(self.world, smallmat.inv_affine(self.parent.world))

    @staticmethod
    def local_max_many(nodes: Sequence[Node]) -> np.ndarray:
        """``np.stack([n.local_max() for n in nodes])`` (N, 4, 4), the inverses and products
        of every node with a parent in one call each (the same bits: smallmat's results do
        not depend on the stack; a root keeps its world, untouched by a product)."""
        out = np.empty((len(nodes), 4, 4))
        child = [k for k, n in enumerate(nodes) if n.parent is not None]
        for k, n in enumerate(nodes):
            if n.parent is None:
                out[k] = n.world
        if child:
            worlds = np.stack([nodes[k].world for k in child])
            parents = np.stack([nodes[k].parent.world for k in child])  # type: ignore[union-attr]
            out[child] = smallmat.mul(worlds, smallmat.inv_affine(parents))
        return out


@dataclass(slots=True, eq=False)
class Scene:
    """What the read built: the scene info, the nodes in file order, the materials."""

    info: SceneInfo = field(default_factory=SceneInfo)
    nodes: list[Node] = field(default_factory=list)  # file order
    materials: dict[int, Any] = field(default_factory=dict)  # MATERIAL index -> plugin data
    extras: dict[str, Any] = field(default_factory=dict)  # "plugin.key" -> data, shared
    #: Each plugin's own typed scene-wide state (:meth:`state`), by its class.
    _states: dict[type, Any] = field(default_factory=dict, init=False, repr=False)

    def state(self, kind: type[_State]) -> _State:
        """The scene's instance of ``kind``, a plugin's own state class, made by ``kind()``
        on first use: what a plugin keeps about the whole file between its handlers and
        hooks (one scene per file, so conversions never share it), typed rather than
        string keys in :attr:`extras`."""
        found = self._states.get(kind)
        if found is None:
            found = self._states[kind] = kind()
        return found

    def add_node(self, node: Node) -> Node:
        """Append ``node`` (file order) and return it."""
        self.nodes.append(node)
        return node
