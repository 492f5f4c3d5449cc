"""The sentences a report gives for each failure to pair and each stall.

Every text here is written the way a teacher would say it: it names both instructions,
the one whose row it is on ("this one") and the other ("the next instruction (line 53)",
"line 50 (POR)"), and it starts with the short code the rule is known by (RAW EAX, NP,
U-only, AGI …), so a report reads `alone: RAW EAX: next instruction (line 53) reads EAX,
which this one writes` and `waited 1: store data not ready: stores MM1, which line 52 (POR)
writes; a store needs its data a clock early`. Stalls carry their reason code separately
(`Stall.reason`, the vocabulary of the summary's stall counts); their detail here is the
sentence after it.

Places: `line 53` when the program is one file, `zbuf_section2.inc:53` when it INCLUDEs
others. Data addresses are named as faults name them, `x0+0x10 (0x00400630)`.
"""

from __future__ import annotations

from bisect import bisect_right

from pentsim.exec.machine import STACK_SIZE, STACK_TOP
from pentsim.masm.program import Instr, Program

PLACE = "place"  # the format spec under which an `AddressStandIn` names its access


class AddressStandIn(int):
    """An access's address whose text the memoized model writes in at each replay
    (timing/memo.py): `Places.address` leaves it to `format(address, PLACE)`, so a stored
    detail names the access, not the address it had the first time."""


class Places:
    """Where instructions and data addresses are, in the words of a report."""

    def __init__(self, program: Program):
        self.many_files = len(set(program.files)) > 1
        symbols = sorted((s.value, s.name) for s in program.symbols.values()
                         if s.kind in ("code", "data"))
        self._starts = [v for v, _ in symbols]
        self._names = [n for _, n in symbols]
        self._segments = [(seg.base, seg.base + len(seg.data)) for seg in program.segments]
        self._cache: dict[int, str] = {}

    def line(self, instr: Instr) -> str:
        """`line 53`, or `zbuf_section2.inc:53` when several files are involved."""
        if self.many_files:
            return f"{instr.loc.path.replace(chr(92), '/').rsplit('/', 1)[-1]}:{instr.loc.line}"
        return f"line {instr.loc.line}"

    def of(self, instr: Instr) -> str:
        """`line 50 (POR)`: an instruction named by its place and mnemonic."""
        return f"{self.line(instr)} ({instr.mnemonic.upper()})"

    def inside(self, instr: Instr) -> str:
        """`line 53, MOVQ`: the same, for inside parentheses."""
        return f"{self.line(instr)}, {instr.mnemonic.upper()}"

    def address(self, address: int) -> str:
        """`x0+0x10 (0x00400630)` inside the program's data, `stack+0x1f0 (…)` on the
        stack, the bare address elsewhere (a harness buffer)."""
        if isinstance(address, AddressStandIn):
            return format(address, PLACE)
        text = self._cache.get(address)
        if text is None:
            text = f"{address:#010x}"
            name = self._name(address)
            if name:
                text = f"{name} ({text})"
            self._cache[address] = text
        return text

    def _name(self, address: int) -> str:
        if any(lo <= address < hi for lo, hi in self._segments):
            k = bisect_right(self._starts, address) - 1
            if k >= 0:
                off = address - self._starts[k]
                return self._names[k] + (f"+{off:#x}" if off else "")
        bottom = STACK_TOP - STACK_SIZE
        if bottom <= address < STACK_TOP:
            return f"stack+{address - bottom:#x}"
        return ""


# ---- why the next instruction did not pair with this one -------------------------------


def branch(next_: str) -> str:
    return f"branch: the next instruction ({next_}) cannot pair after a branch"


def never_pairs(mnemonic: str, next_: str) -> str:
    return f"NP: this one ({mnemonic}) never pairs, so the next instruction ({next_}) waits " \
        "for the next clock"


def only_in_v(mnemonic: str, next_: str) -> str:
    return (f"{mnemonic} pairs only in V: this one cannot be the first of a pair, so the next "
            f"instruction ({next_}) waits for the next clock")


def next_never_pairs(next_: str) -> str:
    return f"NP: the next instruction ({next_}) never pairs"


def next_only_in_u(next_: str) -> str:
    return f"the next instruction ({next_}) pairs only in U"


def next_mmx_external(next_: str) -> str:
    return (f"U-only: the next instruction ({next_}) accesses memory or a GPR, so it "
            "issues only in U")


def mmx_external(mnemonic: str, next_: str) -> str:
    return (f"U-only: this one ({mnemonic}) accesses memory or a GPR and pairs only with a "
            f"register-only MMX instruction; the next instruction ({next_}) is not one")


def displacement_and_immediate(next_: str, pairs_in_u: bool) -> str:
    then = "issues only in U" if pairs_in_u else "does not pair"
    return (f"displacement and immediate: the next instruction ({next_}) has both, so it "
            f"{then}")


def this_displacement_and_immediate(mnemonic: str, next_: str) -> str:
    return (f"displacement and immediate: this one ({mnemonic}) has both, so on this CPU "
            f"the next instruction ({next_}) cannot pair with it")


def two_imm32(mnemonic: str, next_: str) -> str:
    return (f"two 32-bit immediates: this one ({mnemonic}) and the next instruction ({next_}) "
            "each carry one, and on this CPU a pair carries at most one")


def next_prefixed(next_: str, names: str) -> str:
    return (f"prefix: the next instruction ({next_}) has a {names} prefix, so it issues "
            "only in U")


def first_execution(mnemonic: str, length: int, next_: str) -> str:
    return (f"first execution: the next instruction ({next_}) pairs with one run for the "
            f"first time only if that is 1 byte long; this one ({mnemonic}) is {length} bytes")


def unit_busy(unit: str, next_: str) -> str:
    return (f"{unit} busy: the next instruction ({next_}) needs the MMX {unit} too, and "
            "there is one")


def reads_what_this_writes(register: str, next_: str) -> str:
    return f"RAW {register}: the next instruction ({next_}) reads {register}, which this " \
           "one writes"


def writes_what_this_writes(register: str, next_: str) -> str:
    return f"WAW {register}: the next instruction ({next_}) also writes {register}"


def reads_flags(next_: str) -> str:
    return f"RAW flags: the next instruction ({next_}) reads the flags this one sets"


def x87_pairing(next_: str) -> str:
    return (f"x87: this one and the next instruction ({next_}) cannot pair: x87 "
            "instructions pair only as FLD, FADD, FMUL … followed by FXCH")


# ---- why this one waited (the detail after the stall's reason code) ---------------------


def mispredicted(branch_: str, mnemonic: str) -> str:
    return f"{mnemonic} at {branch_} was mispredicted"


def agi(register: str, writer: str | None) -> str:
    by = f", which {writer} wrote in the clock before" if writer else \
        ", written in the clock before"
    return f"{register} forms this one's address{by}"


def operand_late(register: str, writer: str) -> str:
    return f"reads {register}, which {writer} has not finished computing"


def store_data_late(register: str, writer: str) -> str:
    return f"stores {register}, which {writer} writes; a store needs its data a clock early"


def x87_operand_late(index: int, store: bool) -> str:
    what = "stores" if store else "reads"
    return f"{what} ST({index}) before the x87 instruction writing it has finished"


def misaligned(size: int, where: str) -> str:
    return f"{size}-byte access at {where} is misaligned"


def read_miss(where: str) -> str:
    return f"read at {where} missed the data cache"


def bank_conflict(partner: str) -> str:
    return f"this one and its U partner ({partner}) use the same cache bank"
