"""Property tests: the robustness contract holds for generated and mutated input.

CI's share of the fuzzing (a few thousand examples, derandomized so CI is stable); the
long run (100 000+ inputs) is ``fuzz/fuzz_convert.py``, see fuzz/README.md and
docs/robustness.md. The oracle is support/robust.py: convert() returns a strict .ma or
raises a located InputError, nothing else, within a time limit.
"""

from __future__ import annotations

import random
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sceneconv
from sceneconv.core import facelist, numeric
from sceneconv.core.blocks import Block
from sceneconv.core.dispatch import reader_grammar
from sceneconv.core.errors import AseSyntaxError
from sceneconv.core.mel import quote
from sceneconv.core.reader import parse_segment
from sceneconv.core.report import Located
from support.ase_fuzz import HOSTILE, KEYWORDS, NUMBERS, gen_scene, mutate_bytes, mutate_text
from support.rig_fuzz import PERTURBATIONS, gen_rig, number_spans, perturb_number
from sceneconv.maya import iter_strings
from support.robust import run_contract

DATA = Path(__file__).resolve().parent / "data" / "invalid"
BASE = (DATA / "valid_base.ase").read_bytes()
SEEDS = [p.read_bytes() for p in sorted(DATA.glob("*.ase"))]
PM = sceneconv.make_plugin_manager()
GRAMMAR = reader_grammar(PM.handler_registry())  # the built-ins' bulk lists and object keywords

def fast(n: int) -> settings:
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _work() -> Path:
    return Path(tempfile.mkdtemp(prefix="sceneconv-fuzz-"))


WORK = _work()


def _check(data: bytes, **options: object) -> None:
    run_contract(data, WORK, pm=PM, options=dict(options) or None, timeout=30)


@fast(500)
@given(st.randoms(use_true_random=False), st.booleans(), st.sampled_from(["linear", "cubic"]))
def test_generated_scenes(rnd: random.Random, strict: bool, curves: str) -> None:
    _check(gen_scene(rnd), strict=strict, curves=curves)


@fast(400)
@given(st.randoms(use_true_random=False), st.sampled_from(range(len(SEEDS))))
def test_mutated_case_files(rnd: random.Random, which: int) -> None:
    seed = SEEDS[which]
    if rnd.random() < 0.5:
        _check(mutate_bytes(rnd, seed))
    else:
        _check(mutate_text(rnd, seed.decode("utf-8", "replace")).encode("utf-8", "surrogatepass"))


_edit = st.tuples(st.integers(0, len(BASE)), st.integers(0, 40),
                  st.one_of(st.binary(max_size=24),
                            st.sampled_from(KEYWORDS + NUMBERS + ["{", "}", '"']).map(str.encode)))


@fast(400)
@given(st.lists(_edit, min_size=1, max_size=5))
def test_spliced_base_file(edits: list[tuple[int, int, bytes]]) -> None:
    data = bytearray(BASE)
    for pos, cut, insert in edits:
        data[pos : pos + cut] = insert
    _check(bytes(data))


_ase_text = st.lists(
    st.sampled_from(list(' \t\n\r{}"*:,.-+0123456789eE_ABCMESHVRTXLIN\x00\xa0\x1c')
                    + KEYWORDS + NUMBERS + HOSTILE),
    max_size=200).map("".join)


@fast(1500)
@given(_ase_text)
def test_reader_only_raises_located_syntax_errors(text: str) -> None:
    problems: list[tuple[str, int, int]] = []
    try:
        blocks = parse_segment(text, 1, "t.ase",
                               lambda m, at: problems.append((m, at.line, at.col)), GRAMMAR)
    except AseSyntaxError as exc:
        assert exc.line >= 1 and exc.col >= 1
        return
    lines = text.count("\n") + 1
    assert all(1 <= ln <= lines and c >= 1 for _, ln, c in problems)
    stack = list(blocks)
    while stack:  # every block located inside the text
        b = stack.pop()
        assert 1 <= b.line <= lines
        stack.extend(b.children or ())


