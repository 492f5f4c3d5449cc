"""The same 32-bit snippet on the host (`jit32`) and through pentsim's interpreter.

Why: forms that 64-bit mode lacks (AAA … DAS, PUSHA/POPA, 1-byte INC/DEC) and forms whose
32-bit registers matter (REP string instructions count in ECX and walk ESI/EDI) are best
checked by running the very same 32-bit code on both. A case is one `jit32` record: input
registers, EFLAGS, a stack image below ESP and a memory area the registers may point into.
pentsim runs the snippet from a fresh state built from that record, one case per run of
its compiled code, and its outputs are written into a copy of the record in the host's
layout, so the two are compared field by field.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from pentsim.exec import Machine
from pentsim.exec.machine import STACK_TOP
from pentsim.isa import alu
from pentsim.masm import assemble_text
from tests.oracle.interp_harness import Comparison, compare
from tests.oracle.jit32 import STRIDE, HostFunction32

_HEAD = ".586\n.MMX\n.MODEL FLAT\n.CODE\n"
_ESP = STACK_TOP - 0x1000  # pentsim's ESP for the snippet: the stack image is below it
M32 = 0xFFFFFFFF


@functools.cache
def host(snippet: str, memory: int) -> HostFunction32:
    return HostFunction32(snippet, memory)


@dataclass
class _Compiled:
    machine: Machine
    start: int
    end: int
    buffer: int


@functools.cache
def _compiled(body: str, memory: int) -> _Compiled:
    lines = [s.strip() for s in body.replace(";", "\n").splitlines() if s.strip()]
    source = _HEAD + "f PROC\n" + "".join(f"    {s}\n" for s in lines) + \
        "interp32_end:\n    ret\nf ENDP\nEND f\n"
    m = Machine(assemble_text(source, "interp32.asm"))
    end = m.program.symbols["interp32_end"].value
    return _Compiled(m, m.entry_index("f"), m.program.at(end).index,
                     m.add_buffer("interp32_mem", max(memory, 1)))


def run_pentsim(body: str, records: np.ndarray, max_steps: int = 100_000) -> np.ndarray:
    """pentsim's outputs for each record, in the record layout (a new array)."""
    memory = records.dtype.itemsize - STRIDE
    c = _compiled(body, memory)
    m, st, g = c.machine, c.machine.state, c.machine.state.gpr
    out = records.copy()
    for k in range(len(records)):
        rec = out[k]
        regs = [int(v) for v in rec["regs"]]
        reloc = int(rec["reloc"])
        for i in range(8):
            if reloc >> i & 1:
                regs[i] = (regs[i] + c.buffer) & M32
        g[:] = regs
        g[4] = _ESP
        st.set_eflags(int(rec["eflags"]))
        m.memory.write_bytes(_ESP - 64, rec["stack"].tobytes())
        if memory:
            m.memory.write_bytes(c.buffer, rec["mem"].tobytes())
        pc, ops = c.start, m.ops
        for _ in range(max_steps):
            if pc == c.end:
                break
            pc = ops[pc]()
        else:
            raise AssertionError(f"{body}: did not reach its end in {max_steps} steps")
        result = list(g)
        for i in range(8):
            if reloc >> i & 1:
                result[i] = (result[i] - c.buffer) & M32
        result[4] = (g[4] - _ESP) & M32
        rec["out"] = result
        rec["out_eflags"] = st.eflags()
        rec["stack"] = np.frombuffer(m.memory.read_bytes(_ESP - 64, 64), np.uint8)
        if memory:
            rec["mem"] = np.frombuffer(m.memory.read_bytes(c.buffer, memory), np.uint8)
    return out


def run_host(snippet: str, records: np.ndarray) -> np.ndarray:
    """The host's outputs for each record; register outputs that were relocated into the
    memory area are made relative to it again, as pentsim's are."""
    f = host(snippet, records.dtype.itemsize - STRIDE)
    done = f(records)
    for k in range(len(done)):
        base = f.memory_address(k)
        for i in range(8):
            if int(done[k]["reloc"]) >> i & 1 and i != 4:
                done[k]["out"][i] = (int(done[k]["out"][i]) - base) & M32
    return done


def _as_ints(rows: np.ndarray) -> np.ndarray:
    """Byte rows as little-endian Python ints (an object array), for `compare`."""
    return np.array([int.from_bytes(r.tobytes(), "little") for r in rows], dtype=object)


REG_NAMES = ("eax", "ecx", "edx", "ebx", "esp", "ebp", "esi", "edi")
STATUS_AND_DF = alu.STATUS | alu.DF


def compare32(text: str, body: str, records: np.ndarray, flags: int | np.ndarray,
              host_snippet: str | None = None,
              masks: Mapping[str, np.ndarray | int] | None = None) -> Comparison:
    """Run `body` in pentsim and `host_snippet` (default: the same text) on the host over
    `records`; compare every register (ESP as its change), EFLAGS on `flags`, the stack image
    and the memory area."""
    host_out = run_host(host_snippet or body, records)
    ours = run_pentsim(body, records)

    def columns(done: np.ndarray) -> dict[str, np.ndarray]:
        cols = {name: done["out"][:, i].astype(np.uint64) for i, name in enumerate(REG_NAMES)}
        cols["eflags"] = done["out_eflags"].astype(np.uint64)
        cols["stack"] = _as_ints(done["stack"])
        if done.dtype.itemsize > STRIDE:
            cols["mem"] = _as_ints(done["mem"])
        return cols

    inputs = {name: records["regs"][:, i].astype(np.uint64) for i, name in enumerate(REG_NAMES)
              if i != 4}
    inputs["eflags"] = records["eflags"].astype(np.uint64)
    all_masks: dict = {"eflags": np.asarray(flags, np.uint64)}
    all_masks |= dict(masks or {})
    return compare(text, inputs, columns(ours), columns(host_out), all_masks)
