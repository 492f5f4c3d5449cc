"""Random straight-line listings for the scheduler's property tests, and the check that
any legal order of their block computes what the listing computes.

A program is one PROC: ESI points at `buf`, EDI at `buf + 8 + (offs AND 24)` (so, as
`offs` is random input, [EDI+d] sometimes is and sometimes is not [ESI+d']), then a body
of random integer, flag, partial-register, stack, MMX and x87 instructions, then RET.
Nothing in the body writes ESI, EDI or ESP (apart from balanced PUSH/POP), so no input
makes it fault, and every random input is a real test.
"""

from __future__ import annotations

import random
from pathlib import Path

from pentsim.masm import assemble
from pentsim.masm.program import Program
from pentsim.schedule import rewrite
from pentsim.schedule.access import access
from pentsim.schedule.blocks import find_blocks
from pentsim.schedule.deps import DepGraph, build
from pentsim.schedule.liveness import analyse
from pentsim.schedule.rewrite import BlockChange
from pentsim.schedule.verify import Verdict, verify
from pentsim.workload import Workload

HEAD = """.586
.MMX
.MODEL FLAT
.DATA
buf   DB 64 DUP(?)
offs  DD ?
v1    DD ?
v2    DD ?
q1    DQ ?
w1    DW ?
.CODE
f PROC
    mov  esi, OFFSET buf
    mov  edi, offs
    and  edi, 24
    add  edi, OFFSET buf + 8
"""
TAIL = """    ret
f ENDP
END f
"""

R32 = ("eax", "ebx", "ecx", "edx", "ebp")
R16 = ("ax", "bx", "cx", "dx")
R8 = ("al", "ah", "bl", "bh", "cl", "ch", "dl", "dh")
MM = tuple(f"mm{i}" for i in range(8))
ALU = ("add", "sub", "and", "or", "xor", "adc", "sbb")
CONDITIONS = ("e", "ne", "b", "a", "l", "ge", "s", "o", "p", "be")


def _mem32(rng: random.Random) -> str:
    return rng.choice([f"dword ptr [esi+{rng.randrange(0, 11) * 4}]",
                       f"dword ptr [edi+{rng.randrange(0, 5) * 4}]",
                       f"dword ptr [esi+{rng.randrange(0, 40)}]", "v1", "v2"])


def _mem64(rng: random.Random) -> str:
    return rng.choice([f"qword ptr [esi+{rng.randrange(0, 7) * 8}]",
                       f"qword ptr [edi+{rng.randrange(0, 3) * 8}]", "q1"])


def _integer(rng: random.Random) -> str:
    r, s = rng.choice(R32), rng.choice(R32)
    b, c = rng.choice(R8), rng.choice(R8)
    imm = rng.choice([0, 1, 2, 7, 255, -1, 0x12345678])
    forms = [
        f"mov {r}, {s}", f"mov {r}, {imm}", f"mov {r}, {_mem32(rng)}",
        f"mov {_mem32(rng)}, {r}", f"{rng.choice(ALU)} {r}, {s}",
        f"{rng.choice(ALU)} {r}, {imm}", f"{rng.choice(ALU)} {r}, {_mem32(rng)}",
        f"{rng.choice(ALU)} {_mem32(rng)}, {r}", f"cmp {r}, {s}", f"test {r}, {imm}",
        f"{rng.choice(['inc', 'dec', 'neg', 'not'])} {rng.choice([r, b])}",
        f"{rng.choice(['shl', 'shr', 'sar', 'rol', 'ror', 'rcl', 'rcr'])} {r}, "
        f"{rng.choice(['cl', '1', '3', '0', '31'])}",
        f"mov {b}, {c}", f"mov {b}, {imm & 0xFF}", f"add {b}, {c}", f"mov {b}, byte ptr w1",
        f"mov {rng.choice(R16)}, {rng.choice(R16)}", f"mov w1, {rng.choice(R16)}",
        f"movzx {r}, {b}", f"movsx {r}, {rng.choice(R16)}", f"set{rng.choice(CONDITIONS)} {b}",
        f"lea {r}, [{s}+{rng.choice(R32)}*2+5]", f"xchg {r}, {s}", f"imul {r}, {s}",
        f"imul {r}, {s}, {imm}", "mul ecx", "cdq", "cbw", "cwde", "clc", "stc",
        f"shld {r}, {s}, {rng.randrange(0, 32)}",
    ]
    return rng.choice(forms)


