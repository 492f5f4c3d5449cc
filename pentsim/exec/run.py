"""One call of a program, as `Program.run` and `pentsim run` do it, and what it left behind."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pentsim.exec.machine import DEFAULT_MAX_STEPS, Machine, Trace
from pentsim.exec.state import TAG_EMPTY
from pentsim.isa import f80, registers
from pentsim.masm.program import Program


def register_values(machine: Machine) -> dict[str, int]:
    """Every architectural register a user may ask about, by name."""
    st = machine.state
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
        trace: bool = False) -> Run:
    """Run `entry` (default: the END entry, else the first PROC) once from a fresh state.

    The start state is GPRs 0, ESP at the top of a 64 KiB stack, EFLAGS 2 and the FPU as
    after FNINIT; `regs` and `memory` (symbol or address -> bytes/array) change it first.
    """
    machine = Machine(program, trace=trace)
    for where, data in (memory or {}).items():
        machine.write(where, data)
    for name, value in (regs or {}).items():
        machine.set_register(name, value)
    initial = register_values(machine)
    result = machine.call(entry, args=args, max_steps=max_steps)
    return Run(machine, result.steps, result.trace, result.warnings, initial)
