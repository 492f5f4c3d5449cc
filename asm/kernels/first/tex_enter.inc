; tex_enter.inc -- the stack frame shared by the texture routines (simd_wood.asm,
; simd_marble.asm, simd_gray.asm), and the prologue that builds it: the first line of each
; texture PROC. The equates are redefinable (=), so every PROC can INCLUDE this file.
; Saves EBX, ESI, EDI, EBP; leaves EAX -> the saved registers, so argument k (k = 0, 1,
; ...) is at [EAX + 20 + 4k] (each module's TEX_ARGS = 20), and ESP -> TEX_LOCALS bytes of locals, 8-aligned
; so that the QWORD locals are aligned whatever the caller's ESP was. tex_leave.inc
; removes the frame.

TEX_IDX    = 0                  ; QWORD  four word indices for tex_lookup.inc (and the
                                ;        sqrt inputs and outputs of wood_r_sqrt.inc)
TEX_STEPU  = 8                  ; QWORD  | 4du | 4du |   linear stepping
TEX_STEPV  = 16                 ; QWORD  | 4dv | 4dv |
TEX_PREVU  = 8                  ; DWORD  U of pixel 4k-1 (coordinate table; reuses STEPU)
TEX_PREVV  = 12                 ; DWORD  V of pixel 4k-1
TEX_END    = 24                 ; DWORD  end of the turbulence words to colour
TEX_ESP    = 28                 ; DWORD  ESP after the pushes (EAX of tex_enter.inc)
TEX_LOCALS = 32

        push  ebx
        push  esi
        push  edi
        push  ebp
        mov   eax, esp
        and   esp, 0FFFFFFF8h
        sub   esp, TEX_LOCALS
        mov   TEX_ESP[esp], eax