def _mmx(rng: random.Random) -> str:
    m, n = rng.choice(MM), rng.choice(MM)
    forms = [f"movq {m}, {n}", f"movq {m}, {_mem64(rng)}", f"movq {_mem64(rng)}, {m}",
             f"{rng.choice(['paddw', 'pxor', 'pand', 'psubd', 'pmullw', 'pcmpgtw'])} {m}, "
             f"{rng.choice([n, _mem64(rng)])}", f"psllq {m}, {rng.randrange(0, 64)}",
             f"movd {rng.choice(R32)}, {m}", f"movd {m}, {rng.choice(R32)}",
             f"punpcklbw {m}, {n}", "emms"]
    return rng.choice(forms)


def body(rng: random.Random, size: int, mmx: bool = True, x87: bool = True) -> list[str]:
    """`size` random instructions; PUSH/POP balanced, the x87 stack kept shallow."""
    lines: list[str] = []
    pushed = depth = 0
    for _ in range(size):
        kind = rng.random()
        if kind < 0.08:
            if pushed and rng.random() < 0.5:
                lines.append(f"pop {rng.choice(R32)}")
                pushed -= 1
            else:
                lines.append(f"push {rng.choice(R32 + ('esi', 'edi'))}")
                pushed += 1
        elif mmx and kind < 0.3:
            lines.append(_mmx(rng))
        elif x87 and kind < 0.4:
            line, depth = _x87(rng, depth)
            lines.append(line)
        else:
            lines.append(_integer(rng))
    lines += ["pop eax"] * pushed
    return lines


def _x87(rng: random.Random, depth: int) -> tuple[str, int]:
    if depth < 2 or (depth < 5 and rng.random() < 0.4):
        return rng.choice(["fld dword ptr v1", f"fild {_mem32(rng)}", "fld1",
                           "fld st(0)"]), depth + 1
    keep = ["fadd st, st(1)", "fmul st(1), st", "fxch st(1)", "fchs", f"fst {_mem32(rng)}"]
    pop = [f"fstp {_mem32(rng)}", f"fistp {_mem32(rng)}", "faddp st(1), st"]
    if rng.random() < 0.5:
        return rng.choice(keep), depth
    return rng.choice(pop), depth - 1


def listing(lines: list[str]) -> str:
    return HEAD + "".join(f"    {line}\n" for line in lines) + TAIL


def random_listing(rng: random.Random, size: int | None = None, **kinds) -> str:
    return listing(body(rng, size if size is not None else rng.randrange(4, 22), **kinds))


def write(text: str, folder: Path, name: str = "p.asm") -> Path:
    path = folder / name
    path.write_text(text, encoding="latin-1")
    return path


def the_block(program: Program):
    """The block holding the body (the PROC's only block that ends in RET)."""
    return max(find_blocks(program), key=lambda b: b.size)


def graph_of(program: Program, convention: str = "all") -> DepGraph:
    block = the_block(program)
    accesses = [access(i) for i in program.instructions]
    live = analyse(program, convention, accesses)
    return build(accesses[block.start:block.end], live.live_out(block.end - 1),
                 block.terminated)


def random_order(graph: DepGraph, rng: random.Random) -> tuple[int, ...]:
    """A random topological order of the graph (each ready instruction equally likely)."""
    done: list[int] = []
    placed: set[int] = set()
    while len(done) < graph.n:
        ready = [c for c in range(graph.n) if c not in placed and graph.preds[c] <= placed]
        c = rng.choice(ready)
        done.append(c)
        placed.add(c)
    return tuple(done)


def check_order(path: Path, order: tuple[int, ...], trials: int = 8, seed: int = 0) -> Verdict:
    """Run the listing as written and with its body block in `order` on random inputs."""
    program = assemble(path)
    block = the_block(program)
    instrs = tuple(program.instructions[block.start:block.end])
    change = BlockChange((block,), order, (), instrs, (0, 0))
    variant = rewrite.apply(program, [change])
    return verify(program, variant, Workload(), "all", trials, seed, min_trials=trials)
