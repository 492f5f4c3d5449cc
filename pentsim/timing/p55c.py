"""The P55C (and P54C) U/V pipe model over a Trace: pairing, stalls, clocks, and reasons.

In-order, two pipes in lockstep (docs/timing-rules.md#the-issue-model): each issue slot
takes the next instruction for U and, when every pairing rule allows, the one after it for
V; the slot starts when its instructions are decoded, their operands are ready and nothing
else blocks them, and it lasts as long as its slower half (or the imperfect-pairing matrix
says). The rules are methods named after `options.RULES`; each checks `self.on[name]` so
that any one can be switched off for ablation.

Not modelled (the reference gives no usable rule, or the listings do not need it): the L2
cache and DRAM pages (every miss costs `miss_clocks`), self-modifying code, segment loads,
interrupts, the P54C BTB's tagging by the preceding pair, and close-jump BTB aliasing.
"""

from __future__ import annotations

from collections.abc import Callable

from pentsim.exec.machine import Trace
from pentsim.isa.mnemonics import MMX
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.timing import reasons
from pentsim.timing.cache import Cache
from pentsim.timing.classes import timing_class
from pentsim.timing.options import RULES, Options
from pentsim.timing.reasons import Places
from pentsim.timing.static import StaticInfo, static_table
from pentsim.timing.timeline import Stall, Timeline

# Imperfect pairing: clocks of a pair by U class x V class (0 reg-only/MOV, 1 RM, 2 RMW).
PAIR_MATRIX = ((1, 2, 3), (2, 2, 3), (3, 4, 5))  # [A00 §10.2 rule 4]
_MEM_CLASS = {"none": 0, "mov": 0, "rm": 1, "rmw": 2}
_CONDITIONAL = {"jcc", "loop", "loopcc", "jecxz"}
_UNKNOWN = object()  # not yet in the pair-decision cache
_FDIV = frozenset({"fdiv", "fdivr", "fdivp", "fdivrp", "fidiv", "fidivr"})
_PRECISION = {0: 24, 1: 64, 2: 53, 3: 64}  # x87 PC field -> significand bits (01 reserved)
_DECODE_DETAIL = {"I-cache miss": "code cache miss: line fetched before decode",
                  "prefix decode": "66h/67h or other prefix decode clocks",
                  "decode": "decoder: long instruction or FIFO refill"}
_BRANCHES = _CONDITIONAL | {"jmp", "call", "ret"}
_PREFIX_NAMES = {"66": "66h/67h", "seg": "segment", "rep": "REP/LOCK", "0f": "0Fh"}


def _aligned(address: int, size: int) -> bool:
    """No misalignment penalty: word addr MOD 4 < 3; dword/fword 4; qword/tbyte 8 [A00 §6]."""
    if size == 1:
        return True
    if size == 2:
        return address % 4 < 3
    return address % (4 if size in (4, 6) else 8) == 0


class _Misaligned(dict):
    """Size -> whether an access of that many bytes is misaligned, by its address mod 8:
    `_aligned` looks at no more of the address (tests/timing/test_memo.py checks)."""

    def __missing__(self, size: int) -> tuple[bool, ...]:
        table = self[size] = tuple(not _aligned(a, size) for a in range(8))
        return table


MISALIGNED = _Misaligned()


def bank_conflict(u_accesses: tuple, v_accesses: tuple) -> bool:
    """The halves of a pair touch one cache bank (address bits 2-4) [A00 §10.2]."""
    return any((x[0] >> 2) & 7 == (y[0] >> 2) & 7 for x in u_accesses for y in v_accesses)


def _occupancy(tc) -> int:
    """Clocks an x87 instruction holds its pipe: up to where its trailing overlap begins."""
    return max(1, tc.clocks - tc.int_overlap)


def _string_bank_conflicts(mnemonic: str, accesses: tuple) -> int:
    """Iterations of REP MOVS / REP CMPS that hit one cache bank twice in a clock [A00
    §26.3]: MOVS reads the next element while it writes this one, a conflict when
    (ESI + size - EDI) is divisible by 32; CMPS reads both in one clock, a conflict when
    bits 2-4 of ESI and EDI match."""
    reads = [a for a, _, write in accesses if not write] if mnemonic.startswith("movs") else \
        [a for a, _, _ in accesses[0::2]]
    others = [a for a, _, write in accesses if write] if mnemonic.startswith("movs") else \
        [a for a, _, _ in accesses[1::2]]
    if mnemonic.startswith("movs"):
        return sum(1 for nxt, dst in zip(reads[1:], others) if (nxt - dst) % 32 == 0)
    return sum(1 for src, dst in zip(reads, others) if (src >> 2) & 7 == (dst >> 2) & 7)


