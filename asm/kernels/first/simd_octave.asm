; simd_octave.asm -- SIMD_Octave: 2-D Perlin gradient noise along a scanline, summed over
; octaves into a turbulence buffer; four pixels per iteration in 16-bit MMX fixed point.
;
; Implements the article's SIMD_Octave() as Listings 1 and 2 call it, from its text
; (sections 3.0 fBm, 4.0 wood, 5.0 marble, the "averaging scheme for the even pixels
; while the odd pixels are calculated" and "pixel 0 = pixel 1" of the listings, and the
; perspective section's "only pixels one and three are tracked"). The article's own code
; (its Appendix A) is not in our copy; this is written here.
;
; What it computes, for octaves o = 0 .. num_octaves-1 and pixels p = 0 .. 4*quads-1:
;     buf[p] += T_o(p),   T_o(p) = |noise(2^o u_p, 2^o v_p)| >> (5 + o)      (odd p)
;     T_o(4k)   = ((|n(4k-1)| >> 1) + (|n(4k+1)| >> 1)) >> (5 + o)       (even p)
; i.e. Perlin's turbulence sum |noise| / 2^o at frequency 2^o, in Q8 (256 = 1.0): one
; octave gives 0..181, all octaves together less than 2*181. Noise is computed only for
; the odd pixels 4k+1 and 4k+3; each even pixel is the average of its two odd
; neighbours, and pixel 0 (whose left neighbour is not computed: its average uses 0) is
; left for the caller to replace, as the listings do (turbulenceBuf[0] = turbulenceBuf[1]).
; The buffer is added to, not written: the listings memset it to 0 first.
;
; The noise (per odd pixel; formats Qn = n fractional bits, 16-bit words unless noted):
;   cell   X = U >> 22, Y = V >> 22 (10.22 integer part, 0..1023, floor-correct for
;          negative coordinates); the lattice wraps every 256 cells: perm and gradTable
;          repeat every 256 entries, so no masking is needed.
;   hash   i = perm[X], j = perm[X+1]; corner (X+a, Y+b) has gradient gradTable[i|j + Y + b]
;          where gradTable[k] = G[perm[k mod 256]] (G: 256 unit vectors, Q14, gx in the
;          low word). gradTable[i+Y] and [i+Y+1] are adjacent, so one MOVQ fetches two
;          corners (it is unaligned when i+Y is odd).
;   frac   fx = (U >> 7) & 7FFFh, fy likewise: Q15 in 0..32767; fx-1 = fx - 8000h.
;   dots   PMADDWD gradient (Q14) . offset (Q15) = Q29 in a dword (|.| < 2^30), PSRAD 16
;          -> Q13 (PACKSSDW never saturates: |corner value| < 1.42 = 11600).
;   fade   s = t^2 (3 - 2t): PMULHW(t, t) << 1 (Q15), times (1.5 - t) (Q14) with PMULHW,
;          << 2 -> s in Q14, 0..16384 (steps of 2^-12).
;   lerp   a + (PMULHW(b - a, s) << 2), Q13 (|b - a| < 2.84 = 23300 fits a word);
;          first along x for rows Y and Y+1, then along y.
;   output |n| <= 0.707 = 5793 (Q13); the even-pixel average is taken of |n| >> 1.
; Every PSRAD, PMULHW and PSRLW floors; pentsim/reference/textures.py repeats each step.
;
; Entry   SIMD_Octave (NEAR, cdecl), the article's call:
;           SIMD_Octave(u_init, v_init, du, dv, quads, turbulenceBuf, num_octaves)
;         u_init, v_init  10.22 texel coordinates of pixel 0 (signed; 00400000h = 1.0)
;         du, dv          10.22 step per pixel (signed); octave o uses u << o, du << o
;                         (mod 2^32: the 10-bit cell number wraps at 1024, a multiple of
;                         the lattice's 256, so no seam appears)
;         quads           groups of four pixels (alignPixNum >> 2), 0 allowed
;         turbulenceBuf   -> 4*quads words, added to
;         num_octaves     0 allowed (nothing is added)
; Entry   SIMD_Octave_UV (NEAR, cdecl), for the perspective-corrected pass:
;           SIMD_Octave_UV(uvTable, quads, turbulenceBuf, num_octaves)
;         uvTable -> per group k: QWORD | U(4k+1) | U(4k+3) |, QWORD | V(4k+1) | V(4k+3) |
;         (pixel 4k+1 in the HIGH dword): the uv_out that perspective_setup.asm writes.
;         Octave o uses U << o. Same output as SIMD_Octave when the table holds
;         u + n du, v + n dv.
; Tables  perm DB (PERM_ENTRIES), gradTable DD (GRAD_ENTRIES): written by the harness
;         (pentsim/kernels/tables.py: perm_table, grad_table) before the first call.
; Registers  preserves EBX, ESI, EDI, EBP; clobbers EAX, ECX, EDX, MM0-MM7; ends with EMMS.
; Module  INCLUDEd by passes.asm; no END here (pentsim stops reading at END).
; Report  regions octave_loop (one group of four pixels, one octave, linear stepping)
;         and octave_uv_loop (the same from the coordinate table).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Octave, SIMD_Octave_UV

PERM_ENTRIES = 1032                 ; perm[X+1] for X <= 1023, padded to a multiple of 8
GRAD_ENTRIES = 1280                 ; gradTable[i + Y + 1] for i <= 255, Y <= 1023

.DATA
; Every module's data is a multiple of 8 bytes with its qwords first, so the qwords of
; all modules stay 8-aligned (FLAT's _DATA is only DWORD-aligned in MASM 6.11).
octMaskLo   DQ  00007FFF00007FFFh   ; fraction bits of each dword, in its low word
octMaskHi   DQ  7FFF00007FFF0000h   ; ... in its high word
octOffR     DQ  8000000000000000h   ; | -1 | 0 | 0 | 0 |  offsets to corners 00, 01
octOffS     DQ  8000800000008000h   ; | -1 | -1 | 0 | -1 |  offsets to corners 10, 11
octFade     DQ  6000600060006000h   ; 1.5 in Q14, four words
octStepU    DQ  ?                   ; | 4du | 4du | of this octave
octStepV    DQ  ?
octPrevH    DQ  ?                   ; |n(4k-1)| >> 1 in word 0
octShift    DQ  ?                   ; 5 + octave
octScale    DQ  ?                   ; octave (SIMD_Octave_UV: U << octave)
octTmpU     DQ  ?                   ; MM6, MM7 stored for the integer pipe
octTmpV     DQ  ?
gradTable   DD  GRAD_ENTRIES DUP(0)
octU        DD  ?                   ; u << octave, and so on
octV        DD  ?
octDU       DD  ?
octDV       DD  ?
octLeft     DD  ?                   ; octaves still to do
octPad      DD  ?                   ; (keeps the module's data a multiple of 8 bytes)
perm        DB  PERM_ENTRIES DUP(0)

.CODE
; Arguments after the three pushes of SIMD_Octave.
OCT_SAVED = 12
_oct_u$     = OCT_SAVED + 4
_oct_v$     = OCT_SAVED + 8
_oct_du$    = OCT_SAVED + 12
_oct_dv$    = OCT_SAVED + 16
_oct_quads$ = OCT_SAVED + 20
_oct_buf$   = OCT_SAVED + 24
_oct_n$     = OCT_SAVED + 28

SIMD_Octave PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   ecx, _oct_n$[esp]
        test  ecx, ecx
        jz    oct_done
        mov   octLeft, ecx
        mov   eax, _oct_u$[esp]
        mov   octU, eax
        mov   eax, _oct_v$[esp]
        mov   octV, eax
        mov   eax, _oct_du$[esp]
        mov   octDU, eax
        mov   eax, _oct_dv$[esp]
        mov   octDV, eax
        mov   DWORD PTR octShift, 5
        mov   DWORD PTR octShift+4, 0
oct_octave:
; ---- this octave's coordinates of pixels 1 and 3 and their step
        mov   eax, octU
        mov   ebx, octDU
        add   eax, ebx              ; EAX = u + du
        lea   ecx, [eax+ebx*2]      ; ECX = u + 3du
        shl   ebx, 2                ; EBX = 4du
        movd  mm6, eax
        movd  mm0, ecx
        punpckldq mm6, mm0          ; MM6 = | u + 3du | u + du |
        movd  mm0, ebx
        punpckldq mm0, mm0
        movq  octStepU, mm0         ; | 4du | 4du |
        mov   eax, octV
        mov   ebx, octDV
        add   eax, ebx
        lea   ecx, [eax+ebx*2]
        shl   ebx, 2
        movd  mm7, eax
        movd  mm0, ecx
        punpckldq mm7, mm0          ; MM7 = | v + 3dv | v + dv |
        movd  mm0, ebx
        punpckldq mm0, mm0
        movq  octStepV, mm0
        pxor  mm0, mm0
        movq  octPrevH, mm0         ; pixel 0's left neighbour counts as 0
        mov   edi, _oct_buf$[esp]
        mov   esi, _oct_quads$[esp]
        test  esi, esi
        jz    oct_next
oct_quad:
; PMMX-BEGIN octave_loop
INCLUDE octave_quad.inc
        paddd mm6, octStepU
        paddd mm7, octStepV
        add   edi, 8
        dec   esi
        jnz   oct_quad
; PMMX-END
oct_next:
        shl   octU, 1               ; next octave: twice the frequency
        shl   octV, 1
        shl   octDU, 1
        shl   octDV, 1
        inc   DWORD PTR octShift    ; ... and half the amplitude
        dec   octLeft
        jnz   oct_octave
oct_done:
        emms
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Octave ENDP

; Arguments after the four pushes of SIMD_Octave_UV.
OCTUV_SAVED = 16
_octuv_uv$    = OCTUV_SAVED + 4
_octuv_quads$ = OCTUV_SAVED + 8
_octuv_buf$   = OCTUV_SAVED + 12
_octuv_n$     = OCTUV_SAVED + 16

SIMD_Octave_UV PROC NEAR
        push  ebx
        push  esi
        push  edi
        push  ebp
        mov   ecx, _octuv_n$[esp]
        test  ecx, ecx
        jz    octuv_done
        mov   octLeft, ecx
        mov   DWORD PTR octScale, 0
        mov   DWORD PTR octScale+4, 0
        mov   DWORD PTR octShift, 5
        mov   DWORD PTR octShift+4, 0
octuv_octave:
        pxor  mm0, mm0
        movq  octPrevH, mm0
        mov   ebp, _octuv_uv$[esp]
        mov   edi, _octuv_buf$[esp]
        mov   esi, _octuv_quads$[esp]
        test  esi, esi
        jz    octuv_next
octuv_quad:
; PMMX-BEGIN octave_uv_loop
        movd  mm6, DWORD PTR [ebp+4]    ; U(4k+1)
        movd  mm0, DWORD PTR [ebp]      ; U(4k+3)
        punpckldq mm6, mm0              ; MM6 = | U(4k+3) | U(4k+1) |
        pslld mm6, octScale             ; this octave's frequency
        movd  mm7, DWORD PTR [ebp+12]
        movd  mm0, DWORD PTR [ebp+8]
        punpckldq mm7, mm0
        pslld mm7, octScale
INCLUDE octave_quad.inc
        add   ebp, 16
        add   edi, 8
        dec   esi
        jnz   octuv_quad
; PMMX-END
octuv_next:
        inc   DWORD PTR octScale
        inc   DWORD PTR octShift
        dec   octLeft
        jnz   octuv_octave
octuv_done:
        emms
        pop   ebp
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Octave_UV ENDP
