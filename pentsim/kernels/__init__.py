"""The article's procedural-texture kernels bound to pixels: tables, scenes and the asm harness.

`tables` and `scene` are plain numpy and are shared with `pentsim.reference` (the twins
must see the same tables and the same per-scanline inputs as the asm); `harness` loads
`asm/kernels/passes.asm` into a `Machine` and runs it scanline by scanline. This package's
`__init__` imports none of them, so importing `pentsim.kernels.tables` never loads the
simulator.
"""
