"""AAA, AAS, DAA, DAS, AAM and AAD in pentsim.isa.alu against the host CPU, exhaustively.

Why: the BCD adjustments exist only in 32-bit code, so the 64-bit oracle (int_host) cannot
run them; tests/oracle/test_interp_int32.py checks them through the interpreter, this checks
the pure functions on their own, on every input that matters: every AL, a spread of AH
values (AAA and AAS carry into AH), and AF and CF both ways, or every AX for AAM and AAD
with several bases. Results in AX are compared in full, flags where the SDM defines them.
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.isa import alu
from tests.oracle.jit32 import IS_X86_64, SKIP_REASON, HostFunction32, record_dtype

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)

SZP = alu.SF | alu.ZF | alu.PF
AH_VALUES = (0x00, 0x01, 0x09, 0x0A, 0x7F, 0x80, 0x99, 0xFE, 0xFF)

ADJUST = {  # op: (function, the flags the SDM defines)
    "aaa": (alu.aaa, alu.AF | alu.CF),
    "aas": (alu.aas, alu.AF | alu.CF),
    "daa": (alu.daa, SZP | alu.AF | alu.CF),
    "das": (alu.das, SZP | alu.AF | alu.CF),
}


def _run_host(snippet: str, ax: np.ndarray, eflags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    records = np.zeros(len(ax), record_dtype(0))
    records["regs"][:, 0] = ax
    records["eflags"] = eflags | 2
    done = HostFunction32(snippet, 0)(records)
    return done["out"][:, 0] & 0xFFFF, done["out_eflags"]


@pytest.mark.parametrize("op", sorted(ADJUST))
def test_adjust_after_add_or_subtract(op: str) -> None:
    fn, defined = ADJUST[op]
    al = np.arange(256)
    cases = [(ah << 8 | a, af | cf) for ah in AH_VALUES for a in al
             for af in (0, alu.AF) for cf in (0, alu.CF)]
    ax = np.array([c[0] for c in cases], np.uint32)
    eflags = np.array([c[1] for c in cases], np.uint32)
    host_ax, host_flags = _run_host(op, ax, eflags)
    bad = [f"ax={a:#06x} flags={f:#x}: host {int(ha):#06x} {int(hf) & defined:#x}, "
           f"alu {got[0]:#06x} {got[1] & defined:#x}"
           for a, f, ha, hf in zip(ax.tolist(), eflags.tolist(), host_ax, host_flags)
           if (got := fn(a, f))[0] != ha or (got[1] ^ int(hf)) & defined]
    assert not bad, f"{len(bad)} of {len(cases)} differ:\n" + "\n".join(bad[:10])


@pytest.mark.parametrize("base", [10, 1, 2, 7, 16, 0x80, 0xFF])
@pytest.mark.parametrize("op", ["aam", "aad"])
def test_ascii_adjust_multiply_divide(op: str, base: int) -> None:
    fn = alu.aam if op == "aam" else alu.aad
    ax = np.arange(1 << 16, dtype=np.uint32)
    host_ax, host_flags = _run_host(f"{op} {base}", ax, np.zeros(len(ax), np.uint32))
    bad = [f"ax={a:#06x}: host {int(ha):#06x} {int(hf) & SZP:#x}, "
           f"alu {got[0]:#06x} {got[1] & SZP:#x}"
           for a, ha, hf in zip(ax.tolist(), host_ax, host_flags)
           if (got := fn(a, base))[0] != ha or (got[1] ^ int(hf)) & SZP]
    assert not bad, f"{len(bad)} of {len(ax)} differ:\n" + "\n".join(bad[:10])


def test_aam_by_zero_is_a_divide_error() -> None:
    """Not run on the host: #DE would kill the process (jit32's caveat)."""
    with pytest.raises(alu.DivideError):
        alu.aam(0x1234, 0)
