"""A batch: N machines (lanes) that share one Program and advance together.

Why: a frame is hundreds of scanlines that run the same code on different data, and the
scalar interpreter pays its per-instruction Python dispatch once per scanline. A `Batch`
pays it once per instruction for all of them: every register is an array over the lanes
(`exec/lane_state.py`), every writable region one row per lane (`exec/lane_memory.py`),
and each instruction a closure over those arrays (`exec/lane_compile.py`). Everything a
lane does is what a scalar `Machine` would do with the same inputs, bit for bit, faults and
step limits included; tests/exec/test_batch_*.py hold the two engines to that.

How it runs:

- Lockstep. While the lanes agree on every branch, slot k is lane k and the loop is the
  scalar one: `pc = ops[pc]()`.
- Divergence (SIMT). When a branch sends lanes to different places, the lanes split into
  groups by their next instruction. Every lane's state then lives in a `Home`; the group
  with the lowest PC is loaded into the slots (padded with repeats of its own lanes) and
  runs, until it reaches the PC of a waiting group (they merge) or passes it (it waits and
  the lowest runs). Loops therefore run their remaining iterations while the lanes that
  left wait after the loop, and the groups meet again where their paths join. A batch
  without divergence never builds a Home.
- Fallback. An instruction the lane code does not cover (every x87 instruction, DIV, the
  forms `lane_compile` leaves out, instructions added to the table later), or a step the
  lanes cannot take together (a memory operand outside one region: a fault, or lanes in
  different buffers), runs lane by lane through the scalar closures of a `Machine` whose
  regions are pointed at that lane's rows. The scalar code is then also what raises the
  fault, so its message (instruction, address, nearest symbol) is the scalar one; the
  batch adds the lane. `scalar_steps` counts these lane-steps.
- Traces: a batch records none. What needs a Trace (`render --report`, the timing model)
  runs the scalar engine. A call can list every lane's memory accesses, though
  (`log_accesses`, `exec/lane_access.py`): what a sampled timing replays into its data
  cache for the calls it does not time.

The API follows `Machine`: `add_buffer`, `write` (the same bytes in every lane) and
`write_lanes` (a row per lane), `read`, `set_register`, `call` with per-lane arguments, and
`cpu_state(lane)` for one lane's registers as a `CpuState`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pentsim.exec.compile import RETURN_SENTINEL
from pentsim.exec.faults import ExecFault, Halt, StepLimit
from pentsim.exec.lane_access import AccessLog
from pentsim.exec.lane_compile import build_lanes
from pentsim.exec.lane_memory import LaneMemory
from pentsim.exec.lane_operands import HALTED, Diverge, LaneContext, NeedsScalar
from pentsim.exec.lane_state import Home, LaneState
from pentsim.exec.machine import (
    DEFAULT_MAX_STEPS,
    STACK_TOP,
    Machine,
    _fitting,
    _raw,
    set_register,
)
from pentsim.exec.memory import MemoryFault
from pentsim.exec.state import CpuState
from pentsim.isa import registers
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program

DEAD = -2  # a slot whose lane faulted in the scalar path
_NEVER = 1 << 62  # a watch PC no instruction has


@dataclass
class BatchResult:
    """One call of every lane: steps per lane, the lanes that faulted, warnings."""

    steps: np.ndarray  # int64 per lane (a faulted lane's count stops at its fault)
    faults: dict[int, ExecFault] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    accesses: AccessLog | None = None  # every lane's memory accesses, when asked for

    def raise_first(self) -> None:
        """Raise the fault of the lowest faulting lane, if any lane faulted."""
        if self.faults:
            raise self.faults[min(self.faults)]


class Batch:
    """`lanes` copies of one program's machine (see the module docstring)."""

    def __init__(self, program: Program, lanes: int):
        if lanes < 1:
            raise PentsimError(f"a batch needs at least one lane, not {lanes}")
        self.program = program
        self.lanes = lanes
        self.scalar = Machine(program)  # the fallback; its regions point at lane rows
        self.memory = LaneMemory(lanes)
        for region in self.scalar.memory.regions:
            data = bytes(region.data)
            self.memory.add_region(region.name, region.base,
                                   data if data.strip(b"\0") else len(data), region.writable)
        self.state = LaneState(lanes)
        ctx = LaneContext(program, self.state, self.memory)
        built = [build_lanes(instr, ctx) for instr in program.instructions]
        self.ops = [op if op is not None else _scalar_only for op in built]
        self.lane_steps = 0  # every lane's steps, all calls
        self.scalar_steps = 0  # of those, the ones taken lane by lane (the fallback)
        self.divergences = 0  # steps after which the lanes of a group went different ways
        self._faults: dict[int, ExecFault] = {}
        self._addresses: dict[str, int] = {}
        self._identity = np.arange(lanes)
        self._slot_lane = self._identity
        self._real = lanes  # slots 0.._real-1 hold distinct lanes; the rest repeat them
        self._mirror = self._identity

    # ---- memory and registers -----------------------------------------------------------
    def add_buffer(self, name: str, size_or_data: int | bytes | np.ndarray) -> int:
        """Map a named buffer in every lane (zeroed, or holding the given bytes in each)."""
        data = size_or_data if isinstance(size_or_data, int) else _raw(size_or_data)
        base = self.scalar.add_buffer(name, len(data) if not isinstance(data, int) else data)
        self.memory.add_region(name, base, data)
        self._addresses.clear()
        return base

    def address(self, where: str | int) -> int:
        """The address of a data symbol, code label or buffer name (Machine.address),
        remembered: the harness writes the same variables before every call."""
        if isinstance(where, int):
            return where
        found = self._addresses.get(where)
        if found is None:
            found = self._addresses[where] = self.scalar.address(where)
        return found

    def write(self, where: str | int, data: bytes | np.ndarray | np.generic) -> None:
        """Write the same bytes in every lane (a numpy value writes its own bytes)."""
        raw = _raw(data)
        self._write(where, np.frombuffer(raw, np.uint8))

    def write_lanes(self, where: str | int, data: np.ndarray) -> None:
        """Write row k of `data` (any dtype; its bytes) in lane k."""
        data = np.ascontiguousarray(data)
        if len(data) != self.lanes:
            raise PentsimError(f"write_lanes wants one row per lane ({self.lanes}), "
                               f"not {len(data)}")
        self._write(where, data.reshape(self.lanes, -1).view(np.uint8))

    def _write(self, where: str | int, raw: np.ndarray) -> None:
        try:
            self.memory.write_bytes(self.address(where), raw)
        except MemoryFault:
            raise PentsimError(f"{raw.shape[-1]} bytes at {where} do not fit in its "
                               "region") from None

    def read(self, where: str | int, size: int | None = None, dtype=None) -> np.ndarray:
        """(lanes, size) bytes at a symbol or address, or (lanes, size // itemsize) of
        `dtype`."""
        address = self.address(where)
        if size is None:
            size = self.scalar._symbol_length(where, address)
        data = self.memory.read_bytes(address, size)
        return data.view(dtype) if dtype is not None else data

    def set_register(self, name: str, values: int | Sequence[int] | np.ndarray) -> None:
        """Set a register in every lane (one value, or one per lane), as
        `Machine.set_register` does."""
        key = name.lower()
        per_lane = np.broadcast_to(np.asarray(values, dtype=object), (self.lanes,))
        for value in dict.fromkeys(int(v) for v in per_lane):  # the scalar rules: names,
            set_register(CpuState(), name, value)  # ranges and ESP refuse what they refuse
        if key in registers.GPR32:
            self.state.gpr[registers.GPR32.index(key)] = _uint(per_lane, 32)
            return
        if key.startswith("mm") and registers.lookup(key) is not None:
            n = registers.lookup(key).number
            self.state.sync_sexp()
            self.state.mm[n] = _uint(per_lane, 64)
            self.state.sexp[n] = 0xFFFF
            return
        self.set_cpu_states([_with_register(self.cpu_state(k), name, int(v))
                             for k, v in enumerate(per_lane)])

    def set_cpu_states(self, states: Sequence[CpuState]) -> None:
        """Give lane k the registers, flags and x87 state of states[k]."""
        if len(states) != self.lanes:
            raise PentsimError(f"set_cpu_states wants one state per lane ({self.lanes})")
        out: dict[str, list] = {}
        for cpu in states:
            for key, value in _scalar_fields(cpu).items():
                out.setdefault(key, []).append(value)
        _store_fields(self.state, out, self._identity)

    def lane_machine(self, lane: int) -> Machine:
        """A scalar Machine holding lane `lane`'s registers and memory (a copy)."""
        m = Machine(self.program)
        for buffer in self.scalar.memory.regions[len(m.memory.regions):]:
            m.add_buffer(buffer.name, len(buffer.data))
        for region, mine in zip(m.memory.regions, self.memory.regions):
            region.data[:] = mine.lane_view(lane)
        cpu, st = self.cpu_state(lane), m.state
        st.gpr[:], st.mant[:], st.sexp[:], st.tags[:] = cpu.gpr, cpu.mant, cpu.sexp, cpu.tags
        st.flags, st.top, st.cw, st.sw, st.mmx_since = cpu.flags, cpu.top, cpu.cw, cpu.sw, \
            cpu.mmx_since
        return m

    def cpu_state(self, lane: int) -> CpuState:
        """Lane `lane`'s registers as a scalar CpuState (EFLAGS materialised)."""
        self.state.sync_sexp()
        self.state.settle()
        cpu = CpuState()
        _load_scalar(cpu, self.state, lane, self.state.lazy)
        cpu.eflags()
        return cpu

    # ---- calls ---------------------------------------------------------------------------
    def call(self, entry: str | None = None, args: Sequence[int | np.ndarray] = (),
             regs: Mapping[str, int | np.ndarray] | None = None,
             max_steps: int = DEFAULT_MAX_STEPS, log_accesses: bool = False) -> BatchResult:
        """Call `entry` in every lane like a cdecl function (arguments: one value, or one
        per lane) and run until every lane has returned or faulted. `log_accesses`: list
        every lane's memory accesses in `result.accesses` (an AccessLog)."""
        pc = self.scalar.entry_index(entry)
        for name, value in (regs or {}).items():
            self.set_register(name, value)
        esp = STACK_TOP - 4 * (len(args) + 1)
        words = [np.full(self.lanes, RETURN_SENTINEL, np.uint32)]
        for n, a in enumerate(args, 1):  # an argument that does not fit is refused, not cut
            for value in dict.fromkeys(int(v) for v in np.ravel(a)):
                _fitting(f"argument {n}", value, 32)
        words += [np.broadcast_to(np.asarray(a, dtype=np.int64) & 0xFFFFFFFF,
                                  (self.lanes,)).astype(np.uint32) for a in args]
        self.write_lanes(esp, np.stack(words, axis=1))
        self.state.gpr[4] = np.full(self.lanes, esp, np.uint32)
        result = BatchResult(np.zeros(self.lanes, np.int64))
        warned = len(self.scalar.state.warnings)
        if log_accesses:
            result.accesses = self.memory.log = AccessLog(self.lanes)
        try:
            self._run(pc, max_steps, result)
        finally:
            self.memory.log = None
        result.warnings = self.scalar.state.warnings[warned:]
        return result

    def _run(self, pc: int, limit: int, result: BatchResult) -> None:
        """Run the groups until every lane has returned or faulted (module docstring)."""
        steps = result.steps
        self._faults = result.faults
        pending: dict[int, np.ndarray] = {}  # pc -> lanes waiting there (in the Home)
        group = self._identity  # the lanes in slots 0.._real-1
        home: Home | None = None
        while True:
            budget = limit - int(steps[group].max())
            watch = min(pending) if pending else _NEVER
            pc, done, event = self._advance(pc, budget, watch)
            steps[group] += done
            self.lane_steps += done * len(group)
            if isinstance(event, Halt):
                moves = {}
            elif isinstance(event, Diverge):
                self.divergences += 1
                nxt = event.next[:len(group)]
                moves = {w: group[nxt == w] for w in np.unique(nxt).tolist() if w >= 0}
            else:  # out of steps, or at the watch PC
                over = steps[group] >= limit
                for lane in group[over].tolist():
                    result.faults[lane] = self._fault(StepLimit(
                        f"stopped after {limit} steps without returning (raise "
                        "--max-steps?)"), pc, lane)
                moves = {pc: group[~over]} if not over.all() else {}
            if not moves and not pending and home is None:
                return  # the lanes finished together: the slots hold them in order
            if home is None:
                home = Home(self.state)
            self.state.save(home, self._slot_lane[:self._real])
            for where, lanes in moves.items():
                pending[where] = np.union1d(pending[where], lanes) if where in pending \
                    else lanes
            if not pending:
                self._load(home, self._identity)
                return
            pc = min(pending)
            group = pending.pop(pc)
            self._load(home, group)

    def _load(self, home: Home, lanes: np.ndarray) -> None:
        """Fill the slots with `lanes` (repeated to fill them all) from the Home."""
        n = self.lanes
        self._real = len(lanes)
        self._mirror = np.arange(n) % self._real
        self._slot_lane = lanes[self._mirror]
        self.state.load(home, self._slot_lane)
        self.memory.set_slots(self._slot_lane)

    def _advance(self, pc: int, budget: int, watch: int) -> tuple[int, int, BaseException | None]:
        """Run the loaded group up to `budget` steps or until its PC reaches `watch`:
        (pc, steps done, the Halt or Diverge that stopped it, or None)."""
        ops, done, k = self.ops, 0, 0
        while done < budget:
            try:
                if watch == _NEVER:
                    for k in range(done, budget):  # noqa: B007 - k counts the steps if an op raises
                        pc = ops[pc]()
                else:
                    for k in range(done, budget):
                        pc = ops[pc]()
                        if pc >= watch:
                            return pc, k + 1, None
                return pc, budget, None
            except NeedsScalar:
                try:
                    pc = self._fallback(pc)
                except (Halt, Diverge) as e:
                    return pc, k + 1, e
                done = k + 1
                if pc >= watch:
                    return pc, done, None
            except (Halt, Diverge) as e:
                return pc, k + 1, e
        return pc, done, None

    # ---- the scalar path --------------------------------------------------------------------
    def _fallback(self, index: int) -> int:
        """Run instruction `index` lane by lane through the scalar closures; the next index
        if every slot agrees, else raises Diverge (or Halt)."""
        st, machine = self.state, self.scalar
        st.sync_sexp()
        st.settle()
        real, lanes = self._real, self._slot_lane[:self._real].tolist()
        if self.memory.log is not None:
            self.memory.log.unlogged.update(lanes)
        op, cpu = machine.ops[index], machine.state
        regions = list(zip(machine.memory.regions, self.memory.regions))
        lazy = st.lazy
        out: dict[str, list[int]] = {}
        nxt = np.empty(real, np.int64)
        for s, lane in enumerate(lanes):
            for scalar_region, lane_region in regions:
                scalar_region.data = lane_region.lane_view(lane)
            _load_scalar(cpu, st, s, lazy)
            try:
                nxt[s] = op()
            except Halt:
                nxt[s] = HALTED
            except ExecFault as e:
                self._faults[lane] = self._fault(e, index, lane)
                nxt[s] = DEAD
            for key, value in _scalar_fields(cpu).items():
                out.setdefault(key, []).append(value)
        self.scalar_steps += real
        _store_fields(st, out, self._mirror)
        first = int(nxt[0])
        if (nxt == first).all():
            if first >= 0:
                return first
            if first == HALTED:
                raise Halt
        raise Diverge(nxt[self._mirror])

    def _fault(self, e: ExecFault, index: int, lane: int) -> ExecFault:
        """The scalar engine's located fault, naming the lane."""
        self.scalar._pc = index
        located = self.scalar._locate(e)
        if self.lanes > 1:
            located.message += f" [lane {lane}]"
        located.lane = lane  # type: ignore[attr-defined]
        return located


