"""The one module that decides what text reaches a ``.ma`` file.

A ``.ma`` file is a MEL script Maya runs on open, so two rules make injection
impossible, whatever the ASE file contains:

* every string literal goes through :func:`quote` (backslash, quote, newline, tab and
  all other control characters escaped or replaced);
* every node name goes through :class:`NameRegistry` (only ``[A-Za-z0-9_]``, no leading
  digit, unique, never one of Maya's default node names), and the writer refuses any
  name or attribute path that does not match :data:`NODE_NAME` / :data:`ATTR_PATH`.
"""

from __future__ import annotations

import functools
import math
import re

import numpy as np

NODE_NAME = re.compile(r":?[A-Za-z_][A-Za-z0-9_]*\Z")
ATTR_PATH = re.compile(r"\.?[A-Za-z_][A-Za-z0-9_]*(\[\d+(:\d+)?\])?(\.[A-Za-z_][A-Za-z0-9_]*(\[\d+(:\d+)?\])?)*\Z")
PLUG = re.compile(r":?[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*(\[\d+\])?)+\Z")

# Nodes that exist in every Maya scene (DAE2MA's reserved list plus Maya's startup nodes).
RESERVED = frozenset(
    """default defaultShaderList1 renderPartition initialShadingGroup initialMaterialInfo
    lightList1 defaultLightSet lightLinker1 defaultTextureList1 lambert1 particleCloud1
    shaderGlow1 initialParticleSE layerManager defaultLayer defaultObjectSet dof1
    dynController1 globalCacheControl hardwareRenderGlobals defaultHardwareRenderGlobals
    ikSystem ikSCsolver ikRPsolver ikSplineSolver hikSolver characterPartition
    defaultRenderLayer renderLayerManager strokeGlobals time1 persp perspShape top topShape
    side sideShape front frontShape int float string defaultRenderGlobals defaultResolution
    defaultRenderingList1 defaultRenderUtilityList1 defaultColorMgtGlobals standardSurface1
    hardwareRenderingGlobals renderGlobalsList1 postProcessList1 sequenceManager1
    shapeEditorManager poseInterpolatorManager sceneConfigurationScriptNode
    uiConfigurationScriptNode world""".split()
)

_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r"}
# Besides ASCII controls: C1 controls (a Latin-1 byte 0x85 is NEL), the Unicode line and
# paragraph separators some editors and parsers break lines at, and lone surrogates, which
# cannot even be encoded as UTF-8 (the write would fail).
_UNSAFE = re.compile('[\\\\"\x00-\x1f\x7f-\x9f\u2028\u2029\ud800-\udfff]')


def quote(text: str) -> str:
    """A MEL string literal holding ``text``. Control characters other than newline,
    tab and CR (C1 controls, U+2028/9, lone surrogates too) become ``?``; other non-ASCII
    characters are kept (the file is UTF-8)."""
    return '"' + _UNSAFE.sub(lambda m: _ESCAPES.get(m.group(), "?"), text) + '"'


_LEGAL = re.compile(r"[A-Za-z0-9_]*\Z")
_ILLEGAL = re.compile(r"[^A-Za-z0-9_]")


def sanitize(name: str) -> str:
    """A legal Maya name for ``name`` (not yet unique): illegal characters -> ``_``."""
    clean = name if _LEGAL.match(name) else _ILLEGAL.sub("_", name)
    if not clean or clean[0].isdigit():
        clean = "_" + clean
    return clean


class NameRegistry:
    """Hands out legal, globally unique Maya node names, deterministically."""

    def __init__(self) -> None:
        self._taken: set[str] = set()

    def claim(self, wanted: str) -> str:
        base = sanitize(wanted)
        name = base
        n = 1
        while name in self._taken or name in RESERVED:
            name = f"{base}_{n}"
            n += 1
        self._taken.add(name)
        return name

    def __contains__(self, name: str) -> bool:
        return name in self._taken


def check_name(name: str) -> str:
    if not NODE_NAME.match(name):
        raise ValueError(f"illegal Maya node name {name!r}")
    return name


@functools.lru_cache(maxsize=4096)  # the same few dozen paths, on every node
def check_attr(attr: str) -> str:
    if not ATTR_PATH.match(attr):
        raise ValueError(f"illegal attribute path {attr!r}")
    return attr


