"""The interpreter of the accepted statements: text to :class:`~sceneconv.maya.model.MaFile`.

Unknown ``setAttr``/``createNode``/``connectAttr``/``currentUnit`` flags are errors; value counts
of ranges, ``-type`` compounds and ``polyFaces`` are checked as the lines are read."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from sceneconv.maya.curves import check_typed_value
from sceneconv.maya.model import _BOOLS, _NUMERIC_TYPES, Command, MaFile, MaNode, SetAttrCmd
from sceneconv.maya.polyfaces import _parse_poly_faces_tokens
from sceneconv.maya.tokens import MaError, MaSyntaxError, Token, _statements


# flag aliases → canonical short name, and arity (0 = switch, n = number of argument tokens)
_FLAGS: dict[str, dict[str, tuple[str, int]]] = {
    "createNode": {
        "n": ("n", 1), "name": ("n", 1), "p": ("p", 1), "parent": ("p", 1),
        "s": ("s", 0), "shared": ("s", 0), "ss": ("ss", 0), "skipSelect": ("ss", 0),
    },
    "setAttr": {
        "s": ("s", 1), "size": ("s", 1), "k": ("k", 1), "keyable": ("k", 1), "l": ("l", 1), "lock": ("l", 1),
        "cb": ("cb", 1), "channelBox": ("cb", 1), "av": ("av", 0), "alteredValue": ("av", 0),
        "ch": ("ch", 1), "capacityHint": ("ch", 1), "ca": ("ca", 1), "caching": ("ca", 1),
        "c": ("c", 0), "clamp": ("c", 0), "type": ("type", 1), "typ": ("type", 1),
    },
    "connectAttr": {
        "na": ("na", 0), "nextAvailable": ("na", 0), "f": ("f", 0), "force": ("f", 0),
        "l": ("l", 1), "lock": ("l", 1), "rd": ("rd", 1), "referenceDest": ("rd", 1),
    },
    "disconnectAttr": {"na": ("na", 0), "nextAvailable": ("na", 0)},
    "parent": {
        "s": ("s", 0), "shape": ("s", 0), "nc": ("nc", 0), "noConnections": ("nc", 0), "r": ("r", 0),
        "relative": ("r", 0), "a": ("a", 0), "absolute": ("a", 0), "add": ("add", 0), "addObject": ("add", 0),
        "w": ("w", 0), "world": ("w", 0), "rm": ("rm", 0), "removeObject": ("rm", 0),
    },
    "select": {
        "ne": ("ne", 0), "noExpand": ("ne", 0), "r": ("r", 0), "replace": ("r", 0), "add": ("add", 0),
        "af": ("af", 0), "addFirst": ("af", 0), "d": ("d", 0), "deselect": ("d", 0), "tgl": ("tgl", 0),
        "toggle": ("tgl", 0), "cl": ("cl", 0), "clear": ("cl", 0), "all": ("all", 0),
    },
    "file": {
        "r": ("r", 0), "reference": ("r", 0), "i": ("i", 0), "import": ("i", 0), "o": ("o", 0),
        "open": ("o", 0), "f": ("f", 0), "force": ("f", 0), "dns": ("dns", 0), "gl": ("gl", 0),
    },
    "workspace": {"fr": ("fr", 2), "fileRule": ("fr", 2)},
    "currentUnit": {
        "l": ("linear", 1), "linear": ("linear", 1), "a": ("angle", 1), "angle": ("angle", 1),
        "t": ("time", 1), "time": ("time", 1), "f": ("f", 0), "fullName": ("f", 0),
        "ua": ("ua", 1), "updateAnimation": ("ua", 1),
    },
    "addAttr": {"m": ("m", 0), "multi": ("m", 0), "im": ("im", 1), "uac": ("uac", 0), "usedAsColor": ("uac", 0)},
}
#: The values Maya's ``currentUnit`` takes (its MEL reference; the time units are those of
#: MTime::Unit, named as ``currentUnit -q -t`` returns them). Anything else is an error in Maya
#: ("Invalid ... unit"), so the reader refuses it: ``7fps`` is not a rate Maya has.
LINEAR_UNITS = frozenset("mm millimeter cm centimeter m meter km kilometer in inch ft foot yd yard"
                         " mi mile".split())
ANGLE_UNITS = frozenset("deg degree rad radian".split())
TIME_UNITS = frozenset(
    "hour min sec millisec game film pal ntsc show palf ntscf".split()
    + [f"{n}fps" for n in (2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 40, 75, 80, 100, 120, 125, 150, 200,
                          240, 250, 300, 375, 400, 500, 600, 750, 1200, 1500, 2000, 3000, 6000)]
    # the rates Maya 2017 added (not multiples of a tick of 1/6000 s), and 90 and 119.88 fps
    # of later versions' MTime::Unit (k90FPS, k119_88FPS)
    + "23.976fps 29.97fps 29.97df 47.952fps 59.94fps 44100fps 48000fps 90fps 119.88fps".split())
_UNITS = {"linear": LINEAR_UNITS, "angle": ANGLE_UNITS, "time": TIME_UNITS}

# commands whose unknown flags are an error (the ones a converter writes and Maya's own output covers)
_STRICT_FLAGS = {"createNode", "setAttr", "connectAttr", "currentUnit"}


def _split_flags(cmd: str, toks: list[Token], start: int = 1, stop_at_first_positional: bool = False):
    """Generic flag/positional split. Returns (flags, positionals-as-Token, index-after)."""
    table = _FLAGS.get(cmd, {})
    flags: dict[str, Any] = {}
    pos: list[Token] = []
    i = start
    while i < len(toks):
        t = toks[i]
        if t.kind == "flag":
            if t.value in table:
                key, arity = table[t.value]
            elif cmd in _STRICT_FLAGS:
                raise MaSyntaxError(f"unknown {cmd} flag {t.text}", t.line)
            else:
                key = t.value
                arity = 1 if i + 1 < len(toks) and toks[i + 1].kind != "flag" else 0
            args = toks[i + 1 : i + 1 + arity]
            if len(args) != arity or any(a.kind in ("flag", "punct") for a in args):
                raise MaSyntaxError(f"{cmd} flag {t.text} needs {arity} argument(s)", t.line)
            val: Any = True if arity == 0 else (args[0].value if arity == 1 else tuple(a.value for a in args))
            if key in flags and cmd in ("workspace", "requires", "file"):
                prev = flags[key]
                flags[key] = (prev if isinstance(prev, list) else [prev]) + [val]
            else:
                flags[key] = val
            i += 1 + arity
            continue
        if t.kind == "punct":
            raise MaSyntaxError(f"unexpected {t.text!r} in {cmd}", t.line)
        pos.append(t)
        i += 1
        if stop_at_first_positional:
            break
    return flags, pos, i


def parse(text: str, *, require_header: bool = True) -> MaFile:
    """Parse .ma text into a :class:`MaFile`.  ``require_header``: text must start with ``//Maya`` (Maya's rule)."""
    if require_header and not text.startswith("//Maya"):
        # The likeliest mistake is an input given instead of its output: say so, rather
        # than send the user looking for a header in a file that is not a .ma at all.
        if text.lstrip("\ufeff \t\r\n").upper().startswith("*3DSMAX_ASCIIEXPORT"):
            raise MaSyntaxError("this is a 3ds Max ASCII export (.ase), not a Maya ASCII file:"
                                " convert it first (sceneconv convert FILE.ase), then check"
                                " the .ma", 1)
        raise MaSyntaxError("a .ma file must start with '//Maya'", 1)
    ma = MaFile()
    current: MaNode | None = None
    ambiguous: set[str] = set()

    def rekey(nd: MaNode, new_key: str) -> None:
        old = nd.key
        items = [(new_key if k == old else k, v) for k, v in ma.nodes.items()]
        ma.nodes.clear()
        ma.nodes.update(items)
        nd.key = new_key
        for other in ma.nodes.values():
            if other.parent == old:
                other.parent = new_key
            other.extra_parents = [new_key if p == old else p for p in other.extra_parents]

    def resolve(name: str, line: int) -> MaNode:
        try:
            n = ma.find(name)
        except MaError as e:
            raise MaError(f"line {line}: {e}") from None
        if n is None:
            raise MaError(f"line {line}: no node {name!r}")
        return n

    for toks in _statements(text):
        cmd = toks[0].value
        line = toks[0].line

        if cmd == "setAttr":
            flags: dict[str, Any] = {}
            i = 1
            table = _FLAGS["setAttr"]
            attr_tok: Token | None = None
            type_: str | None = None
            while i < len(toks):
                t = toks[i]
                if t.kind == "flag":
                    if t.value not in table:
                        raise MaSyntaxError(f"unknown setAttr flag {t.text}", t.line)
                    key, arity = table[t.value]
                    if arity:
                        if i + 1 >= len(toks) or toks[i + 1].kind not in ("num", "word", "str"):
                            raise MaSyntaxError(f"setAttr {t.text} needs an argument", t.line)
                        val = toks[i + 1].value
                    else:
                        val = True
                    if key == "type":
                        if toks[i + 1].kind != "str" and toks[i + 1].kind != "word":
                            raise MaSyntaxError("setAttr -type needs a type name", t.line)
                        type_ = val
                    else:
                        flags[key] = val
                    i += 1 + arity
                    continue
                if attr_tok is None:
                    if t.kind != "str":
                        raise MaSyntaxError(f"setAttr: expected the quoted attribute name, got {t.text!r}", t.line)
                    attr_tok = t
                    i += 1
                    continue
                break
            if attr_tok is None:
                raise MaSyntaxError("setAttr without an attribute", line)
            values = toks[i:]
            for v in values:
                if v.kind == "flag":
                    raise MaSyntaxError(f"unexpected flag {v.text} among setAttr values", v.line)
                if v.kind == "punct" and type_ != "attributeAlias":
                    raise MaSyntaxError(f"unexpected {v.text!r} among setAttr values", v.line)
            if any(v.kind == "word" and v.value not in _BOOLS for v in values) and type_ is None:
                bad = next(v for v in values if v.kind == "word" and v.value not in _BOOLS)
                raise MaSyntaxError(f"bare word {bad.text!r} in an untyped setAttr", bad.line)
            if any(v.kind == "str" for v in values) and type_ is None:
                raise MaSyntaxError("string value without -type", line)
            attr = attr_tok.value
            if attr.startswith("."):
                target = current
                if target is None:
                    raise MaSyntaxError(f"relative setAttr {attr!r} with no current node", line)
                akey = attr[1:]
            else:
                node_part, dot, akey = _split_plug(attr)
                if not dot:
                    raise MaSyntaxError(f"setAttr {attr!r}: not an attribute path", line)
                target = ma.find(node_part)
            if not akey:
                raise MaSyntaxError(f"setAttr {attr!r}: empty attribute name", line)
            sa = SetAttrCmd(flags, list(values), line, type_, akey)
            _check_setattr(sa)
            if target is None:
                ma.orphan_setattrs.append((attr, sa))
            else:
                target.attrs.setdefault(akey, []).append(sa)
            continue

        if cmd == "createNode":
            flags, pos, _ = _split_flags(cmd, toks)
            if len(pos) != 1 or pos[0].kind not in ("word", "str"):
                raise MaSyntaxError("createNode needs exactly one node type", line)
            ntype = pos[0].value
            name = flags.get("n")
            if name is None:  # Maya names it <type>1, <type>2, ... (approximated: first free)
                k = 1
                while f"{ntype}{k}" in ma.nodes:
                    k += 1
                name = f"{ntype}{k}"
                flags["auto_name"] = True
            if not isinstance(name, str) or not name or "|" in name or "." in name:
                raise MaSyntaxError(f"bad node name {name!r}", line)
            pnode = resolve(flags["p"], line) if "p" in flags else None
            nd = MaNode(type=ntype, name=name, parent=None, flags=flags, line=line)
            # key: the short name, or the DAG path when the short name is (or becomes) ambiguous
            if name in ma.nodes or name in ambiguous:
                if name in ma.nodes:
                    old = ma.nodes[name]
                    rekey(old, ma.path(old))
                ambiguous.add(name)
                nd.parent = pnode.key if pnode is not None else None
                nd.key = "__pending__"
                ma.nodes[nd.key] = nd
                newk = ma.path(nd)
                if newk in ma.nodes:
                    raise MaError(f"line {line}: duplicate node {newk!r}")
                del ma.nodes["__pending__"]
                nd.key = newk
            else:
                nd.key = name
                nd.parent = pnode.key if pnode is not None else None
            ma.nodes[nd.key] = nd
            current = None if flags.get("ss") else nd
            ma.commands.append(Command(cmd, flags, [ntype], line))
            continue

        flags, pos, _ = _split_flags(cmd, toks)
        args = [p.value for p in pos]
        ma.commands.append(Command(cmd, flags, args, line))

        if cmd == "requires":
            ma.requires.append(tuple(str(a) for a in args))
            ma.requires_flags.append(flags)
        elif cmd == "currentUnit":
            if args:
                raise MaSyntaxError("currentUnit takes flags only", line)
            for kind, known in _UNITS.items():
                if kind in flags and str(flags[kind]) not in known:
                    raise MaSyntaxError(f"Maya has no {kind} unit {flags[kind]!r} "
                                        f"(currentUnit -{kind[0]})", line)
            ma.units.update({k: v for k, v in flags.items() if k in _UNITS})
        elif cmd == "fileInfo":
            if len(args) != 2 or any(p.kind != "str" for p in pos):
                raise MaSyntaxError("fileInfo needs two strings", line)
            ma.file_info[args[0]] = args[1]
        elif cmd == "file":
            ma.files.append(ma.commands[-1])
        elif cmd == "rename":
            if "uid" in flags:
                if current is None:
                    raise MaSyntaxError("rename -uid with no current node", line)
                current.uid = flags["uid"]
            elif len(args) == 2:
                nd = resolve(args[0], line)
                if args[1] in ma.nodes:
                    raise MaError(f"line {line}: rename to existing name {args[1]!r}")
                rekey(nd, args[1])
                nd.name = args[1]
            elif len(args) == 1 and current is not None:
                rekey(current, args[0])
                current.name = args[0]
            else:
                raise MaSyntaxError("rename: unsupported form", line)
        elif cmd == "select":
            ma.selects.append((flags, [str(a) for a in args]))
            if flags.get("ne"):
                if len(args) != 1:
                    raise MaSyntaxError("select -ne needs one node", line)
                name = str(args[0])
                nd = ma.find(name)
                if nd is None:
                    bare = name.lstrip(":")
                    nd = MaNode(type=None, name=bare, key=bare, line=line)
                    ma.default_nodes[bare] = nd
                current = nd
            else:
                current = None
        elif cmd == "addAttr":
            if current is None:
                raise MaSyntaxError("addAttr with no current node", line)
            if args:
                raise MaSyntaxError("addAttr with object arguments is not supported", line)
            current.added_attrs.append(flags)
        elif cmd == "lockNode":
            if current is not None:
                current.locked = bool(flags.get("l", 1))
        elif cmd == "parent":
            if flags.get("w"):
                for a in args:
                    resolve(str(a), line).parent = None
                continue
            if len(args) < 2:
                raise MaSyntaxError("parent needs child(ren) and a parent", line)
            *kids, par = [str(a) for a in args]
            pnode = resolve(par, line)
            for k in kids:
                kn = resolve(k, line)
                if flags.get("add"):
                    kn.extra_parents.append(pnode.key)
                else:
                    kn.parent = pnode.key
        elif cmd in ("connectAttr", "disconnectAttr"):
            if len(args) != 2 or any(p.kind != "str" for p in pos):
                raise MaSyntaxError(f"{cmd} needs two quoted plugs", line)
            (ma.connections if cmd == "connectAttr" else ma.disconnections).append((args[0], args[1], flags))
        elif cmd == "relationship":
            if len(args) < 2:
                raise MaSyntaxError("relationship needs a kind and nodes", line)
            ma.relationships.append(tuple(str(a) for a in args))
        # instanceable, dataStructure, workspace: recorded in ma.commands only
    return ma


