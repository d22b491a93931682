"""The writer: MEL quoting, Maya names, section order, refusal of unsafe names and paths."""

from __future__ import annotations

import numpy as np
import pytest
from sceneconv.maya import iter_strings, parse

from sceneconv.core import mel
from sceneconv.core.writer import MaWriter, NodeBlock


@pytest.mark.parametrize(
    "text",
    ['plain', 'a "quoted" word', "back\\slash", "line\nbreak", "tab\there", 'end\\', '";system("x");"',
     "ctrl\x01char", "$var `cmd` // /* {} ;", "Schlüsselbein"],
)
def test_quote_round_trips_through_a_mel_string_literal(text: str) -> None:
    literal = mel.quote(text)
    decoded = [s for _, s in iter_strings(f"fileInfo {literal} {literal};")]
    expected = text.replace("\x01", "?")  # control characters other than \n \t \r become ?
    assert decoded == [expected, expected]


@pytest.mark.parametrize(
    ("ase_name", "maya_name"),
    [("Box01", "Box01"), ("Bip01 L Thigh", "Bip01_L_Thigh"), ("01 - Default", "_01___Default"),
     ("", "_"), ('a"b;c', "a_b_c"), ("Camera01.Target", "Camera01_Target"), ("ü", "_")],
)
def test_sanitize_makes_legal_maya_names(ase_name: str, maya_name: str) -> None:
    assert mel.sanitize(ase_name) == maya_name
    assert mel.NODE_NAME.match(mel.sanitize(ase_name))


def test_name_registry_keeps_names_unique_and_off_maya_defaults() -> None:
    names = mel.NameRegistry()
    assert [names.claim(n) for n in ("Box", "Box", "Box 1", "persp", "lambert1")] == [
        "Box", "Box_1", "Box_1_1", "persp_1", "lambert1_1"]


@pytest.mark.parametrize("bad", ['a"b', "a;b", "a b", "1abc", "a.b", ""])
def test_writer_refuses_illegal_node_names(bad: str) -> None:
    with pytest.raises(ValueError):
        MaWriter("x").create_node("transform", bad)


@pytest.mark.parametrize("bad", ['.t";system("rm");//', ".t .r", ".t\n"])
def test_writer_refuses_illegal_attribute_paths(bad: str) -> None:
    node = MaWriter("x").create_node("transform", "a")
    with pytest.raises(ValueError):
        node.set(bad, 1)


def test_writer_refuses_non_finite_numbers() -> None:
    node = MaWriter("x").create_node("transform", "a")
    with pytest.raises(ValueError):
        node.set(".tx", float("nan"))
    with pytest.raises(ValueError):
        node.set_array(".vt", np.array([[0.0, np.inf, 0.0]]))


def test_sections_come_in_maya_order_and_parents_precede_children() -> None:
    w = MaWriter("order")
    w.connect("child.t", "other.t")
    w.select_default(":time1").set(".o", 1)
    w.create_node("transform", "child", parent="root", dag=True)
    w.create_node("lambert", "mat")
    w.create_node("transform", "root", dag=True)
    w.file_info("k", "v")
    w.units(time="ntsc")
    text = w.render()
    order = [text.index(s) for s in ("//Maya ASCII", 'requires maya "2018"', "currentUnit",
                                     'fileInfo "k"', '-n "root"', '-n "child"', '-n "mat"',
                                     "select -ne :time1", "connectAttr", "// End of order.ma")]
    assert order == sorted(order)
    ma = parse(text)
    assert ma.node("child").parent == "root"
    assert ma.units["time"] == "ntsc"


def test_set_array_writes_every_element_once_in_index_order() -> None:
    w = MaWriter("arr")
    pts = np.arange(12, dtype=float).reshape(4, 3) / 3
    w.create_node("mesh", "m", parent="t").set_array(".vt", pts)
    w.create_node("transform", "t", dag=True)
    node = parse(w.render()).node("m")
    np.testing.assert_allclose(node.array("vt", width=3), pts, rtol=1e-9)


def test_atomic_write_gives_the_file_normal_permissions(tmp_path) -> None:
    import os

    from sceneconv.core.atomic import write_atomic

    target = tmp_path / "out.ma"
    write_atomic(target, "//Maya ASCII 2018 scene\n")
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask
    target.chmod(0o640)
    write_atomic(target, "//Maya ASCII 2018 scene\n")  # an existing file keeps its mode
    assert target.stat().st_mode & 0o777 == 0o640