def _scalar_only() -> int:
    raise NeedsScalar


def _uint(values: np.ndarray, bits: int) -> np.ndarray:
    mask = (1 << bits) - 1
    return np.array([int(v) & mask for v in values], np.uint32 if bits == 32 else np.uint64)


def _with_register(cpu: CpuState, name: str, value: int) -> CpuState:
    """`cpu` after `machine.set_register` (the scalar rules: names, aliases, masks)."""
    set_register(cpu, name, value)
    return cpu


_GPR_NAMES = registers.GPR32


def _load_scalar(cpu: CpuState, st: LaneState, s: int, lazy: tuple | None) -> None:
    """Slot s of the lane state into a scalar CpuState (the lazy record as ints)."""
    cpu.gpr[:] = [int(g[s]) for g in st.gpr]
    cpu.flags = int(st.flags[s])
    if lazy is not None:
        fn, a, b, r, size, cf = lazy
        cpu.lazy = (fn, _at(a, s), _at(b, s), _at(r, s), size, _at(cf, s))
        cpu.lazy_writes = st.lazy_writes
    else:
        cpu.lazy, cpu.lazy_writes = None, 0
    cpu.mant[:] = st.mm[:8, s].tolist()
    cpu.sexp[:] = st.sexp[:, s].tolist()
    cpu.tags[:] = st.tags[s].tolist()
    cpu.top, cpu.cw, cpu.sw = int(st.top[s]), int(st.cw[s]), int(st.sw[s])
    since = int(st.mmx_since[s])
    cpu.mmx_since = None if since < 0 else since


