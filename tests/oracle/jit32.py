"""Run 32-bit x86 code on the host CPU, from this 64-bit process: the oracle for the forms
that 64-bit mode lacks (AAA … DAS, PUSHA/POPA, 1-byte INC/DEC, BOUND, …) and for whole
32-bit snippets (REP string instructions with their 32-bit ESI/EDI/ECX).

How: 64-bit Linux keeps a 32-bit user code segment in the GDT for compatibility mode
(selector 0x23). A far call through a 16:32 pointer to that selector switches the CPU to
32-bit execution; a 32-bit RETF returns to 64-bit mode (selector 0x33 pushed by the call).
Everything the 32-bit code touches must lie below 4 GiB, so code, stack and records live in
one RWX mapping made with MAP_32BIT. The 64-bit trampoline saves RSP in that mapping,
switches to the low stack, makes the far call and restores RSP. The 32-bit side loads DS
and ES from SS (a 64-bit process may run with null DS/ES, which 32-bit code cannot use),
runs the record loop and restores them. No compiler and no extra package are needed.

One record per case (`STRIDE` + the caller's memory bytes):

    +0   EAX ECX EDX EBX (ESP, ignored) EBP ESI EDI       inputs
    +32  EFLAGS in (status flags and DF; the loop clears DF afterwards)
    +36  relocation mask: bit i adds the address of the record's memory area (+160) to
         register i before the snippet, so ESI/EDI/EBX can point into it
    +40  the same eight registers after the snippet (ESP as ESP after minus ESP before)
    +72  EFLAGS after
    +80  64 bytes of stack just below ESP: copied there before the snippet (for POPs)
         and back after it (what PUSHes left)
    +160 the caller's memory area

Caveat, as for `jit.HostFunction`: a #DE or an unmasked x87 exception kills this process.
"""

from __future__ import annotations

import ctypes
import mmap
import struct

import numpy as np

from tests.oracle.jit import IS_X86_64, SKIP_REASON

__all__ = ["HostFunction32", "IS_X86_64", "SKIP_REASON", "STRIDE", "MEMORY", "record_dtype"]

STRIDE = 160  # the fixed part of a record; the memory area follows
MEMORY = 160
_MAP_32BIT = 0x40  # Linux x86-64: map in the low 2 GiB
_USER32_CS = 0x23  # Linux's 32-bit user code segment
_PAGE = 0x1000
_CODE, _DATA, _STACK_PAGES = 0x0000, 0x3000, 16  # offsets in the mapping; stack above data
_FARPTR, _SAVED_RSP, _CUR, _COUNT, _SAVED_ESP = 0, 16, 24, 28, 32  # in the data page
_OUT, _SCRATCH_TOP = 64, 0x800  # registers after the snippet; a stack for saving EFLAGS
_MOVSD = "rep movs dword ptr [edi], dword ptr [esi]"  # keystone's spelling of REP MOVSD
_REGS = ("eax", "ecx", "edx", "ebx", "esp", "ebp", "esi", "edi")


def record_dtype(memory: int) -> np.dtype:
    """The record layout above with a memory area of `memory` bytes."""
    return np.dtype({
        "names": ["regs", "eflags", "reloc", "out", "out_eflags", "stack", "mem"],
        "formats": [("<u4", 8), "<u4", "<u4", ("<u4", 8), "<u4", ("u1", 64), ("u1", memory)],
        "offsets": [0, 32, 36, 40, 72, 80, 160],
        "itemsize": STRIDE + memory,
    })


def _asm(text: str, address: int, mode: int) -> bytes:
    from keystone import KS_ARCH_X86, Ks

    code, _ = Ks(KS_ARCH_X86, mode).asm(text.replace("\n", ";"), address)
    if not code:
        raise ValueError(f"keystone produced no code for: {text!r}")
    return bytes(code)