def check_plug(plug: str) -> str:
    if not PLUG.match(plug):
        raise ValueError(f"illegal plug {plug!r}")
    return plug


class NonFiniteError(ValueError):
    """NaN or infinity, which a ``.ma`` file cannot hold."""

    def __init__(self, message: str = "NaN or infinity cannot be written to a .ma file") -> None:
        super().__init__(message)


def number(value: float) -> str:
    """One number as Maya writes it: integers plain, floats with 10 significant digits."""
    v = float(value)
    if not math.isfinite(v):
        raise NonFiniteError()
    if v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return f"{v:.10g}"


def numbers(values: np.ndarray | list[float] | tuple[float, ...]) -> str:
    """Many numbers, space-separated, in one formatting call (fast for big arrays)."""
    arr = np.asarray(values, dtype=np.float64).ravel()
    if not np.isfinite(arr).all():
        raise NonFiniteError()
    arr = arr + 0.0  # -0.0 -> 0.0
    if not arr.size:
        return ""
    return ("%.10g " * arr.size % tuple(arr.tolist()))[:-1]


def number_rows(values: np.ndarray) -> list[str]:
    """Each row of an (N, k) float array as :func:`number` would write its values, joined
    by spaces: one formatting call when every value is finite and below 1e10 in magnitude
    (where ``%.10g`` of ``v + 0.0`` and :func:`number` agree: integers print plain, -0 as
    0), else value by value. Raises :class:`NonFiniteError` for NaN or infinity."""
    arr = np.asarray(values, dtype=np.float64)
    n, k = arr.shape
    if not n:
        return []
    if not np.isfinite(arr).all():
        raise NonFiniteError()
    if np.abs(arr).max() < 1e10:
        row = " ".join(["%.10g"] * k)
        return ((row + "\x00") * n % tuple((arr + 0.0).ravel().tolist())).split("\x00")[:-1]
    return [" ".join(number(v) for v in r) for r in arr.tolist()]


def integers(values: np.ndarray | list[int]) -> str:
    arr = np.asarray(values, dtype=np.int64).ravel()
    if not arr.size:
        return ""
    return ("%d " * arr.size % tuple(arr.tolist()))[:-1]


#: What :func:`table` puts between its rows (one element a line, as Maya writes them).
ROW_SEP = "\n\t\t"


def table(values: np.ndarray, integer: bool = False, row_sep: str = ROW_SEP) -> str:
    """An (N, width) array as N lines of numbers, formatted in one call."""
    arr = np.asarray(values)
    n = arr.shape[0]
    width = math.prod(arr.shape[1:])  # (np.prod of a tuple costs ~20 us a call)
    if not n:
        return ""
    if integer:
        flat = arr.astype(np.int64).ravel()
        cell = "%d"
        cells = integer_cells(flat)
    else:
        flat = arr.astype(np.float64).ravel()
        if not np.isfinite(flat).all():
            raise NonFiniteError()
        flat = flat + 0.0  # -0.0 -> 0.0
        cell = "%.10g"
        cells = _decimal_cells(flat)
    if cells is not None:
        return joined_cells(cells, width, [" "] * (width - 1) + [row_sep])[: -len(row_sep)]
    row = " ".join([cell] * width)
    return ((row + row_sep) * n % tuple(flat.tolist()))[: -len(row_sep)]


class Cells:
    """Values as indices into a table of their texts (``texts[index]``), for
    :func:`joined_cells`. ``key`` names a table shared by many calls (None: this call's
    own), under which the texts with each separator appended are kept."""

    __slots__ = ("index", "texts", "key")

    def __init__(self, index: np.ndarray, texts: np.ndarray, key: object) -> None:
        self.index = index
        self.texts = texts
        self.key = key


def joined_cells(cells: Cells, width: int, after: list[str]) -> str:
    """Rows of ``width`` cells, cell ``c`` followed by ``after[c]``, as one string.

    Each text is looked up with its separator already appended, and the whole output is
    one ``str.join``: copying strings, no formatting (about twice as fast as ``%``).
    """
    index = cells.index.reshape(-1, width)
    out = np.empty(index.shape, dtype=object)
    for c in range(width):
        suffixed = _with_suffix(cells, after[c])
        if suffixed is not None:
            out[:, c] = suffixed[index[:, c]]
        else:  # (a rare separator: appended to this column's texts only)
            out[:, c] = [t + after[c] for t in cells.texts[index[:, c]].tolist()]
    return "".join(out.ravel().tolist())