def _at(x, s: int) -> int:
    return int(x[s]) if isinstance(x, np.ndarray) and x.ndim else int(x)


def _scalar_fields(cpu: CpuState) -> dict[str, object]:
    return {"gpr": list(cpu.gpr), "flags": cpu.flags, "lazy": cpu.lazy,
            "lazy_writes": cpu.lazy_writes, "mant": list(cpu.mant), "sexp": list(cpu.sexp),
            "tags": list(cpu.tags), "top": cpu.top, "cw": cpu.cw, "sw": cpu.sw,
            "mmx_since": -1 if cpu.mmx_since is None else cpu.mmx_since}


def _store_fields(st: LaneState, out: dict[str, list], mirror: np.ndarray) -> None:
    """Per-slot scalar states (`_scalar_fields` lists, slots 0..m-1) into the lane state;
    slot s >= m repeats slot mirror[s]."""
    gpr = np.array(out["gpr"], np.uint32).T[:, mirror]
    for n in range(8):
        st.gpr[n] = gpr[n]
    st.mm[:8] = np.array(out["mant"], np.uint64).T[:, mirror]
    st.sexp[:] = np.array(out["sexp"], np.uint16).T[:, mirror]
    st.tags[:] = np.array(out["tags"], np.uint8)[mirror]
    for name in ("top", "cw", "sw", "mmx_since"):
        getattr(st, name)[:] = np.array(out[name])[mirror]
    st.mmx_ready, st.sexp_pending = False, 0
    _store_flags(st, out, mirror)


