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
; scratch during set-up (the pixel-1 half before PUNPCKLDQ). The set-up arithmetic is
; done in EAX..EDX with ADD/SHL, so like PADDD it wraps mod 2^32.
;
; Entry     perspective_setup (NEAR, no arguments; returns with RET)
; Inputs    u, v, du, dv, ddu, ddv  DD  10.22 fixed point (signed; 00400000h = 1.0)
;           n_iter  DD  iterations, 1 .. MAX_ITER (the loop is DEC/JNZ, like the
;                   article's; 0 would run 2^32 times)
; Outputs   uv_out  DQ  per iteration k: uv_out[16k] = U, uv_out[16k+8] = V, the values
;                   of that iteration before its update (iteration 0 = the set-up)
; Registers the caller sets none. Preserves EBX; clobbers EAX, ECX, EDX, MM0-MM7;
;           ends with EMMS.
; Instructions used: MOV ADD SHL DEC JNZ PUSH POP RET MOVD MOVQ PUNPCKLDQ PADDD EMMS.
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
        push  ebx
; PMMX-BEGIN perspective_setup
; ---- U, DU, DDU for pixels 1 and 3 -> MM0, MM2, MM4
        mov   eax, u                ; EAX = u
        mov   ebx, du               ; EBX = du
        mov   ecx, ddu              ; ECX = ddu
        add   eax, ebx              ; EAX = u + du                      U, pixel 1
        mov   edx, ecx              ; EDX = ddu
        add   ebx, ebx              ; EBX = 2du
        add   edx, edx              ; EDX = 2ddu
        add   ecx, edx              ; ECX = 3ddu
        movd  mm6, eax              ; MM6 = | 0 | u + du |
        add   ecx, ebx              ; ECX = 2du + 3ddu
        add   ebx, ebx              ; EBX = 4du
        add   ecx, eax              ; ECX = u + 3du + 3ddu              U, pixel 3
        add   ebx, edx              ; EBX = 4du + 2ddu
        movd  mm0, ecx              ; MM0 = | 0 | u + 3du + 3ddu |
        shl   edx, 2                ; EDX = 8ddu
        punpckldq mm0, mm6          ; MM0 = | u + du | u + 3du + 3ddu |          = U
        add   ebx, edx              ; EBX = 4du + 10ddu                 DU, pixel 1
        movd  mm6, ebx              ; MM6 = | 0 | 4du + 10ddu |
        add   ebx, edx              ; EBX = 4du + 18ddu                 DU, pixel 3
        movd  mm2, ebx              ; MM2 = | 0 | 4du + 18ddu |
        add   edx, edx              ; EDX = 16ddu
        punpckldq mm2, mm6          ; MM2 = | 4du + 10ddu | 4du + 18ddu |        = DU
        movd  mm4, edx              ; MM4 = | 0 | 16ddu |
        punpckldq mm4, mm4          ; MM4 = | 16ddu | 16ddu |                    = DDU
; ---- V, DV, DDV for pixels 1 and 3 -> MM1, MM3, MM5 (the same steps)
        mov   eax, v                ; EAX = v
        mov   ebx, dv               ; EBX = dv
        mov   ecx, ddv              ; ECX = ddv
        add   eax, ebx              ; EAX = v + dv                      V, pixel 1
        mov   edx, ecx              ; EDX = ddv
        add   ebx, ebx              ; EBX = 2dv
        add   edx, edx              ; EDX = 2ddv
        add   ecx, edx              ; ECX = 3ddv
        movd  mm7, eax              ; MM7 = | 0 | v + dv |
        add   ecx, ebx              ; ECX = 2dv + 3ddv
        add   ebx, ebx              ; EBX = 4dv
        add   ecx, eax              ; ECX = v + 3dv + 3ddv              V, pixel 3
        add   ebx, edx              ; EBX = 4dv + 2ddv
        movd  mm1, ecx              ; MM1 = | 0 | v + 3dv + 3ddv |
        shl   edx, 2                ; EDX = 8ddv
        punpckldq mm1, mm7          ; MM1 = | v + dv | v + 3dv + 3ddv |          = V
        add   ebx, edx              ; EBX = 4dv + 10ddv                 DV, pixel 1
        movd  mm7, ebx              ; MM7 = | 0 | 4dv + 10ddv |
        add   ebx, edx              ; EBX = 4dv + 18ddv                 DV, pixel 3
        movd  mm3, ebx              ; MM3 = | 0 | 4dv + 18ddv |
        add   edx, edx              ; EDX = 16ddv
        punpckldq mm3, mm7          ; MM3 = | 4dv + 10ddv | 4dv + 18ddv |        = DV
        movd  mm5, edx              ; MM5 = | 0 | 16ddv |
        punpckldq mm5, mm5          ; MM5 = | 16ddv | 16ddv |                    = DDV
; PMMX-END
        mov   ecx, n_iter           ; ECX = iterations left
        mov   eax, OFFSET uv_out    ; EAX = this iteration's output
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
        pop   ebx
        emms
        ret
perspective_setup ENDP

END
