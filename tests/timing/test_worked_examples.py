"""Published worked examples with the clocks their authors state, as regions timed --warm.

Each example is a listing in tests/data/worked/ (the sequence as its source prints it, inside
`; PMMX-BEGIN name` / `; PMMX-END`), with a harness that cannot pair with the region's first
or last instruction (a CLD, which never pairs, right before and after) and sets up registers
and data as the example assumes (data cached: a line that is only written is read first,
since the Pentium does not allocate on a write miss). Sources: Agner Fog's Pentium manual
(A00 sections), Abrash's Graphics Programming Black Book (GPBB chapters), Intel's VTune
Pentium help (VT); docs/timing-rules.md says what each rule is and where it comes from.

Expected values are the clocks the sources state, never the model's output. Loops are
measured per iteration by differencing two trip counts, which removes the harness, the
prologue and the final (mispredicted) exit. Examples marked P5 run on the P54C; P5/PMMX ones
on both CPUs; PMMX ones on the P55C. Examples the model cannot be asked about, or parts of
them, are listed in OUT_OF_SCOPE with the reason.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

from pentsim.masm import assemble
from pentsim.report.data import Summary, summaries
from pentsim.timing import Options, Timeline, time_call

DATA = Path(__file__).resolve().parents[1] / "data" / "worked"
BOTH = ("p55c", "p54c")
P5 = ("p54c",)
PMMX = ("p55c",)


@dataclass(frozen=True)
class Example:
    """One stated number of one published example.

    `clocks`: the region's clocks (per iteration when `trips` is given: the memory symbol
    holding the trip count and two counts; `per` trips make one stated iteration).
    `starts`: stated issue clock of each of the region's instructions, relative to the first.
    """

    key: str
    file: str
    region: str
    cpus: tuple[str, ...]
    clocks: float | None = None
    trips: tuple[str, int, int] | None = None
    per: int = 1
    starts: tuple[int, ...] | None = None
    source: str = ""


EXAMPLES = [
    Example("W1", "w01_same_dword.asm", "w01", BOTH, 3, source="A00 §10.2"),
    Example("W5 RMW pair", "w05_rmw_pair.asm", "w05_rmw", BOTH, 5, source="A00 §11"),
    Example("W5 split", "w05_rmw_pair.asm", "w05_split", BOTH, 3, source="A00 §11"),
    Example("W7 fixed", "w07_cache_sets.asm", "fixed", BOTH, 3, trips=("trips", 4, 8),
            source="A00 §7"),
    # "No extra clock" for SETNZ's 0Fh: the CMP m,0 + MOV pair (read/modify x MOV: 2) and
    # SETNZ (1) make 3.
    Example("W9 SETNZ", "w09_prefix_shadow.asm", "setnz", P5, 3, source="A00 §12"),
    Example("W11", "w11_three_fadd_chains.asm", "w11", BOTH,
            starts=(0, 1, 2, 3, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11),
            source="A00 §24"),
    Example("W13", "w13_fmul_fld.asm", "w13", BOTH, 12,
            starts=(0, 1, 2, 3, 4, 5, 5, 6, 8, 10), source="A00 §24"),
    # FDIV 1, FXCH 1, SHR/INC 3, CMC (printed "3-4", which collides with SHR/INC in clock 3;
    # not asserted), FADD [x] 38, FXCH 38, FMUL [y] 40.
    Example("W15", "w15_fdiv_overlap.asm", "w15", BOTH,
            starts=(0, 0, 2, 2, None, 37, 37, 39), source="A00 §24"),
    Example("W17 FIMUL", "w17_fimul.asm", "fimul", BOTH, starts=(0, 3), source="A00 §24"),
    Example("W17 split", "w17_fimul.asm", "split", BOTH, starts=(0, 1, 4), source="A00 §24"),
    Example("W19", "w19_changesign_strings.asm", "w19", BOTH, 11, trips=("count", 4, 8),
            source="A00 §25.1 ex. 1.1"),
    Example("W21", "w21_counter_index.asm", "w21", BOTH, 4, trips=("N", 4, 8),
            source="A00 ex. 1.3"),
    Example("W23", "w23_inc_jnc.asm", "w23", BOTH, 3, trips=("N", 4, 8), source="A00 ex. 1.5"),
    Example("W25", "w25_unrolled.asm", "w25", BOTH, 5, trips=("N", 4, 8), per=2,
            source="A00 ex. 1.8"),
    Example("W27", "w27_mmx_paddb.asm", "w27", PMMX, 4, trips=("N", 4, 8),
            source="A00 ex. 1.11"),
    Example("W29", "w29_daxpy.asm", "w29", BOTH, 6, trips=("N", 4, 8), source="A00 ex. 1.13"),
    Example("W31", "w31_null_test.asm", "and_test", P5, 4, source="GPBB ch.21"),
    Example("W31 TEST", "w31_null_test.asm", "test_test", P5, 3, source="GPBB ch.21"),
    Example("W33", "w33_partial_waw.asm", "w33", P5, 2, source="GPBB ch.21"),
    Example("W35", "w35_implicit_esp.asm", "w35", P5, 3, source="GPBB ch.21"),
    Example("W37", "w37_jnz_in_u.asm", "w37", P5, 3, trips=("trips", 4, 8), source="GPBB ch.21"),
    Example("W39 AND/AND", "w05_rmw_pair.asm", "w39_and_and", P5, 5, source="GPBB ch.20"),
    Example("W39 ADD m,r", "w39_ch20_counts.asm", "add_mem", P5, 3, source="GPBB ch.20"),
    # "1.5 cycles effective": the three split instructions pair with three unrelated ones.
    Example("W39 split", "w39_ch20_counts.asm", "split", P5, 3, source="GPBB ch.20"),
    Example("W39 SHR CL", "w39_ch20_counts.asm", "shr_cl", P5, 4, source="GPBB ch.20"),
    Example("W39 SHR imm", "w39_ch20_counts.asm", "shr_imm", P5, 1, source="GPBB ch.20"),
    # Measured, not the annotated 6: the prefix of the 2-cycle ADD AX,[ESI] is hidden.
    Example("W41", "w41_checksum_l21_1.asm", "l21_1", P5, 5, trips=("words", 4, 8),
            source="GPBB ch.21 L21-1"),
    Example("W41 ADC EAX", "w41_checksum_l21_1.asm", "l21_1_eax", P5, 4, trips=("words", 4, 8),
            source="GPBB ch.21"),
    Example("W43", "w43_checksum_l21_3.asm", "l21_3", P5, 6, trips=("trips", 4, 8),
            source="GPBB ch.21 L21-3"),
    Example("W45", "w45_checksum_l21_5.asm", "l21_5", P5, 4, trips=("trips", 4, 8),
            source="GPBB ch.21 L21-5"),
    Example("W47", "w47_texture_agi.asm", "w47", P5, 3, starts=(0, 0, 2, 2), source="GPBB ch.58"),
    Example("W49", "w49_dot_product.asm", "w49", P5, 17, starts=(0, 1, 2, 3, 4, 5, 8, 11, 15),
            source="GPBB ch.63"),
    Example("W51", "w51_cross_product.asm", "w51", P5, 36,
            starts=(0, 1, 2, 3, 6, 10, 12, 13, 14, 15, 18, 22, 24, 25, 26, 27, 30, 34),
            source="GPBB ch.63"),
    # The comments' FXCH ST(1) "starts on cycle 25" (and the FADDs after it at 26 and 27)
    # contradict the FXCH rule (FADD m + FXCH pairs, docs/timing-rules.md#x87.fxch) and the
    # store rule (the FSTP of a FADD started at 27 cannot start at 30); the rules give the
    # stated 34 cycles, and the starts are asserted up to cycle 24 and for the FSTPs.
    Example("W53", "w53_transform.asm", "w53", P5, 34,
            starts=(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 11, 12, 13, 14, 15, 16, 17, 18, 19,
                    20, 20, 21, 22, 23, 23, 24, None, None, None, None, None, 28, 30, 32),
            source="GPBB ch.63"),
    # Intel lists cycles 1, 2, 2, 3 per instruction, which puts ADD EAX in the clock the
    # stalled pair still occupies; lockstep (docs/timing-rules.md#imperfect.bank) issues the
    # pair in clock 2 and the ADDs in 3. The stated total, 3 cycles, is asserted.
    Example("W55", "w55_bank_conflict.asm", "conflict", BOTH, 3, source="VT lipsbank_conflict"),
    Example("W55 reordered", "w55_bank_conflict.asm", "reordered", BOTH, 2,
            starts=(0, 0, 1, 1), source="VT lipsbank_conflict"),
]

OUT_OF_SCOPE = {
    "W3": "16-bit mode (PUSH AX with SP divisible by 4 pairs into one dword): pentsim runs "
          "32-bit flat code only [A00 §10.2]",
    "W7 thrash clocks": "the ≈60 clocks per iteration are 3 L2 fills, \"60 or so\" by "
                        "Agner's own words: they depend on the board's L2, which the model "
                        "reduces to one miss cost; the thrashing itself (3 misses per "
                        "iteration on the 2-way P54C, none on the 4-way P55C) is asserted",
    "W17 strict": "Agner's 9 vs 7 clocks are asserted as issue clocks, but the Japanese "
                  "translators' note (measured) says FIMUL already overlaps FILD by 2 clocks; "
                  "the source itself marks it disputed [A00 §24 with the translators' note]",
}


@cache
def _timeline(file: str, cpu: str, memory: tuple = ()) -> Timeline:
    program = assemble(DATA / file)
    timeline, _ = time_call(program, warm=True, options=Options(cpu=cpu),
                            memory=dict(memory))
    return timeline


def _region(file: str, region: str, cpu: str, memory: tuple = ()) -> Summary:
    return next(s for s in summaries(_timeline(file, cpu, memory)) if s.name == region)


def _trips(symbol: str, n: int) -> tuple:
    return ((symbol, struct.pack("<I", n)),)


def model_clocks(example: Example, cpu: str) -> float:
    """The model's clocks for the example's stated number (per iteration for loops)."""
    if example.trips is None:
        return _region(example.file, example.region, cpu).clocks
    symbol, a, b = example.trips
    low = _region(example.file, example.region, cpu, _trips(symbol, a)).clocks
    high = _region(example.file, example.region, cpu, _trips(symbol, b)).clocks
    return (high - low) / ((b - a) / example.per)


def model_starts(example: Example, cpu: str) -> list[int]:
    """Issue clock of each of the region's instructions (last execution), from the first."""
    issues = [i for i in _timeline(example.file, cpu).issues if example.region in i.instr.regions]
    return [i.clock - issues[0].clock for i in issues]


