"""Run x86-64 machine code on the host CPU: the oracle the simulator is checked against.

Why: the host CPU executes MMX, x87 and 32-bit integer instructions with exactly the
semantics of a Pentium MMX (the project's oracle notes, section 3a), so a snippet
assembled with keystone and run natively gives expected values that owe nothing to our code.

A `HostFunction` is a loop that the JIT builds around a snippet:

    for each record at RDI (RSI records, `stride` bytes apart):
        <prologue>    loads inputs from [RDI + ...]
        <snippet>     the instruction(s) under test
        <epilogue>    stores outputs to [RDI + ...]
        RDI += stride

The caller writes the prologue and epilogue (they know the record layout), and passes the
records as one numpy byte buffer, so a batch of 100,000 cases is one native call.

Caveat (oracles.md, "Caveats"): an unmasked x87 exception or an integer #DE kills this
process with SIGFPE. Callers must keep FPU exceptions masked (CW |= 0x3F) and must never
hand a zero divisor or an overflowing quotient to DIV/IDIV.
"""

from __future__ import annotations

import ctypes
import mmap
import platform

import numpy as np

IS_X86_64 = platform.machine().lower() in ("x86_64", "amd64")
SKIP_REASON = f"the host-CPU oracle needs an x86-64 host, this is {platform.machine()}"

_CALL = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_size_t)


def assemble64(text: str) -> bytes:
    """Assemble Intel-syntax x86-64 text (instructions separated by ';' or newlines)."""
    from keystone import KS_ARCH_X86, KS_MODE_64, Ks

    encoding, _ = Ks(KS_ARCH_X86, KS_MODE_64).asm(text.replace("\n", ";"), 0)
    if not encoding:
        raise ValueError(f"keystone produced no code for: {text!r}")
    return bytes(encoding)


class HostFunction:
    """A natively executable loop `f(records, count)` around one snippet.

    RDI points at the current record and RSI counts down; R8-R15, RAX-RDX, RBP and the MMX
    and x87 registers are free for the prologue, snippet and epilogue. RBX, RBP and R12-R15
    are callee-saved, so the loop saves and restores them.
    """

    def __init__(self, prologue: str, snippet: str, epilogue: str, stride: int):
        self.stride = stride
        self.source = (
            "push rbx; push rbp; push r12; push r13; push r14; push r15;"
            "test rsi, rsi; jz done;"
            f"top: {prologue}; {snippet}; {epilogue};"
            f"add rdi, {stride}; dec rsi; jnz top;"
            "done: emms; pop r15; pop r14; pop r13; pop r12; pop rbp; pop rbx; ret"
        )
        code = assemble64(self.source)
        size = (len(code) + mmap.PAGESIZE - 1) // mmap.PAGESIZE * mmap.PAGESIZE
        self._buf = mmap.mmap(-1, size, prot=mmap.PROT_READ | mmap.PROT_WRITE | mmap.PROT_EXEC)
        self._buf.write(code)
        address = ctypes.addressof(ctypes.c_char.from_buffer(self._buf))
        self._fn = _CALL(address)

    def __call__(self, records: np.ndarray) -> np.ndarray:
        """Run the loop over `records` (uint8, shape (n, stride)) in place and return them."""
        if records.dtype != np.uint8 or records.ndim != 2 or records.shape[1] != self.stride:
            raise ValueError(f"records must be uint8 of shape (n, {self.stride})")
        records = np.ascontiguousarray(records)
        self._fn(records.ctypes.data, records.shape[0])
        return records
