; first/scene.asm -- the software thread of the article's mixed-rendering scene
; (`pentsim scene --kernels first`) over the kernels as first written: the same
; ../scene_thread.inc as asm/kernels/scene.asm, then this folder's passes.asm, so that the
; scene's clocks show what the tuning bought (the same pixels).

INCLUDE ../scene_thread.inc
INCLUDE passes.asm