class P55CModel:
    """The full model. Caches, BTB and decode state persist across `run` calls (warm runs)."""

    name = "full"

    def __init__(self, program: Program, options: Options | None = None):
        self.program = program
        self.places = Places(program)  # how reasons name instructions and addresses
        self.opt = options or Options()
        cpu = self.cpu = self.opt.description
        if not cpu.has_mmx and any(i.mnemonic in MMX for i in program.instructions):
            raise PentsimError(f"the {cpu.name.upper()} has no MMX instructions; use a CPU "
                               "with MMX (--cpu p55c)")
        self.info = static_table(program, self.opt)
        self.fifo = cpu.decoder.window  # decoded instructions waiting for issue [A00 §12]
        self.slot_decoder = cpu.decoder.unit == "slot"
        self.refill = 1 + cpu.decoder.queue_clocks if self.slot_decoder else 0
        self.dcache = Cache(cpu.dcache.size, cpu.dcache.ways)
        self.icache = Cache(cpu.icache.size, cpu.icache.ways)
        self.predictor = cpu.predictor()
        self.first_time = cpu.first_time_pairing and self.opt.on("pair.first_time")
        self.seen: set[int] = set()  # static instructions executed before (first-time rule)
        self.on = {name: self.opt.on(name) for name in RULES}  # looked up per step
        # the switches of the rules the run loop asks most often, as attributes
        self.fifo_on, self.code_cache_on = self.on["decode.fifo"], self.on["cache.code"]
        self.multiply_latency_on = self.on["mmx.multiply_latency"]
        self.predict_on = self.on["branch.predict"]
        self.decode_costs = [self._decode_cost(s) for s in self.info]
        self.cost = [self._clocks(s) for s in self.info]  # clocks of each, issued alone
        self.rep_two_streams = {s.instr.index for s in self.info if s.tc.accesses == 2}
        # (address, first and last 32-byte code line, length) of each, for the fetch
        self.fetch = [(s.instr.address, s.instr.address >> 5,
                       (s.instr.address + s.length - 1) >> 5, s.length) for s in self.info]
        self.pair_cache: dict[tuple[int, int], str | None] = {}
        self.slot_stalls: list[list[Stall]] = [[], []]
        self.fdiv_classes: dict = {}
        self.duration_cache: dict[tuple[int, int], int] = {}
        # registers each instruction writes -> whether as a stack op (no AGI on ESP after it)
        self.written = [{reg: reg in s.agi_free for reg in s.writes}
                        for s in self.info]
        self.writer_names = [self.places.of(s.instr) for s in self.info]

    # ---- the run ----------------------------------------------------------------------
    def run(self, trace: Trace) -> Timeline:
        timeline = Timeline(self.name, self.opt.cpu)
        self._reset_run(trace)
        self.issue_steps(trace.steps, 0, len(trace.steps), timeline.records.append)
        timeline.end = self.clock
        return timeline

    def issue_steps(self, steps: list, k: int, stop: int, append: Callable) -> int:
        """Issue steps k, k+1, ... slot by slot from the state the model is in, passing one
        record per step to `append`, until a slot ends at or past `stop`; return the step
        after it. `run` issues a whole Trace; `pentsim.timing.memo` one basic block."""
        info, n = self.info, len(steps)
        cache, first_time = self.pair_cache, self.first_time
        while k < stop:
            ui = steps[k][0]
            if k + 1 < n:
                key = (ui, steps[k + 1][0])
                why_not = cache.get(key, _UNKNOWN)
                if why_not is _UNKNOWN:
                    why_not = self._pair_reason(info[ui], info[key[1]])
                    if not first_time or ui in self.seen:  # the first-time rule changes
                        cache[key] = why_not
            else:
                why_not = "end of trace"
            if why_not:
                members = [k]
                issue_clock, stalls = self._start(members, steps)
                duration = self.cost[ui]
                if duration < 0:  # the clocks depend on the run (REP count, bits, leaf)
                    duration = self._dynamic_clocks(info[ui], k, steps)
                self._commit(members, steps, issue_clock, duration)
                append((k, info[ui].instr, "U", issue_clock, duration, None,
                        tuple(stalls[0]) if stalls[0] else (),
                        None if why_not == "end of trace" else why_not))
                k += 1
                continue
            members = [k, k + 1]
            issue_clock, stalls = self._start(members, steps)
            duration = self._duration(members, steps)
            self._commit(members, steps, issue_clock, duration)
            append((k, info[ui].instr, "U", issue_clock, duration, k + 1,
                    tuple(stalls[0]) if stalls[0] else (), None))
            append((k + 1, info[key[1]].instr, "V", issue_clock, duration, k,
                    tuple(stalls[1]) if stalls[1] else (), None))
            k += 2
        return k

    def _reset_run(self, trace: Trace) -> None:
        self.clock = 0  # earliest start of the next slot
        self.precision = _PRECISION[(trace.start_cw >> 8) & 3]  # x87 PC: FDIV's clocks
        self.cw_loads = trace.cw_loads  # step -> control word its FLDCW loaded
        self.notes = trace.notes  # step -> operand facts (timing/operands.py)
        # register -> (clock its value is ready, line of its writer): the end of its slot
        self.ready: dict[str, tuple[int, int]] = {}
        # the registers whose value is ready later than that (MMX multiply results)
        self.late: dict[str, tuple[int, int]] = {}
        self.penalty: tuple[int, str] | None = None  # a mispredict the next slot pays for
        self.prev_writes: dict[str, bool] = {}  # regs the previous slot wrote -> stack-kind
        self.fp_ready = [0] * 8  # x87 physical register -> ready clock
        self.fp_free = 0  # the FPU accepts the next x87 instruction
        self.last_fmul = -10
        self.last_fp_end = -10  # the clock after the last FP instruction (FNSTSW's wait)
        self.multiplier_free = 0  # integer MUL/IMUL may start (after FDIV/FSQRT)
        self.divider_free = 0  # the next FDIV/FSQRT may start
        self.top = 0
        self.after_emms = False
        self.last_mode = ""  # "mmx" or "x87": the family of the last such instruction
        self.write_buffers = [0] * self.cpu.write_buffers
        self.dec_clock = -self.refill  # the decoder's clock (a slot decoder's stages are full)
        self.dec_used = 0  # instructions decoded in it
        self.issued: list[int] = []  # issue clock per step (for FIFO room)
        self.slot_issue: list[int] = []  # issue clock per slot (for the slot decoder)
        self.fetched_line = -1  # the code line the last instruction was fetched from
        self.redirect = -self.refill  # the decoder may not start before (after a mispredict)

    # ---- pairing ------------------------------------------------------------------------
    def _pair_reason(self, u: StaticInfo, v: StaticInfo) -> str | None:
        """None when u (in U) and v (in V) pair; otherwise why not, for the report.

        Depends only on the two static instructions (and, on the P54C, on whether u ran
        before), so the run loop caches it per pair of instructions.
        """
        on, cpu = self.on.__getitem__, self.cpu
        this, nxt = u.instr.mnemonic.upper(), self.places.inside(v.instr)
        if u.kind in _BRANCHES:
            return reasons.branch(nxt)
        if u.family == "x87" or v.family == "x87":
            return self._fp_pair_reason(u, v)
        if on("pair.classes"):
            if u.tc.pairing not in ("UV", "PU"):
                return reasons.never_pairs(this, nxt) if u.tc.pairing == "NP" else \
                    reasons.only_in_v(this, nxt)
            if v.tc.pairing not in ("UV", "PV"):
                return reasons.next_never_pairs(nxt) if v.tc.pairing == "NP" else \
                    reasons.next_only_in_u(nxt)
        if on("mmx.external"):
            if v.tc.mmx_external:
                return reasons.next_mmx_external(nxt)
            if u.tc.mmx_external and v.family != "mmx":
                return reasons.mmx_external(this, nxt)
        if on("pair.disp_imm") and v.disp_and_imm:
            return reasons.displacement_and_immediate(nxt, cpu.disp_imm_u_only)
        if on("pair.disp_imm") and not cpu.disp_imm_u_only and u.disp_and_imm:
            return reasons.this_displacement_and_immediate(this, nxt)
        if on("pair.imm32") and cpu.one_imm32_per_pair and u.imm32 and v.imm32:
            return reasons.two_imm32(this, nxt)
        if on("pair.prefix"):
            reason = self._prefix_reason(u, v)
            if reason:
                return reason
        if self.first_time and u.instr.index not in self.seen and u.length != 1:
            return reasons.first_execution(this, u.length, nxt)
        if on("mmx.units") and u.tc.unit is not None and u.tc.unit == v.tc.unit:
            return reasons.unit_busy(u.tc.unit, nxt)
        if on("pair.deps"):
            return self._dependency_reason(u, v)
        return None

    def _prefix_reason(self, u: StaticInfo, v: StaticInfo) -> str | None:
        kinds = v.prefix_kinds & self.cpu.u_only_prefixes
        if kinds:
            names = "/".join(_PREFIX_NAMES[k] for k in sorted(kinds))
            return reasons.next_prefixed(self.places.inside(v.instr), names)
        return None

    def _dependency_reason(self, u: StaticInfo, v: StaticInfo) -> str | None:
        stack_pair = u.stack_op and v.stack_op and (u.kind, v.kind) in (
            ("push", "push"), ("push", "call"), ("pop", "pop"))
        nxt = self.places.line(v.instr)
        for reg in sorted(u.writes):
            if stack_pair and reg == "esp":
                continue
            if reg in v.reads:
                return reasons.reads_what_this_writes(reg.upper(), nxt)
            if reg in v.writes:
                return reasons.writes_what_this_writes(reg.upper(), nxt)
        if u.flags_written & v.flags_read and v.kind != "jcc":
            return reasons.reads_flags(nxt)
        return None

    def _fp_pair_reason(self, u: StaticInfo, v: StaticInfo) -> str | None:
        if v.instr.mnemonic == "fxch" and self.on["x87.fxch"] and u.tc.fx:
            return None
        return reasons.x87_pairing(self.places.inside(v.instr))

    # ---- when a slot can start --------------------------------------------------------
    def _start(self, members: list[int], steps) -> tuple[int, list[list[Stall]]]:
        """The issue clock of the slot, and the stalls that delayed each member."""
        on = self.on
        stalls = self.slot_stalls  # reused: the run loop copies them out as tuples
        stalls[0].clear()
        stalls[1].clear()
        start = self.clock
        if self.penalty is not None:
            clocks, detail = self.penalty
            stalls[0].append(Stall("mispredict", clocks, detail))
            start += clocks
            self.penalty = None
        info = self.info
        if self.slot_decoder:  # decode (prefixes, window) and code-cache misses
            ready, cause = self._decode_slot(members, steps)
            if ready > start:
                stalls[0].append(Stall(cause, ready - start, _DECODE_DETAIL[cause]))
                start = ready
        else:
            j = 0
            for member in members:  # decode (prefixes, length, FIFO) and code-cache misses
                ready, cause = self._decode(member, steps)
                if ready > start:
                    stalls[j].append(Stall(cause, ready - start, _DECODE_DETAIL[cause]))
                    start = ready
                j += 1
        j = 0
        agi = on["agi"] and self.prev_writes
        agi_reg = None
        for member in members:
            s = info[steps[member][0]]
            if self.late or s.store_source is not None:
                start = self._operand_waits(s, start, stalls[j])
            if s.family != "int":
                if s.family == "x87" or self.last_mode == "x87":  # (MMX after MMX: none)
                    start = self._unit_waits(s, start, stalls[j])
            elif s.kind in ("multiply", "imul") and self.multiplier_free > start and \
                    on["x87.latency"]:
                stalls[j].append(Stall("FPU busy", self.multiplier_free - start, "integer "
                                       "multiply waits for FDIV/FSQRT (one FP multiplier)"))
                start = self.multiplier_free
            if agi and s.address_regs and agi_reg is None:
                agi_reg = self._agi(s)
                agi_at = j
            j += 1
        if agi_reg and start == self.clock:  # a slot already delayed has its address in time
            writer = self.ready.get(agi_reg)  # lockstep: 1 clock for the slot
            stalls[agi_at].append(Stall("AGI", 1, reasons.agi(agi_reg.upper(),
                                                              writer[1] if writer else None)))
            start += 1
        if steps[members[0]][1] or (len(members) == 2 and steps[members[1]][1]):
            start = self._memory_waits(members, steps, start, stalls)
        return start, stalls

    def _unit_waits(self, s: StaticInfo, start: int, stalls: list[Stall]) -> int:
        """The x87 unit, and the MMX <-> x87 transition costs."""
        if s.family == "x87":
            start = self._fpu_waits(s, start, stalls)
        if self.on["transition.mmx_fp"]:
            extra = self._transition(s)
            if extra:
                stalls.append(Stall("transition", extra, "first x87 after EMMS"
                                    if s.family == "x87" else "first MMX after x87"))
                start += extra
        return start

    def _operand_waits(self, s: StaticInfo, start: int, stalls: list[Stall]) -> int:
        """Results not yet ready. Only two things can make an integer or MMX operand late:
        an MMX multiply (its result is ready 3 clocks after issue, after its slot ends) and
        the store-early rule (a store wants its data one clock before it issues)."""
        late, early = self.late, self.on["store.early"]
        src = s.store_source
        if late:
            for reg in s.reads:
                if reg in late:
                    ready, line = late[reg]
                    if reg == src and early:
                        ready += 1
                    if ready > start:
                        if reg == src:
                            stalls.append(Stall("store data not ready", ready - start,
                                                reasons.store_data_late(reg.upper(), line)))
                        else:
                            stalls.append(Stall("latency", ready - start,
                                                reasons.operand_late(reg.upper(), line)))
                        start = ready
        if src is not None and early and src not in late and src in self.ready:
            ready, line = self.ready[src]
            if ready + 1 > start:
                stalls.append(Stall("store data not ready", ready + 1 - start,
                                    reasons.store_data_late(src.upper(), line)))
                start = ready + 1
        return start

    def _fpu_waits(self, s: StaticInfo, start: int, stalls: list[Stall]) -> int:
        if not self.on["x87.latency"] or s.kind == "fxch":
            return start  # FXCH is a rename at decode: it waits for no value and no unit
        if self.fp_free > start:
            stalls.append(Stall("FPU busy", self.fp_free - start, "x87 unit busy"))
            start = self.fp_free
        if s.instr.mnemonic in ("fnstsw", "fstsw") and self.last_fp_end + 4 > start:
            wait = self.last_fp_end + 4 - start  # [A00 §26.7]: integer code may fill it
            stalls.append(Stall("FPU busy", wait, "FNSTSW waits 4 clocks after an FP "
                                "instruction"))
            start += wait
        if s.tc.unit == "divider" and self.divider_free > start:
            stalls.append(Stall("FPU busy", self.divider_free - start, "the divider is busy "
                                "until the last clock of the previous FDIV/FSQRT"))
            start = self.divider_free
        if s.instr.mnemonic in ("fmul", "fmulp") and self.last_fmul + 2 > start:
            stalls.append(Stall("FPU busy", self.last_fmul + 2 - start,
                                "FMUL cannot start in the clock after an FMUL"))
            start = self.last_fmul + 2
        for i in s.fp_reads:
            ready = self.fp_ready[(self.top + i) & 7]
            if s.tc.store_early and i == 0 and self.on["store.early"]:
                ready += 1
            if ready > start:
                code = "store data not ready" if s.tc.store_early else "latency"
                stalls.append(Stall(code, ready - start,
                                    reasons.x87_operand_late(i, s.tc.store_early)))
                start = ready
        return start

    def _transition(self, s: StaticInfo) -> int:
        if s.family == "x87" and self.after_emms:
            return self.opt.emms_fp_clocks
        if s.family == "mmx" and self.last_mode == "x87":
            return self.opt.fp_mmx_clocks
        return 0

    def _agi(self, s: StaticInfo) -> str | None:
        for reg in s.address_order:
            stack_writer = self.prev_writes.get(reg)
            if stack_writer is None:
                continue
            if stack_writer:
                continue  # ESP of PUSH/POP/CALL/RET (predicted [A00 §9]), ESI/EDI of a string op
            return reg
        return None

    def _memory_waits(self, members: list[int], steps, start: int,
                      stalls: list[list[Stall]]) -> int:
        """Misalignment, D-cache misses, write buffers and bank conflicts of the slot."""
        on = self.on
        aligned_rule, cache_rule = on["misaligned"], on["cache.data"]
        extras: list[list[Stall]] | None = None
        for j, member in enumerate(members):
            for address, size, write in steps[member][1]:
                extra = None
                if aligned_rule and MISALIGNED[size][address & 7]:
                    extra = Stall("misaligned", 3,
                                  reasons.misaligned(size, self.places.address(address)))
                    extras = extras or [[], []]
                    extras[j].append(extra)
                if not cache_rule:
                    continue
                if write:
                    if self.dcache.write(address, size):
                        start = self._write_buffer(start, stalls[j])
                elif self.dcache.read(address, size):
                    extras = extras or [[], []]
                    extras[j].append(Stall("D-cache miss", self.opt.miss_clocks,
                                           reasons.read_miss(self.places.address(address))))
        if extras is not None:
            start += self._combined_extra(extras, stalls)
        if self.rep_two_streams and len(members) == 1 and \
                steps[members[0]][0] in self.rep_two_streams and on["imperfect.bank"]:
            s = self.info[steps[members[0]][0]]
            if s.tc.accesses == 2:  # REP MOVS / REP CMPS
                conflicts = _string_bank_conflicts(s.instr.mnemonic, steps[members[0]][1])
                if conflicts:
                    stalls[0].append(Stall("bank conflict", conflicts, "REP string: source "
                                           "and destination in one cache bank"))
                    start += conflicts
        if len(members) == 2 and on["imperfect.bank"]:
            a, b = steps[members[0]][1], steps[members[1]][1]
            if a and b and bank_conflict(a, b):
                partner = self.info[steps[members[0]][0]].instr
                stalls[1].append(Stall("bank conflict", 1,
                                       reasons.bank_conflict(self.places.inside(partner))))
                start += 1
        return start

    def _combined_extra(self, extras: list[list[Stall]], stalls: list[list[Stall]]) -> int:
        """Clocks the slot pays for its halves' memory extras. When both halves pay, the
        pair takes longer than either alone but less than the sum [A00 §10.2 item 5]: the
        larger extra plus `pair_overlap` of the smaller, which is what the smaller half's
        stall entry then shows."""
        totals = [sum(st.clocks for st in mine) for mine in extras]
        if totals[0] and totals[1]:
            small = 0 if totals[0] < totals[1] else 1
            extra = int(totals[small] * self.opt.pair_overlap)
            stalls[1 - small].extend(extras[1 - small])
            first = extras[small][0]
            stalls[small].append(Stall(first.reason, extra, "; ".join(
                st.detail for st in extras[small]) + " (overlapping the other half)"))
            return totals[1 - small] + extra
        for j, mine in enumerate(extras):
            stalls[j].extend(mine)
        return sum(totals)

    def _write_buffer(self, start: int, stalls: list[Stall]) -> int:
        if not self.on["write_buffers"]:
            return start
        buffers = self.write_buffers
        i = min(range(len(buffers)), key=buffers.__getitem__)
        if buffers[i] > start:
            stalls.append(Stall("write buffers full", buffers[i] - start,
                                f"{len(buffers)} write misses pending"))
            start = buffers[i]
        buffers[i] = start + self.opt.write_clocks
        return start

    # ---- decode -----------------------------------------------------------------------
    def _fetch(self, index: int, clock: int) -> int:
        """`clock` plus the code-cache misses of fetching instruction `index`."""
        address, first, last, length = self.fetch[index]
        if last != self.fetched_line or first != last:
            misses = self.icache.read(address, length)
            self.fetched_line = last
            if misses:
                return clock + misses * self.opt.miss_clocks
        return clock

    def _decode(self, member: int, steps) -> tuple[int, str]:
        """The clock by which `member` is decoded, and what made it late (called in order).

        The FIFO decoder (P55C): two instructions per clock into a queue of `window`
        instructions, which an instruction may leave in the clock it is decoded [A00 §12].
        """
        index = steps[member][0]
        cause = "decode"
        clock = self.dec_clock
        if self.redirect > clock:
            clock, self.dec_used = self.redirect, 0
        fifo = self.fifo
        if self.fifo_on and member >= fifo:
            room = self.issued[member - fifo]
            if room > clock:
                clock, self.dec_used = room, 0
        if self.code_cache_on:  # (inline for speed: this runs for every instruction)
            address, first, last, length = self.fetch[index]
            if last != self.fetched_line or first != last:
                misses = self.icache.read(address, length)
                self.fetched_line = last
                if misses:
                    clock, self.dec_used = clock + misses * self.opt.miss_clocks, 0
                    cause = "I-cache miss"
        extra, mode = self.decode_costs[index]
        if extra and cause == "decode":
            cause = "prefix decode"
        if mode != "pair" or self.dec_used >= 2:
            if self.dec_used:
                clock += 1
            self.dec_used = 0
        clock += extra
        self.dec_clock = clock
        self.dec_used = 2 if mode == "alone" else self.dec_used + 1
        return clock, cause

    def _decode_slot(self, members: list[int], steps) -> tuple[int, str]:
        """The clock from which the slot may issue, and what made it late (called in order).

        The pipeline decoder (P54C): D1 decodes one issue slot per clock, after one clock per
        prefix of its instructions; it works at most `window` slots ahead of the slot that
        is issuing, and a decoded slot reaches EX `queue_clocks` later (D2). So the clocks
        of a multi-clock instruction hide the prefixes of the next `window` slots [A00 §12;
        GPBB ch.21, Listing 21.1 measured].
        """
        decoder = self.cpu.decoder
        clock = max(self.dec_clock, self.redirect)
        j = len(self.slot_issue)
        if self.on["decode.fifo"]:
            window = decoder.window
            room = self.slot_issue[j - window] if j >= window else j - window
            clock = max(clock, room)
        cause = "decode"
        extra = 0
        for member in members:
            index = steps[member][0]
            if self.on["cache.code"]:
                fetched = self._fetch(index, clock)
                if fetched != clock:
                    clock, cause = fetched, "I-cache miss"
            extra += self.decode_costs[index][0]
        if extra and cause == "decode":
            cause = "prefix decode"
        self.dec_clock = clock + 1 + extra
        return self.dec_clock + decoder.queue_clocks, cause

    def _decode_cost(self, s: StaticInfo) -> tuple[int, str]:
        """Extra decode clocks and how it shares a decode clock: fixed per instruction.

        'pair': two per clock; 'first': starts a decode clock but an unprefixed instruction
        may join it (a segment/REP prefix); 'alone': decoded by itself (66h/67h, or longer
        than 7 bytes). P55C: two instructions decode per clock if the first has no prefix,
        or only a segment/REP prefix, and the second has none [A00 §12]. P54C: every prefix
        (0Fh too, except on a near Jcc) costs a clock [A00 §12].
        """
        on, decoder = self.opt.on, self.cpu.decoder
        extra, mode = 0, "pair"
        if on("decode.prefix"):
            counts = {"66": s.op66, "seg": s.seg_prefixes, "rep": s.other_prefixes,
                      "0f": int(s.has_0f and not (s.kind == "jcc" and decoder.free_0f_on_jcc))}
            counted = {k: n for k, n in counts.items() if n and decoder.prefix_clocks[k]}
            if counted:
                extra = max(decoder.prefix_clocks[k] for k in counted) + \
                    decoder.extra_prefix_clocks * (sum(counted.values()) - 1)
                mode = "alone" if decoder.alone & counted.keys() else "first"
        if on("decode.long") and decoder.long_bytes is not None and \
                s.length > decoder.long_bytes:
            mode = "alone"
        return extra, mode

    # ---- how long a slot lasts --------------------------------------------------------
    def _duration(self, members: list[int], steps) -> int:
        """Clocks of a pair: the slower half, the imperfect-pairing matrix, FXCH's rule."""
        ui, vi = steps[members[0]][0], steps[members[1]][0]
        u, v = self.info[ui], self.info[vi]
        if v.instr.mnemonic == "fxch":
            after = steps[members[1] + 1][0] if members[1] + 1 < len(steps) else None
            imperfect = after is None or self.info[after].family != "x87"
            return self.cost[ui] + (1 if imperfect and self.on["x87.fxch"] else 0)
        key = (ui, vi)
        if key not in self.duration_cache:
            longer = max(self.cost[ui], self.cost[vi])
            if self.on["imperfect.rm_rmw"]:
                longer = max(longer, PAIR_MATRIX[_MEM_CLASS[u.tc.mem]][_MEM_CLASS[v.tc.mem]])
            self.duration_cache[key] = longer
        return self.duration_cache[key]

    def _clocks(self, s: StaticInfo) -> int:
        """Clocks the instruction holds its pipe when issued alone; x87 instructions release
        it when their trailing overlap clocks begin (the overlap is the hardware's, not a
        rule: `x87.latency` governs only the waits for results and for the FPU). -1 marks
        a cost that depends on the run (`_dynamic_clocks`)."""
        tc = s.tc
        if tc.data or any(_occupancy(v) != _occupancy(tc) for _, v in tc.variants):
            return -1
        if s.instr.mnemonic == "fxch" and not self.on["x87.fxch"]:
            return 0
        if s.family == "x87":
            return _occupancy(tc)
        return tc.clocks

    def _dynamic_clocks(self, s: StaticInfo, k: int, steps) -> int:
        """Clocks that depend on the run. A REP string instruction: base + per-iteration
        clocks for the iterations its memory accesses show [A00 §28.1]. BSF/BSR: about
        11 + 2n for n bits scanned [A97], 6 (BSF) / 7 (BSR) for a zero source [P54C-M].
        CPUID: 14 for leaf 0, 16 for the others [P54C-M]. 16-bit PUSHA/POPA: 9 when SP is
        divisible by 4, else 5 [A00 §28.1]. x87 instructions whose clocks follow an operand
        (a zero divide, FSIN/FCOS by their argument): the class for its note."""
        tc = s.tc
        if tc.data is None:
            return _occupancy(tc.for_note(self.notes.get(k)))
        if tc.data == "rep":
            return tc.clocks + tc.per_iteration * (len(steps[k][1]) // tc.accesses)
        if tc.data == "stack_alignment":  # the lowest stack address is SP (after PUSHA)
            accesses = steps[k][1]
            return 9 if accesses and min(a for a, _, _ in accesses) % 4 == 0 else tc.clocks
        note = self.notes.get(k)
        if note is None:
            return tc.clocks
        if tc.data == "bitscan":
            if note < 0:
                return 6 if s.instr.mnemonic == "bsf" else 7
            return tc.clocks + 2 * note
        return 14 if note == 0 else 16  # cpuid

    # ---- after the slot ---------------------------------------------------------------
    def _commit(self, members: list[int], steps, start: int, duration: int) -> None:
        end = start + duration
        prev: dict[str, bool] = {}
        penalty = 0
        first_time = self.first_time
        for j, member in enumerate(members):
            index, _, nxt = steps[member]
            s = self.info[index]
            self.issued.append(start)
            if member in self.cw_loads:  # FLDCW: a new precision for later FDIVs
                self.precision = _PRECISION[(self.cw_loads[member] >> 8) & 3]
            if first_time:
                self.seen.add(index)
            if s.writes:
                line = self.writer_names[index]  # how a later stall names this writer
                entry = (end, line)
                if s.tc.unit == "multiplier" and self.multiply_latency_on:
                    slow = (start + s.tc.result_latency, line)
                    for reg in s.writes:
                        self.ready[reg] = entry
                        self.late[reg] = slow
                else:
                    for reg in s.writes:
                        self.ready[reg] = entry
                        if self.late:
                            self.late.pop(reg, None)
                prev = {**prev, **self.written[index]} if prev else self.written[index]
            if s.family == "int":
                if s.kind in _BRANCHES and self.predict_on:
                    clocks = self._branch(s, nxt, pipe="UV"[j])
                    if clocks:
                        penalty = clocks
                        self.penalty = (clocks, reasons.mispredicted(
                            self.places.line(s.instr), s.instr.mnemonic.upper()))
                continue
            if s.family == "x87":
                self._commit_fp(s, start, self.notes.get(member))
            self.after_emms = s.instr.mnemonic == "emms"
            self.last_mode = s.family
        self.prev_writes = prev
        if self.slot_decoder:
            self.slot_issue.append(start)
        self.clock = end
        if self.late:  # results now ready are no longer late
            self.late = {r: v for r, v in self.late.items() if v[0] > end}
        if penalty:
            # the decoder restarts at the resolved target, its first slot issuing at
            # `end + penalty` (the penalty is the refill of the stages before EX)
            self.redirect = end + penalty - self.refill

    def _commit_fp(self, s: StaticInfo, start: int, note: int | None) -> None:
        if s.kind == "fxch":  # a rename: the pending results move with the registers
            a, b = self.top & 7, (self.top + s.fp_reads[1]) & 7
            self.fp_ready[a], self.fp_ready[b] = self.fp_ready[b], self.fp_ready[a]
            return
        tc = s.tc
        if s.instr.mnemonic in _FDIV:  # 19/33/39 clocks by the precision in force [A00 §28.2]
            tc = self._fdiv_class(s)
        tc = tc.for_note(note)  # a zero divide, FSIN/FCOS by argument (timing/operands.py)
        if self.on["x87.latency"]:
            self.fp_free = start + max(1, tc.clocks - tc.fp_overlap)
            if s.instr.mnemonic not in ("fnstsw", "fstsw", "fnstcw", "fstcw", "fldcw"):
                self.last_fp_end = start + max(1, tc.clocks - tc.int_overlap)
            if tc.unit == "divider":
                # FDIV and FSQRT use the FP multiplier that integer MUL/IMUL need [GPBB ch.63]
                self.multiplier_free = start + tc.clocks
                self.divider_free = start + tc.clocks - tc.divide_overlap
        if s.instr.mnemonic in ("fmul", "fmulp"):
            self.last_fmul = start
        if s.instr.mnemonic in ("fninit", "finit"):
            self.top, self.precision = 0, 64
            return
        self.top = (self.top - s.fp_push) & 7
        for i in s.fp_writes:
            self.fp_ready[(self.top + i) & 7] = start + tc.clocks
        self.top = (self.top + s.fp_pop) & 7

    def _fdiv_class(self, s: StaticInfo):
        key = (s.instr.index, self.precision)
        if key not in self.fdiv_classes:
            self.fdiv_classes[key] = timing_class(s.instr, self.precision)
        return self.fdiv_classes[key]

    def _branch(self, s: StaticInfo, nxt: int, pipe: str) -> int:
        """Predict, update, and return the penalty of a mispredicted control transfer."""
        if self.predict(s, nxt):
            return 0
        if s.kind == "jcc":
            u, v = self.opt.jcc_mispredict
            return u if pipe == "U" else v
        return self.opt.ret_mispredict if s.kind == "ret" else self.opt.jmp_mispredict

    def predict(self, s: StaticInfo, nxt: int) -> bool:
        """Whether the predictor gets the control transfer `s` -> step `nxt` right, updating
        it: the branch's only address-dependent event (`pentsim.timing.memo` asks it too)."""
        instr = s.instr
        program = self.program
        target = program.instructions[nxt].address if nxt >= 0 else -1
        taken = nxt != instr.index + 1
        p = self.predictor
        if s.kind in _CONDITIONAL:
            right = p.conditional(s.last_byte, taken, target, s.kind == "jcc")
        elif s.kind == "call":
            right = p.unconditional(s.last_byte, target)
            p.call(instr.next_address)
        elif s.kind == "ret":
            right = p.ret(s.last_byte, target) if nxt >= 0 else True
        elif target == instr.next_address:
            right = False  # a JMP to the next instruction never gets an entry [A00 §22.2]
        else:
            right = p.unconditional(s.last_byte, target)
        return right



    # ---- pipeline state (for pentsim.timing.memo) -------------------------------------
    # Every attribute `_reset_run` sets is pipeline state: what a later slot's timing may
    # depend on. `pipeline_state` gives it in a normal form, relative to the clock the next
    # slot may start at, with each clock capped where no later comparison can tell it from
    # the cap (the comparison is named beside each; slots start in order, so every later
    # `start` is at least `self.clock`). Equal forms mean equal timing of everything after;
    # `set_pipeline_state` puts a form back at another clock. The code and data caches, the
    # predictor and `seen` persist across runs and are not in it; neither are the run's
    # data (`cw_loads`, `notes`: read only at their own steps) and the code line last
    # fetched (which only decides which code-cache reads happen): `pentsim.timing.memo`
    # keys and replays those itself.
    PIPELINE_STATE = ("clock", "precision", "ready", "late", "penalty", "prev_writes",
                      "fp_ready", "fp_free", "last_fmul", "last_fp_end", "multiplier_free",
                      "divider_free", "top", "after_emms", "last_mode", "write_buffers",
                      "dec_clock", "dec_used", "issued", "slot_issue", "redirect")
    RUN_DATA = ("cw_loads", "notes", "fetched_line")

    def pipeline_state(self) -> tuple:
        """The pipeline state in its normal form (see above): a hashable tuple."""
        c = self.clock
        # store-early data wait `ready + 1 > start`: nothing ready before c can matter
        ready = tuple(sorted((reg, t - c, line) for reg, (t, line) in self.ready.items()
                             if t >= c))
        late = tuple(sorted((reg, t - c, line) for reg, (t, line) in self.late.items()))
        decoder = self._decoder_state(c)
        return (
            self.precision, ready, late, self.penalty,
            tuple(sorted(self.prev_writes.items())),
            tuple(max(t - c, -1) for t in self.fp_ready),  # `ready (+1) > start`
            max(self.fp_free - c, 0),  # `fp_free > start`
            max(self.last_fmul - c, -2),  # `last_fmul + 2 > start`
            max(self.last_fp_end - c, -4),  # `last_fp_end + 4 > start`
            max(self.multiplier_free - c, 0),  # `multiplier_free > start`
            max(self.divider_free - c, 0),  # `divider_free > start`
            self.top, self.after_emms, self.last_mode,
            # `buffers[i] > start`, then the earliest is reused: a multiset
            tuple(sorted(max(t - c, 0) for t in self.write_buffers)),
            decoder)

    def _decoder_state(self, c: int) -> tuple:
        """The decoder's part of `pipeline_state`. The next decode starts at the latest of
        the decoder's clock, the redirect of a mispredict and the FIFO's (or D1 window's)
        room, and the decoder's clock never goes back: so that start and its clocks-used
        say all, and a later redirect or room before it is as good as none."""
        fifo_rule = self.on["decode.fifo"]
        dec, redirect = self.dec_clock, self.redirect
        if self.slot_decoder:  # D1 waits for the slot `window` back (`_decode_slot`)
            window = self.cpu.decoder.window
            recent = self.slot_issue[-window:] if fifo_rule else []
            # in a run's first `window` slots the room is an absolute clock (len - window):
            # then the clock itself is part of the state
            full = len(self.slot_issue) >= window
            room = recent[0] if full and recent else len(recent) - window
            start = max(dec, redirect, room if fifo_rule else redirect)
            return (start - c, tuple(max(t, start) - c for t in recent), None if full else c)
        # the FIFO decoder: the first instruction of the next slot waits for the one `fifo`
        # steps back to have issued (`_decode`), when that many have run
        recent = list.__getitem__(self.issued, slice(-self.fifo, None)) if fifo_rule else []
        floor = max(redirect, recent[0]) if len(recent) == self.fifo else redirect
        used = self.dec_used
        if floor > dec:  # the next decode starts at `floor` with no instruction in it
            dec, used = floor - 1, 0
        start = max(dec, floor)
        return (dec - c, used, max(redirect, dec) - c,
                tuple(max(t, start) - c for t in recent))

    def set_pipeline_state(self, state: tuple, clock: int, step: int) -> None:
        """Put back a `pipeline_state` form, the next slot starting at `clock` with trace
        step `step`."""
        (self.precision, ready, late, self.penalty, prev, fp_ready, fp_free, last_fmul,
         last_fp_end, multiplier_free, divider_free, self.top, self.after_emms,
         self.last_mode, buffers, decoder) = state
        c = self.clock = clock
        self.ready = {reg: (c + t, line) for reg, t, line in ready}
        self.late = {reg: (c + t, line) for reg, t, line in late}
        self.prev_writes = dict(prev)
        self.fp_ready = [c + t for t in fp_ready]
        self.fp_free, self.last_fmul = c + fp_free, c + last_fmul
        self.last_fp_end, self.multiplier_free = c + last_fp_end, c + multiplier_free
        self.divider_free = c + divider_free
        self.write_buffers = [c + t for t in buffers]
        if self.slot_decoder:
            start, recent, _ = decoder
            self.dec_clock = self.redirect = c + start
            self.slot_issue = [c + t for t in recent]
        else:
            dec, self.dec_used, redirect, recent = decoder
            self.dec_clock, self.redirect = c + dec, c + redirect
            self.issued = RecentIssues(step - len(recent), [c + t for t in recent])


class RecentIssues(list):
    """The issue clocks of steps `first`, `first` + 1, ..., indexed by step like the whole
    list `P55CModel.issued` is: what `set_pipeline_state` restores (the FIFO decoder looks
    only `window` steps back)."""

    def __init__(self, first: int, clocks: list[int]):
        super().__init__(clocks)
        self.first = first

    def __getitem__(self, step):  # type: ignore[override]
        return list.__getitem__(self, step - self.first)
