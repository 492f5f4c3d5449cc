; simd_marble.asm -- SIMD_Marble: the marble colours of a scanline from its turbulence,
; four pixels per iteration (and SIMD_Marble_UV for the perspective-corrected pass).
;
; Implements the article's section 5 ("Marble"), its table form: "1. Calculate
; turbulence(x). 2. Calculate index to the Marble table: i = u + 10 * turbulence(x).
; 3. Determine marble(x) by reading Marble[i]"; the sine, its [0,1] transform and the
; colour blend (steps 2-4 of the first form) are in MarbleTable, computed at set-up.
; The article's own code (Appendix C) is not in our copy; this is written here.
;
; Fixed point (marble_index.inc):
;   u   10.22 texels; the index uses u >> 13 = 512 entries per texel, wrapped mod 4096
;   t   turbulence, Q8, clamped to 0..255
;   i   (2 (u mod 4096) + 5 t) >> 1 = u + 10 t/4, at most 4732 < 5000
; Reads turbulenceBuf and overwrites it with the colours, as Listing 2 expects.
;
; Entry   SIMD_Marble (NEAR, cdecl), the article's call:
;           SIMD_Marble(u_init, du, alignPixNum)
;         u_init, du   10.22, pixel p at u_init + p du (signed)
;         alignPixNum  pixels, a multiple of 4 (0 allowed), at most 1024
; Entry   SIMD_Marble_UV (NEAR, cdecl): SIMD_Marble_UV(uvTable, alignPixNum), uvTable as
;         for SIMD_Octave_UV; even pixels' U averaged from the odd ones (tex_uv_u.inc),
;         pixel 0 takes pixel 1's.
; Tables  MarbleTable DW 5000 (565 or 555): written by the harness
;         (pentsim/kernels/tables.py). turbulenceBuf is passes.asm's.
; Registers  preserves EBX, ESI, EDI, EBP; clobbers EAX, ECX, EDX, MM0-MM7; ends with EMMS.
; Module  INCLUDEd by passes.asm; no END here (see simd_wood.asm about EXTERN).
; Report  regions marble_loop, marble_uv_loop (one group of four pixels each).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Marble, SIMD_Marble_UV
EXTERN turbulenceBuf:WORD


.DATA
marble0FFFD DQ  00000FFF00000FFFh   ; u mod 4096, per dword
marble00FFW DQ  00FF00FF00FF00FFh   ; 255 per word: t clamp
marble5     DQ  0005000500050005h   ; 2 * 10 / 4
MarbleTable DW  5000 DUP(0)

.CODE
; Arguments, from EAX after tex_enter.inc (above its four pushes and the return address).
TEX_ARGS = 20
_marble_u$    = TEX_ARGS
_marble_du$   = TEX_ARGS + 4
_marble_n$    = TEX_ARGS + 8
_marbleuv_uv$ = TEX_ARGS
_marbleuv_n$  = TEX_ARGS + 4

SIMD_Marble PROC NEAR
INCLUDE tex_enter.inc
        mov   ecx, _marble_u$[eax]
        mov   edx, _marble_du$[eax]
INCLUDE tex_pairs.inc
        movq  mm0, mm4                  ; | U1 | U0 |
        movq  mm1, mm5                  ; | U3 | U2 |
        movq  QWORD PTR TEX_STEPU[esp], mm6
        mov   esi, OFFSET MarbleTable
        mov   ecx, _marble_n$[eax]
INCLUDE tex_buffer.inc
        jz    mb_done
mb_quad:
; PMMX-BEGIN marble_loop
INCLUDE marble_index.inc
INCLUDE tex_lookup.inc
        paddd mm0, QWORD PTR TEX_STEPU[esp]
        paddd mm1, QWORD PTR TEX_STEPU[esp]
        add   edi, 8
        cmp   edi, TEX_END[esp]
        jb    mb_quad
; PMMX-END
mb_done:
INCLUDE tex_leave.inc
SIMD_Marble ENDP

SIMD_Marble_UV PROC NEAR
INCLUDE tex_enter.inc
        mov   ebp, _marbleuv_uv$[eax]
        mov   ecx, [ebp+4]
        mov   TEX_PREVU[esp], ecx       ; pixel 0 takes pixel 1's U
        mov   esi, OFFSET MarbleTable
        mov   ecx, _marbleuv_n$[eax]
INCLUDE tex_buffer.inc
        jz    mbuv_done
mbuv_quad:
; PMMX-BEGIN marble_uv_loop
INCLUDE tex_uv_u.inc
INCLUDE marble_index.inc
INCLUDE tex_lookup.inc
        add   ebp, 16
        add   edi, 8
        cmp   edi, TEX_END[esp]
        jb    mbuv_quad
; PMMX-END
mbuv_done:
INCLUDE tex_leave.inc
SIMD_Marble_UV ENDP
