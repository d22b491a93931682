"""The ASE reader: encodings, header check, exporter variants, located errors, streaming."""

from __future__ import annotations

import io

import numpy as np
import pytest

import sceneconv
from sceneconv.core.errors import InputError, NotAseError
from sceneconv.core.reader import read_blocks, read_stream

TRI = ('*3DSMAX_ASCIIEXPORT 200\n*GEOMOBJECT {\n\t*NODE_NAME "t"\n\t*MESH {\n'
       '\t\t*MESH_NUMVERTEX 3\n\t\t*MESH_NUMFACES 1\n\t\t*MESH_VERTEX_LIST {\n'
       '\t\t\t*MESH_VERTEX 2 0 1 0\n\t\t\t*MESH_VERTEX 0 0 0 0\n\t\t\t*MESH_VERTEX 1 1 0 0\n'
       '\t\t}\n\t\t*MESH_FACE_LIST {\n\t\t\t*MESH_FACE 0: A: 0 B: 1 C: 2 AB: 1 BC: 1 CA: 1'
       '\t*MESH_SMOOTHING \t*MESH_MTLID 0\n\t\t}\n\t}\n}\n')


def _points(path):
    ctx = sceneconv.read_scene(path)
    return ctx.scene.nodes[0].mesh.points


@pytest.mark.parametrize("encoding,bom", [("utf-8", b""), ("utf-8", b"\xef\xbb\xbf"),
                                          ("utf-16-le", b"\xff\xfe"), ("utf-16-be", b"\xfe\xff")])
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_encodings_and_line_ends(tmp_path, encoding, bom, newline):
    src = tmp_path / "t.ase"
    src.write_bytes(bom + TRI.replace("\n", newline).encode(encoding))
    # the leading index is authoritative: rows arrive as 2, 0, 1
    np.testing.assert_allclose(_points(src), [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


@pytest.mark.parametrize("data", [b"ASEF\x00\x01\x00\x00", b"", b"hello world\n",
                                  b"\x89PNG\r\n\x1a\n"])
def test_refuses_files_that_are_not_max_exports(tmp_path, data):
    src = tmp_path / "x.ase"
    src.write_bytes(data)
    with pytest.raises(NotAseError) as err:
        list(read_blocks(src))
    assert str(err.value).startswith(f"{src}:")


def test_count_mismatch_is_reported_with_a_location(tmp_path):
    src = tmp_path / "t.ase"
    src.write_text(TRI.replace("MESH_NUMVERTEX 3", "MESH_NUMVERTEX 4"))
    ctx = sceneconv.read_scene(src)
    assert any(p.line > 0 and "4" in p.message for p in ctx.report.problems), ctx.report.problems


def test_bad_number_error_carries_path_line_col(tmp_path):
    src = tmp_path / "t.ase"
    src.write_text('*3DSMAX_ASCIIEXPORT 200\n*HELPEROBJECT {\n\t*NODE_NAME "h"\n\t*NODE_TM {\n'
                   '\t\t*TM_ROW0 1 0 zero\n\t}\n}\n')
    with pytest.raises(InputError) as err:
        sceneconv.read_scene(src)
    assert err.value.path == str(src) and err.value.line == 5 and err.value.col >= 1


def test_blocks_are_yielded_one_at_a_time():
    """The first top-level block arrives before the reader has seen the rest of the input."""
    class Stream(io.StringIO):
        reads = 0

        def read(self, n=-1):
            Stream.reads += 1
            return super().read(min(n, 64) if n and n > 0 else 64)

    body = "*3DSMAX_ASCIIEXPORT 200\n" + "".join(
        f'*HELPEROBJECT {{\n\t*NODE_NAME "h{i}"\n}}\n' for i in range(200))
    stream = Stream(body)
    blocks = read_stream(stream, "mem.ase")
    first = next(blocks)
    assert first.keyword == "3DSMAX_ASCIIEXPORT"
    assert stream.tell() < len(body)
    assert sum(1 for b in blocks if b.keyword == "HELPEROBJECT") == 200