def test_a_long_output_name_gets_a_short_temporary_file(tmp_path) -> None:
    """The temporary file's name does not grow with the target's: a 250-character name
    (most file systems allow 255) is written, and nothing else is left in the folder."""
    import os

    from sceneconv.core.atomic import _TEMPORARY, remove_stale_temporaries, write_atomic

    target = tmp_path / ("n" * 247 + ".ma")
    seen: list[str] = []
    write_atomic(target, "//Maya ASCII 2018 scene\n", verify=lambda tmp: seen.append(tmp.name))
    assert target.read_text() == "//Maya ASCII 2018 scene\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]
    (name,) = seen
    assert len(name) < 40 and _TEMPORARY.fullmatch(name) and str(os.getpid()) in name
    # this process's own temporary file is kept by the clean-up, a dead one's removed
    (tmp_path / name).write_text("being written")
    assert remove_stale_temporaries(tmp_path) == []


def test_a_failed_verify_leaves_the_target_and_no_temporary_file(tmp_path) -> None:
    from sceneconv.core.atomic import write_atomic

    target = tmp_path / "out.ma"
    target.write_text("old")

    def refuse(tmp) -> None:
        raise ValueError("no")

    with pytest.raises(ValueError):
        write_atomic(target, "new", verify=refuse)
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ma"]


@pytest.mark.parametrize("rows", [
    [[0.0, -0.0, 1.0], [-5.0, 123456789.0, 9999999999.0]],  # integers print plain, -0 as 0
    [[0.1, -2.5e-7, 1e-320], [3.14159265358979, -1e9 - 0.5, 7.0]],
    [[1.5e10, 12345678901.0, -2.0**40], [1e14, 0.25, -1e15]],  # beyond the one-call range
])
def test_set_each_writes_what_set_writes_row_by_row(rows: list[list[float]]) -> None:
    w = MaWriter("x")
    one = [w.create_node("transform", f"a{i}") for i in range(len(rows))]
    many = [w.create_node("transform", f"b{i}") for i in range(len(rows))]
    for block, row in zip(one, rows):
        block.set(".t", *row, type="double3")
    NodeBlock.set_each(many, ".t", np.array(rows), type="double3")
    assert [b.lines for b in many] == [b.lines for b in one]


@pytest.mark.parametrize("values", [
    [0.0, -0.0, 1.0, -5, 123456789.0, 9999999999.0, 7],  # integers plain, -0 as 0
    [0.1, -2.5e-7, 1e-320, 3.14159265358979, -1e9 - 0.5, np.float64(-0.0)],
    [1.5e10, 12345678901.0, -2.0**40, 1e14, 0.25, -1e15, 10**30],  # beyond the one-call range
    [True, 0.5, 1],  # a boolean is written yes/no
    [-0.0, 0.1] * 40 + [3],  # a skin's weight list: the numpy-checked path
    [0.1] * 80 + [1e12],
])
def test_set_of_many_numbers_writes_what_formatting_each_value_writes(values: list) -> None:
    w = MaWriter("x")
    block = w.create_node("skinCluster", "sc")
    block.set(".wl[0:9].w", *values)
    expected = " ".join(mel.boolean(v) if isinstance(v, bool) else mel.number(v) for v in values)
    assert block.lines == [f'\tsetAttr ".wl[0:9].w" {expected};']


def test_bulk_curve_calls_write_what_one_call_per_curve_writes() -> None:
    """create_each + set_array_each + connect_each: the text of create_node, set_array and
    connect for each node, in the same order (tables of several key counts and widths, a
    -0, an empty one, one too big to batch, a repeated connection)."""
    rng = np.random.default_rng(3)
    tables = [np.stack([np.arange(n) * 2.0, rng.normal(size=n) * 100], 1) for n in (3, 1, 7, 3)]
    tables[0][1, 1] = -0.0
    whole = np.stack([np.arange(80) - 40.0, rng.normal(size=80)], 1)  # frames: looked up
    whole[40, 0] = -0.0
    tables.append(whole)
    tables += [np.zeros((0, 2)), rng.normal(size=(3000, 2)), np.arange(9.0).reshape(3, 3)]
    types = ["animCurveTL", "animCurveTA", "animCurveTU"] * 2 + ["animCurveTL"] * 2
    names = [f"c{i}" for i in range(len(tables))]
    plugs = [f"n{i // 2}.tx" for i in range(len(tables))]
    one, many = MaWriter("x"), MaWriter("x")
    for t, name, table, plug in zip(types, names, tables, plugs):
        one.create_node(t, name).set(".tan", 2).set_array(".ktv", table)
        one.connect(f"{name}.o", plug)
    one.connect("c0.o", "n0.tx")
    blocks = many.create_each(types, names)
    for block in blocks:
        block.set(".tan", 2)
    NodeBlock.set_array_each(blocks, ".ktv", tables)
    many.connect_each([f"{n}.o" for n in names] + ["c0.o"], plugs + ["n0.tx"])
    with pytest.raises(ValueError):
        many.create_each(["animCurveTL"], ["c1"])  # created twice
    with pytest.raises(ValueError):
        many.create_each(["animCurveTL"], ['x";system("y'])
    assert many.render() == one.render()


