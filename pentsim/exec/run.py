"""One call of a program, as `Program.run` and `pentsim run` do it, and what it left behind."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pentsim.exec.machine import DEFAULT_MAX_STEPS, Machine, Trace
from pentsim.exec.state import TAG_EMPTY, CpuState
from pentsim.isa import f80, registers
from pentsim.masm.program import Program


def register_values(machine: Machine) -> dict[str, int]:
    """Every architectural register a user may ask about, by name."""
    return state_values(machine.state)


def state_values(st: CpuState) -> dict[str, int]:
    """`register_values` of a CpuState."""
    values = {name: st.gpr[n] for n, name in enumerate(registers.GPR32)}
    values["eflags"] = st.eflags()
    values.update({f"mm{i}": st.mant[i] for i in range(8)})
    values.update({f"st{j}": st.st(j) for j in range(8)})
    values.update(fpu_cw=st.cw, fpu_sw=st.status_word(), fpu_tags=st.tag_word())
    return values


def st_tags(values: Mapping[str, int]) -> list[int]:
    """The tags of ST(0) … ST(7) (0 valid, 1 zero, 2 special, 3 empty) from the tag word
    and the TOP field of the status word in `values` (as `register_values` gives them)."""
    if "fpu_tags" not in values:
        return [TAG_EMPTY] * 8
    top = (values.get("fpu_sw", 0) >> 11) & 7
    return [(values["fpu_tags"] >> (2 * ((top + j) & 7))) & 3 for j in range(8)]


@dataclass
class Run:
    """The final state of one call: registers, memory by symbol, steps, Trace, warnings."""

    machine: Machine
    steps: int
    trace: Trace | None
    warnings: list[str]
    initial: dict[str, int] = field(default_factory=dict)

    @property
    def program(self) -> Program:
        return self.machine.program

    @property
    def regs(self) -> dict[str, int]:
        return register_values(self.machine)

    def changed(self) -> set[str]:
        """Names of registers the call changed. ST(i) counts as changed when its tag did
        (it was filled or emptied) or when it holds a value both before and after and the
        value differs: the bits of an empty register mean nothing (MMX code leaves them
        behind, EMMS empties the tags), so a change to them is no change to ST(i)."""
        now = self.regs
        out = {k for k, v in now.items() if not k.startswith("st") and self.initial.get(k) != v}
        before, after = st_tags(self.initial), st_tags(now)
        for j in range(8):
            name = f"st{j}"
            if before[j] != after[j] or (after[j] != TAG_EMPTY and
                                         self.initial.get(name) != now[name]):
                out.add(name)
        return out

    def memory(self, symbol: str | int, size: int | None = None) -> bytes:
        return self.machine.read(symbol, size)

    def array(self, symbol: str | int, dtype, size: int | None = None) -> np.ndarray:
        return self.machine.read(symbol, size, dtype=dtype)

    def st_float(self, j: int) -> float:
        return f80.to_float(self.machine.state.st(j))


def run(program: Program, entry: str | None = None, regs: Mapping[str, int] | None = None,
        memory: Mapping[str | int, bytes | np.ndarray] | None = None,
        args: Sequence[int] = (), max_steps: int = DEFAULT_MAX_STEPS,
        trace: bool = False, engine: str = "scalar") -> Run:
    """Run `entry` (default: the END entry, else the first PROC) once from a fresh state.

    The start state is GPRs 0, ESP at the top of a 64 KiB stack, EFLAGS 2 and the FPU as
    after FNINIT; `regs` and `memory` (symbol or address -> bytes/array) change it first.
    `engine="batched"` runs it as the one lane of a `Batch` (no Trace), which must end the
    same way.
    """
    if engine == "batched":
        return _run_batched(program, entry, regs, memory, args, max_steps)
    machine = Machine(program, trace=trace)
    for where, data in (memory or {}).items():
        machine.write(where, data)
    for name, value in (regs or {}).items():
        machine.set_register(name, value)
    initial = register_values(machine)
    result = machine.call(entry, args=args, max_steps=max_steps)
    return Run(machine, result.steps, result.trace, result.warnings, initial)


def _run_batched(program: Program, entry: str | None, regs: Mapping[str, int] | None,
                 memory: Mapping[str | int, bytes | np.ndarray] | None, args: Sequence[int],
                 max_steps: int) -> Run:
    """`run` on a one-lane Batch; the Run holds a Machine with the lane's final state."""
    from pentsim.exec.batch import Batch

    batch = Batch(program, 1)
    for where, data in (memory or {}).items():
        batch.write(where, data)
    for name, value in (regs or {}).items():
        batch.set_register(name, value)
    initial = state_values(batch.cpu_state(0))
    result = batch.call(entry, args=args, max_steps=max_steps)
    result.raise_first()
    return Run(batch.lane_machine(0), int(result.steps[0]), None, result.warnings, initial)