CASES = [(e, cpu) for e in EXAMPLES for cpu in e.cpus]


@pytest.mark.parametrize("example, cpu", CASES, ids=[f"{e.key}-{cpu}" for e, cpu in CASES])
def test_worked_example(example: Example, cpu: str):
    if example.clocks is not None:
        assert model_clocks(example, cpu) == example.clocks, example.source
    if example.starts is not None:
        got = model_starts(example, cpu)
        assert len(got) == len(example.starts)
        stated = [(k, s) for k, s in enumerate(example.starts) if s is not None]
        assert [(k, got[k]) for k, _ in stated] == stated, example.source


def test_w07_two_way_cache_thrashes_on_the_p54c_only():
    # A00 §7: the three loads of `thrash` share one cache set: all three miss in every
    # iteration on the 2-way P54C; the 4-way P55C keeps them (Agner's inference, §4).
    def misses(cpu: str, n: int) -> int:  # D-cache read misses inside the region
        timeline = _timeline("w07_cache_sets.asm", cpu, _trips("trips", n))
        return sum(s.detail.count("read at") for i in timeline.issues
                   if "thrash" in i.instr.regions for s in i.stalls if s.reason == "D-cache miss")
    assert misses("p54c", 8) - misses("p54c", 4) == 4 * 3
    assert misses("p55c", 8) == misses("p55c", 4) == 0


