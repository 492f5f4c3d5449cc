"""The string instructions as tests/oracle/test_interp_string.py and tools/sweep_interp check
them through the interpreter against the host's 32-bit code (tests/oracle/jit32.py).

MOVS, LODS, STOS, CMPS and SCAS in byte, word and dword forms, alone and with REP, REPE
and REPNE, with the direction flag clear and set, on random buffers. Counts run from 0 (no
iteration: nothing changes, not even the flags) up past the buffer's width; for CMPS and
SCAS the buffers are built with long equal runs and planted differences so that REPE and
REPNE stop early as often as they run out. Every register, the six status flags and DF
(a compare defines all six; with a count of 0 or no compare they must not change), and the
whole memory area are compared.
"""

from __future__ import annotations

import numpy as np

from pentsim.isa import alu
from tests.oracle.interp32 import STATUS_AND_DF, compare32
from tests.oracle.interp_harness import Comparison
from tests.oracle.jit32 import record_dtype

MEMORY = 160
N = 1500
OPS = {  # op: the prefixes it takes
    "movs": (None, "rep"), "lods": (None, "rep"), "stos": (None, "rep"),
    "cmps": (None, "repe", "repne"), "scas": (None, "repe", "repne"),
}
SIZES = {"b": 1, "w": 2, "d": 4}
_KS_OPERANDS = {"movs": "{p} [edi], {p} [esi]", "cmps": "{p} [esi], {p} [edi]",
                "lods": "{p} [esi]", "stos": "{p} [edi]", "scas": "{p} [edi]"}
_PTR = {1: "byte ptr", 2: "word ptr", 4: "dword ptr"}


def records(op: str, size: int, prefix: str | None, n: int, seed: int) -> np.ndarray:
    """n cases: random registers, ECX 0..20 (and a few large ones without a prefix), ESI
    and EDI inside the area so that every access stays in it, either direction."""
    rng = np.random.default_rng([seed, size, len(op), hash(prefix) & 0xFFFF, ord(op[0])])
    rec = np.zeros(n, record_dtype(MEMORY))
    rec["regs"] = rng.integers(0, 1 << 32, (n, 8), dtype=np.uint64).astype(np.uint32)
    count = rng.integers(0, 21, n)
    count[: n // 20] = 0
    if prefix is None:
        count = rng.integers(0, 1 << 32, n)
    rec["regs"][:, 1] = count
    down = rng.integers(0, 2, n).astype(bool)
    rec["eflags"] = (rng.integers(0, 1 << 12, n) & alu.STATUS) | 2 | np.where(down, alu.DF, 0)
    span = size * 20  # the most bytes one pointer can cover (count <= 20)
    start = rng.integers(0, MEMORY - span - size + 1, (n, 2))
    start = np.where(down[:, None], start + span, start)  # walking down: start high
    rec["regs"][:, 6], rec["regs"][:, 7] = start[:, 0], start[:, 1]
    rec["reloc"] = (1 << 6) | (1 << 7)
    mem = rng.integers(0, 256, (n, MEMORY), dtype=np.uint8)
    if op in ("cmps", "scas"):
        # 40% a few byte values (short runs), 40% one value with a few planted changes
        # (long runs: REPE runs out, REPNE stops at once), 20% random bytes
        kind = rng.random(n)
        few = rng.integers(0, 3, (n, MEMORY), dtype=np.uint8)
        value = rng.integers(0, 256, n, dtype=np.uint8)
        flat = np.repeat(value[:, None], MEMORY, axis=1)
        for _ in range(3):
            at = rng.integers(0, MEMORY, n)
            flat[np.arange(n), at] = rng.integers(0, 256, n, dtype=np.uint8)
        mem = np.where((kind < 0.4)[:, None], few, np.where((kind < 0.8)[:, None], flat, mem))
        accumulator = np.where(kind < 0.4, rng.integers(0, 3, n), value.astype(np.int64))
        accumulator = accumulator * 0x01010101  # SCAS compares AL, AX or EAX
        rec["regs"][:, 0] = np.where(kind < 0.8, accumulator, rec["regs"][:, 0])
    rec["mem"] = mem
    return rec


FORMS = [(op, suffix, prefix) for op, prefixes in OPS.items() for suffix in SIZES
         for prefix in prefixes]



def check(op: str, suffix: str, prefix: str | None, n: int = N, seed: int = 9) -> Comparison:
    """One string form over n cases: pentsim's text against keystone's spelling of it."""
    size = SIZES[suffix]
    rec = records(op, size, prefix, n, seed)
    text = f"{prefix + ' ' if prefix else ''}{op}{suffix}"
    host = f"{prefix + ' ' if prefix else ''}{op} " + _KS_OPERANDS[op].format(p=_PTR[size])
    return compare32(text, text, rec, STATUS_AND_DF, host_snippet=host)