def decode(data: bytes) -> str:
    """The text of a file: UTF-8, falling back to cp1252/latin-1 for old Windows files."""
    for enc in ("utf-8", "cp1252"):
        try:
            return data.decode(enc)
        except UnicodeDecodeError:
            continue
    return data.decode("latin-1")


def parse_file(path: str | Path, *, require_header: bool = True) -> MaFile:
    """Read a file (see :func:`decode`) and :func:`parse` it."""
    return parse(decode(Path(path).read_bytes()), require_header=require_header)


def _split_plug(plug: str) -> tuple[str, str, str]:
    """``"|a|b.attr[0].x"`` → (``"|a|b"``, ``"."``, ``"attr[0].x"``)."""
    node, dot, attr = plug.partition(".")
    return node, dot, attr


_RANGE_END = re.compile(r"\[(\d+)(?::(\d+))?\]$")


def _check_setattr(sa: SetAttrCmd) -> None:
    """Count checks that do not need attribute tables."""
    m = _RANGE_END.search(sa.attr)
    vals = sa.values
    if m:
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) is not None else a
        if b < a:
            raise MaSyntaxError(f"bad range in {sa.attr!r}", sa.line)
        # note: -s is the element count of a (possibly sparse) multi, not an upper bound on indices
        # (Maya writes `setAttr -s 2 ".pt[4:5]"`), so it is not checked against the range here.
        count = b - a + 1
        if vals and (sa.type is None or sa.type in _NUMERIC_TYPES):
            if len(vals) % count:
                raise MaSyntaxError(f"{len(vals)} values do not divide over {count} elements of {sa.attr!r}", sa.line)
            if sa.type in _NUMERIC_TYPES and len(vals) != count * _NUMERIC_TYPES[sa.type]:
                raise MaSyntaxError(f"-type {sa.type}: {len(vals)} values for {count} elements", sa.line)
    elif vals and sa.type in _NUMERIC_TYPES and len(vals) != _NUMERIC_TYPES[sa.type]:
        raise MaSyntaxError(f"-type {sa.type} needs {_NUMERIC_TYPES[sa.type]} values, got {len(vals)}", sa.line)
    check_typed_value(sa)
    if sa.type == "polyFaces":
        faces = _parse_poly_faces_tokens(vals, sa.line)
        if m and len(faces) != count:
            raise MaSyntaxError(f"{sa.attr!r}: {len(faces)} faces for a range of {count}", sa.line)
        if "ch" in sa.flags:
            ch = sum(len(f.f) + sum(len(h) for h in f.h) for f in faces)
            if int(sa.flags["ch"]) != ch:
                raise MaSyntaxError(f"-ch {sa.flags['ch']} but the faces have {ch} edges", sa.line)