def test_w09_cld_hides_the_rep_prefix_and_a_far_cld_does_not():
    # A00 §12 (P5): CLD (2 clocks) right before REP MOVSD hides its prefix clock; with six
    # NOPs (three 1-clock pairs) between them, REP MOVSD pays it: far - near = 3 + 1.
    def prefix_stalls(region: str) -> int:
        return _region("w09_prefix_shadow.asm", region, "p54c").stalls["prefix decode"]
    near = _region("w09_prefix_shadow.asm", "near", "p54c").clocks
    far = _region("w09_prefix_shadow.asm", "far", "p54c").clocks
    assert (prefix_stalls("near"), prefix_stalls("far")) == (0, 1)
    assert far - near == 4


def test_w39_mov_bx_costs_one_and_a_half_to_two_cycles():
    # GPBB ch.20: `mov bx,[esi]` in 32-bit code takes 1.5-2 cycles (the 66h prefix) after
    # 1-clock instructions that cannot hide it.
    clocks = _region("w39_ch20_counts.asm", "mov_bx", "p54c").clocks
    assert 1.5 <= clocks <= 2


def test_every_example_of_the_training_set_is_covered():
    # 28 published examples (W1 ... W55, odd numbers): each is tested or listed out of scope.
    keys = {e.key.split()[0] for e in EXAMPLES} | {k.split()[0] for k in OUT_OF_SCOPE}
    assert keys == {f"W{n}" for n in range(1, 56, 2)}