def _store_flags(st: LaneState, out: dict[str, list], mirror: np.ndarray) -> None:
    """Keep the slots' EFLAGS lazy when they all hold the same kind of record, else make
    each real first."""
    lazy, writes, flags = out["lazy"], out["lazy_writes"], out["flags"]
    kinds = {(x[0], x[4]) if x is not None else None for x in lazy}
    if len(kinds) == 1 and len(set(writes)) == 1:
        st.flags = np.array(flags, np.uint32)[mirror]
        kind = next(iter(kinds))
        if kind is None:
            st.lazy, st.lazy_writes = None, 0
            return
        fn, size = kind
        wide = np.uint64 if any(x[3] >> 32 for x in lazy) else np.uint32
        a, b, r, cf = (np.array([x[i] for x in lazy], t)[mirror]
                       for i, t in ((1, np.uint32), (2, np.uint32), (3, wide), (5, np.uint32)))
        st.lazy, st.lazy_writes = (fn, a, b, r, size, cf), writes[0]
        return
    real = []
    for f, x, w in zip(flags, lazy, writes):
        if x is not None:
            f = (f & ~w) | x[0](x[1], x[2], x[3], x[4], x[5])
        real.append(f)
    st.flags = np.array(real, np.uint32)[mirror]
    st.lazy, st.lazy_writes = None, 0


__all__ = ["Batch", "BatchResult"]