class HostFunction32:
    """`f(records)`: run a 32-bit snippet once per record (see the module docstring).

    The snippet may change every register, EFLAGS (DF included) and the stack below its
    ESP; the loop puts the stack pointer back after each record.
    """

    def __init__(self, snippet: str, memory: int = MEMORY):
        from keystone import KS_MODE_32, KS_MODE_64

        self.dtype = record_dtype(memory)
        self.stride = self.dtype.itemsize
        self._records_at = _DATA + _PAGE * (1 + _STACK_PAGES)
        self._size = self._records_at
        self._map = None
        self._capacity = 0
        self._snippet = snippet
        self._modes = (KS_MODE_32, KS_MODE_64)

    def _build(self, capacity: int) -> None:
        """Map code, data, stack and room for `capacity` records, and assemble the code."""
        size = self._records_at + (capacity * self.stride + _PAGE - 1) // _PAGE * _PAGE
        self._map = mmap.mmap(-1, size, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS | _MAP_32BIT,
                              prot=mmap.PROT_READ | mmap.PROT_WRITE | mmap.PROT_EXEC)
        base = ctypes.addressof(ctypes.c_char.from_buffer(self._map))
        if base + size > 1 << 32:
            raise OSError("MAP_32BIT gave an address above 4 GiB")
        self._base, self._capacity = base, capacity
        data = base + _DATA
        stack_top = base + self._records_at - 16
        mode32, mode64 = self._modes
        code32_at = base + _CODE + 0x1000
        loop = _loop32(self._snippet, data, self.stride)
        code32 = _asm(loop, code32_at, mode32)
        enter = _asm(f"push rbx; push rbp; push r12; push r13; push r14; push r15;"
                     f"mov rax, {data + _SAVED_RSP}; mov qword ptr [rax], rsp;"
                     f"mov rsp, {stack_top}; mov rax, {data + _FARPTR}", base, mode64)
        leave = _asm(f"mov rax, {data + _SAVED_RSP}; mov rsp, qword ptr [rax];"
                     "pop r15; pop r14; pop r13; pop r12; pop rbp; pop rbx; ret", 0, mode64)
        code64 = enter + b"\xff\x18" + leave  # FF 18: call far [rax] (m16:32)
        if len(code64) > 0x1000 or len(code32) > 0x2000:
            raise ValueError("snippet too long for the code pages")
        self._map[_CODE:_CODE + len(code64)] = code64
        self._map[0x1000:0x1000 + len(code32)] = code32
        struct.pack_into("<IH", self._map, _DATA + _FARPTR, code32_at, _USER32_CS)
        self._fn = ctypes.CFUNCTYPE(None)(base + _CODE)

    def __call__(self, records: np.ndarray) -> np.ndarray:
        """Run over `records` (of `self.dtype`) and return them as the host left them."""
        if records.dtype != self.dtype:
            raise ValueError("records must have HostFunction32.dtype")
        n = len(records)
        if self._map is None or n > self._capacity:
            self._build(max(n, 256))
        at = self._base + self._records_at
        raw = records.tobytes()
        self._map[self._records_at:self._records_at + len(raw)] = raw
        struct.pack_into("<II", self._map, _DATA + _CUR, at, n)
        self._fn()
        out = self._map[self._records_at:self._records_at + len(raw)]
        return np.frombuffer(out, self.dtype).copy()

    def memory_address(self, k: int) -> int:
        """Where record k's memory area is while the host runs it (valid after a call)."""
        return self._base + self._records_at + k * self.stride + STRIDE


def _loop32(snippet: str, data: int, stride: int) -> str:
    """The 32-bit record loop around `snippet` (module docstring)."""
    cur, count, saved = data + _CUR, data + _COUNT, data + _SAVED_ESP
    out, scratch = data + _OUT, data + _SCRATCH_TOP
    relocs = "".join(f"test dword ptr [edi+36], {1 << i}; jz r{i}; add dword ptr [edi+{4 * i}], "
                     f"ebx; r{i}:" for i in range(8) if i != 4)
    return "\n".join([
        "push ds", "push es", "mov ax, ss", "mov ds, ax", "mov es, ax",
        f"mov dword ptr [{saved}], esp",
        f"cmp dword ptr [{count}], 0", "je done",
        "top:",
        f"mov edi, dword ptr [{cur}]",
        "lea ebx, [edi+160]", relocs,
        # the stack image goes just below ESP
        "lea esi, [edi+80]", "lea edi, [esp-64]", "mov ecx, 16", "cld", _MOVSD,
        f"mov edi, dword ptr [{cur}]",
        f"mov esp, {scratch}", "push dword ptr [edi+32]", "popfd",  # not on the image
        f"mov esp, dword ptr [{saved}]",
        "mov eax, dword ptr [edi]", "mov ecx, dword ptr [edi+4]", "mov edx, dword ptr [edi+8]",
        "mov ebx, dword ptr [edi+12]", "mov ebp, dword ptr [edi+20]",
        "mov esi, dword ptr [edi+24]", "mov edi, dword ptr [edi+28]",
        snippet,
        # save the registers without touching the snippet's stack, then EFLAGS on a
        # scratch stack of our own
        *(f"mov dword ptr [{out + 4 * i}], {reg}" for i, reg in enumerate(_REGS)),
        f"mov esp, {scratch}", "pushfd", "pop eax", f"mov dword ptr [{out + 32}], eax",
        f"mov ebp, dword ptr [{cur}]",
        f"mov esi, {out}", "lea edi, [ebp+40]", "mov ecx, 9", "cld", _MOVSD,
        f"mov eax, dword ptr [{saved}]", "sub dword ptr [ebp+56], eax",  # ESP's change
        f"mov esp, dword ptr [{saved}]", "cld",
        "lea esi, [esp-64]", "lea edi, [ebp+80]", "mov ecx, 16", _MOVSD,
        f"add dword ptr [{cur}], {stride}", f"dec dword ptr [{count}]", "jnz top",
        "done:", "cld", "pop es", "pop ds", "retf",
    ])