def _with_suffix(cells: Cells, suffix: str) -> np.ndarray | None:
    """The table's texts with ``suffix`` appended: kept for a shared table, up to
    :data:`_SUFFIXED_MAX` of them (one per UV set's ``mu`` line would otherwise grow
    without bound); None when there is no room."""
    if cells.key is None:
        return np.array([t + suffix for t in cells.texts.tolist()], dtype=object)
    found = _SUFFIXED.get((cells.key, suffix))
    if found is None:
        if len(_SUFFIXED) >= _SUFFIXED_MAX:
            return None
        found = np.array([t + suffix for t in cells.texts.tolist()], dtype=object)
        _SUFFIXED[(cells.key, suffix)] = found
    return found


#: (table key, separator) -> the table's texts with the separator appended.
_SUFFIXED: dict[tuple[object, str], np.ndarray] = {}
_SUFFIXED_MAX = 12


def _decimal_cells(flat: np.ndarray) -> Cells | None:
    """The values as :class:`Cells` of their ``%.10g`` texts, when they are few-decimal
    numbers.

    UVs, colours and file normals are the file's 4-decimal numbers: a few thousand
    distinct values repeated over millions of rows. Each distinct value is then formatted
    once and looked up (3x faster than formatting every one). Only values that *are*
    exactly ``k / 10**4`` qualify, and the text comes from formatting that very double,
    so the output is the same as formatting each value. Values in [-1, 1] (normals,
    most UVs and colours) share one table for the whole process.
    """
    if flat.size < 64:
        return None
    # A look at a few values first: transformed points are seldom 4-decimal numbers, and
    # the whole-array test below costs tens of microseconds per mesh.
    if not looks_decimal(flat):
        return None
    keys = np.rint(flat * _SCALE)
    if not (keys / _SCALE == flat).all():
        return None
    lo, hi = int(keys.min()), int(keys.max())
    if -_UNIT <= lo and hi <= _UNIT:
        global _unit_lut
        if _unit_lut is None:
            _unit_lut = _lut(-_UNIT, _UNIT)
        return Cells((keys + _UNIT).astype(np.intp), _unit_lut, "unit decimals")
    if (hi - lo + 1) * 4 <= flat.size:
        return Cells((keys - lo).astype(np.intp), _lut(lo, hi), None)
    return None


def looks_decimal(values: np.ndarray) -> bool:
    """Whether the first few values are few-decimal numbers (``k / 10**4``), a glance that
    tells normals and UVs (which :func:`table` formats from a look-up table) from
    transformed points (formatted value by value), so they are not stacked together."""
    for v in values.ravel()[:4].tolist():
        # (a value too large to scale, or NaN, is no few-decimal number: round() of an
        # infinity or NaN raises)
        if not abs(v) < 1e300 or round(v * _SCALE) / _SCALE != v:
            return False
    return True


def _lut(lo: int, hi: int) -> np.ndarray:
    return np.array(["%.10g" % (k / _SCALE) for k in range(lo, hi + 1)], dtype=object)


_unit_lut: np.ndarray | None = None
_UNIT = 10_000
_SCALE = 1e4


def integer_cells(flat: np.ndarray) -> Cells | None:
    """Integers in ``[-_INT_SPAN, _INT_SPAN)`` as :class:`Cells` of their ``%d`` texts
    (edge and face indices of all but huge meshes); None for others."""
    if flat.size < 64:
        return None
    lo, hi = int(flat.min()), int(flat.max())
    if lo < -_INT_SPAN or hi >= _INT_SPAN:
        return None
    global _int_lut
    span = len(_int_lut) // 2
    if not (-span <= lo and hi < span):
        span = max(span * 2, 1 << 10)
        while not (-span <= lo and hi < span):
            span *= 2
        _int_lut = np.array([str(k) for k in range(-span, span)], dtype=object)
        for key in [k for k in _SUFFIXED if k[0] == "integers"]:
            del _SUFFIXED[key]
    return Cells(flat + span, _int_lut, "integers")


_int_lut: np.ndarray = np.array([], dtype=object)
#: The largest integer table kept: 2 * 2**15 texts (about 3.5 MB, and as much per separator).
_INT_SPAN = 1 << 15


def boolean(value: bool) -> str:
    return "yes" if value else "no"
