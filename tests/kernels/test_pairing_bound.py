"""tools/pairing_bound.py: the most of a block that can pair, over every legal order.

The search is checked against brute force (every permutation) on small blocks, its order
against the dependences and the pairing model, and section #2's figures against what the
listing's own text says (its memory forms counted here by hand)."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from pentsim.kernels.article import TABLE1
from pentsim.masm import assemble, assemble_text
from tools import pairing_bound as pb

ROOT = Path(__file__).resolve().parents[2]
SECTION2 = ROOT / "asm" / "article" / "zbuf_part2.asm"

SMALL = """.586
.MMX
.MODEL FLAT
.DATA
a DQ 1
b DQ 2
.CODE
f PROC NEAR
; PMMX-BEGIN blk
{body}
; PMMX-END
        ret
f ENDP
END f
"""
BODIES = [
    # two MMX memory loads, their register-only users, an integer pair
    """        movq  mm0, a
        movq  mm1, b
        paddw mm0, mm1
        psrlw mm1, 2
        mov   eax, 1
        add   ebx, eax
        pxor  mm2, mm2""",
    # a shifter conflict, a store, a false dependence on MM1
    """        movq  mm1, mm0
        psrlq mm1, 8
        psllq mm0, 8
        movq  a, mm1
        movq  mm1, mm2
        paddd mm1, mm0
        inc   ecx""",
]


def _brute_force(block: pb.Block) -> int:
    """The most pairs of any order that keeps the dependences: every permutation, each
    split into slots greedily as the hardware does and also every other way (a pair needs
    two consecutive instructions that pair)."""
    best = 0
    for order in itertools.permutations(range(block.n)):
        place = {p: k for k, p in enumerate(order)}
        if any(place[i] > place[j] for j in range(block.n) for i in block.preds[j]):
            continue
        best = max(best, _most_pairs(order, block.pairs))
    return best


def _most_pairs(order: tuple[int, ...], pairs: frozenset[tuple[int, int]], k: int = 0) -> int:
    """The most disjoint consecutive pairs of `order` from position k on."""
    if k >= len(order) - 1:
        return 0
    alone = _most_pairs(order, pairs, k + 1)
    if (order[k], order[k + 1]) in pairs:
        return max(alone, 1 + _most_pairs(order, pairs, k + 2))
    return alone


@pytest.mark.parametrize("rename", [False, True])
@pytest.mark.parametrize("body", BODIES)
def test_the_search_finds_what_brute_force_finds(body, rename):
    block = pb.block(assemble_text(SMALL.format(body=body)), "blk", rename)
    bound = pb.best_pairing(block)
    assert bound.pairs == _brute_force(block)


def test_the_order_is_legal_and_pairs_as_claimed():
    block = pb.block(assemble(SECTION2), "zbuf_section2")
    bound = pb.best_pairing(block)
    place = {p: k for k, p in enumerate(bound.order)}
    assert sorted(bound.order) == list(range(block.n))
    assert all(place[i] < place[j] for j in range(block.n) for i in block.preds[j])
    assert pb.PairOracle(block.instrs, pb.Options()).paired(bound.order) == 2 * bound.pairs


def test_section2_bounds():
    """27 instructions (the article's section #2 as printed). Counted by hand from the
    listing: 13 MMX forms touch memory (MOVQ low_z, high_z, [ESI]; PANDN [EDI], [ESI]; the
    two stores; MOVQ/PADDD/MOVQ of z_inc, high_z, low_z twice), 10 are register-only
    (2 PSRAD, PACKSSDW, PCMPGTW, 2 MOVQ MM3,MM2, 2 PAND, 2 POR), 4 are integer (PUSH,
    MOV, ADD, POP). So at most 10 register-only ones pair with memory ones and the 4
    integer ones pair among themselves: 24 of 27, 88.89 %, with no dependence at all."""
    program = assemble(SECTION2)
    block = pb.block(program, "zbuf_section2")
    assert block.n == 27
    assert pb.counting_bound(block) == (13, 10, 24)
    assert pb.best_pairing(block).pairs == 6  # 12 of 27: 44.44 %, as written
    assert pb.best_pairing(pb.block(program, "zbuf_section2", rename=True)).pairs == 7
    article = TABLE1["Z-buffering integration, part II"].pairing_pct
    assert article > 100 * 24 / 27  # beyond what any order of these 27 could pair


def test_the_tool_prints_and_refuses_a_missing_region(capsys):
    assert pb.main([str(SECTION2), "--region", "zbuf_section2"]) == 0
    out = capsys.readouterr().out
    assert "most pairs over every legal order: 6 (12 of 27" in out and "88.89 %" in out
    assert pb.main([str(SECTION2), "--region", "nowhere"]) == 2
    assert "no region 'nowhere'" in capsys.readouterr().err
