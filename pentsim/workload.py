"""How a listing is run to be timed or checked: the call, its inputs, and a harness hook.

`pentsim schedule` and `pentsim diff` run listings many times (to time them, to check a
schedule on random inputs), so they carry what `pentsim report` takes (entry, cdecl
arguments, registers and memory to set first) as one value, plus, for kernels that a
harness feeds, a `setup` that maps buffers and writes tables into each fresh `Machine`
(as `pentsim.kernels.harness.KernelMachine` does).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from pentsim.exec.machine import DEFAULT_MAX_STEPS, CallResult, Machine
from pentsim.masm.program import Program
from pentsim.timing import Options, make_model
from pentsim.timing.timeline import Timeline


@dataclass(frozen=True)
class Workload:
    entry: str | None = None
    args: tuple[int, ...] = ()
    regs: Mapping[str, int] = field(default_factory=dict)
    memory: Mapping[str | int, bytes] = field(default_factory=dict)
    setup: Callable[[Machine], None] | None = None
    max_steps: int = DEFAULT_MAX_STEPS

    def machine(self, program: Program, trace: bool = False,
                vary: Callable[[Machine], None] | None = None) -> Machine:
        """A fresh machine for `program` with the harness set up and the inputs written;
        `vary` changes it between the two (the verifier's random inputs), so what the
        user fixed with `memory` and `regs` stays fixed."""
        machine = Machine(program, trace=trace)
        if self.setup is not None:
            self.setup(machine)
        if vary is not None:
            vary(machine)
        for where, data in self.memory.items():
            machine.write(where, data)
        for name, value in self.regs.items():
            machine.set_register(name, value)
        return machine

    def call(self, machine: Machine, max_steps: int | None = None) -> CallResult:
        return machine.call(self.entry, args=self.args,
                            max_steps=max_steps if max_steps is not None else self.max_steps)

    def time(self, program: Program, options: Options, warm: bool = False,
             model: str = "full") -> tuple[Timeline, CallResult]:
        """Run with a Trace and time the call on a fresh model: the first call, or with
        `warm` the second, the first having warmed the same model (as `time_call`)."""
        machine = self.machine(program, trace=True)
        timer = make_model(model, program, options)
        result = self.call(machine)
        if warm:
            timer.run(result.trace)
            result = self.call(machine)
        return timer.run(result.trace), result
