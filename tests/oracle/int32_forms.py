"""The rest of the P5 integer set as tests/oracle/test_interp_int32.py and tools/sweep_interp
check it through the interpreter against the host's 32-bit code: the forms, their inputs,
the flags each defines and what is masked, and the comparison.

Each form runs on registers from a mix of uniform and boundary values, random status flags,
and a random memory area that ESI (and EBX for XLAT) point into. Every register, the flags
the SDM defines for the form, the stack image below ESP and the memory area are compared.
Where a pushed value is an address (PUSHA's ESP), or a flag is the host's own (PUSHF's IF,
RF …), that slot is masked out and named here.
"""

from __future__ import annotations

import numpy as np

from pentsim.isa import alu
from tests.oracle.int_host import MASK, edges
from tests.oracle.interp32 import STATUS_AND_DF, compare32
from tests.oracle.interp_harness import Comparison
from tests.oracle.jit32 import MEMORY, record_dtype

N = 2000
S = alu.STATUS
CF, ZF, AF = alu.CF, alu.ZF, alu.AF
SZP = alu.SF | alu.ZF | alu.PF
_ALL_ONES_64 = (1 << 512) - 1  # the stack image, as an int


def _values(rng: np.random.Generator, n: int, size: int = 32) -> np.ndarray:
    edge = rng.choice(np.array(edges(size), np.int64), n) + rng.integers(-2, 3, n)
    uniform = rng.integers(0, 1 << 32, n, dtype=np.int64)
    small = rng.integers(0, 64, n)
    pick = rng.integers(0, 10, n)
    v = np.where(pick < 4, uniform, np.where(pick < 7, edge, small)) & 0xFFFFFFFF
    high = rng.integers(0, 1 << 32, n, dtype=np.int64) & (0xFFFFFFFF ^ MASK[size])
    return (v & MASK[size] | np.where(rng.random(n) < 0.5, high, 0)).astype(np.uint32)


def records(name: str, n: int = N, size: int = 32, seed: int = 11) -> np.ndarray:
    rng = np.random.default_rng([seed, size, *name.encode()])
    rec = np.zeros(n, record_dtype(MEMORY))
    for i in range(8):
        rec["regs"][:, i] = _values(rng, n, size)
    rec["eflags"] = (rng.integers(0, 1 << 12, n) & S) | 2
    rec["mem"] = rng.integers(0, 256, (n, MEMORY), dtype=np.uint8)
    rec["stack"] = rng.integers(0, 256, (n, 64), dtype=np.uint8)
    if "[esi]" in name:
        rec["regs"][:, 6] = 64  # ESI: the middle of the memory area
        rec["reloc"] = 1 << 6
    return rec


def _xlat(rec):
    rec["regs"][:, 3] = 0  # EBX: the table at the start of the area
    rec["regs"][:, 0] &= np.uint32(0xFFFFFF7F)  # AL < 128, inside the area
    rec["reloc"] = 1 << 3


def _bit_offsets(rec):
    """Register bit offsets for BT m, r: -512..511 bits, so the dword reached lies within
    64 bytes either side of ESI (the middle of the area)."""
    rng = np.random.default_rng(5)
    rec["regs"][:, 1] = (rng.integers(-512, 512, len(rec)) & 0xFFFFFFFF).astype(np.uint32)


def _bit_offsets16(rec):
    rng = np.random.default_rng(6)
    rec["regs"][:, 1] = (rng.integers(-512, 512, len(rec)) & 0xFFFF).astype(np.uint32) | \
        (rec["regs"][:, 1] & np.uint32(0xFFFF0000))


def _equal_half(rec):
    """CMPXCHG: make the accumulator equal the destination in half the cases."""
    rng = np.random.default_rng(7)
    same = rng.random(len(rec)) < 0.5
    rec["regs"][:, 0] = np.where(same, rec["regs"][:, 2], rec["regs"][:, 0])


def _equal_half_memory(rec):
    rng = np.random.default_rng(8)
    same = rng.random(len(rec)) < 0.5
    mem32 = rec["mem"][:, 64:72].copy().view("<u4")
    rec["regs"][:, 0] = np.where(same, mem32[:, 0], rec["regs"][:, 0])
    rec["regs"][:, 2] = np.where(same, mem32[:, 1], rec["regs"][:, 2])


def _popf_image(rec):
    """POPF's value: random, but never TF (a real single-step trap), AC (alignment checks,
    which Linux enables) or NT."""
    img = rec["stack"].view("<u4")
    img[:, 15] &= np.uint32(~(0x100 | 0x40000 | 0x4000) & 0xFFFFFFFF)
    img[:, 15] &= np.uint32(~((0x100 | 0x4000) << 16) & 0xFFFFFFFF)  # POPF's word: 62..63


