"""``sceneconv check``: real Maya files pass, sceneconv's output passes strictly, hostile or
broken files are refused at their line, and ``convert --check`` writes nothing that fails."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.core.convert import convert_file
from sceneconv.core.mel import quote
from sceneconv.maya import parse
from sceneconv.maya.attrs import load_table
from sceneconv.maya.check import check_file, check_text
from support.corpus import CORPUS
from test_injection import PAYLOADS

MA_CORPUS = CORPUS.parent / "ma"
DATA = Path(__file__).parent / "data"
SAMPLE = Path(__file__).parents[1] / "src" / "sceneconv" / "samples" / "sample_scene.ase"
HEAD = "//Maya ASCII 2018 scene\nrequires maya \"2018\";\n"


def _ma_corpus() -> list[Path]:
    if not MA_CORPUS.is_dir():
        pytest.skip(f"Maya corpus not found: {MA_CORPUS} (expected ../shared/corpus next to the project)")
    return sorted(MA_CORPUS.rglob("*.ma"))


def test_the_attribute_table_is_package_data() -> None:
    assert resources.files("sceneconv.maya").joinpath("maya_attrs.json").is_file()
    table = load_table()
    mesh = table.node_type("mesh")
    assert mesh is not None and mesh.attrs["vt"].long == "vrts"
    assert mesh.attrs["v"].long == "visibility"  # inherited from dagNode
    assert table.default_nodes["lambert1"] == "lambert"


def test_every_real_maya_file_is_accepted() -> None:
    files = _ma_corpus()
    assert len(files) >= 15
    for f in files:
        result = check_file(f)
        assert result.ok, [str(p) for p in result.errors]


def test_sceneconv_output_passes_the_strict_check(tmp_path: Path) -> None:
    sources = [SAMPLE, *sorted((DATA / "golden").glob("*.ase")),
               *sorted((DATA / "lights_cameras").glob("*.ase"))]
    for src in sources:
        out = tmp_path / (src.stem + ".ma")
        convert_file(src, out)
        result = check_file(out, strict=True)
        assert result.ok and not result.problems, [str(p) for p in result.problems]
    z = tmp_path / "z.ma"
    convert_file(SAMPLE, z, options={"up_axis": "z"})  # the up-axis script node
    assert check_file(z, strict=True).ok


def _problems(text: str, strict: bool = False) -> list[tuple[int, str, str]]:
    return [(p.line, p.severity, p.message) for p in check_text(HEAD + text, "t.ma", strict=strict).problems]


def test_problems_are_found_at_their_lines() -> None:
    got = _problems('createNode transform -n "a";\n'          # 3
                    'setAttr ".tq" 1;\n'                     # 4 unknown attribute
                    'setAttr ".t" 1 2;\n'                    # 5 count
                    'setAttr ".v" -type "string" "x";\n'     # 6 type
                    'setAttr ".t[0]" 1 2 3;\n'               # 7 index on a non-multi
                    'createNode mesh -n "m" -p "a";\n'       # 8
                    'setAttr -s 2 ".vt[0:1]" 0 0 1 1;\n'     # 9 2 values for a float3
                    'setAttr ".fc[0]" 1 2 3;\n'              # 10 polyFaces without -type
                    'connectAttr "a.t" "b.t";\n'             # 11 missing node
                    'connectAttr "a.msg" "m.nosuch";\n'      # 12 missing attribute
                    'createNode fooBar -n "f";\n'            # 13 unknown type: a doubt
                    'relationship "link" ":lightLinker1" "nosuch.message" ":defaultLightSet.message";\n')
    lines = {line: (sev, msg) for line, sev, msg in got}
    assert sorted(lines) == [4, 5, 6, 7, 9, 10, 11, 12, 13, 14]
    assert lines[4] == ("error", "setAttr a.tq: transform has no attribute 'tq'")
    assert "takes 3 per element" in lines[5][1] and "string" in lines[6][1]
    assert "not a multi" in lines[7][1] and ".vt[0:1]: 4 values, expected 6" in lines[9][1]
    assert "needs -type \"polyFaces\"" in lines[10][1] and "no node 'b'" in lines[11][1]
    assert "nosuch" in lines[12][1]
    assert lines[13][0] == "warning"
    assert lines[14] == ("error", "relationship 'nosuch.message': no node 'nosuch' in the file")
    # a range whose values do not divide over its elements stops the reader at that line
    assert _problems('createNode mesh -n "m";\nsetAttr ".vt[0:1]" 0 0 0 1 1;\n')[0][:2] == (4, "error")
    strict = {line: sev for line, sev, _ in _problems('createNode fooBar -n "f";\n', strict=True)}
    assert strict == {3: "error"}


def test_what_maya_allows_is_accepted() -> None:
    ok = ('createNode transform -n "a";\n'
          'setAttr ".translate" -type "double3" 1 2 3;\n'     # long name, -type
          'setAttr ".tx" 4;\n'                                 # a compound's child alone
          'addAttr -ci true -sn "w0" -ln "myWeight" -at "double";\n'
          'setAttr ".w0" 1;\n'                                 # a user attribute
          'createNode mesh -n "m" -p "a";\n'
          'setAttr -s 2 ".vt[0:1]" 0 0 0 1 1 1;\n'
          'setAttr ".iog[0].og[1].gcl" -type "componentList" 1 "f[0]";\n'
          'connectAttr "a.msg" ":defaultLightSet.dsm" -na;\n'  # a default node
          'connectAttr "m.iog" ":initialShadingGroup.dsm" -na;\n')
    assert _problems(ok) == []


@pytest.mark.parametrize("payload", PAYLOADS)
def test_hostile_strings_written_without_quoting_never_pass(payload: str) -> None:
    """A string pasted in raw either is refused, or stays a string: whatever is accepted
    reads back as the two statements written, the payload inside the one string."""
    text = HEAD + f'fileInfo "x" "{payload}";\n'
    result = check_text(text, "t.ma")
    if result.ok:
        ma = parse(text)
        assert [c.name for c in ma.commands] == ["requires", "fileInfo"] and list(ma.file_info) == ["x"]
    if payload in ('";system("id");//', 'quote"inside', "new\nline", "back\\slash\\"):
        assert not result.ok  # these break out of the string (or leave it open)
    quoted = HEAD + f'fileInfo "x" {quote(payload)};\n'
    assert check_text(quoted, "t.ma", strict=True).ok


@pytest.mark.parametrize("statement", [
    'python("import os; os.system(\'id\')");', 'system("rm -rf /");', 'eval "print 1";',
    '`ls -l`;', '$x = 1;', 'setAttr ".x" -type "string" "a";system("id");//";',
    'print "x";', 'setAttr ".t" nan 0 0;', 'fileInfo "a" "b\nc";'])
def test_mel_outside_the_subset_is_refused(statement: str) -> None:
    result = check_text(HEAD + 'createNode transform -n "a";\n' + statement + "\n", "t.ma")
    assert not result.ok and result.errors[0].line == 4, statement


def test_a_script_node_with_its_own_mel_is_a_doubt_and_strictly_an_error() -> None:
    text = ('createNode script -n "sceneConfigurationScriptNode";\n'
            'setAttr ".b" -type "string" "python(\\"import os\\")";\n')
    assert [(l, s) for l, s, _ in _problems(text)] == [(3, "warning")]
    assert [(l, s) for l, s, _ in _problems(text, strict=True)] == [(3, "error")]
    fixed = ('createNode script -n "sceneConfigurationScriptNode";\n'
             'setAttr ".b" -type "string" "playbackOptions -min 0 -max 10 -ast 0 -aet 10 ";\n')
    assert _problems(fixed, strict=True) == []


def test_cli_exit_codes_and_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = tmp_path / "good.ma"
    convert_file(SAMPLE, good)
    bad = tmp_path / "bad.ma"
    bad.write_text(HEAD + 'createNode transform -n "a";\nsetAttr ".tq" 1;\n')
    assert main(["check", str(good)]) == 0
    assert main(["check", str(good), str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:4: error: setAttr a.tq" in err
    assert main(["check", str(tmp_path / "missing.ma")]) == 2
    capsys.readouterr()
    assert main(["check", "--json", str(bad)]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["command"] == "check" and doc["exit_code"] == 1
    assert doc["files"][0]["problems"][0]["line"] == 4


def test_convert_check_writes_no_output_that_fails(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "s.ma"
    assert main(["convert", str(SAMPLE), "-o", str(out), "--check"]) == 0
    assert check_file(out, strict=True).ok
    out.write_text("// old output\n")
    code = main(["convert", str(SAMPLE), "-o", str(out), "--check",
                 "--plugins-dir", str(DATA / "check")])
    assert code == 1
    assert out.read_text() == "// old output\n"  # the failed output did not replace it
    assert "fails sceneconv check" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.ma"]  # no temporary left
    # without --check the same plugin's output is written
    assert main(["convert", str(SAMPLE), "-o", str(out), "--plugins-dir", str(DATA / "check")]) == 0


@pytest.mark.parametrize("statement, message", [
    ('setAttr -s 2 ".vt[0:1]" 0 0 0 1 nan 1;', "not numbers"),
    ('setAttr -s 2 ".vt[0:1]" 0 0 0 1 `ls` 1;', "not numbers"),
    ('setAttr -s 2 ".ed[0:1]" 0 1 0 1 2.5 0;', "not integers"),
    ('setAttr -s 2 ".vt[0:1]" 0 0 0 1 1e999 1;', "non-finite"),
    ('setAttr -s 2 ".vt[0:1]" 0 0 0 1 1e 1;', "not numbers"),
    ('setAttr -s 2 ".uvst[0].uvsp[0:1]" -type "float3" 0 0 1 1;', "float2"),
    ('setAttr -s 1 ".fc[0:0]" f 3 0 1 2;', 'needs -type "polyFaces"'),
    ('setAttr -s 1 -ch 4 ".fc[0:0]" -type "polyFaces" f 3 0 1 2;', "-ch 4 but the faces have 3"),
    ('setAttr -s 2 ".fc[0:1]" -type "polyFaces" f 3 0 1 2;', "1 faces for a range of 2"),
    ('setAttr -s 1 ".fc[0:0]" -type "polyFaces" f 3 0 1 mu;', "a keyword among the integers"),
    ('setAttr -s 1 ".fc[0:0]" -type "polyFaces" mu 0 3 0 1 2;', "before the first 'f'"),
    ('setAttr -s 1 ".fc[0:0]" -type "polyFaces" f 3 0 1 2 zz 1 2;', "neither a keyword nor an integer"),
    ('setAttr -s 1 ".fc[0:0]" -type "polyFaces" f 3 0 1 2 5 1 2;', "expected a keyword"),
    ('setAttr -s 1 ".fc[0:0]" -type "polyFaces" f;', "cut short"),
])
def test_bulk_arrays_are_held_to_the_readers_rules(statement: str, message: str) -> None:
    """Big mesh arrays are checked apart from the reader (numpy speed), by the same rules."""
    text = ('createNode transform -n "t";\ncreateNode mesh -n "m" -p "t";\n'  # 3, 4
            '\tsetAttr -s 3 ".vt[0:2]"\n\t\t0 0 0\n\t\t1 0 0\n\t\t0 1 0;\n'      # 5-8, valid
            + statement + "\n"                                                    # 9
            'setAttr ".nosuch" 1;\n')                                             # 10
    got = _problems(text)
    assert [(line, sev) for line, sev, _ in got] == [(9, "error"), (10, "error")], got
    assert message in got[0][2]


# Every time unit Maya's currentUnit takes (its MEL reference, and MTime::Unit for 90 and
# 119.88 fps), written out here rather than taken from the reader so that a unit dropped
# from the reader fails.
MAYA_TIME_UNITS = (
    "hour min sec millisec game film pal ntsc show palf ntscf "
    "2fps 3fps 4fps 5fps 6fps 8fps 10fps 12fps 16fps 20fps 40fps 75fps 80fps 100fps 120fps "
    "125fps 150fps 200fps 240fps 250fps 300fps 375fps 400fps 500fps 600fps 750fps 1200fps "
    "1500fps 2000fps 3000fps 6000fps "
    "23.976fps 29.97fps 29.97df 47.952fps 59.94fps 44100fps 48000fps 90fps 119.88fps").split()

# a file as sceneconv writes one: the units, then a keyed channel whose key times are frames
# of that unit
UNIT_TEMPLATE = HEAD + (
    "currentUnit -l centimeter -a degree -t {unit};\n"                     # 3
    'createNode transform -n "box";\n'
    'createNode animCurveTL -n "box_translateX";\n'
    '\tsetAttr -s 2 ".ktv[0:1]"  1 0 24 10;\n'
    'connectAttr "box_translateX.o" "box.tx";\n')


@pytest.mark.parametrize("unit", MAYA_TIME_UNITS)
def test_every_time_unit_maya_takes_passes(unit: str) -> None:
    result = check_text(UNIT_TEMPLATE.format(unit=unit), "t.ma", strict=True)
    assert result.ok, [str(p) for p in result.problems]
    assert parse(UNIT_TEMPLATE.format(unit=unit)).units["time"] == unit


@pytest.mark.parametrize("unit", ["7fps", "0fps", "24fps.", "2.5fps", "23.98fps", "30df",
                                  "filmx", "29.97", "fps", '"7fps"'])
def test_a_time_unit_maya_does_not_have_is_reported(unit: str) -> None:
    got = [(p.line, p.severity) for p in check_text(UNIT_TEMPLATE.format(unit=unit), "t.ma").problems]
    assert got == [(3, "error")]
    (problem,) = check_text(UNIT_TEMPLATE.format(unit=unit), "t.ma").problems
    if unit in ("7fps", "0fps", "2.5fps", "23.98fps", "30df", "filmx", '"7fps"'):
        assert "Maya has no time unit" in problem.message


@pytest.mark.parametrize("flag, value, ok", [
    ("-l", "mm", True), ("-l", "inch", True), ("-l", "mile", True), ("-l", "parsec", False),
    ("-a", "rad", True), ("-a", "radian", True), ("-a", "grad", False),
])
def test_linear_and_angle_units_are_maya_s(flag: str, value: str, ok: bool) -> None:
    text = HEAD + f"currentUnit {flag} {value};\n"
    assert check_text(text, "t.ma", strict=True).ok is ok


def test_every_unit_the_converter_writes_passes_check(tmp_path: Path) -> None:
    from sceneconv.plugins.scene import TIME_UNITS

    assert set(TIME_UNITS.values()) <= set(MAYA_TIME_UNITS)
    # a real conversion at 20 fps: convert --check writes it (it used to stop at '20fps')
    src = tmp_path / "s20.ase"
    src.write_text(SAMPLE.read_text().replace("*SCENE_FRAMESPEED 30", "*SCENE_FRAMESPEED 20"))
    out = tmp_path / "s20.ma"
    assert main(["convert", str(src), "-o", str(out), "--check"]) == 0
    assert "currentUnit -l centimeter -a degree -t 20fps;" in out.read_text()
    assert check_file(out, strict=True).ok


def test_checking_an_ase_file_says_to_convert_it_first(capsys) -> None:
    assert main(["check", str(SAMPLE)]) == 1
    err = capsys.readouterr().err
    assert f"{SAMPLE}:1: error: this is a 3ds Max ASCII export (.ase)" in err
    assert "convert it first" in err and "//Maya" not in err
    # (any other text still gets Maya's rule)
    assert "must start with '//Maya'" in check_text("createNode transform;\n", "x.ma").problems[0].message


def test_check_json_starts_with_the_header_every_document_has(tmp_path, capsys) -> None:
    from sceneconv.jsonout import header

    out = tmp_path / "s.ma"
    convert_file(SAMPLE, out)
    assert main(["check", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {k: doc[k] for k in ("schema", "format", "sceneconv", "command")} == header("check")
    assert list(doc)[:4] == ["schema", "format", "sceneconv", "command"]
