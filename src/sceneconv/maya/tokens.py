"""Tokens and statements of the Maya ASCII command subset sceneconv reads.

What is accepted (and nothing else): ``//`` and ``/* */`` comments; double-quoted strings with the
escapes ``\\\\ \\" \\n \\t \\r``; statements ending with ``;``; ``( "a" + "b" )`` string
concatenation; the commands of :data:`ALLOWED_COMMANDS`. Anything else (``python(...)``,
``system(...)``, ``eval``, a backtick, ``$var``, ``nan``/``inf``) raises :class:`MaSyntaxError`
with the line number: a ``.ma`` file is executed by Maya, so MEL outside the subset is refused.
"""

from __future__ import annotations

import math
import re
from typing import Any, Iterator, NamedTuple

ALLOWED_COMMANDS = frozenset(
    """requires currentUnit fileInfo file createNode setAttr addAttr rename select parent connectAttr
    disconnectAttr relationship lockNode instanceable dataStructure workspace""".split()
)


class MaSyntaxError(ValueError):
    """The text is not in the accepted .ma subset."""

    def __init__(self, message: str, line: int | None = None):
        self.line = line
        super().__init__(f"line {line}: {message}" if line is not None else message)


class MaError(ValueError):
    """The text parses, but the data is inconsistent (bad index, open face loop, ...)."""


# --------------------------------------------------------------------------------------------
# Tokenizer
# --------------------------------------------------------------------------------------------


class Token(NamedTuple):
    kind: str  # "num" | "str" | "word" | "flag" | "punct"
    value: Any  # int/float for num, decoded text for str, text otherwise
    line: int
    text: str  # source text (for num/word/flag/punct); decoded text for str


_NUM_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_FLAG_RE = re.compile(r"-[A-Za-z][A-Za-z0-9_]*")
# bare words: commands, yes/no, polyFaces keywords, Index_Data, :defaultNode, |dag|path, ns:name
_WORD_RE = re.compile(r"[A-Za-z_:|][A-Za-z0-9_:|]*")
# a word that starts with digits: Maya's time units written as rates (``currentUnit -t 20fps``,
# ``23.976fps``, ``29.97df``). Only their shape here; which rates exist is the reader's check
# (parse.TIME_UNITS), so that ``7fps`` is reported as no time unit rather than as stray text.
_RATE_RE = re.compile(r"\d+(?:\.\d+)?(?:fps|df)")
_ESCAPES = {"\\": "\\", '"': '"', "n": "\n", "t": "\t", "r": "\r"}
_BAD_WORDS = re.compile(r"(?i)^(nan|inf|infinity|1\.#inf|1\.#ind|1\.#qnan)$")
_DELIMS = set(" \t\r\n;(){},+\"/")


_D = r"(?=[ \t\r\n;(){},+\"/]|\Z)"
_MASTER = re.compile(
    r"(?P<nl>\n)|(?P<ws>[ \t\r\f\v]+)|(?P<lc>//[^\n]*)|(?P<bc>/\*.*?\*/)"
    r'|(?P<str>"(?:[^"\\\n]|\\[\\"ntr])*")|(?P<punct>[;(){},+])'
    r"|(?P<num>" + _NUM_RE.pattern + ")" + _D
    + r"|(?P<rate>" + _RATE_RE.pattern + ")" + _D
    + r"|(?P<flag>" + _FLAG_RE.pattern + ")" + _D
    + r"|(?P<word>" + _WORD_RE.pattern + ")" + _D,
    re.S,
)
_UNESCAPE = re.compile(r"\\(.)")


def tokenize(text: str) -> Iterator[Token]:
    """Yield tokens; raise :class:`MaSyntaxError` on anything outside the subset.

    Fast path: one master regex.  Anything it cannot match is re-scanned by the character-level
    tokenizer, which raises the precise error.
    """
    pos, n, line = 0, len(text), 1
    match = _MASTER.match
    while pos < n:
        m = match(text, pos)
        if m is None:
            # precise diagnosis (raises); the slow scanner restarts at this position
            for _ in _tokenize_slow(text, pos, line):
                pass
            raise MaSyntaxError("unexpected text", line)  # pragma: no cover
        kind = m.lastgroup
        s = m.group()
        pos = m.end()
        if kind == "nl":
            line += 1
        elif kind in ("ws", "lc"):
            pass
        elif kind == "bc":
            line += s.count("\n")
        elif kind == "str":
            v = _UNESCAPE.sub(lambda mm: _ESCAPES[mm.group(1)], s[1:-1]) if "\\" in s else s[1:-1]
            yield Token("str", v, line, v)
        elif kind == "num":
            if "." in s or "e" in s or "E" in s:
                fv = float(s)
                if not math.isfinite(fv):
                    raise MaSyntaxError(f"non-finite number {s!r}", line)
                yield Token("num", fv, line, s)
            else:
                yield Token("num", int(s), line, s)
        elif kind == "flag":
            yield Token("flag", s[1:], line, s)
        elif kind == "rate":
            yield Token("word", s, line, s)
        elif kind == "word":
            if _BAD_WORDS.match(s):
                raise MaSyntaxError(f"non-finite value {s!r}", line)
            yield Token("word", s, line, s)
        else:
            yield Token("punct", s, line, s)


