"""Run a laid-out Program under unicorn in 32-bit mode, as an oracle for whole listings.

The program's own bytes are mapped at their own addresses (so every absolute address in the
code is right), with the same stack and the same return sentinel as `pentsim.exec`. A stub
runs FNINIT first, because a fresh unicorn starts with FPCW = 0 rather than the 0x037F a
program sees after reset (oracles.md, "Pitfall"). MMX registers are read through FP0..FP7,
the physical x87 registers, since unicorn 2.1 does not implement UC_X86_REG_MM0..7.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from pentsim.exec.compile import RETURN_SENTINEL
from pentsim.exec.machine import STACK_SIZE, STACK_TOP, Machine
from pentsim.isa.registers import GPR32
from pentsim.masm.program import Program

STUB = 0x00200000


@dataclass
class UnicornResult:
    gpr: dict[str, int]
    mm: list[int]
    segments: dict[str, bytes]
    stack: bytes


def run_unicorn(program: Program, entry: str, regs: Mapping[str, int],
                memory: Mapping[str, bytes], args: Sequence[int] = (),
                before_each: Callable | None = None) -> UnicornResult:
    """Run `entry` under unicorn; `before_each(mu, address)` is called before every
    instruction of the program (not of the FNINIT stub)."""
    import unicorn as uc
    from keystone import KS_ARCH_X86, KS_MODE_32, Ks
    from unicorn import x86_const as X

    mu = uc.Uc(uc.UC_ARCH_X86, uc.UC_MODE_32)
    for seg in program.segments:
        size = (len(seg.data) + 0xFFF) // 0x1000 * 0x1000
        if size:
            mu.mem_map(seg.base, size)
            mu.mem_write(seg.base, bytes(seg.data))
    mu.mem_map(STACK_TOP - STACK_SIZE, STACK_SIZE)
    mu.mem_map(STUB, 0x1000)
    mu.mem_map(RETURN_SENTINEL & ~0xFFF, 0x1000)

    machine = Machine(program)  # only to resolve names the way the simulator does
    for name, data in memory.items():
        mu.mem_write(machine.address(name), bytes(data))
    start = program.instructions[machine.entry_index(entry)].address
    stub = bytes(Ks(KS_ARCH_X86, KS_MODE_32).asm(f"fninit; jmp {start:#x}", STUB)[0])
    mu.mem_write(STUB, stub)

    esp = STACK_TOP
    for a in reversed(list(args)):
        esp -= 4
        mu.mem_write(esp, (a & 0xFFFFFFFF).to_bytes(4, "little"))
    esp -= 4
    mu.mem_write(esp, RETURN_SENTINEL.to_bytes(4, "little"))
    ids = [getattr(X, f"UC_X86_REG_{n.upper()}") for n in GPR32]
    for name, reg_id in zip(GPR32, ids):
        mu.reg_write(reg_id, regs.get(name, 0) if name != "esp" else esp)
    if before_each is not None:
        def hook(mu, address, size, user_data):
            if not STUB <= address < STUB + 0x1000:
                before_each(mu, address)
        mu.hook_add(uc.UC_HOOK_CODE, hook)
    mu.emu_start(STUB, RETURN_SENTINEL, count=10_000_000)
    fp = [mu.reg_read(getattr(X, f"UC_X86_REG_FP{i}"))[0] for i in range(8)]
    return UnicornResult(
        gpr={name: mu.reg_read(reg_id) for name, reg_id in zip(GPR32, ids)},
        mm=fp,
        segments={s.name: bytes(mu.mem_read(s.base, len(s.data)))
                  for s in program.segments if s.data},
        stack=bytes(mu.mem_read(STACK_TOP - STACK_SIZE, STACK_SIZE)),
    )


def assert_agrees_with_unicorn(program: Program, entry: str, regs: Mapping[str, int],
                               memory: Mapping[str, bytes], args: Sequence[int],
                               where: str) -> None:
    """Call `entry` on pentsim and under unicorn from the same state; compare the GPRs,
    the MMX registers (physical x87 significands), every data segment and the stack."""
    machine = Machine(program)
    for name, data in memory.items():
        machine.write(name, data)
    for name, value in regs.items():
        machine.set_register(name, value)
    machine.call(entry, args=args)
    oracle = run_unicorn(program, entry, regs, memory, args)
    assert {n: machine.state.gpr[i] for i, n in enumerate(GPR32)} == oracle.gpr, where
    assert machine.state.mant == oracle.mm, where
    for seg in program.segments:
        if seg.data:
            assert machine.read(seg.base, len(seg.data)) == oracle.segments[seg.name], \
                f"{where}: segment {seg.name}"
    assert machine.read(STACK_TOP - STACK_SIZE, STACK_SIZE) == oracle.stack, where