def test_set_array_each_reports_non_finite_values_like_set_array() -> None:
    problems: list[str] = []
    w = MaWriter("x", problem=lambda message, at=None: problems.append(message))
    blocks = w.create_each(["animCurveTL"] * 2, ["a", "b"])
    NodeBlock.set_array_each(blocks, ".ktv", [np.array([[0.0, np.inf]]), np.array([[1.0, 2.0]])])
    assert [str(line) for b in blocks for line in b.lines] == [
        '\tsetAttr -s 1 ".ktv[0:0]"\n\t\t0 0;', '\tsetAttr -s 1 ".ktv[0:0]"\n\t\t1 2;']
    assert len(problems) == 1 and "a.ktv" in problems[0]


def test_set_each_reports_non_finite_values_like_set() -> None:
    problems: list[str] = []
    w = MaWriter("x", problem=lambda message, at=None: problems.append(message))
    blocks = [w.create_node("transform", "a"), w.create_node("transform", "b")]
    NodeBlock.set_each(blocks, ".t", np.array([[1.0, np.nan, 2.0], [0.5, 0.5, 0.5]]),
                       type="double3")
    assert blocks[0].lines == ['\tsetAttr ".t" -type "double3" 1 0 2;']
    assert blocks[1].lines == ['\tsetAttr ".t" -type "double3" 0.5 0.5 0.5;']
    assert len(problems) == 1 and "a.t" in problems[0]


def _small_tables(seed: int, count: int) -> list[list[tuple[str, np.ndarray, bool]]]:
    """Per shape: points (any floats), normals and UVs (4-decimal), edges (integers); a
    NaN in one shape's points."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        n = int(rng.integers(1, 30))
        points = rng.normal(size=(n, 3)) * 100
        if i == count // 3:
            points[0, 1] = np.nan
        out.append([(".vt", points, False),
                    (".n", np.round(rng.uniform(-1, 1, size=(2 * n, 3)), 4), False),
                    (".uvst[0].uvsp", np.round(rng.uniform(0, 3, size=(n, 2)), 4), False),
                    (".ed", rng.integers(0, 5000, size=(n, 3)), True)])
    return out


def test_small_tables_formatted_together_read_as_each_formatted_alone() -> None:
    """Hundreds of small shapes (their small tables stacked for formatting, few-decimal
    ones apart from the others): each table's text is what formatting it alone gives,
    and the NaN is reported once, for its shape."""
    shapes = _small_tables(5, 300)
    problems: list[str] = []
    w = MaWriter("many", problem=lambda message, at=None: problems.append(str(message)))
    w.create_node("transform", "t", dag=True)
    blocks = [w.create_node("mesh", f"s{i}", parent="t") for i in range(len(shapes))]
    for block, tables in zip(blocks, shapes):
        for attr, values, integer in tables:
            block.set_array(attr, values, integer=integer)
    text = w.render()
    assert len(problems) == 1 and f"s{len(shapes) // 3}.vt" in problems[0]
    bodies = text.split("createNode mesh -n ")[1:]
    assert len(bodies) == len(shapes)
    for i, (tables, body) in enumerate(zip(shapes, bodies)):
        expected = [f'"s{i}" -p "t";']
        for attr, values, integer in tables:
            clean = np.where(np.isfinite(values), values, 0.0) if not integer else values
            n = len(values)
            expected.append(f'\tsetAttr -s {n} "{attr}[0:{n - 1}]"\n\t\t'
                            f"{mel.table(clean, integer=integer)};")
        assert body.split("\n// End")[0].rstrip("\n") == "\n".join(expected), i


def test_a_read_only_target_is_left_alone_unless_asked(tmp_path) -> None:
    """A Perforce file not checked out is read-only: Windows refuses to replace it, POSIX
    would replace it silently. Everywhere alike: refused, named, nothing left behind; with
    replace_read_only it is replaced and stays read-only."""
    import stat

    from sceneconv.core.atomic import ReadOnlyTarget, write_atomic

    target = tmp_path / "out.ma"
    target.write_text("checked in")
    target.chmod(0o444)
    with pytest.raises(ReadOnlyTarget, match="read-only") as info:
        write_atomic(target, "new")
    assert info.value.filename == str(target)
    assert target.read_text() == "checked in"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ma"]
    write_atomic(target, "new", replace_read_only=True)
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o444
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ma"]
