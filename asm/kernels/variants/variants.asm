; variants.asm -- method variants for `pentsim chart methods`: the turbulence computed at
; every pixel instead of the article's even-pixel averaging, and perspective by an exact
; x87 division per pixel instead of the quadratic ddu/ddv approximation. Each variant is
; a pass callable like the article's (Listings 1 and 2), so it can be timed the way the
; article's passes are, from its first instruction through its RET.
;
; The program: this file's routines, then (last line) asm/kernels/passes.asm, INCLUDEd
; unchanged, whose END ends it. So every routine, table and helper of passes.asm is here
; as it is there (the harness writes the same tables, pentsim/kernels/tables.py), and the
; variants reuse them: passBegin, scanlineOut, SIMD_Octave_UV, the texture routines, the
; octave constants and scratch of simd_octave.asm, uv_out of perspective_setup.asm.
;
; ---- SIMD_Octave_Every(u_init, v_init, du, dv, quads, turbulenceBuf, num_octaves)
; SIMD_Octave's arguments, set-up and octave loop (asm/kernels/simd_octave.asm), with one
; difference: each iteration computes the noise of all four pixels 4k..4k+3
; (the noise block of octave_quad.inc, octave_every_noise.inc, run for the even pair and
; then the odd pair) where SIMD_Octave computes pixels 4k+1, 4k+3 and averages the even
; ones from their odd neighbours. What differs, exactly:
;   * the even pixels: T_o(p) = |noise(2^o u_p, 2^o v_p)| >> (5 + o) for every p, where
;     SIMD_Octave has T_o(4k) = ((|n(4k-1)| >> 1) + (|n(4k+1)| >> 1)) >> (5 + o);
;   * pixel 0 is computed, so its pass does not copy pixel 1 over it;
;   * the coordinates: MM6, MM7 start at the even pair | u + 2du | u | (octave o: u << o)
;     and step by du to the odd pair and by 3du on to the next even pair, where
;     SIMD_Octave starts at | u + 3du | u + du | and steps by 4du (the same values
;     mod 2^32 for the odd pixels);
;   * no octPrevH (there is no neighbour to carry);
;   * twice the noise work per group.
; The odd pixels' turbulence is bit for bit SIMD_Octave's.
; Twin: pentsim/reference/variants.py, simd_octave_every.
;
; ---- woodPassEveryMMX(u_init, v_init, du, dv, Num_Pix, screen_buffer, num_octaves, linear)
; ---- marblePassEveryMMX(u_init, v_init, du, dv, Num_Pix, screen_buffer, num_octaves)
; woodPassMMX / marblePassMMX of passes.asm with SIMD_Octave_Every for SIMD_Octave and
; without `turbulenceBuf[0] = turbulenceBuf[1]` (pixel 0 is known). 0 <= Num_Pix <= 1024.
;
; ---- perspDivide(params, quads)
; The exact perspective coordinates of the pixels the _UV routines read, by division on
; the x87: for p = 4k+1 and 4k+3 (k < quads)
;     U(p) = (au p + bu) / (c p + d),   V(p) = (av p + bv) / (c p + d)
; rounded to integers (FISTP, round to nearest even) and written to uv_out in
; perspective_setup.asm's layout (per group: DWORD U(4k+3), U(4k+1), V(4k+3), V(4k+1)).
; U/w, V/w and 1/w of a plane are linear in screen x, so these are exact up to rounding:
; params -> six REAL8: au, bu, av, bv (10.22 units: texels * 2^22), c, d (1/w up to a
; scale), for the span's pixel p = 0, 1, ... One FDIV per computed pixel, shared by U
; and V (q = 1/(c p + d), then U = (au p + bu) q); the even pixels are averaged from
; their odd neighbours by the _UV texture routines and SIMD_Octave_UV, as for the
; quadratic pass, so the same pixels are computed and only their coordinates differ.
; Each operation rounds to the control word's precision: the harness and the twin use the
; default (FNINIT: 64-bit significand, round to nearest), and the twin rounds every
; operation the same way (pentsim/reference/variants.py, persp_divide). The FDIVs are
; the cost of doing perspective right: 39 clocks each at 64-bit precision (19 at 24-bit
; precision on a real P55C, but pentsim's model charges 39 whatever the precision
; control: the xfail test_fdiv_latency_follows_the_precision_control in
; tests/kernels/test_variants.py). The pass's first MMX instruction after them pays the
; x87-to-MMX transition.
; Uses ST(0)-ST(3); leaves the x87 stack empty. Clobbers EAX, ECX, EDX.
;
; ---- woodPassDivideMMX(params, Num_Pix, screen_buffer, num_octaves, linear)
; ---- marblePassDivideMMX(params, Num_Pix, screen_buffer, num_octaves)
; woodPassPerspMMX / marblePassPerspMMX of passes.asm with perspDivide for perspSetup.
; 0 <= Num_Pix <= 256 (uv_out). The division comes first, before the pass's first MMX
; instruction, so no EMMS is needed between them (the caller's last pass ended with EMMS).
;
; Registers  every entry preserves EBX, ESI, EDI, EBP; passes end with EMMS.
; Report  regions octave_every_loop (one group of four pixels, one octave) and
;         persp_divide_loop (the divisions of one group).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Octave_Every, woodPassEveryMMX, marblePassEveryMMX
PUBLIC perspDivide, woodPassDivideMMX, marblePassDivideMMX

.DATA
; qwords first, and a multiple of 8 bytes, like every module of passes.asm
evStep1U    DQ  ?                   ; | du | du | of this octave
evStep1V    DQ  ?
evStep3U    DQ  ?                   ; | 3du | 3du |
evStep3V    DQ  ?
evEven      DQ  ?                   ; | 0 | n(4k+2) | 0 | n(4k) |
pdOne       REAL8 1.0
pdTwo       REAL8 2.0
; The lattice as SIMD_Octave first read it (asm/kernels/first/simd_octave.asm), for the
; noise block (octave_every_noise.inc is a copy of the first octave_quad.inc's); the tuned
; SIMD_Octave reads the same data laid out as gradPairs and octPerm instead.
PERM_ENTRIES = 1032
GRAD_ENTRIES = 1280
gradTable   DD  GRAD_ENTRIES DUP(0)
perm        DB  PERM_ENTRIES DUP(0)

.CODE
; Arguments after the three pushes of SIMD_Octave_Every (as SIMD_Octave's).
EV_SAVED = 12
_ev_u$     = EV_SAVED + 4
_ev_v$     = EV_SAVED + 8
_ev_du$    = EV_SAVED + 12
_ev_dv$    = EV_SAVED + 16
_ev_quads$ = EV_SAVED + 20
_ev_buf$   = EV_SAVED + 24
_ev_n$     = EV_SAVED + 28

SIMD_Octave_Every PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   ecx, _ev_n$[esp]
        test  ecx, ecx
        jz    ev_done
        mov   octLeft, ecx
        mov   eax, _ev_u$[esp]
        mov   octU, eax
        mov   eax, _ev_v$[esp]
        mov   octV, eax
        mov   eax, _ev_du$[esp]
        mov   octDU, eax
        mov   eax, _ev_dv$[esp]
        mov   octDV, eax
        mov   DWORD PTR octShift, 5
        mov   DWORD PTR octShift+4, 0
ev_octave:
; ---- this octave's coordinates of pixels 0 and 2 and their steps
        mov   eax, octU
        mov   ebx, octDU
        lea   ecx, [eax+ebx*2]      ; ECX = u + 2du
        movd  mm6, eax
        movd  mm0, ecx
        punpckldq mm6, mm0          ; MM6 = | u + 2du | u |
        movd  mm0, ebx
        punpckldq mm0, mm0
        movq  evStep1U, mm0         ; | du | du |
        lea   ebx, [ecx+ebx]        ; EBX = 3du (ECX - EAX = 2du)
        sub   ebx, eax
        movd  mm0, ebx
        punpckldq mm0, mm0
        movq  evStep3U, mm0         ; | 3du | 3du |
        mov   eax, octV
        mov   ebx, octDV
        lea   ecx, [eax+ebx*2]
        movd  mm7, eax
        movd  mm0, ecx
        punpckldq mm7, mm0          ; MM7 = | v + 2dv | v |
        movd  mm0, ebx
        punpckldq mm0, mm0
        movq  evStep1V, mm0
        lea   ebx, [ecx+ebx]        ; EBX = 3du (ECX - EAX = 2du)
        sub   ebx, eax
        movd  mm0, ebx
        punpckldq mm0, mm0
        movq  evStep3V, mm0
        mov   edi, _ev_buf$[esp]
        mov   esi, _ev_quads$[esp]
        test  esi, esi
        jz    ev_next
ev_quad:
; One octave at the four pixels 4k..4k+3: the noise block twice, then |n|, the scale and
; the PADDW into the buffer (octave_quad.inc's averaging is what is left out).
; Here  MM6 = | U(4k+2) | U(4k) |, MM7 = | V(4k+2) | V(4k) | (this octave's), EDI -> the
;       group's four turbulence words. Clobbers MM0-MM5, EAX-EDX, octTmpU/V, evEven.
; PMMX-BEGIN octave_every_loop
INCLUDE octave_every_noise.inc      ; the even pair 4k, 4k+2
        pslld mm2, 16
        psrld mm2, 16               ; MM2 = | 0 | n(4k+2) | 0 | n(4k) |
        movq  evEven, mm2
        paddd mm6, evStep1U         ; the odd pair: U + du
        paddd mm7, evStep1V
INCLUDE octave_every_noise.inc      ; the odd pair 4k+1, 4k+3
        pslld mm2, 16               ; MM2 = | n(4k+3) | 0 | n(4k+1) | 0 |
        por   mm2, evEven           ; MM2 = | n3 | n2 | n1 | n0 |
        movq  mm3, mm2              ; |n| of the four pixels
        psraw mm3, 15
        pxor  mm2, mm3
        psubw mm2, mm3
        psrlw mm2, octShift         ; Q13 >> (5 + octave) = Q8 / 2^octave
        paddw mm2, [edi]            ; (wrapping; all octaves sum below 2*181)
        movq  [edi], mm2
        paddd mm6, evStep3U         ; the next group's even pair
        paddd mm7, evStep3V
        add   edi, 8
        dec   esi
        jnz   ev_quad
; PMMX-END
ev_next:
        shl   octU, 1               ; next octave: twice the frequency
        shl   octV, 1
        shl   octDU, 1
        shl   octDV, 1
        inc   DWORD PTR octShift    ; ... and half the amplitude
        dec   octLeft
        jnz   ev_octave
ev_done:
        emms
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Octave_Every ENDP

; Arguments of the passes, EBP frame ([EBP+8] = the first): as passes.asm's.
_evp_u$      = 8
_evp_v$      = 12
_evp_du$     = 16
_evp_dv$     = 20
_evp_n$      = 24
_evp_screen$ = 28
_evp_oct$    = 32
_evp_linear$ = 36

woodPassEveryMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _evp_n$[ebp]
        call  passBegin                 ; alignPixNum, memset
        add   esp, 4
        mov   ebx, eax                  ; EBX = alignPixNum
        push  DWORD PTR _evp_oct$[ebp]
        push  OFFSET turbulenceBuf
        shr   eax, 2
        push  eax
        push  DWORD PTR _evp_dv$[ebp]
        push  DWORD PTR _evp_du$[ebp]
        push  DWORD PTR _evp_v$[ebp]
        push  DWORD PTR _evp_u$[ebp]
        call  SIMD_Octave_Every         ; every pixel: no pixel 0 = pixel 1
        add   esp, 28
        push  ebx
        push  DWORD PTR _evp_dv$[ebp]
        push  DWORD PTR _evp_du$[ebp]
        push  DWORD PTR _evp_v$[ebp]
        push  DWORD PTR _evp_u$[ebp]
        cmp   DWORD PTR _evp_linear$[ebp], 0
        je    wpe_sqrt
        call  SIMD_Wood_Linear
        jmp   wpe_out
wpe_sqrt:
        call  SIMD_Wood_Sqrt
wpe_out:
        add   esp, 20
        push  DWORD PTR _evp_n$[ebp]
        push  DWORD PTR _evp_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
woodPassEveryMMX ENDP

marblePassEveryMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        push  DWORD PTR _evp_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        push  DWORD PTR _evp_oct$[ebp]
        push  OFFSET turbulenceBuf
        shr   eax, 2
        push  eax
        push  DWORD PTR _evp_dv$[ebp]
        push  DWORD PTR _evp_du$[ebp]
        push  DWORD PTR _evp_v$[ebp]
        push  DWORD PTR _evp_u$[ebp]
        call  SIMD_Octave_Every
        add   esp, 28
        push  ebx
        push  DWORD PTR _evp_du$[ebp]
        push  DWORD PTR _evp_u$[ebp]
        call  SIMD_Marble
        add   esp, 12
        push  DWORD PTR _evp_n$[ebp]
        push  DWORD PTR _evp_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
marblePassEveryMMX ENDP

; perspDivide(params, quads): see the header. Stack comments list ST(0) first; p is the
; pixel number as a real (exact: small integers), starting at 1 and stepping by 2.
_pd_params$ = 8
_pd_quads$  = 12

perspDivide PROC NEAR
        push  ebx
        mov   edx, _pd_params$[esp]     ; EDX -> au, bu, av, bv, c, d (REAL8)
        mov   ecx, _pd_quads$[esp]      ; ECX = groups left
        mov   eax, OFFSET uv_out        ; EAX -> this group's row of uv_out
        test  ecx, ecx
        jz    pd_done
        fld1                            ; p = 1
pd_quad:
; PMMX-BEGIN persp_divide_loop
; ---- pixel 4k+1 -> DWORD [EAX+4] (U), [EAX+12] (V)
        fld   QWORD PTR [edx]           ; au | p
        fmul  st, st(1)                 ; au p | p
        fadd  QWORD PTR [edx+8]         ; nu = au p + bu | p
        fld   QWORD PTR [edx+16]        ; av | nu | p
        fmul  st, st(2)
        fadd  QWORD PTR [edx+24]        ; nv | nu | p
        fld   QWORD PTR [edx+32]        ; c | nv | nu | p
        fmul  st, st(3)
        fadd  QWORD PTR [edx+40]        ; den = c p + d | nv | nu | p
        fdivr pdOne                     ; q = 1 / den | nv | nu | p
        fmul  st(2), st                 ; q | nv | U = nu q | p
        fmulp st(1), st                 ; V = nv q | U | p
        fistp DWORD PTR [eax+12]        ; U | p
        fistp DWORD PTR [eax+4]         ; p
        fadd  pdTwo                     ; p + 2
; ---- pixel 4k+3 -> DWORD [EAX] (U), [EAX+8] (V)
        fld   QWORD PTR [edx]
        fmul  st, st(1)
        fadd  QWORD PTR [edx+8]
        fld   QWORD PTR [edx+16]
        fmul  st, st(2)
        fadd  QWORD PTR [edx+24]
        fld   QWORD PTR [edx+32]
        fmul  st, st(3)
        fadd  QWORD PTR [edx+40]
        fdivr pdOne
        fmul  st(2), st
        fmulp st(1), st
        fistp DWORD PTR [eax+8]
        fistp DWORD PTR [eax]
        fadd  pdTwo                     ; the next group's 4k+1
        add   eax, 16
        dec   ecx
        jnz   pd_quad
; PMMX-END
        fstp  st(0)                     ; the x87 stack empty again
pd_done:
        pop   ebx
        ret
perspDivide ENDP

; Arguments of the division passes, EBP frame.
_pdp_params$ = 8
_pdp_n$      = 12
_pdp_screen$ = 16
_pdp_oct$    = 20
_pdp_linear$ = 24

woodPassDivideMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        mov   eax, _pdp_n$[ebp]
        add   eax, 3
        shr   eax, 2                    ; groups of four (the x87 part comes first)
        push  eax
        push  DWORD PTR _pdp_params$[ebp]
        call  perspDivide               ; uv_out
        add   esp, 8
        push  DWORD PTR _pdp_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        test  eax, eax
        jz    wpd_out
        push  DWORD PTR _pdp_oct$[ebp]
        push  OFFSET turbulenceBuf
        shr   eax, 2
        push  eax
        push  OFFSET uv_out
        call  SIMD_Octave_UV
        add   esp, 16
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax    ; pixel 0 = pixel 1
        push  ebx
        push  OFFSET uv_out
        cmp   DWORD PTR _pdp_linear$[ebp], 0
        je    wpd_sqrt
        call  SIMD_Wood_Linear_UV
        jmp   wpd_done
wpd_sqrt:
        call  SIMD_Wood_Sqrt_UV
wpd_done:
        add   esp, 8
wpd_out:
        push  DWORD PTR _pdp_n$[ebp]
        push  DWORD PTR _pdp_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
woodPassDivideMMX ENDP

marblePassDivideMMX PROC NEAR
        push  ebp
        mov   ebp, esp
        push  ebx
        mov   eax, _pdp_n$[ebp]
        add   eax, 3
        shr   eax, 2
        push  eax
        push  DWORD PTR _pdp_params$[ebp]
        call  perspDivide
        add   esp, 8
        push  DWORD PTR _pdp_n$[ebp]
        call  passBegin
        add   esp, 4
        mov   ebx, eax
        test  eax, eax
        jz    mpd_out
        push  DWORD PTR _pdp_oct$[ebp]
        push  OFFSET turbulenceBuf
        shr   eax, 2
        push  eax
        push  OFFSET uv_out
        call  SIMD_Octave_UV
        add   esp, 16
        mov   ax, WORD PTR turbulenceBuf+2
        mov   WORD PTR turbulenceBuf, ax
        push  ebx
        push  OFFSET uv_out
        call  SIMD_Marble_UV
        add   esp, 8
mpd_out:
        push  DWORD PTR _pdp_n$[ebp]
        push  DWORD PTR _pdp_screen$[ebp]
        call  scanlineOut
        add   esp, 8
        emms
        pop   ebx
        pop   ebp
        ret
marblePassDivideMMX ENDP

; passes.asm comes last: every module of the article's passes, and (through
; perspective_setup.asm) the END of this program.
INCLUDE ../passes.asm
