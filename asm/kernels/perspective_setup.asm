; perspective_setup.asm -- quadratic perspective set-up for four-pixel MMX scanline loops
; (the article's "ddu/ddv" section, Tables 1-3 and its register diagrams; the article's
; own code for this, Appendix D, is not in our copy, so this is written here).
;
; Four pixels are drawn per iteration and the even pixels are averaged from the odd ones,
; so only pixels 1 and 3 of each group are tracked. With u, du, ddu the texel U of
; pixel 0, its step and the step's step (Table 1), pixel n has
;     U_n = u + n*du + n(n-1)/2*ddu,    DU_n = du + n*ddu,
; and iteration k (k = 0, 1, ...) holds pixels 4k+1 and 4k+3 (Table 2):
;     U  = | U_4k+1      | U_4k+3      |   set up as | u + du        | u + 3du + 3ddu |
;     DU = | 4du+(16k+10)ddu | 4du+(16k+18)ddu |  set up as | 4du + 10ddu | 4du + 18ddu |
;     DDU = | 16ddu | 16ddu |                 (Table 3 and the table after it)
; and each iteration does U += DU, DU += DDU (PADDD), and the same for V.
;
; Dword order (as the article's diagrams, drawn high dword first): pixel 4k+1 is in the
; HIGH dword, pixel 4k+3 in the LOW dword. In memory the low dword comes first, so each
; stored qword is: bytes 0-3 = pixel 4k+3, bytes 4-7 = pixel 4k+1.
;
; Registers (the article's diagrams reuse MM0/MM1 for each pair; all six live at once
; here): MM0 = U, MM1 = V, MM2 = DU, MM3 = DV, MM4 = DDU, MM5 = DDV; MM6 and MM7 are
; scratch during set-up.
;
; TUNED (asm/kernels/first/perspective_setup.asm is the set-up as first written: the same
; values, computed in EAX..EDX and moved into MMX with ten MOVD r32 -> mm, which issue
; only in U and never pair with an integer instruction). Here U and V are computed side by
; side in the two dwords of MMX registers, | v | u | + | dv | du | ..., straight from the
; variables (u, v / du, dv / ddu, ddv are adjacent, 8-aligned qwords), with PADDD and
; one PSLLD (all mod 2^32, as the integer ADDs were), then regrouped by coordinate with
; PUNPCKLDQ/PUNPCKHDQ: 33 instructions that pair with each other, no integer registers.
;
; Entry     perspective_setup (NEAR, no arguments; returns with RET)
; Inputs    u, v, du, dv, ddu, ddv  DD  10.22 fixed point (signed; 00400000h = 1.0)
;           n_iter  DD  iterations, 1 .. MAX_ITER (the loop is DEC/JNZ, like the
;                   article's; 0 would run 2^32 times)
; Outputs   uv_out  DQ  per iteration k: uv_out[16k] = U, uv_out[16k+8] = V, the values
;                   of that iteration before its update (iteration 0 = the set-up)
; Registers the caller sets none. Preserves EBX, EDX; clobbers EAX, ECX, MM0-MM7;
;           ends with EMMS.
; Instructions used: MOV ADD DEC JNZ RET MOVQ PADDD PSLLD PUNPCKLDQ PUNPCKHDQ EMMS.
; Report    regions perspective_setup (the set-up) and perspective_loop (the updates).

.586
.MMX
.MODEL FLAT

PUBLIC perspective_setup

MAX_ITER = 64

.DATA
; uv_out comes first so its qwords are 8-byte aligned (no ALIGN 8: FLAT's _DATA is only
; DWORD-aligned in MASM 6.11).
uv_out      DQ  (2 * MAX_ITER) DUP(?)
u           DD  0                   ; 0.0
v           DD  0                   ; 0.0
du          DD  00400000h           ; 1.0 texel per pixel
dv          DD  00200000h           ; 0.5
ddu         DD  00001000h           ; 1/1024
ddv         DD  0FFFFF000h          ; -1/1024
n_iter      DD  4

.CODE
perspective_setup PROC NEAR
; PMMX-BEGIN perspective_setup
; ---- U and V side by side: X = | v | u |, D = | dv | du |, E = | ddv | ddu | (lane 0 = U)
        movq  mm0, QWORD PTR u          ; MM0 = X
        movq  mm2, QWORD PTR du         ; MM2 = D
        movq  mm4, QWORD PTR ddu        ; MM4 = E
        paddd mm0, mm2                  ; MM0 = X + D                        pixel 1
        mov   ecx, n_iter               ; ECX = iterations left (the loop's)
        movq  mm3, mm2
        mov   eax, OFFSET uv_out        ; EAX = this iteration's output
        movq  mm5, mm4
        paddd mm3, mm3                  ; MM3 = 2D
        paddd mm5, mm5                  ; MM5 = 2E
        movq  mm1, mm0
        movq  mm6, mm5
        paddd mm1, mm3                  ; X + 3D
        pslld mm6, 2                    ; MM6 = 8E
        paddd mm1, mm5
        paddd mm3, mm3                  ; MM3 = 4D
        paddd mm1, mm4                  ; MM1 = X + 3D + 3E                  pixel 3
        movq  mm7, mm6
        paddd mm7, mm5                  ; 10E
        movq  mm4, mm6
        paddd mm7, mm3                  ; MM7 = 4D + 10E                     DU, DV pixel 1
        paddd mm4, mm4                  ; MM4 = 16E                          DDU, DDV
        movq  mm2, mm7
        paddd mm2, mm6                  ; MM2 = 4D + 18E                     DU, DV pixel 3
; ---- regroup by coordinate: pixel 1 in the high dword, pixel 3 in the low one
        movq  mm6, mm1
        punpckldq mm1, mm0              ; MM1 = | u1 | u3 |
        movq  mm3, mm2
        punpckhdq mm6, mm0              ; MM6 = | v1 | v3 |
        movq  mm5, mm4
        punpckldq mm2, mm7              ; MM2 = | du1 | du3 |               = DU
        movq  mm0, mm1                  ; MM0 = U
        punpckhdq mm3, mm7              ; MM3 = | dv1 | dv3 |               = DV
        movq  mm1, mm6                  ; MM1 = V
        punpckldq mm4, mm4              ; MM4 = | 16ddu | 16ddu |           = DDU
        punpckhdq mm5, mm5              ; MM5 = | 16ddv | 16ddv |           = DDV
; PMMX-END
uv_loop:
; PMMX-BEGIN perspective_loop
        movq  [eax], mm0            ; store U (pixels 4k+1 | 4k+3)
        paddd mm0, mm2              ; U  += DU
        movq  [eax+8], mm1          ; store V
        paddd mm1, mm3              ; V  += DV
        paddd mm2, mm4              ; DU += DDU
        paddd mm3, mm5              ; DV += DDV
        add   eax, 16
        dec   ecx
        jnz   uv_loop
; PMMX-END
        emms
        ret
perspective_setup ENDP

END