def _stack_mask(skip: tuple[int, int]) -> int:
    """The stack image's bits with bytes [a, b) left out."""
    a, b = skip
    return _ALL_ONES_64 ^ (((1 << (8 * (b - a))) - 1) << (8 * a))


# The pushed EFLAGS sits at image bytes 60..63; compare only the bits pentsim models and IF.
_PUSHF_KEEP = _ALL_ONES_64 ^ ((0xFFFFFFFF ^ (STATUS_AND_DF | 0x202)) << (8 * 60))
_PUSHF16_KEEP = _ALL_ONES_64 ^ ((0xFFFF ^ (STATUS_AND_DF | 0x202)) << (8 * 62))

# (name, pentsim text, host text or None for the same, defined flags, setup, extra masks)
FORMS = [
    ("xlat", "xlat", "xlatb", S, _xlat, {}),
    *((f"bswap {r}", f"bswap {r}", None, S, None, {}) for r in ("eax", "ecx", "esi")),
    *((f"{op} {d}, {s}", f"{op} {d}, {s}", None, ZF, None, {})
      for op in ("bsf", "bsr") for d, s in (("ecx", "eax"), ("cx", "dx"))),
    *((f"{op} {d}, {s}", f"{op} {d}, {s}", None, CF, None, {})
      for op in ("bt", "bts", "btr", "btc")
      for d, s in (("eax", "ecx"), ("ax", "cx"), ("eax", "13"), ("dx", "35"))),
    *((f"{op} dword ptr [esi], {i}", f"{op} dword ptr [esi], {i}", None, CF, None, {})
      for op in ("bt", "bts", "btr", "btc") for i in ("0", "31", "45")),
    *((f"{op} dword ptr [esi], ecx", f"{op} dword ptr [esi], ecx", None, CF, _bit_offsets, {})
      for op in ("bt", "bts", "btr", "btc")),
    *((f"{op} word ptr [esi], cx", f"{op} word ptr [esi], cx", None, CF, _bit_offsets16, {})
      for op in ("bt", "bts")),
    *((f"cmpxchg {d}, {s}", f"cmpxchg {d}, {s}", None, S, _equal_half, {})
      for d, s in (("edx", "ecx"), ("dx", "bx"), ("dl", "cl"))),
    ("cmpxchg [esi], ecx", "cmpxchg dword ptr [esi], ecx", None, S, None, {}),
    ("lock cmpxchg8b [esi]", "lock cmpxchg8b qword ptr [esi]", None, S, _equal_half_memory,
     {}),
    *((f"xadd {d}, {s}", f"xadd {d}, {s}", None, S, None, {})
      for d, s in (("eax", "ecx"), ("ax", "dx"), ("bl", "ch"), ("eax", "eax"))),
    ("xadd [esi], edx", "xadd dword ptr [esi], edx", None, S, None, {}),
    ("pushad", "pushad", None, S, None, {"stack": _stack_mask((44, 48))}),
    ("pusha", "pusha", "pushaw", S, None, {"stack": _stack_mask((54, 56))}),  # keystone: 32
    ("popad", "sub esp, 32; popad", None, S, None, {}),
    ("popa", "sub esp, 16; popa", "sub esp, 16; popaw", S, None, {}),
    ("pushfd", "pushfd", None, S, None, {"stack": _PUSHF_KEEP}),
    ("pushf", "pushf", None, S, None, {"stack": _PUSHF16_KEEP}),
    ("popf", "sub esp, 2; popf", None, STATUS_AND_DF, _popf_image, {}),
    ("popfd", "sub esp, 4; popfd", None, STATUS_AND_DF | 0x200000, _popf_image, {}),
    ("lahf", "lahf", None, S, None, {}),
    ("sahf", "sahf", None, S, None, {}),
    ("aaa", "aaa", None, AF | CF, None, {}),
    ("aas", "aas", None, AF | CF, None, {}),
    ("daa", "daa", None, S & ~alu.OF, None, {}),
    ("das", "das", None, S & ~alu.OF, None, {}),
    *((f"aam {b}", f"aam {b}", None, SZP, None, {}) for b in (10, 1, 7, 16, 255)),
    *((f"aad {b}", f"aad {b}", None, SZP, None, {}) for b in (10, 0, 7, 16, 255)),
    *((f"{op} {r}", f"{op} {r}", None, S & ~CF, None, {})  # the 1-byte 40h+r forms
      for op in ("inc", "dec") for r in ("eax", "edi", "ax", "si")),
    *((f"{op} t", f"{op} t; mov edx, 1; jmp e; t: mov edx, 2; e:", None, S, None, {})
      for op in ("loope", "loopne", "loop")),
]


def check(form: tuple, n: int = N, seed: int = 11) -> Comparison:
    """One form of FORMS over n cases."""
    name, text, host, flags, setup, masks = form
    rec = records(name, n, seed=seed)
    if setup is not None:
        setup(rec)
    return compare32(name, text.replace(";", "\n"), rec, flags, host or text, masks)
