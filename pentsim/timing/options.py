"""The switchable rules of the P55C model, their sources, and the model's parameters.

Every rule the full model applies is named here with the section of
../shared/reference/pentium-mmx-timing.md (and its primary source) that documents it.
`Options.disabled` switches rules off for ablation: a disabled rule behaves as if the
hardware had no such constraint (its checks pass, its stalls are zero). Parameters where
the sources disagree, or that depend on the system rather than the CPU, are fields with a
documented default.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pentsim.masm.errors import PentsimError, did_you_mean
from pentsim.timing.cpu import CpuDescription, cpu


@dataclass(frozen=True)
class Rule:
    name: str
    summary: str
    source: str


RULES: dict[str, Rule] = {r.name: r for r in (
    Rule("pair.classes", "UV/PU/PV/NP pairability, with the TEST-immediate (accumulator only) "
         "and MOV-accumulator quirks", "§2.2; A00 §10.1, §26.13-14, §28.1"),
    Rule("pair.deps", "RAW and WAW block pairing (WAR allowed), partial register = whole, "
         "flag writers pair with each other and with Jcc, PUSH/POP/CALL ESP exceptions",
         "§2.3 rules 2-6; A00 §10.1, IDB §3.1.2"),
    Rule("pair.disp_imm", "an instruction with both displacement and immediate goes only in U "
         "(P54C: does not pair)", "§2.3 rule 8; A00 §10.1"),
    Rule("pair.prefix", "prefixed instructions: P55C segment/REP/LOCK U only; P54C every prefix "
         "(and 0Fh except on near Jcc) U only", "§2.3 rule 7; A00 §10.1, VT prefix"),
    Rule("pair.first_time", "P54C: on first execution a pair forms only if the first "
         "instruction is 1 byte long", "§2.6; A00 §8"),
    Rule("mmx.units", "one MMX shifter (shift, pack, unpack) and one multiplier: two of the "
         "same unit do not pair", "§6; A00 §10.1 rule 10"),
    Rule("mmx.external", "an MMX instruction that touches memory or a GPR issues only in U and "
         "pairs only with a register-only MMX instruction in V", "§6; A00 §10.1, ex. 1.11/1.12"),
    Rule("mmx.multiply_latency", "PMULLW/PMULHW/PMADDWD results are ready 3 clocks after issue "
         "(pipelined)", "§6; A00 §28.3"),
    Rule("store.early", "MMX stores (MOVQ/MOVD to memory or r32) and FST m32/m64 need their data "
         "one clock early", "§6, §7; A00 §10.1, §24, GPBB ch.63"),
    Rule("agi", "address generation interlock: 1 clock when a base/index register was written "
         "by the previous issue slot; PUSH/POP/CALL/RET ESP cases", "§3; A00 §9, SDM 1FH"),
    Rule("imperfect.rm_rmw", "a pair with read/modify or read/modify/write halves takes the "
         "clocks of the U x V matrix 1/2/3, 2/2/3, 3/4/5", "§2.5; A00 §10.2 rule 4"),
    Rule("imperfect.bank", "the two halves of a pair touching the same dword or cache bank "
         "(address bits 2-4) cost 1 clock", "§2.5 items 2-3; A00 §10.2, VT bank"),
    Rule("misaligned", "a misaligned memory access costs 3 clocks (word crossing a dword, "
         "dword not 4-aligned, qword not 8-aligned)", "§1, §4; A00 §6, GPBB ch.19"),
    Rule("decode.prefix", "P55C decode: 0Fh free, segment/REP +1, 66h/67h +2 and decoded "
         "alone, each further prefix +1; P54C +1 per prefix (0Fh free on near Jcc)",
         "§2.4; A00 §12, VT prefix_pen"),
    Rule("decode.long", "P55C: an instruction longer than 7 bytes decodes alone", "§2.3 rule 8, "
         "§2.4; A00 §10.1 rule 8, §12"),
    Rule("decode.fifo", "P55C: decoded instructions wait in a 4-entry FIFO, emptied by a "
         "mispredicted branch", "§2.4; A00 §12"),
    Rule("branch.predict", "branch prediction: PMMX BTB (16 sets x 16 ways, 4-bit local "
         "history), static not-taken without an entry, 4-entry return stack; mispredicted Jcc "
         "costs 4 (U) / 5 (V), other control transfers 4 (P54C: BTB 64x4, 2-bit counters, 3/4)",
         "§5; A00 §22.1-22.2, AM"),
    Rule("cache.data", "L1 data cache (P55C 16 KB 4-way, P54C 8 KB 2-way, 32-byte lines, LRU); "
         "a read miss costs `miss_clocks`; no write-allocate", "§1, §4; A00 §7"),
    Rule("cache.code", "L1 code cache, same geometry; fetching a missing line costs "
         "`miss_clocks` before decode", "§1; A00 §7"),
    Rule("write_buffers", "write misses go to memory through 4 write buffers (P54C 2), each "
         "busy `write_clocks`; a store waits for a free one", "§1, §4; A00 §7, GPBB ch.20"),
    Rule("x87.latency", "x87 latencies, overlap and throughput: FADD/FMUL 3 (pipelined), FMUL "
         "not in the clock after an FMUL, FDIV 19/33/39, trailing clocks overlap later "
         "instructions", "§7, §8.2; A00 §24, §28.2"),
    Rule("x87.fxch", "FXCH is a rename at decode and never waits for the registers it swaps; "
         "it pairs in V after FLD/FADD/FSUB/FMUL/FDIV/FCOM/FCHS/FABS and is then free; "
         "otherwise it takes a clock; an FXCH pair not followed by an FP instruction is "
         "imperfect (+1)", "§7; A00 §24, GPBB ch.63"),
    Rule("transition.mmx_fp", "the first x87 instruction after EMMS costs 58 clocks; the first "
         "MMX instruction after x87 code costs 38", "§6; A00 §27.4"),
)}


@dataclass(frozen=True)
class Options:
    """One model configuration: a registered CPU (`pentsim.timing.cpu`), the rules switched
    off, and overrides of the description's parameters (None takes the CPU's value)."""

    cpu: str = "p55c"
    disabled: frozenset[str] = field(default_factory=frozenset)
    core_mhz: int | None = None
    # Memory costs in clocks; by default the CPU's nanoseconds at `core_mhz`.
    miss_clocks: int | None = None
    write_clocks: int | None = None
    fldcw_clocks: int = 8  # 8 per A00/86Box; 7 per GPBB ch.63/MAME (reference §12 item 1)
    emms_fp_clocks: int = 58
    fp_mmx_clocks: int = 38
    # Mispredict penalties (clocks beyond the predicted cost); None takes the CPU's.
    jcc_mispredict: tuple[int, int] | None = None
    jmp_mispredict: int | None = None
    ret_mispredict: int | None = None
    # A pair whose halves both pay extra (cache misses, misalignment) takes longer than
    # either alone but less than the sum [A00 §10.2 item 5], which gives no number: the
    # pair pays the larger extra plus this fraction of the smaller.
    pair_overlap: float = 0.5
    # Replay basic blocks already timed from the same pipeline state and events instead of
    # timing them again (`pentsim.timing.memo`): the same Timeline, faster. False times
    # every step, for comparison.
    memo: bool = True

    def __post_init__(self) -> None:
        description = cpu(self.cpu)
        mhz = self.core_mhz or description.core_mhz
        defaults = {"core_mhz": mhz,
                    "miss_clocks": round(description.miss_ns * mhz / 1000),
                    "write_clocks": round(description.write_ns * mhz / 1000),
                    "jcc_mispredict": description.jcc_mispredict,
                    "jmp_mispredict": description.jmp_mispredict,
                    "ret_mispredict": description.ret_mispredict}
        for name, value in defaults.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)
        unknown = set(self.disabled) - set(RULES)
        if unknown:
            name = sorted(unknown)[0]
            raise PentsimError(f"unknown timing rule {name}",
                               did_you_mean(name, RULES) or "see pentsim report --list-rules")

    def on(self, rule: str) -> bool:
        return rule not in self.disabled

    @property
    def description(self) -> CpuDescription:
        return cpu(self.cpu)
