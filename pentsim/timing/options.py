"""The switchable rules of the P55C model, their sources, and the model's parameters.

Every rule the full model applies is named here with its primary sources; docs/timing-rules.md
describes each one under its name (`docs/timing-rules.md#agi`) with the evidence for it.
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
         "and MOV-accumulator quirks", "A00 §10.1, §26.13-14, §28.1"),
    Rule("pair.deps", "RAW and WAW block pairing (WAR allowed), partial register = whole, "
         "flag writers pair with each other and with Jcc, PUSH/POP/CALL ESP exceptions",
         "A00 §10.1, IDB §3.1.2"),
    Rule("pair.disp_imm", "an instruction with both displacement and immediate goes only in U "
         "(P54C: does not pair)", "A00 §10.1"),
    Rule("pair.imm32", "P54C: two instructions that each carry a 32-bit immediate do not "
         "pair", "P54C-M 18, 66-69; A00 §10.1 rule 2, §12"),
    Rule("pair.prefix", "prefixed instructions: P55C segment/REP/LOCK U only; P54C every prefix "
         "(and 0Fh except on near Jcc) U only", "A00 §10.1, VT prefix"),
    Rule("pair.first_time", "P54C: on first execution a pair forms only if the first "
         "instruction is 1 byte long", "A00 §8"),
    Rule("mmx.units", "one MMX shifter (shift, pack, unpack) and one multiplier: two of the "
         "same unit do not pair", "A00 §10.1 rule 10"),
    Rule("mmx.external", "an MMX instruction that touches memory or a GPR issues only in U and "
         "pairs only with a register-only MMX instruction in V", "A00 §10.1, ex. 1.11/1.12"),
    Rule("mmx.multiply_latency", "PMULLW/PMULHW/PMADDWD results are ready 3 clocks after issue "
         "(pipelined)", "A00 §28.3"),
    Rule("store.early", "MMX stores (MOVQ/MOVD to memory or r32) and FST m32/m64 need their data "
         "one clock early", "A00 §10.1, §24, GPBB ch.63"),
    Rule("agi", "address generation interlock: 1 clock when a base/index register was written "
         "by the previous issue slot (not when the slot is late anyway); no AGI on ESP after "
         "PUSH/POP/CALL/RET nor on ESI/EDI after a string instruction",
         "A00 §9, §28.1, SDM 1FH, P54C-M"),
    Rule("imperfect.rm_rmw", "a pair with read/modify or read/modify/write halves takes the "
         "clocks of the U x V matrix 1/2/3, 2/2/3, 3/4/5", "A00 §10.2 rule 4"),
    Rule("imperfect.bank", "the two halves of a pair touching the same dword or cache bank "
         "(address bits 2-4) cost 1 clock; REP MOVS/CMPS pay 1 per iteration on a bank "
         "conflict",
         "A00 §10.2, §26.3, VT bank"),
    Rule("misaligned", "a misaligned memory access costs 3 clocks (word crossing a dword, "
         "dword not 4-aligned, qword not 8-aligned)", "A00 §6, GPBB ch.19"),
    Rule("decode.prefix", "P55C decode: 0Fh free, segment/REP +1, 66h/67h +2 and decoded "
         "alone, each further prefix +1; P54C +1 per prefix in D1 (0Fh free on near Jcc), "
         "then decoded with its V partner",
         "A00 §12, VT prefix_pen, GPBB ch.21"),
    Rule("decode.long", "P55C: an instruction longer than 7 bytes decodes alone",
         "A00 §10.1 rule 8, §12"),
    Rule("decode.fifo", "P55C: decoded instructions wait in a 4-entry FIFO; P54C: D1 works "
         "at most 3 slots ahead of EX, so multi-clock instructions hide later prefixes; a "
         "mispredicted branch empties both",
         "A00 §12, GPBB ch.21 L21-1"),
    Rule("branch.predict", "branch prediction: PMMX BTB (16 sets x 16 ways, 4-bit local "
         "history), static not-taken without an entry, 4-entry return stack; mispredicted Jcc "
         "costs 4 (U) / 5 (V), other control transfers 4 (P54C: BTB 64x4, 2-bit counters, 3/4)",
         "A00 §22.1-22.2, AM"),
    Rule("cache.data", "L1 data cache (P55C 16 KB 4-way, P54C 8 KB 2-way, 32-byte lines, LRU); "
         "a read miss costs `miss_clocks`; no write-allocate", "A00 §7"),
    Rule("cache.code", "L1 code cache, same geometry; fetching a missing line costs "
         "`miss_clocks` before decode", "A00 §7"),
    Rule("write_buffers", "write misses go to memory through 4 write buffers (P54C 2), each "
         "busy `write_clocks`; a store waits for a free one", "A00 §7, GPBB ch.20"),
    Rule("x87.latency", "x87 latencies, overlap and throughput: FADD/FMUL 3 (pipelined), FMUL "
         "not in the clock after an FMUL, FDIV 19/33/39, FSQRT 70, a divide only in the last "
         "clock of the previous one, zero dividend/radicand 6/4, FSIN/FCOS 16-90 by argument, "
         "trailing clocks overlap later instructions",
         "A00 §24, §28.2, GPBB ch.63, P54C-M"),
    Rule("x87.fxch", "FXCH is a rename at decode and never waits for the registers it swaps; "
         "it pairs in V after FLD/FADD/FSUB/FMUL/FDIV/FCOM/FCHS/FABS and is then free; "
         "otherwise it takes a clock; an FXCH pair not followed by an FP instruction is "
         "imperfect (+1)", "A00 §24, GPBB ch.63"),
    Rule("transition.mmx_fp", "the first x87 instruction after EMMS costs 58 clocks; the first "
         "MMX instruction after x87 code costs 38", "A00 §27.4"),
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
    fldcw_clocks: int = 8  # 8 per A00/86Box; 7 per GPBB ch.63/MAME (timing-rules.md, §12)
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
