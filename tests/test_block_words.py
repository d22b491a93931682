"""Block.words() and numbers(): the argument tokens as the ASE grammar has them (a quoted
string is one token without its quotes)."""

from __future__ import annotations

import pytest

from sceneconv.core.blocks import Block
from sceneconv.core.errors import AseSyntaxError


def _block(args: str) -> Block:
    return Block("MESH_BONE_NAME", args, 7, 3, "x.ase")


@pytest.mark.parametrize("args, words", [
    ('0 "Bip01 L Thigh"', ["0", "Bip01 L Thigh"]),
    (' "a b" 3 x', ["a b", "3", "x"]),
    ('"" 2', ["", "2"]),
    ('"unterminated name', ["unterminated name"]),
    ("1.0\t2,5  -0", ["1.0", "2,5", "-0"]),
])
def test_a_quoted_argument_is_one_word_without_its_quotes(args: str, words: list[str]) -> None:
    assert _block(args).words() == words


def test_a_word_that_is_no_number_is_named_with_its_position() -> None:
    with pytest.raises(AseSyntaxError) as caught:
        _block('1 "Bip01" 3').numbers(3)
    assert "'Bip01' is not a number" in str(caught.value)
    assert "x.ase:7:3" in str(caught.value)
