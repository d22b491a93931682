"""``convert_file(..., progress=)``: the bytes read of one file, for a progress bar.

The callback gets increasing byte counts, from 0 to the file's size, a bounded number of
times (about every 1 %), and the output does not change by a byte.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from support.corpus import corpus

from sceneconv.core import reader
from sceneconv.core.convert import convert_file
from sceneconv.core.reader import ReadPosition, read_blocks

#: 74 top-level blocks (a skinned character: 2.3 MB).
MANY_BLOCKS = "kgca/fbx/newMan.ASE"


def _convert(src: Path, dst: Path) -> list[tuple[int, int]]:
    calls: list[tuple[int, int]] = []
    convert_file(src, dst, progress=lambda done, total: calls.append((done, total)))
    return calls


def _assert_a_progress(calls: list[tuple[int, int]], size: int) -> None:
    assert calls[0] == (0, size)
    assert calls[-1] == (size, size)
    done = [d for d, _ in calls]
    assert done == sorted(set(done)), "byte counts must strictly increase"
    assert all(t == size for _, t in calls)
    # bounded: one call per 1 % at most, plus the first and the last
    assert 10 <= len(calls) <= 102


@pytest.mark.parametrize("chunk", [reader.READ_CHUNK_CHARS, 50_000],
                         ids=["one-chunk", "many-chunks"])
def test_progress_counts_up_to_the_file_size(tmp_path: Path, chunk: int,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    # Small reads: many chunks, and segments placed between their two byte offsets.
    monkeypatch.setattr(reader, "READ_CHUNK_CHARS", chunk)
    src = corpus(MANY_BLOCKS)
    calls = _convert(src, tmp_path / "out.ma")
    _assert_a_progress(calls, src.stat().st_size)


def test_the_callback_changes_no_output_byte(tmp_path: Path) -> None:
    src = corpus(MANY_BLOCKS)
    convert_file(src, tmp_path / "plain" / "out.ma")
    _convert(src, tmp_path / "tracked" / "out.ma")
    assert (tmp_path / "plain" / "out.ma").read_bytes() == (
        tmp_path / "tracked" / "out.ma").read_bytes()


@pytest.mark.parametrize("encoding,newline", [("utf-8", "\r\n"), ("utf-16", "\n")],
                         ids=["crlf", "utf-16"])
def test_the_reader_position_follows_bytes_not_characters(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, encoding: str, newline: str) -> None:
    """Each block's count is past the byte where the block starts, and the last is the
    size, whatever the file's bytes per character."""
    monkeypatch.setattr(reader, "READ_CHUNK_CHARS", 50_000)
    text = corpus(MANY_BLOCKS).read_text()
    src = tmp_path / "variant.ase"
    src.write_bytes(text.replace("\n", newline).encode(encoding))
    raw = src.read_bytes()
    # the byte offset of each line's start (after a BOM: utf-16 writes one)
    bom = len("".encode(encoding))
    unit = "utf-16-le" if encoding == "utf-16" else encoding
    line_starts = []
    offset = bom
    for line in text.split("\n"):
        line_starts.append(offset)
        offset += len((line + newline).encode(unit))
    position = ReadPosition()
    seen = []
    for block in read_blocks(src, position=position):
        assert position.bytes >= line_starts[block.line - 1]
        seen.append(position.bytes)
    assert seen == sorted(seen) and len(set(seen)) > 10
    assert position.bytes == len(raw)
