"""Machine.write takes bytes and numpy values (a numpy scalar is its bytes, not a count)."""

from __future__ import annotations

import numpy as np

from pentsim.exec import Machine
from pentsim.masm import assemble_text

LISTING = """
.586
.MODEL FLAT
.DATA
x DD 0FFFFFFFFh, 0FFFFFFFFh
.CODE
f PROC NEAR
        ret
f ENDP
END
"""


def test_write_a_numpy_scalar():
    machine = Machine(assemble_text(LISTING))
    machine.write("x", np.uint32(7))
    assert machine.read("x", 8) == bytes([7, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF])
