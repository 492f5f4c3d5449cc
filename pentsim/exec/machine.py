"""A loaded program ready to call: memory regions, state, compiled code, and the run loop.

`Machine` is what harnesses use (add a buffer, write inputs, call a routine, read outputs,
call again); `run()` is the one-shot form behind `Program.run` and `pentsim run`. A call
pushes the arguments (cdecl) and a return address that no code owns; the RET that jumps
there ends the call. With `trace=True` every executed instruction is recorded with its
memory accesses and where control went next; without it the loop does nothing but call
the compiled closures.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import groupby

import numpy as np

from pentsim.exec.compile import RETURN_SENTINEL, compile_program
from pentsim.exec.faults import ExecFault, Halt, RanPastEnd, StepLimit
from pentsim.exec.memory import Memory, MemoryFault, TracingMemory
from pentsim.exec.state import CpuState
from pentsim.isa import registers
from pentsim.isa.mnemonics import FAMILY
from pentsim.masm.errors import PentsimError, did_you_mean
from pentsim.masm.program import Instr, Program

STACK_SIZE = 64 * 1024
STACK_TOP = 0x00F00000  # the stack region is [STACK_TOP - STACK_SIZE, STACK_TOP)
BUFFER_BASE = 0x01000000  # harness buffers are placed from here, page by page
DEFAULT_MAX_STEPS = 50_000_000
STACK_WINDOW = 256  # ESP this close to the bottom of the stack when a push faults: overflow
STACK_RETURNS_SHOWN = 4  # return addresses a stack-overflow message lists, newest first
_BRANCH_KINDS = {"jcc", "loop", "loopcc", "jecxz"}


@dataclass(frozen=True, slots=True)
class MemAccess:
    address: int
    size: int
    write: bool


@dataclass(frozen=True, slots=True)
class TraceRecord:
    """One executed instruction: what it was, what memory it touched, where control went.

    `taken` is None for instructions that are not branches, True/False for conditional ones
    (Jcc, LOOP, JECXZ) and True for JMP, CALL and RET. `next_index` is -1 after the RET that
    ended the run.
    """

    instr: Instr
    accesses: tuple[MemAccess, ...]
    next_index: int
    taken: bool | None


class Trace:
    """The dynamic instruction stream of one call, stored compactly, read as records."""

    def __init__(self, program: Program, steps: list[tuple[int, tuple, int]],
                 start_cw: int = 0x037F, cw_loads: dict[int, int] | None = None,
                 notes: dict[int, int] | None = None):
        self.program = program
        self.steps = steps  # (instruction index, ((address, size, is_write), ...), next index)
        # the x87 control word at the start and the steps whose FLDCW changed it: FDIV's
        # clocks follow its precision control (docs/timing-rules.md#x87.latency)
        self.start_cw = start_cw
        self.cw_loads = cw_loads or {}
        # step -> what a probe (`Machine(probes=…)`) read just before that step ran: the
        # operand values some instructions' clocks depend on (timing/operands.py)
        self.notes = notes or {}

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self) -> Iterator[TraceRecord]:
        return (self.record(k) for k in range(len(self.steps)))

    def record(self, k: int) -> TraceRecord:
        index, accesses, nxt = self.steps[k]
        instr = self.program.instructions[index]
        kind = _kind(instr)
        if kind in _BRANCH_KINDS:
            taken: bool | None = nxt != index + 1
        elif kind in ("jmp", "call", "ret"):
            taken = True
        else:
            taken = None
        return TraceRecord(instr, tuple(MemAccess(*a) for a in accesses), nxt, taken)

    def transitions(self) -> list[tuple[int, str, str]]:
        """(step, from, to) each time execution moves between MMX and x87 instructions."""
        out, last = [], None
        for k, (index, _, _) in enumerate(self.steps):
            family = FAMILY[self.program.instructions[index].mnemonic]
            if family in ("mmx", "x87"):
                if last is not None and family != last:
                    out.append((k, last, family))
                last = family
        return out


def _raw(data) -> bytes:
    """The bytes of `data`; a numpy scalar or array gives its own bytes, never a count."""
    if isinstance(data, np.ndarray | np.generic):
        return data.tobytes()
    if isinstance(data, int):
        raise PentsimError(f"write wants bytes or a numpy value, not the int {data}",
                           "write (5).to_bytes(4, 'little') or np.uint32(5)")
    return bytes(data)


def _fitting(name: str, value: int, bits: int) -> int:
    """`value` as `bits` unsigned bits; it may be written signed (-1) or unsigned (0xFF),
    but a value outside both ranges is an error rather than silently cut."""
    if not -(1 << (bits - 1)) <= value < 1 << bits:
        shown = f"{value:#x}" if value >= 10 else str(value)
        raise PentsimError(f"{name} cannot hold {shown}: it has {bits} bits",
                           f"{name} takes {-(1 << (bits - 1))}..{(1 << bits) - 1} "
                           f"(or 0x0..{(1 << bits) - 1:#x})")
    return value & ((1 << bits) - 1)


def set_register(st: CpuState, name: str, value: int) -> None:
    """Set a register by name (eax…edi and their parts, mm0…mm7, eflags, fpu_cw) before a
    call; a value that does not fit it is an error, never truncated. ESP is the call's to
    set (it pushes the arguments and the return address)."""
    key = name.lower()
    if key == "eflags":
        st.set_eflags(_fitting(name, value, 32))
        return
    if key in ("fpu_cw", "cw"):
        st.cw = _fitting(name, value, 16)
        return
    reg = registers.lookup(key)
    if reg is None or reg.kind not in ("gpr", "mmx"):
        known = list(registers.GPR32) + [f"mm{i}" for i in range(8)] + ["eflags", "fpu_cw"]
        raise PentsimError(f"cannot set {name}", did_you_mean(name, known) or
                           "registers: eax…edi (and ax, al …), mm0…mm7, eflags, fpu_cw")
    if reg.full == "esp":
        raise PentsimError(f"cannot set {name}: the call sets ESP", "it starts at "
                           f"{STACK_TOP - 4:#010x} (the return address), 4 lower per "
                           "argument; pass arguments with --arg")
    value = _fitting(name, value, 8 * reg.size)
    if reg.kind == "mmx":
        st.mant[reg.number] = value
        st.sexp[reg.number] = 0xFFFF
        return
    full = registers.GPR32.index(reg.full)
    mask = reg.mask
    st.gpr[full] = (st.gpr[full] & ~mask & 0xFFFFFFFF) | ((value << reg.shift) & mask)


def _observed(op: Callable[[], int], observe: Callable[[Machine], None],
              machine: Machine) -> Callable[[], int]:
    """`op`, then `observe(machine)`, also when `op` ends the call (Halt) or faults."""
    def run() -> int:
        try:
            return op()
        finally:
            observe(machine)
    return run


def _kind(instr: Instr) -> str:
    from pentsim.isa.table import spec

    return spec(instr.mnemonic).kind


@dataclass
class CallResult:
    steps: int
    trace: Trace | None = None
    warnings: list[str] = field(default_factory=list)


class Machine:
    """A program mapped into memory with a stack, its code compiled, ready for calls."""

    def __init__(self, program: Program, trace: bool = False,
                 probes: Mapping[int, Callable[[CpuState, Memory], int]] | None = None):
        """`probes`: instruction index -> a function of the state before it runs, whose
        result a traced run records in `Trace.notes` for that step."""
        self.program = program
        self.probes = dict(probes or {})
        self.memory: Memory = TracingMemory() if trace else Memory()
        self.tracing = trace
        for seg in program.segments:
            if seg.data:
                self.memory.add_region(seg.name, seg.base, bytes(seg.data),
                                       writable=not seg.is_code)
        self.memory.add_region("stack", STACK_TOP - STACK_SIZE, STACK_SIZE)
        self._next_buffer = BUFFER_BASE
        self.state = CpuState()
        self.ops = compile_program(program, self.state, self.memory)

    # ---- memory by name -----------------------------------------------------------------
    def add_buffer(self, name: str, size_or_data: int | bytes | np.ndarray) -> int:
        """Map a named buffer (zeroed, or holding the given bytes) and return its address."""
        data = _raw(size_or_data) if not isinstance(size_or_data, int) else size_or_data
        size = data if isinstance(data, int) else len(data)
        base = self._next_buffer
        self.memory.add_region(name, base, data if not isinstance(data, int) else size)
        self._next_buffer = base + (size + 0xFFF) // 0x1000 * 0x1000 + 0x1000  # a guard page
        return base

    def address(self, where: str | int) -> int:
        """The address of a data symbol, code label or buffer name (or an address itself)."""
        if isinstance(where, int):
            return where
        symbols = {k.lower(): s for k, s in self.program.symbols.items()
                   if s.kind in ("data", "code")}
        if where.lower() in symbols:
            return symbols[where.lower()].value
        region = self.memory.region_named(where)
        if region is not None:
            return region.base
        names = list(symbols) + [r.name for r in self.memory.regions]
        raise PentsimError(f"no symbol or buffer named {where}", did_you_mean(where, names))

    def write(self, where: str | int, data: bytes | np.ndarray | np.generic) -> None:
        """Write bytes, or the bytes of a numpy array or scalar (np.uint32(5): 4 bytes)."""
        raw = _raw(data)
        address = self.address(where)
        region = next((r for r in self.memory.regions if r.base <= address < r.end), None)
        if region is None:
            raise PentsimError(f"{where} ({address:#010x}) is outside every memory region")
        if not region.writable:
            raise PentsimError(f"{where} is code, not data: pentsim does not modify code",
                               "write the inputs of a routine to its data symbols or buffers")
        if address + len(raw) > region.end:
            raise PentsimError(f"{len(raw)} bytes at {where} do not fit in its region "
                               f"({region.name} has {region.end - address} from there)")
        self.memory.write_bytes(address, raw)

    def read(self, where: str | int, size: int | None = None, dtype=None):
        """Bytes at a symbol (its whole definition by default), or a numpy view of them."""
        address = self.address(where)
        if size is None:
            size = self._symbol_length(where, address)
        data = self.memory.read_bytes(address, size)
        return np.frombuffer(data, dtype=dtype).copy() if dtype is not None else data

    def _symbol_length(self, where: str | int, address: int) -> int:
        if isinstance(where, str):
            for s in self.program.symbols.values():
                if s.name.lower() == where.lower() and s.kind == "data":
                    return s.length
            region = self.memory.region_named(where)
            if region is not None:
                return len(region.data)
        raise PentsimError(f"say how many bytes to read at {where}")

    def describe(self, address: int) -> str:
        """Where `address` is, for a message: `symbol+offset` inside the program's
        segments, `region+offset` inside the stack or a buffer, and for an address outside
        every region how far past the end of the region below it."""
        segments = {s.name for s in self.program.segments}
        regions = self.memory.regions
        inside = next((r for r in regions if r.base <= address < r.end), None)
        if inside is not None:
            if inside.name in segments:
                return self.program.nearest_symbol(address)
            off = address - inside.base
            return inside.name if not off else f"{inside.name}+{off:#x}"
        below = max((r for r in regions if r.end <= address), key=lambda r: r.end, default=None)
        if below is None or address - below.end >= 0x10000:
            return "no region near it"
        past = f"{address - below.end:#x} past the end of {below.name}"
        if below.name in segments:
            return f"{self.program.nearest_symbol(address)}, {past}"
        return past

    # ---- registers ----------------------------------------------------------------------
    def set_register(self, name: str, value: int) -> None:
        """Set a register before a call (see `set_register`)."""
        set_register(self.state, name, value)

    # ---- calls --------------------------------------------------------------------------
    def entry_index(self, entry: str | None) -> int:
        name = entry or self.program.entry or next(iter(self.program.procs), None)
        if name is None:
            if not self.program.instructions:
                raise PentsimError("the program has no instructions to run")
            return 0
        for proc in self.program.procs.values():
            if proc.name.lower() == name.lower():
                return self._index_at(proc.start, name)
        for s in self.program.symbols.values():
            if s.kind == "code" and s.name.lower() == name.lower():
                return self._index_at(s.value, name)
        labels = sorted({*self.program.procs, *(s.name for s in self.program.symbols.values()
                                                 if s.kind == "code")})
        raise PentsimError(f"unknown entry {name}", did_you_mean(name, labels) or
                           "entries: " + ", ".join(labels[:10]))

    def _index_at(self, address: int, name: str) -> int:
        instr = self.program.at(address)
        if instr is None:
            raise PentsimError(f"entry {name} has no instructions")
        return instr.index

    def call(self, entry: str | None = None, args: Sequence[int] = (),
             regs: Mapping[str, int] | None = None,
             max_steps: int = DEFAULT_MAX_STEPS,
             observe: Callable[[Machine], None] | None = None) -> CallResult:
        """Call `entry` like a cdecl function and run until it returns.

        `observe`, if given, is called with the machine once when the call starts (arguments
        and return address pushed) and again after every instruction, the RET that ends the
        call included; the step mode of the HTML report records registers with it. Without
        it the run loop is untouched."""
        pc = self.entry_index(entry)
        st = self.state
        for name, value in (regs or {}).items():
            self.set_register(name, value)
        esp = STACK_TOP
        values = [_fitting(f"argument {n}", a, 32) for n, a in enumerate(args, 1)]
        for a in reversed(values):
            esp -= 4
            self.memory.write(esp, 4, a)
        esp -= 4
        self.memory.write(esp, 4, RETURN_SENTINEL)
        st.gpr[4] = esp
        if isinstance(self.memory, TracingMemory):
            self.memory.log.clear()
        warned = len(st.warnings)
        compiled = self.ops
        if observe is not None:
            observe(self)
            self.ops = [_observed(op, observe, self) for op in compiled]
        try:
            if self.tracing:
                steps, trace = self._run_traced(pc, max_steps)
            else:
                steps, trace = self._run(pc, max_steps), None
        except ExecFault as e:
            raise self._locate(e) from None
        finally:
            self.ops = compiled
        return CallResult(steps, trace, st.warnings[warned:])

    def _run(self, pc: int, limit: int) -> int:
        ops, n = self.ops, -1
        self._pc = pc
        try:
            for n in range(limit):  # noqa: B007 - n is the step count when RET halts
                pc = ops[pc]()
        except Halt:
            return n + 1
        except ExecFault:
            self._pc = pc
            raise
        self._pc = pc
        raise StepLimit(f"stopped after {limit} steps without returning (raise --max-steps?)")

    def _run_traced(self, pc: int, limit: int) -> tuple[int, Trace]:
        ops, log = self.ops, self.memory.log  # type: ignore[attr-defined]
        loads = self.memory.cw_loads  # type: ignore[attr-defined]
        steps: list[tuple[int, tuple, int]] = []
        cw_at: dict[int, int] = {}
        notes: dict[int, int] = {}
        probes, state, memory = self.probes, self.state, self.memory
        start_cw = self.state.cw
        append = steps.append
        i = pc
        try:
            for _ in range(limit):
                i = pc
                if probes and i in probes:
                    notes[len(steps)] = probes[i](state, memory)
                pc = ops[i]()
                append((i, tuple(log), pc))
                log.clear()
                if loads:
                    cw_at[len(steps) - 1] = loads.pop()
        except Halt:
            append((i, tuple(log), -1))
            log.clear()
            return len(steps), Trace(self.program, steps, start_cw, cw_at, notes)
        except ExecFault:
            self._pc = i
            raise
        self._pc = pc
        raise StepLimit(f"stopped after {limit} steps without returning (raise --max-steps?)")

    def _locate(self, e: ExecFault) -> ExecFault:
        """Say which instruction faulted, where it is, and what the address was near."""
        instrs = self.program.instructions
        at = self._pc if 0 <= self._pc < len(instrs) else None
        if isinstance(e, RanPastEnd) and instrs:
            at = len(instrs) - 1  # name the last instruction: the RET belongs after it
            e.hint = e.hint or "a procedure ends with RET, which returns to its caller"
        if at is not None:
            instr = instrs[at]
            e.where = (f"{instr.loc}: {instr.text} (at {instr.address:#010x}, "
                       f"{self.program.nearest_symbol(instr.address)})")
        if isinstance(e, MemoryFault) and self._overflows_stack(e):
            e.message = self._stack_overflow()
            e.hint = "a procedure that calls itself needs a case that returns without calling"
        elif isinstance(e, MemoryFault):
            e.message += f" (nearest: {self.describe(e.address)})"
            if STACK_TOP <= e.address < STACK_TOP + 256 and not e.write:
                e.hint = ("the entry reads its arguments above ESP: pass them with --arg "
                          "(cdecl, the first --arg is [esp+4])")
        return e

    def _overflows_stack(self, e: MemoryFault) -> bool:
        """A write just below the stack while ESP is at its bottom: the stack is full."""
        bottom = STACK_TOP - STACK_SIZE
        return e.write and bottom - STACK_SIZE <= e.address < bottom and \
            self.state.gpr[4] < bottom + STACK_WINDOW

    def _stack_overflow(self) -> str:
        """How deep the calls went, and where the newest of them return to.

        The return addresses are read back from the stack: every word from ESP up that is
        the address just after a CALL (what a CALL pushes) counts as one nested call."""
        after_call = {i.next_address: i for i in self.program.instructions
                      if _kind(i) == "call"}
        esp = max(self.state.gpr[4], STACK_TOP - STACK_SIZE)
        words = self.memory.read_bytes(esp, STACK_TOP - esp)
        returns = [a for k in range(0, len(words) - 3, 4)
                   if (a := int.from_bytes(words[k:k + 4], "little")) in after_call]
        text = f"the stack overflowed ({STACK_SIZE // 1024} KiB) after {len(returns)} " \
               "nested call(s)"
        runs = [(a, len(list(group))) for a, group in groupby(returns)]
        if runs:
            shown = [f"{self.program.nearest_symbol(a)} (after the CALL at "
                     f"{after_call[a].loc.path.rsplit('/', 1)[-1]}:{after_call[a].loc.line})"
                     + (f" x{n}" if n > 1 else "") for a, n in runs[:STACK_RETURNS_SHOWN]]
            more = ", …" if len(runs) > STACK_RETURNS_SHOWN else ""
            text += "; return addresses, newest first: " + ", ".join(shown) + more
        return text


__all__ = ["CallResult", "Machine", "MemAccess", "Trace", "TraceRecord"]
