"""A problem repeated within one list or object is reported once, with its count and the
first position; 3ds Max's C-runtime spellings of NaN and infinity are named as such."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sceneconv.cli import main
from sceneconv.core.blocks import not_a_number

#: A UV list 128 of whose 144 rows have '-1.#IND' (as a broken unwrap exports them).
UV_IND = Path(__file__).parent / "data" / "uv" / "uv_ind.ase"


def test_a_nan_on_every_row_of_a_uv_list_is_one_warning_with_its_count(tmp_path, capsys):
    code = main(["convert", str(UV_IND), "-o", str(tmp_path / "a.ma")])
    err = capsys.readouterr().err
    assert code == 0
    rows = [ln for ln in err.splitlines() if "list.row-unreadable" in ln]
    assert len(rows) == 1, err
    assert f"{UV_IND}:416:4: *MESH_TVERT: '-1.#IND' is NaN" in rows[0]
    assert "(128 times, the first here)" in rows[0]

    main(["convert", str(UV_IND), "-o", str(tmp_path / "b.ma"), "--json"])
    doc = json.loads(capsys.readouterr().out)
    (p,) = [p for p in doc["files"][0]["problems"] if p["code"] == "list.row-unreadable"]
    assert (p["line"], p["col"], p["count"]) == (416, 4, 128)
    assert "count" not in doc["files"][0]["problems"][1]  # (a single problem: no key)
    assert doc["summary"]["problems"] == 128 + 4  # every time a problem was reported
    assert (tmp_path / "a.ma").read_text().replace("a.ma", "") == \
        (tmp_path / "b.ma").read_text().replace("b.ma", "")


def test_the_same_message_in_two_objects_stays_two_problems(tmp_path, capsys):
    text = UV_IND.read_text()
    start = text.index("*GEOMOBJECT")
    obj = text[start:]
    two = text + obj.replace('"Plane01"', '"Plane02"')
    src = tmp_path / "two.ase"
    src.write_text(two)
    main(["convert", str(src), "-o", str(tmp_path / "two.ma"), "--json"])
    problems = json.loads(capsys.readouterr().out)["files"][0]["problems"]
    rows = [p for p in problems if p["code"] == "list.row-unreadable"]
    assert [p["count"] for p in rows] == [128, 128] and rows[0]["line"] < rows[1]["line"]


@pytest.mark.parametrize("word, what", [
    ("1.#IND", "NaN"), ("-1.#IND", "NaN"), ("1.#QNAN", "NaN"), ("-1.#IND00", "NaN"),
    ("1.#INF", "infinity"), ("-1.#INF", "minus infinity")])
def test_the_c_runtime_spellings_are_named(word, what):
    assert not_a_number(word) == (
        f"{word!r} is {what} (as 3ds Max's C runtime prints it), not a usable number")


def test_other_words_are_just_not_numbers():
    assert not_a_number("abc") == "'abc' is not a number"
    assert not_a_number("1.#INFINITE") == "'1.#INFINITE' is not a number"
