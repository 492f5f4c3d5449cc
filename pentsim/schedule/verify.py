"""Check a schedule by running it: the listing as written and as scheduled, on random
inputs, must end in the same state.

Each trial draws one input and runs both programs from it on the interpreter:

* registers: random GPRs, EFLAGS and MMX registers (then whatever the user fixed with
  `--set`; ESP is the call's);
* memory: the listing's data items and the harness's buffers, either as the listing
  defines them, or each one replaced by random bytes with probability 1/2, or all of them
  random (trials cycle through the three); what the user fixed with `--mem` stays.

A trial on which the listing as written faults or does not return (random data can make
a loop count huge or a pointer wild) tells nothing and is discarded; enough others must
remain (`min_trials`). Then the two final states are compared: the step count, every
writable memory region (data, stack, buffers) byte for byte, and the registers the
calling convention lets a caller see (`liveness.Convention`): with cdecl EAX, EDX, EBX,
ESI, EDI, EBP, ESP, DF, the x87 TOP, tag, control and status words, and every x87/MMX
register whose tag is not empty; with `all` every GPR, every flag and all eight
registers. This is the state the liveness analysis keeps live at the RET, so a schedule
that reorders dead writes passes, and one that breaks a live value does not.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from pentsim.exec.faults import ExecFault
from pentsim.exec.machine import Machine
from pentsim.isa import alu
from pentsim.isa.registers import GPR32
from pentsim.masm.program import Program
from pentsim.schedule.liveness import CDECL_REGISTERS, Convention
from pentsim.workload import Workload

MIN_TRIALS = 8
_TAG_EMPTY = 3


@dataclass
class Mismatch:
    trial: int
    inputs: str  # how the input was drawn
    differences: list[str]


@dataclass
class Verdict:
    convention: Convention
    compared: int = 0  # trials on which both ran and were compared
    discarded: int = 0  # trials on which the listing as written faulted or did not return
    mismatches: list[Mismatch] = field(default_factory=list)
    min_trials: int = MIN_TRIALS

    @property
    def ok(self) -> bool:
        return not self.mismatches and self.compared >= self.min_trials

    def summary(self) -> str:
        if self.mismatches:
            m = self.mismatches[0]
            return (f"on random input {m.trial} ({m.inputs}) the scheduled code ends in a "
                    f"different state: " + "; ".join(m.differences[:4]) +
                    (f"; and {len(m.differences) - 4} more" if len(m.differences) > 4 else ""))
        if self.compared < self.min_trials:
            return (f"only {self.compared} random inputs let the listing as written return "
                    f"({self.discarded} faulted or ran past the step limit); at least "
                    f"{self.min_trials} are needed to trust the check")
        return (f"{self.compared} random inputs end in the same state ({self.convention} "
                f"view" + (f"; {self.discarded} inputs discarded: the listing as written "
                            "faulted or did not return" if self.discarded else "") + ")")


@dataclass(frozen=True)
class _Input:
    description: str
    writes: tuple[tuple[int, bytes], ...]
    regs: tuple[tuple[str, int], ...]

    def apply(self, machine: Machine) -> None:
        for address, data in self.writes:
            machine.write(address, data)
        for name, value in self.regs:
            machine.set_register(name, value)


def _items(program: Program, machine: Machine) -> list[tuple[int, int, str]]:
    """What random inputs may replace: (address, size, name) of every writable data item
    and of every buffer the harness added."""
    items = [(d.address, len(d.data), d.name or f"{d.address:#x}") for d in program.data_items
             if d.data and _writable(machine, d.address)]
    segments = {s.name for s in program.segments} | {"stack"}
    return items + [(r.base, len(r.data), r.name) for r in machine.memory.regions
                    if r.name not in segments]


def _draw(rng: random.Random, trial: int, items: list[tuple[int, int, str]]) -> _Input:
    """One random input: registers always, data items by the trial's mode."""
    regs = [(r, rng.getrandbits(32)) for r in GPR32 if r != "esp"]
    regs.append(("eflags", rng.getrandbits(32) & (alu.STATUS | alu.DF)))
    regs += [(f"mm{i}", rng.getrandbits(64)) for i in range(8)]
    mode = trial % 3
    chosen = [] if mode == 0 else items if mode == 2 else \
        [it for it in items if rng.random() < 0.5]
    writes = tuple((address, rng.randbytes(size)) for address, size, _ in chosen)
    shown = ", ".join(name for _, _, name in chosen[:6]) + (" …" if len(chosen) > 6 else "")
    how = "the listing's data" if not chosen else \
        "all data random" if mode == 2 else f"random {shown}"
    return _Input(f"{how}, random registers", writes, tuple(regs))


