"""The CPUs the timing model knows, as data: one frozen description per chip, in a registry.

The model (`p55c.py`) reads every machine parameter from a `CpuDescription` and has no
branch on a CPU's name: caches, write buffers, decoder and prefix rules, the decode FIFO,
the branch predictor and its costs, miss costs, and the per-CPU differences in the
instruction timing classes all live here, each field with its source (`[timing-rules#agi]`
is docs/timing-rules.md#agi, which cites the primary sources: A00 = Agner Fog's Pentium manual,
GPBB = Abrash's Black Book, IDB = Intel's data book, VT = Intel VTune help, P54C-M = the
InstLatX86 measurements of a P54C in docs/data/).

A new variant is one new description, usually `dataclasses.replace` of an existing one
(a P55C on another bus ratio changes `core_mhz` and keeps the rest), passed to `register`.
`--cpu` offers every registered name.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

from pentsim.timing.branch import P5Predictor, PmmxPredictor

# Prefix kinds as the decoder and the pairing rules see them.
PREFIX_KINDS = ("66", "seg", "rep", "0f")  # 66h/67h, segment override, REP/LOCK, 0Fh opcode


@dataclass(frozen=True)
class CacheGeometry:
    size: int  # bytes
    ways: int
    line: int = 32  # bytes; 128 sets on both chips (set = address bits 5-11)


@dataclass(frozen=True)
class Decoder:
    """How instructions are decoded: prefix clocks, which decode alone, the queue, long ones.

    An instruction's extra decode clocks are the largest `prefix_clocks` of the prefix kinds
    it carries plus `extra_prefix_clocks` for each further counted prefix (a kind with 0
    clocks is not counted). A kind in `alone` makes it decode in a clock of its own; any
    other counted prefix lets only an unprefixed instruction join it in its decode clock.

    `unit` says what the decoder works on. "instruction": two instructions per clock into a
    FIFO of `window` instructions, which an instruction may leave in the clock it is decoded
    (the P55C). "slot": the D1 stage decodes one issue slot per clock, at most `window`
    slots ahead of the slot issuing, and a decoded slot issues `queue_clocks` after its
    decode clock ends (the P5's D2 stage).
    """

    unit: Literal["instruction", "slot"]
    window: int
    queue_clocks: int
    prefix_clocks: Mapping[str, int]
    extra_prefix_clocks: int
    alone: frozenset[str]  # prefix kinds that make the instruction decode alone
    long_bytes: int | None  # longer instructions decode alone (None: no such limit)
    free_0f_on_jcc: bool = True  # a near Jcc's 0Fh costs nothing and does not restrict


@dataclass(frozen=True)
class CpuDescription:
    name: str
    title: str
    has_mmx: bool
    core_mhz: int
    dcache: CacheGeometry
    icache: CacheGeometry
    write_buffers: int
    decoder: Decoder
    # Pairing differences.
    u_only_prefixes: frozenset[str]  # prefix kinds that keep an instruction out of V
    disp_imm_u_only: bool  # displacement + immediate: True = U only, False = never pairs
    one_imm32_per_pair: bool  # a pair carries at most one 32-bit immediate
    first_time_pairing: bool  # first execution pairs only after a 1-byte instruction
    # Branches: the predictor and the penalties beyond the predicted cost.
    predictor: Callable[[], object]
    jcc_mispredict: tuple[int, int]  # (in U, in V)
    jmp_mispredict: int
    ret_mispredict: int
    # Memory: nanoseconds, turned into clocks at `core_mhz` (the bus ratio is in there).
    miss_ns: float  # an L1 miss served by L2 until the data arrives
    write_ns: float  # a write miss on its way to L2/RAM, holding a write buffer
    # Per-CPU differences to the shared timing classes: mnemonic -> fields to replace.
    class_overrides: Mapping[str, Mapping[str, object]] = field(
        default_factory=lambda: MappingProxyType({}))

    def clocks(self, ns: float) -> int:
        return round(ns * self.core_mhz / 1000)

    @property
    def miss_clocks(self) -> int:
        return self.clocks(self.miss_ns)

    @property
    def write_clocks(self) -> int:
        return self.clocks(self.write_ns)


# L1 miss: Agner gives 50-100 ns until the first bytes arrive [A00 §7]; 86 ns is 20 clocks at
# 233 MHz. Write miss: about 100 ns to L2/RAM [A00 §7]: 23 clocks at 233 MHz.
_MISS_NS, _WRITE_NS = 86.0, 100.0

P55C = CpuDescription(
    name="p55c", title="Pentium MMX (P55C), 233 MHz", has_mmx=True, core_mhz=233,
    # 16 KB 4-way data and code caches [timing-rules#cache.data; A00 §7]
    dcache=CacheGeometry(16384, 4), icache=CacheGeometry(16384, 4),
    write_buffers=4,  # [timing-rules#write_buffers; A00 §7]
    # 0Fh free, segment/REP +1, 66h/67h +2 and decoded alone, each further prefix +1;
    # 4-entry FIFO; more than 7 bytes decodes alone [timing-rules#decode.prefix; A00 §12]
    decoder=Decoder(unit="instruction", window=4, queue_clocks=0,
                    prefix_clocks=MappingProxyType({"66": 2, "seg": 1, "rep": 1, "0f": 0}),
                    extra_prefix_clocks=1, alone=frozenset({"66"}), long_bytes=7),
    # segment/REP/LOCK: U only; 66h/67h/0Fh either pipe [timing-rules#pair.prefix; A00 §10.1]
    u_only_prefixes=frozenset({"seg", "rep"}),
    disp_imm_u_only=True,  # [timing-rules#pair.disp_imm; A00 §10.1 rule 8]
    one_imm32_per_pair=False,  # no P55C evidence for it [timing-rules#pair.imm32]
    first_time_pairing=False,  # the 2000 text: PMMX is exempt [A00 §8]
    predictor=PmmxPredictor,  # [timing-rules#branch.predict; A00 §22.2]
    jcc_mispredict=(4, 5), jmp_mispredict=4, ret_mispredict=4,  # [A00 §22.2, AM]
    miss_ns=_MISS_NS, write_ns=_WRITE_NS,
    class_overrides=MappingProxyType({}),
)

P54C = CpuDescription(
    name="p54c", title="Pentium (P54C), 166 MHz", has_mmx=False, core_mhz=166,
    # 8 KB 2-way [A00 §7, GPBB ch.19]
    dcache=CacheGeometry(8192, 2), icache=CacheGeometry(8192, 2),
    write_buffers=2,  # one per pipe [A00 §7, GPBB ch.20]
    # every prefix, 0Fh included (except on a near Jcc), costs a clock in D1; D1 decodes one
    # slot per clock up to 3 slots ahead of EX: "an instruction taking N clocks can hide
    # N-1 prefixes of the next two (sometimes three) instructions or pairs" [A00 §12]; three,
    # as GPBB ch.21 Listing 21.1 measured (5 and 4 cycles) [timing-rules#decode.prefix]
    decoder=Decoder(unit="slot", window=3, queue_clocks=2,
                    prefix_clocks=MappingProxyType({"66": 1, "seg": 1, "rep": 1, "0f": 1}),
                    extra_prefix_clocks=1, alone=frozenset(), long_bytes=None),
    # a prefixed instruction (0Fh too, except near Jcc) pairs only in U [A00 §10.1, IDB]
    u_only_prefixes=frozenset(PREFIX_KINDS),
    disp_imm_u_only=False,  # does not pair at all [A00 §10.1 rule 8, IDB, GPBB Table 20.1]
    # MOV r32,imm32 and ADD r32,imm32 copies measure 1.0 clock each where the imm8 forms
    # pair, while an imm32 pairs beside no immediate or an imm8 [timing-rules#pair.imm32;
    # P54C-M 18, 66-69; A00 §10.1 rule 2, §12]
    one_imm32_per_pair=True,
    first_time_pairing=True,  # [timing-rules#pair.first_time; A00 §8, GPBB ch.20]
    predictor=P5Predictor,  # [A00 §22.1]
    # Jcc 3 in U / 4 in V; JMP/CALL 3 in total = 2 beyond its clock [GPBB ch.19/21];
    # RET 2 predicted / 5 mispredicted = 3 [A00 §28.1]
    jcc_mispredict=(3, 4), jmp_mispredict=2, ret_mispredict=3,
    miss_ns=_MISS_NS, write_ns=_WRITE_NS,
    # RDTSC in user mode: 12 measured (Agner's PPlain figure is 11) [A00 §28.1 note j;
    # P54C-M 555]; LAHF/SAHF 3 measured where Agner's table says 2 [P54C-M 475-476]
    class_overrides=MappingProxyType({
        "rdtsc": MappingProxyType({"clocks": 12, "source": "P54C-M 555 (A00: 11)"}),
        "lahf": MappingProxyType({"clocks": 3, "source": "P54C-M 475 (A00: 2)"}),
        "sahf": MappingProxyType({"clocks": 3, "source": "P54C-M 476 (A00: 2)"}),
        # FINCSTP/FDECSTP 1 measured where Agner's table says 2 [P54C-M 596-597]
        "fincstp": MappingProxyType({"clocks": 1, "source": "P54C-M 597 (A00: 2)"}),
        "fdecstp": MappingProxyType({"clocks": 1, "source": "P54C-M 596 (A00: 2)"})}),
)

CPUS: dict[str, CpuDescription] = {}


def register(description: CpuDescription) -> CpuDescription:
    """Make a description available by its name (to `Options(cpu=…)` and `--cpu`)."""
    CPUS[description.name] = description
    return description


def cpu(name: str) -> CpuDescription:
    """The registered description called `name`, or a clear error naming the choices."""
    try:
        return CPUS[name]
    except KeyError:
        from pentsim.masm.errors import PentsimError, did_you_mean

        raise PentsimError(f"unknown CPU {name}", did_you_mean(name, CPUS) or
                           f"choose one of {', '.join(CPUS)}") from None


register(P55C)
register(P54C)
