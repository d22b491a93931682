"""Every problem has a stable code: each built-in call site gives one, docs/problems.md
lists exactly those, --json carries them and --strict --ignore CODE lets them through."""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path

from sceneconv.cli import main
from support.corpus import CORPUS

SRC = Path(__file__).resolve().parents[1] / "src" / "sceneconv"
DOC = Path(__file__).resolve().parents[1] / "docs" / "problems.md"
DATA = Path(__file__).parent / "data"
CHANNEL_GAP = DATA / "materials" / "channel_gap.ase"  # one uv.duplicate-channel problem


def _calls() -> list[tuple[str, int, str | None]]:
    """(file, line, code) of every problem reported in the source: ``ctx.problem(...)``,
    a sink called ``problem``/``_problem``, ``coded(message, code)``, and every
    ``ctx.unconvertible(..., code=...)`` (its own table in problems.md)."""
    found = []
    for f in sorted(SRC.rglob("*.py")):
        if f.parent.name == "maya":  # sceneconv check's findings in a .ma, not ASE problems
            continue
        tree = ast.parse(f.read_text())
        for n in ast.walk(tree):
            if not isinstance(n, ast.Call):
                continue
            name = n.func.attr if isinstance(n.func, ast.Attribute) else getattr(n.func, "id", "")
            if name == "coded":
                found.append((f.name, n.lineno, ast.literal_eval(n.args[1])))
            elif name == "unconvertible":  # ctx.unconvertible(child, reason, code=...)
                kw = {k.arg: k.value for k in n.keywords}
                code = kw["code"].value if isinstance(kw.get("code"), ast.Constant) else None
                if code is not None:  # (else a helper's relay: its calls are below)
                    found.append((f.name, n.lineno, code))
            elif name == "lost" and len(n.args) == 3 and isinstance(n.args[2], ast.Constant):
                found.append((f.name, n.lineno, n.args[2].value))  # lost(kw, reason, code)
            elif name in ("problem", "_problem") and n.args:
                kw = {k.arg: k.value for k in n.keywords}
                first = n.args[0]
                if "code" in kw and isinstance(kw["code"], ast.Constant):
                    found.append((f.name, n.lineno, kw["code"].value))
                elif not (isinstance(first, ast.Call) and getattr(first.func, "id", "") == "coded"):
                    found.append((f.name, n.lineno, None))  # a relay of a coded message?
    return found


def test_every_problem_in_the_source_has_a_documented_code():
    documented = set(re.findall(r"^\| `([a-z]+\.[a-z0-9-]+)` \|", DOC.read_text(), re.M))
    codes = set()
    for file, line, code in _calls():
        if code is None:
            # only the relays that pass on a message already coded are allowed no code
            assert file in {"context.py", "nodeblock.py"}, f"{file}:{line}: no code="
            continue
        assert re.fullmatch(r"[a-z]+\.[a-z0-9-]+", code), (file, line, code)
        codes.add(code)
    from sceneconv.core import errors

    codes |= {"input.error", errors.NotAseError.code, errors.AseSyntaxError.code,
              "plugin.error", "output.os-error"}
    assert codes == documented, (codes - documented, documented - codes)


def test_the_ignore_table_is_the_documented_problem_codes():
    """sceneconv.core.codes.PROBLEM_CODES (what --ignore accepts) is the "Problems" table
    of problems.md, and every code the source reports there is in it."""
    from sceneconv.core.codes import PROBLEM_CODES

    text = DOC.read_text()
    table = text[text.index("## Problems: repaired"):text.index("## Unconvertible")]
    assert PROBLEM_CODES == set(re.findall(r"^\| `([a-z]+\.[a-z0-9-]+)` \|", table, re.M))


def test_ignore_hides_the_code_from_the_log_but_not_from_json(tmp_path, capsys):
    for extra in ((), ("--strict",)):
        out = tmp_path / f"log{len(extra)}.ma"
        code = main(["convert", str(CHANNEL_GAP), "-o", str(out), "--ignore",
                     "uv.duplicate-channel", *extra])
        assert code == 0 and "uv.duplicate-channel" not in capsys.readouterr().err
    code = main(["convert", str(CHANNEL_GAP), "-o", str(tmp_path / "j.ma"), "--json",
                 "--ignore", "uv.duplicate-channel"])
    problems = json.loads(capsys.readouterr().out)["files"][0]["problems"]
    assert [(p["code"], p.get("ignored")) for p in problems] == [("uv.duplicate-channel", True)]
    main(["convert", str(CHANNEL_GAP), "-o", str(tmp_path / "k.ma")])
    assert "uv.duplicate-channel" in capsys.readouterr().err  # (shown without --ignore)


