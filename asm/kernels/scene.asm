; scene.asm -- the software thread of the article's mixed-rendering scene (`pentsim scene`)
; with the tuned kernels: scene_thread.inc (the span set-up, the scene passes, SIMD_Light,
; fast_ftol; its header says what they do), then passes.asm, INCLUDEd unchanged.
; asm/kernels/first/scene.asm is the same thread over the kernels as first written.

INCLUDE scene_thread.inc
INCLUDE passes.asm