_row_body = st.lists(st.one_of(st.sampled_from(["*MESH_VERTEX", "*MESH_FACE", "*MESH_TVERT",
                                                "A:", "B:", "C:", "*MESH_MTLID", "\n", "\n"]),
                               st.sampled_from(NUMBERS), st.integers(-5, 10).map(str)),
                     max_size=80).map(" ".join)


@fast(600)
@given(_row_body, st.one_of(st.none(), st.integers(-3, 10**13)))
def test_numeric_lists_never_raise_and_stay_small(body: str, declared: int | None) -> None:
    def problem(message: str, at: Located | None) -> None:
        assert isinstance(message, str) and at is not None and at.line >= 0 and at.col >= 0

    block = Block("MESH_VERTEX_LIST", "", 3, 1, "t.ase", children=[], raw=body, raw_line=3)
    table = numeric.rows(block, "MESH_VERTEX", 4, problem)
    values, present = numeric.by_index(table, declared, "vertex", block, problem)
    assert len(values) == len(present) <= numeric.max_index_for(len(table))
    assert np.isfinite(numeric.finite_or_zero(values, "v", block, problem)).all()
    fblock = Block("MESH_FACE_LIST", "", 3, 1, "t.ase", children=[], raw=body, raw_line=3)
    faces = facelist.faces(fblock, problem)
    assert len(faces.index) == len(faces.abc) == len(faces.mtlid) == len(faces.smoothing)


@fast(500)
@given(st.text())
def test_quote_round_trips(text: str) -> None:
    strings = [v for _, v in iter_strings(f"fileInfo \"k\" {quote(text)};\n")]
    assert len(strings) == 2
    value = strings[1]
    assert len(value) == len(text)
    for a, b in zip(text, value):
        assert a == b or b == "?"


# -- rigs: the skeleton, skin, shape, animation and mesh-animation paths ---------------------
@fast(120)
@given(st.randoms(use_true_random=False))
def test_generated_rigs_convert_cleanly(rnd: random.Random) -> None:
    """An undamaged rig converts with no problem at all: the perturbation tests below then
    damage rigs the plugins really read through."""
    out = run_contract(gen_rig(rnd).encode(), WORK, pm=PM, timeout=30)
    assert out.ok and not out.report.problems, out.report.problems  # type: ignore[attr-defined]


@fast(250)
@given(st.randoms(use_true_random=False), st.sampled_from(PERTURBATIONS),
       st.integers(1, 2), st.booleans())
def test_rigs_with_one_number_perturbed(rnd: random.Random, value: str, times: int,
                                        strict: bool) -> None:
    text = gen_rig(rnd)
    for _ in range(times):
        text = perturb_number(rnd, text, value)
    _check(text.encode(), strict=strict)


@fast(100)
@given(st.randoms(use_true_random=False))
def test_mutated_rigs(rnd: random.Random) -> None:
    _check(mutate_text(rnd, gen_rig(rnd)).encode("utf-8", "surrogatepass"))


@pytest.mark.parametrize("value", ["1e11", "1e308", "-1.#IND", "0"])
def test_a_bone_node_tm_entry_perturbed_converts_or_fails_located(value: str) -> None:
    """The issue's case: one entry of a bone's NODE_TM set to 1e11 (or overflowing, NaN,
    zero) under an animated chain, every entry of every bone's NODE_TM rows."""
    rnd = random.Random(3)
    text = gen_rig(rnd)
    while "Bone0" not in text or "TM_ANIMATION" not in text:
        text = gen_rig(rnd)
    spans = [s for s in number_spans(text)
             if text.rfind("*TM_ROW", 0, s[0]) > text.rfind("\n", 0, s[0])]
    assert spans
    for start, end in spans:
        _check((text[:start] + value + text[end:]).encode())