def _tokenize_slow(text: str, i: int = 0, line: int = 1) -> Iterator[Token]:
    n = len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
            continue
        if c in " \t\r\f\v":
            i += 1
            continue
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                raise MaSyntaxError("unterminated block comment", line)
            line += text.count("\n", i, j)
            i = j + 2
            continue
        if c == '"':
            start_line = line
            j = i + 1
            buf: list[str] = []
            while True:
                if j >= n:
                    raise MaSyntaxError("unterminated string", start_line)
                d = text[j]
                if d == '"':
                    break
                if d == "\n":
                    raise MaSyntaxError("raw newline inside a string (write \\n)", line)
                if d == "\\":
                    if j + 1 >= n:
                        raise MaSyntaxError("unterminated string", start_line)
                    e = text[j + 1]
                    if e not in _ESCAPES:
                        raise MaSyntaxError(f"unknown escape \\{e} in string", line)
                    buf.append(_ESCAPES[e])
                    j += 2
                    continue
                buf.append(d)
                j += 1
            s = "".join(buf)
            yield Token("str", s, start_line, s)
            i = j + 1
            continue
        if c in ";(){},+":
            yield Token("punct", c, line, c)
            i += 1
            continue
        if c == "`":
            raise MaSyntaxError("backtick (command substitution) is not allowed", line)
        if c == "$":
            raise MaSyntaxError("MEL variables ($...) are not allowed", line)
        m = _NUM_RE.match(text, i)
        if m and (m.end() >= n or text[m.end()] in _DELIMS):
            s = m.group()
            v: Any
            if re.fullmatch(r"[+-]?\d+", s):
                v = int(s)
            else:
                v = float(s)
                if not math.isfinite(v):
                    raise MaSyntaxError(f"non-finite number {s!r}", line)
            yield Token("num", v, line, s)
            i = m.end()
            continue
        m = _RATE_RE.match(text, i)
        if m and (m.end() >= n or text[m.end()] in _DELIMS):
            yield Token("word", m.group(), line, m.group())
            i = m.end()
            continue
        m = _FLAG_RE.match(text, i)
        if m and (m.end() >= n or text[m.end()] in _DELIMS):
            yield Token("flag", m.group()[1:], line, m.group())
            i = m.end()
            continue
        m = _WORD_RE.match(text, i)
        if m and (m.end() >= n or text[m.end()] in _DELIMS):
            s = m.group()
            if _BAD_WORDS.match(s):
                raise MaSyntaxError(f"non-finite value {s!r}", line)
            yield Token("word", s, line, s)
            i = m.end()
            continue
        j = i
        while j < n and text[j] not in _DELIMS:
            j += 1
        raise MaSyntaxError(f"unexpected text {text[i:max(j, i + 1)]!r}", line)


def iter_strings(text: str) -> Iterator[tuple[int, str]]:
    """Every string literal of ``text`` as ``(line, decoded value)`` (each piece of a ``+`` concatenation separately)."""
    for tok in tokenize(text):
        if tok.kind == "str":
            yield tok.line, tok.value


def _statements(text: str) -> Iterator[list[Token]]:
    """Split tokens into statements; fold ``( "a" + "b" )`` into one string token."""
    cur: list[Token] = []
    toks = tokenize(text)
    for tok in toks:
        if tok.kind == "punct" and tok.value == ";":
            if not cur:
                continue  # an empty statement ";" is harmless in MEL
            yield cur
            cur = []
            continue
        if tok.kind == "punct" and tok.value == "(":
            if not cur:
                raise MaSyntaxError("statement starts with '('", tok.line)
            parts: list[str] = []
            expect_str = True
            for t2 in toks:
                if expect_str:
                    if t2.kind != "str":
                        raise MaSyntaxError("only string concatenation is allowed inside ( )", t2.line)
                    parts.append(t2.value)
                    expect_str = False
                elif t2.kind == "punct" and t2.value == "+":
                    expect_str = True
                elif t2.kind == "punct" and t2.value == ")":
                    break
                else:
                    raise MaSyntaxError("expected '+' or ')' in string concatenation", t2.line)
            else:
                raise MaSyntaxError("unterminated '('", tok.line)
            s = "".join(parts)
            cur.append(Token("str", s, tok.line, s))
            continue
        if tok.kind == "punct" and tok.value in ")+":
            raise MaSyntaxError(f"unexpected {tok.value!r}", tok.line)
        if not cur:
            if tok.kind != "word":
                raise MaSyntaxError(f"statement starts with {tok.kind} {tok.text!r}", tok.line)
            if tok.value not in ALLOWED_COMMANDS:
                raise MaSyntaxError(f"command {tok.value!r} is not allowed in .ma", tok.line)
        cur.append(tok)
    if cur:
        raise MaSyntaxError(f"statement {cur[0].value!r} is not terminated by ';'", cur[0].line)

