"""pentsim.reference never imports the simulator (DESIGN.md: the twins must not share its
code), nor the texture registry or the scene, which point at the twins. (Importing any
pentsim module runs pentsim/__init__, which loads the assembler and its mnemonic and
register tables; the interpreter, the ISA semantics and the timing model
are what the twins must never see.)"""

from __future__ import annotations

import subprocess
import sys


def test_reference_does_not_import_the_simulator():
    code = ("import sys, pentsim.reference.textures, pentsim.reference.lighting, "
            "pentsim.reference.scene; "
            "bad = [m for m in sys.modules if m.startswith(('pentsim.exec', 'pentsim.isa.alu', "
            "'pentsim.isa.mmx_ops', 'pentsim.isa.f80', 'pentsim.isa.table', "
            "'pentsim.timing', 'pentsim.kernels.harness', 'pentsim.kernels.registry', "
            "'pentsim.scene'))]; print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