def _writable(machine: Machine, address: int) -> bool:
    region, _ = machine.memory.find(address, 1)
    return region.writable


def observable(machine: Machine, convention: Convention) -> dict[str, int]:
    """The final registers a caller can see under `convention`, by name."""
    st = machine.state
    regs = GPR32 if convention == "all" else CDECL_REGISTERS
    out = {r: st.gpr[GPR32.index(r)] for r in regs}
    flags = alu.STATUS | alu.DF if convention == "all" else alu.DF
    out["eflags"] = st.eflags() & flags
    out.update(top=st.top, fpu_tags=st.tag_word(), fpu_cw=st.cw, fpu_sw=st.status_word())
    for i in range(8):
        if convention == "all" or st.tags[i] != _TAG_EMPTY:
            out[f"r{i} (MM{i})"] = st.physical(i)
    return out


def _differences(a: Machine, b: Machine, steps: tuple[int, int],
                 convention: Convention) -> list[str]:
    out = []
    if steps[0] != steps[1]:
        out.append(f"{steps[0]} instructions executed as written, {steps[1]} as scheduled")
    ra, rb = observable(a, convention), observable(b, convention)
    for name in ra.keys() | rb.keys():
        if ra.get(name) != rb.get(name):
            out.append(f"{name.upper()} {_hex(ra.get(name))} as written, "
                       f"{_hex(rb.get(name))} as scheduled")
    for region in a.memory.regions:
        if not region.writable:
            continue
        other = b.memory.region_named(region.name)
        theirs = other.data if other is not None else bytearray()
        if region.data != theirs:
            at = next((k for k in range(len(region.data))
                       if k >= len(theirs) or region.data[k] != theirs[k]), 0)
            address = region.base + at
            out.append(f"memory at {a.describe(address)} ({address:#010x}): "
                       f"{region.data[at:at + 8].hex(' ')} as written, "
                       f"{bytes(theirs[at:at + 8]).hex(' ')} as scheduled")
    return sorted(out)


def _hex(value: int | None) -> str:
    return "absent" if value is None else f"{value:#x}"


def verify(original: Program, scheduled: Program, workload: Workload,
           convention: Convention = "cdecl", trials: int = 32, seed: int = 0,
           min_trials: int = MIN_TRIALS) -> Verdict:
    """Run both programs on up to `trials` random inputs (drawing at most four times as
    many) and compare what they leave behind."""
    probe = workload.machine(original)
    items = _items(original, probe)
    limit = max(10 * workload.call(probe).steps, 100_000)
    verdict = Verdict(convention, min_trials=min_trials)
    rng = random.Random(seed)
    for trial in range(4 * trials):
        if verdict.compared >= trials:
            break
        drawn = _draw(rng, trial, items)
        a = workload.machine(original, vary=drawn.apply)
        try:
            steps_a = workload.call(a, limit).steps
        except ExecFault:
            verdict.discarded += 1
            continue
        b = workload.machine(scheduled, vary=drawn.apply)
        verdict.compared += 1
        try:
            steps_b = workload.call(b, limit).steps
        except ExecFault as e:
            verdict.mismatches.append(Mismatch(trial, drawn.description,
                                               [f"the scheduled code faulted: {e.render()}"]))
            continue
        diffs = _differences(a, b, (steps_a, steps_b), convention)
        if diffs:
            verdict.mismatches.append(Mismatch(trial, drawn.description, diffs))
    return verdict