def test_an_unknown_ignore_code_is_a_usage_error_listing_the_codes(tmp_path, capsys):
    out = tmp_path / "x.ma"
    code = main(["convert", str(CHANNEL_GAP), "-o", str(out), "--ignore", "uv.w-droped"])
    err = capsys.readouterr().err
    assert code == 2 and not out.exists()
    assert "'uv.w-droped' (did you mean 'uv.w-dropped'?)" in err
    assert "uv.duplicate-channel" in err and "skin.no-weight" in err  # the list


def test_a_code_of_a_plugin_not_built_in_may_be_ignored(tmp_path, capsys):
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    (plugins / "studio_tags.py").write_text("")  # (a plugin with no hooks at all)
    code = main(["convert", str(CHANNEL_GAP), "-o", str(tmp_path / "x.ma"), "--plugins-dir",
                 str(plugins), "--ignore", "studio_tags.odd-tag"])
    assert code == 0, capsys.readouterr().err


def _convert(out, capsys, *extra):
    code = main(["convert", str(CHANNEL_GAP), "-o", str(out), "--json", *extra])
    return code, json.loads(capsys.readouterr().out)["files"][0]


def test_json_carries_the_code_and_strict_ignore_lets_it_through(tmp_path, capsys):
    code, f = _convert(tmp_path / "plain.ma", capsys)
    assert code == 0 and [p["code"] for p in f["problems"]] == ["uv.duplicate-channel"]
    code, f = _convert(tmp_path / "strict.ma", capsys, "--strict")
    assert code == 1 and f["status"] == "failed" and f["error"]["code"] == "uv.duplicate-channel"
    assert not (tmp_path / "strict.ma").exists()
    code, f = _convert(tmp_path / "ignored.ma", capsys, "--strict", "--ignore",
                       "uv.duplicate-channel")
    assert code == 0 and f["status"] == "converted"
    ignored, plain = ((tmp_path / n).read_text().replace(n, "") for n in ("ignored.ma", "plain.ma"))
    assert ignored == plain  # the same output (but for its own file name)
    assert [p["code"] for p in f["problems"]] == ["uv.duplicate-channel"]  # still reported


def test_a_plugin_problem_without_code_gets_plugin_and_function(tmp_path):
    from sceneconv.core.context import ConvertContext, Options
    from sceneconv.core.report import ConversionReport, Position

    ctx = ConvertContext("x.ase", Options(), ConversionReport("x.ase"))
    ctx.plugin = "studio_tags"

    def check_tags() -> None:
        ctx.problem("odd tag", Position(3, 1))

    check_tags()
    assert ctx.report.problems[0].code == "studio_tags.check_tags"


def test_ignoring_the_corpus_strict_failures_by_code(tmp_path, capsys):
    """On the corpus, each strict failure goes away when its code is ignored."""
    if not CORPUS.is_dir():
        import pytest

        pytest.skip(f"ASE corpus not found at {CORPUS}")
    main(["convert", str(CORPUS), "--out-dir", str(tmp_path / "a"), "--strict", "--json", "-q"])
    failed = [f for f in json.loads(capsys.readouterr().out)["files"] if f["status"] == "failed"]
    codes = {f["error"]["code"] for f in failed}
    assert failed and "uv.w-dropped" in codes
    # A file stops at its first strict problem: ignoring that code may reveal its next one.
    for attempt in range(10):
        code = main(["convert", str(CORPUS), "--out-dir", str(tmp_path / f"b{attempt}"),
                     "--strict", "-q", "--json", "--ignore", ",".join(sorted(codes))])
        doc = json.loads(capsys.readouterr().out)
        failed = [f for f in doc["files"] if f["status"] == "failed"]
        if not failed:
            break
        assert not {f["error"]["code"] for f in failed} & codes  # an ignored code never fails
        codes |= {f["error"]["code"] for f in failed}
    assert code == 0
    assert doc["summary"]["failed"] == 0 and doc["summary"]["converted"] == len(doc["files"])
