"""Simulated instructions per second of a functional run, beside unicorn on the same code.

Runs, in one process and side by side: an MMX loop (10 MMX + loop control instructions per
iteration) and the article's Z-buffer scanline (zbuf_scanline.asm, 256 pixels), each through
pentsim without a Trace, pentsim with a Trace, and unicorn (32-bit, same bytes at the same
addresses). Prints instructions per second; the project target for a functional run without
a Trace is 1,000,000 on a 2-core CI-class machine.

    python -m tools.bench_exec [--iterations N] [--repeat R]
"""

from __future__ import annotations

import argparse
import struct
import time
from pathlib import Path

from pentsim.exec import Machine
from pentsim.exec.compile import RETURN_SENTINEL
from pentsim.exec.machine import STACK_SIZE, STACK_TOP
from pentsim.masm import assemble, assemble_text

ROOT = Path(__file__).resolve().parents[1]
TARGET = 1_000_000

MMX_LOOP = """
.586
.MMX
.MODEL FLAT
.DATA
buf DQ 16 DUP(1234567890ABCDEFh)
iterations DD 100000
.CODE
mmx_loop PROC
    mov ecx, iterations
    mov esi, OFFSET buf
top:
    movq mm0, [esi]
    movq mm1, [esi+8]
    paddw mm0, mm1
    psrlw mm1, 2
    pmullw mm0, mm1
    pand mm0, mm1
    por mm1, mm0
    paddusb mm2, mm0
    psubw mm3, mm1
    movq [esi+16], mm0
    add eax, 4
    dec ecx
    jnz top
    emms
    ret
mmx_loop ENDP
END
"""


def _unicorn(program, entry: str, calls: int, memory: dict) -> float:
    """Seconds for `calls` calls of `entry` under unicorn."""
    import unicorn as uc
    from unicorn import x86_const as X

    mu = uc.Uc(uc.UC_ARCH_X86, uc.UC_MODE_32)
    for seg in program.segments:
        if seg.data:
            mu.mem_map(seg.base, (len(seg.data) + 0xFFF) // 0x1000 * 0x1000)
            mu.mem_write(seg.base, bytes(seg.data))
    mu.mem_map(STACK_TOP - STACK_SIZE, STACK_SIZE)
    mu.mem_map(RETURN_SENTINEL & ~0xFFF, 0x1000)
    machine = Machine(program)
    for name, data in memory.items():
        mu.mem_write(machine.address(name), data)
    start = program.instructions[machine.entry_index(entry)].address
    t0 = time.perf_counter()
    for _ in range(calls):
        mu.mem_write(STACK_TOP - 4, struct.pack("<I", RETURN_SENTINEL))
        mu.reg_write(X.UC_X86_REG_ESP, STACK_TOP - 4)
        mu.emu_start(start, RETURN_SENTINEL)
    return time.perf_counter() - t0


def _pentsim(program, entry: str, calls: int, memory: dict, trace: bool) -> tuple[float, int]:
    machine = Machine(program, trace=trace)
    for name, data in memory.items():
        machine.write(name, data)
    steps = 0
    t0 = time.perf_counter()
    for _ in range(calls):
        steps += machine.call(entry).steps
    return time.perf_counter() - t0, steps


def bench(name: str, program, entry: str, calls: int, memory: dict, repeat: int) -> bool:
    best = {"pentsim": float("inf"), "pentsim+trace": float("inf"), "unicorn": float("inf")}
    steps = 0
    for _ in range(repeat):
        seconds, steps = _pentsim(program, entry, calls, memory, trace=False)
        best["pentsim"] = min(best["pentsim"], seconds)
        seconds, _ = _pentsim(program, entry, calls, memory, trace=True)
        best["pentsim+trace"] = min(best["pentsim+trace"], seconds)
        best["unicorn"] = min(best["unicorn"], _unicorn(program, entry, calls, memory))
    print(f"{name}: {steps:,} instructions per run ({calls} call(s)), best of {repeat}")
    for who, seconds in best.items():
        print(f"  {who:<14} {steps / seconds:>14,.0f} instructions/s   ({seconds * 1e3:8.1f} ms)")
    rate = steps / best["pentsim"]
    print(f"  functional run without Trace: {rate / TARGET:.2f} x the target of {TARGET:,}/s")
    return rate >= TARGET


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--iterations", type=int, default=100_000, help="MMX loop iterations")
    parser.add_argument("--repeat", type=int, default=3, help="take the best of R runs")
    args = parser.parse_args()
    loop = assemble_text(MMX_LOOP, "mmx_loop.asm")
    ok = bench("MMX loop", loop, "mmx_loop", 1,
               {"iterations": struct.pack("<I", args.iterations)}, args.repeat)
    scanline = assemble(ROOT / "asm/article/zbuf_scanline.asm")
    colors = bytes(range(256)) * 2
    ok &= bench("Z-buffer scanline (zbuf_scanline.asm, 256 pixels)", scanline, "zbuf_scanline",
                400, {"n_pixels": struct.pack("<I", 256), "colors": colors}, args.repeat)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
