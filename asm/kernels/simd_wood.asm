; simd_wood.asm -- SIMD_Wood_Linear and SIMD_Wood_Sqrt: the wood colours of a scanline
; from its turbulence, four pixels per iteration (and their _UV forms for the
; perspective-corrected pass). TUNED (asm/kernels/first/simd_wood.asm is the code as first
; written; the same bits come out, pentsim/reference/textures.py).
;
; Implements the article's section 4 ("Wood"): the algorithm "at texel location
; x = (u,v)": 1. r = sqrt(u^2 + v^2) (SIMD_Wood_Sqrt, from sqrtTable) or r = |u - v|
; (SIMD_Wood_Linear, "a fast, parallel absolute value calculation"); 2. turbulence(x)
; (already in turbulenceBuf, from SIMD_Octave); 3. i = 10 * r + 15 * turbulence(x);
; 4. wood(x) = Wood[i]. The article's own code (Appendices B and G) is not in our copy.
;
; Fixed point:
;   u, v       10.22 texels, signed (00400000h = 1.0)
;   r          R = 4r, Q9 texels (512 = 1.0), wrapped mod 1024: seamless, as the rings
;              repeat every 51.2 R. Linear: R = (|u - v| >> 13) mod 1024 (u - v wraps mod
;              2^32 and is taken as signed; |-2^31| stays 2^31). Sqrt: u, v = U >> 14, V >> 14
;              (Q8, PACKSSDW saturates beyond +-128 texels), q = (u^2 + v^2) >> 8 (PMADDWD,
;              PSRLD 8, PACKSSDW saturates at 32767) clamped to 2047, R = sqrtTable[q] mod
;              1024 = floor(32 sqrt(q)) mod 1024: exact for u^2 + v^2 < 8 texels^2
;   t          T = 4t, the turbulence buffer's Q8 (256 = 1.0), clamped to 0..255
;   i          10 r + 15 t = (10 R + 15 T) >> 2, at most 3513 < 6000
; The routines read turbulenceBuf and overwrite it with the colours, as Listing 1 expects.
;
; How it is tuned (what the first version spent its clocks on, and what replaced it):
;   * woodTable holds one colour per DWORD (zero-extended): the lookups are plain 32-bit
;     MOVs, no 66h prefix (two decode clocks, decodes alone) and no MOVZX (3 clocks, never
;     pairs); two colours are joined with SHL/OR and stored as one DWORD. The index
;     reaches the table as the byte offset 4i = (10 R + 15 T) AND NOT 3.
;   * 10 R + 15 T is one PMADDWD per pixel pair: R (masked in the high word) and T
;     (unpacked into the low word) share a dword, multiplied by | 10 | 15 |.
;   * Linear: W = U - V is stepped directly (by du - dv; mod 2^32, so the same bits as
;     subtracting per pixel); |W| >> 13 mod 1024 is the high word of |W| << 3, masked.
;   * Sqrt: sqrt10Table[q] = 10 (sqrtTable[q] mod 1024) holds the radius term ready (the
;     table it reads anyway, with the wrap and the 10 folded in); 15 T comes from PMADDWD
;     with | 0 | 15 | and | 15 | 0 |: the integer pipe adds them.
;   * Software pipelining: each iteration's integer column looks up and stores group k
;     while its MMX column computes group k+1; the two are interleaved so that nearly every
;     instruction pairs (by hand; SIMD_Wood_Sqrt's loop then by `pentsim schedule --region
;     wood_sqrt_loop --warm --rename --beam 32` on a bench calling it for 32 pixels: 44 ->
;     39 clocks per group alone; its moved lines say where they were, git show
;     deff6b3:asm/kernels/simd_wood.asm). The last group's integer column follows the loop
;     (wood_*_colours.inc). The loop counter is the negative offset EDI from the words'
;     end (ADD/JNZ); no stack frame; constants in registers where they fit.
;
; Entry   SIMD_Wood_Linear / SIMD_Wood_Sqrt (NEAR, cdecl), the article's calls:
;           SIMD_Wood_Linear(u_init, v_init, du, dv, alignPixNum)
;         u_init, v_init, du, dv  10.22, pixel p at (u_init + p du, v_init + p dv)
;         alignPixNum             pixels, a multiple of 4 (0 allowed), at most 1024
; Entry   SIMD_Wood_Linear_UV / SIMD_Wood_Sqrt_UV (NEAR, cdecl):
;           SIMD_Wood_Linear_UV(uvTable, alignPixNum)
;         uvTable as for SIMD_Octave_UV (perspective_setup.asm's uv_out: pixels 4k+1 and
;         4k+3 only); the even pixels' U and V are averaged from their odd neighbours
;         (tex_uv_coords.inc), and pixel 0 takes pixel 1's.
; Tables  sqrt10Table DD 2048, woodTable DD 6000 (565 or 555, zero-extended): written by
;         the harness (pentsim/kernels/tables.py, laid out as declared here).
;         turbulenceBuf is passes.asm's.
; Registers  preserves EBX, ESI, EDI, EBP; clobbers EAX, ECX, EDX, MM0-MM7; ends with EMMS.
; Module  INCLUDEd by passes.asm; no END here. (EXTERN turbulenceBuf: passes.asm defines
;         it; pentsim resolves the definition first. Real MASM would want EXTERNDEF.)
; Report  regions wood_linear_loop, wood_sqrt_loop, wood_linear_uv_loop, wood_sqrt_uv_loop
;         (one group of four pixels each).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Wood_Linear, SIMD_Wood_Sqrt, SIMD_Wood_Linear_UV, SIMD_Wood_Sqrt_UV
EXTERN turbulenceBuf:WORD


.DATA
wood00FFW   DQ  00FF00FF00FF00FFh   ; 255 per word: the T clamp
woodQMax    DQ  07FF07FF07FF07FFh   ; 2047: the last sqrtTable entry
woodRHigh   DQ  03FF000003FF0000h   ; R mod 1024 in the high word of each dword
wood10x15   DQ  000A000F000A000Fh   ; | 10 | 15 | per dword: 10 R + 15 T by PMADDWD
wood15Even  DQ  0000000F0000000Fh   ; 15 T of words 0, 2 by PMADDWD
wood15Odd   DQ  000F0000000F0000h   ; ... of words 1, 3
woodZero    DQ  0
woodIdx     DQ  ?, ?                ; from the MMX column to the integer column
woodT15     DQ  ?, ?
woodStepV   DQ  ?                   ; | 4dv | 4dv | (SIMD_Wood_Sqrt)
sqrt10Table DD  2048 DUP(0)
woodTable   DD  6000 DUP(0)

.CODE
; Arguments above the three pushes (four for the _UV forms) and the return address.
_wd_u$    = 16
_wd_v$    = 20
_wd_du$   = 24
_wd_dv$   = 28
_wd_n$    = 32
_wduv_uv$ = 20
_wduv_n$  = 24

SIMD_Wood_Linear PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   eax, _wd_u$[esp]
        mov   ecx, _wd_du$[esp]
        sub   eax, _wd_v$[esp]          ; w = u - v
        sub   ecx, _wd_dv$[esp]         ; dw = du - dv
        movd  mm0, eax
        movd  mm7, ecx
        mov   eax, _wd_n$[esp]
        punpckldq mm0, mm0              ; | W0 | W0 |
        movq  mm4, mm7
        psllq mm4, 32                   ; | dw | 0 |
        punpckldq mm7, mm7              ; | dw | dw |
        paddd mm0, mm4                  ; MM0 = | W1 | W0 |
        pslld mm7, 1
        movq  mm1, mm0
        paddd mm1, mm7                  ; MM1 = | W3 | W2 |
        pslld mm7, 1                    ; MM7 = | 4dw | 4dw |
        pxor  mm6, mm6                  ; MM6 = 0
        test  eax, eax
        jz    wl_done
        mov   edi, OFFSET turbulenceBuf
        lea   esi, [edi+eax*2]          ; ESI = end of the words
        sub   edi, esi                  ; EDI = -2 alignPixNum: [ESI+EDI] = this group
; ---- the indices of group 0
        movq  mm2, mm0
        psrad mm2, 31
        movq  mm3, mm0
        pxor  mm3, mm2
        psubd mm3, mm2                  ; |W0|, |W1|
        movq  mm2, mm1
        psrad mm2, 31
        movq  mm4, mm1
        pxor  mm4, mm2
        psubd mm4, mm2                  ; |W2|, |W3|
        pslld mm3, 3
        pslld mm4, 3
        pand  mm3, woodRHigh            ; | R1 | 0 | R0 | 0 |
        pand  mm4, woodRHigh            ; | R3 | 0 | R2 | 0 |
        movq  mm2, [esi+edi]            ; T
        movq  mm5, mm2
        psubusw mm5, wood00FFW
        psubw mm2, mm5                  ; min(T, 255)
        movq  mm5, mm2
        punpcklwd mm2, mm6              ; | 0 | T1 | 0 | T0 |
        punpckhwd mm5, mm6              ; | 0 | T3 | 0 | T2 |
        por   mm3, mm2                  ; | R1 | T1 | R0 | T0 |
        por   mm4, mm5
        pmaddwd mm3, wood10x15          ; | 10 R1 + 15 T1 | 10 R0 + 15 T0 |
        pmaddwd mm4, wood10x15
        paddd mm0, mm7
        paddd mm1, mm7
        add   edi, 8
        jz    wl_last
wl_quad:
; PMMX-BEGIN wood_linear_loop
        movq  woodIdx, mm3              ; group k: 10 R + 15 T of its four pixels
        movq  mm2, mm0                  ; group k+1 (the MMX column)
        movq  woodIdx+8, mm4
        movq  mm5, mm1
        mov   eax, DWORD PTR woodIdx    ; group k (the integer column)
        mov   ebx, DWORD PTR woodIdx+4
        mov   ecx, DWORD PTR woodIdx+8
        psrad mm2, 31                   ; sign of W0, W1
        mov   edx, DWORD PTR woodIdx+12
        movq  mm3, mm0
        and   eax, 0FFFFFFFCh           ; 4 i = 4 ((10 R + 15 T) >> 2): the entry's offset
        psrad mm5, 31                   ; sign of W2, W3
        and   ebx, 0FFFFFFFCh
        movq  mm4, mm1
        and   ecx, 0FFFFFFFCh
        pxor  mm3, mm2
        and   edx, 0FFFFFFFCh
        pxor  mm4, mm5
        mov   eax, woodTable[eax]
        psubd mm3, mm2                  ; |W0|, |W1|
        mov   ebx, woodTable[ebx]
        psubd mm4, mm5                  ; |W2|, |W3|
        movq  mm2, [esi+edi]            ; T
        pslld mm3, 3
        pand  mm3, woodRHigh            ; | R1 | 0 | R0 | 0 |
        movq  mm5, mm2
        psubusw mm5, wood00FFW
        pslld mm4, 3
        pand  mm4, woodRHigh            ; | R3 | 0 | R2 | 0 |
        psubw mm2, mm5                  ; min(T, 255)
        mov   ecx, woodTable[ecx]
        movq  mm5, mm2
        mov   edx, woodTable[edx]
        punpcklwd mm2, mm6              ; | 0 | T1 | 0 | T0 |
        shl   ebx, 16
        punpckhwd mm5, mm6              ; | 0 | T3 | 0 | T2 |
        shl   edx, 16
        por   mm3, mm2                  ; | R1 | T1 | R0 | T0 |
        or    eax, ebx
        por   mm4, mm5
        pmaddwd mm3, wood10x15          ; | 10 R1 + 15 T1 | 10 R0 + 15 T0 |
        paddd mm0, mm7
        pmaddwd mm4, wood10x15
        paddd mm1, mm7
        or    ecx, edx
        mov   [esi+edi-8], eax          ; colours of group k
        mov   [esi+edi-4], ecx
        add   edi, 8
        jnz   wl_quad
; PMMX-END
wl_last:
        movq  woodIdx, mm3              ; the last group
        movq  woodIdx+8, mm4
INCLUDE wood_linear_colours.inc
wl_done:
        emms
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Wood_Linear ENDP

SIMD_Wood_Sqrt PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   ecx, _wd_u$[esp]
        mov   edx, _wd_du$[esp]
INCLUDE tex_pairs.inc
        movq  mm0, mm4                  ; | U1 | U0 |
        movq  mm1, mm5                  ; | U3 | U2 |
        movq  mm7, mm6                  ; | 4du | 4du |
        mov   ecx, _wd_v$[esp]
        mov   edx, _wd_dv$[esp]
INCLUDE tex_pairs.inc
        movq  mm2, mm4                  ; | V1 | V0 |
        movq  mm3, mm5                  ; | V3 | V2 |
        movq  woodStepV, mm6            ; | 4dv | 4dv |
        mov   eax, _wd_n$[esp]
        test  eax, eax
        jz    ws_done
        mov   edi, OFFSET turbulenceBuf
        lea   esi, [edi+eax*2]          ; ESI = end of the words
        sub   edi, esi                  ; EDI = -2 alignPixNum: [ESI+EDI] = this group
        call  ws_group                  ; group 0 -> MM4, MM5, MM6
        add   edi, 8
        jz    ws_last
ws_quad:
; PMMX-BEGIN wood_sqrt_loop
        movq  woodIdx, mm4              ; group k: q of its pixels (words)
        movq  mm4, mm0                  ; group k+1 (the MMX column)
        movq  woodT15, mm5              ; 15 T of pixels 0, 2
        movq  mm5, mm1
        movq  woodT15+8, mm6            ; 15 T of pixels 1, 3
        psrad mm4, 14  ; moved from line 246
        mov   eax, DWORD PTR woodIdx    ; group k (the integer column)
        psrad mm5, 14  ; moved from line 248
        movq  mm6, mm3  ; moved from line 244
        packssdw mm4, mm5               ; | u3 | u2 | u1 | u0 |  ; moved from line 252
        movq  mm5, mm2  ; moved from line 254
        psrad mm6, 14
        mov   ebx, eax  ; moved from line 249
        psrad mm5, 14  ; moved from line 256
        shr   ebx, 16
        packssdw mm5, mm6               ; | v3 | v2 | v1 | v0 |  ; moved from line 258
        movq  mm6, mm4  ; moved from line 260
        punpcklwd mm4, mm5              ; | v1 | u1 | v0 | u0 |  ; moved from line 262
        punpckhwd mm6, mm5              ; | v3 | u3 | v2 | u2 |  ; moved from line 264
        pmaddwd mm4, mm4                ; u^2 + v^2  ; moved from line 266
        and   eax, 0FFFFh               ; q0 .. q3  ; moved from line 257
        pmaddwd mm6, mm6  ; moved from line 268
        paddd mm0, mm7  ; moved from line 270
        mov   ebx, sqrt10Table[ebx*4]  ; moved from line 263
        psrld mm4, 8  ; moved from line 274
        mov   eax, sqrt10Table[eax*4]   ; 10 R  ; moved from line 261
        psrld mm6, 8  ; moved from line 276
        mov   ecx, DWORD PTR woodIdx+4  ; moved from line 247
        mov   edx, ecx  ; moved from line 251
        packssdw mm4, mm6               ; q, saturated at 32767  ; moved from line 278
        shr   edx, 16  ; moved from line 255
        movq  mm5, mm4  ; moved from line 280
        psubusw mm5, woodQMax  ; moved from line 283
        paddd mm1, mm7
        mov   edx, sqrt10Table[edx*4]  ; moved from line 267
        and   ecx, 0FFFFh  ; moved from line 259
        movq  mm6, [esi+edi]            ; T  ; moved from line 282
        psubw mm4, mm5                  ; min(q, 2047)  ; moved from line 285
        mov   ecx, sqrt10Table[ecx*4]  ; moved from line 265
        movq  mm5, mm6  ; moved from line 287
        add   edx, DWORD PTR woodT15+12  ; moved from line 275
        add   ebx, DWORD PTR woodT15+8  ; moved from line 271
        and   ebx, 0FFFFFFFCh  ; moved from line 279
        and   edx, 0FFFFFFFCh  ; moved from line 284
        psubusw mm5, wood00FFW  ; moved from line 288
        mov   ebx, woodTable[ebx]  ; moved from line 289
        psubw mm6, mm5                  ; min(T, 255)  ; moved from line 290
        paddd mm2, woodStepV  ; moved from line 298
        movq  mm5, mm6  ; moved from line 292
        shl   ebx, 16  ; moved from line 295
        mov   edx, woodTable[edx]  ; moved from line 293
        pmaddwd mm5, wood15Even         ; | 15 T2 | 15 T0 |  ; moved from line 294
        shl   edx, 16  ; moved from line 297
        add   ecx, DWORD PTR woodT15+4  ; moved from line 273
        and   ecx, 0FFFFFFFCh  ; moved from line 281
        add   eax, DWORD PTR woodT15    ; 10 R + 15 T  ; moved from line 269
        pmaddwd mm6, wood15Odd          ; | 15 T3 | 15 T1 |  ; moved from line 296
        and   eax, 0FFFFFFFCh           ; 4 i: the entry's offset  ; moved from line 277
        mov   ecx, woodTable[ecx]  ; moved from line 291
        paddd mm3, woodStepV  ; moved from line 300
        mov   eax, woodTable[eax]  ; moved from line 286
        or    ecx, edx  ; moved from line 301
        or    eax, ebx  ; moved from line 299
        mov   [esi+edi-4], ecx  ; moved from line 303
        mov   [esi+edi-8], eax          ; colours of group k  ; moved from line 302
        add   edi, 8
        jnz   ws_quad
; PMMX-END
ws_last:
        movq  woodIdx, mm4              ; the last group
        movq  woodT15, mm5
        movq  woodT15+8, mm6
INCLUDE wood_sqrt_colours.inc
ws_done:
        emms
        pop   edi
        pop   esi
        pop   ebx
        ret
; ws_group -- group 0 of SIMD_Wood_Sqrt, the loop's MMX column alone: q -> MM4,
; 15 T -> MM5 (pixels 0, 2), MM6 (1, 3); steps MM0-MM3.
ws_group:
        movq  mm4, mm0
        psrad mm4, 14
        movq  mm5, mm1
        psrad mm5, 14
        packssdw mm4, mm5
        movq  mm5, mm2
        psrad mm5, 14
        movq  mm6, mm3
        psrad mm6, 14
        packssdw mm5, mm6
        movq  mm6, mm4
        punpcklwd mm4, mm5
        punpckhwd mm6, mm5
        pmaddwd mm4, mm4
        pmaddwd mm6, mm6
        psrld mm4, 8
        psrld mm6, 8
        packssdw mm4, mm6
        movq  mm5, mm4
        psubusw mm5, woodQMax
        psubw mm4, mm5
        movq  mm6, [esi+edi]
        movq  mm5, mm6
        psubusw mm5, wood00FFW
        psubw mm6, mm5
        movq  mm5, mm6
        pmaddwd mm5, wood15Even
        pmaddwd mm6, wood15Odd
        paddd mm0, mm7
        paddd mm1, mm7
        paddd mm2, woodStepV
        paddd mm3, woodStepV
        ret
SIMD_Wood_Sqrt ENDP

SIMD_Wood_Linear_UV PROC NEAR
        push  ebx
        push  esi
        push  edi
        push  ebp
        mov   eax, _wduv_n$[esp]
        mov   ebp, _wduv_uv$[esp]       ; EBP -> the row of the group the MMX column does
        test  eax, eax
        jz    wluv_done
        movd  mm6, DWORD PTR [ebp+4]
        movd  mm7, DWORD PTR [ebp+12]
        psrad mm6, 1                    ; U(1) / 2: pixel 0 takes pixel 1's coordinates
        psrad mm7, 1
        mov   edi, OFFSET turbulenceBuf
        lea   esi, [edi+eax*2]          ; ESI = end of the words
        sub   edi, esi                  ; EDI = -2 alignPixNum: [ESI+EDI] = this group
        jmp   wluv_first
wluv_quad:
; PMMX-BEGIN wood_linear_uv_loop
        movq  woodIdx, mm0              ; group k
        movq  woodIdx+8, mm1
INCLUDE wood_linear_colours.inc
wluv_first:
INCLUDE tex_uv_coords.inc
INCLUDE wood_linear_uv_group.inc
        add   ebp, 16
        add   edi, 8
        jnz   wluv_quad
; PMMX-END
        movq  woodIdx, mm0              ; the last group
        movq  woodIdx+8, mm1
INCLUDE wood_linear_colours.inc
wluv_done:
        emms
        pop   ebp
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Wood_Linear_UV ENDP

SIMD_Wood_Sqrt_UV PROC NEAR
        push  ebx
        push  esi
        push  edi
        push  ebp
        mov   eax, _wduv_n$[esp]
        mov   ebp, _wduv_uv$[esp]
        test  eax, eax
        jz    wsuv_done
        movd  mm6, DWORD PTR [ebp+4]
        movd  mm7, DWORD PTR [ebp+12]
        psrad mm6, 1
        psrad mm7, 1
        mov   edi, OFFSET turbulenceBuf
        lea   esi, [edi+eax*2]          ; ESI = end of the words
        sub   edi, esi                  ; EDI = -2 alignPixNum: [ESI+EDI] = this group
        jmp   wsuv_first
wsuv_quad:
; PMMX-BEGIN wood_sqrt_uv_loop
        movq  woodIdx, mm0              ; group k
        movq  woodT15, mm4
        movq  woodT15+8, mm5
INCLUDE wood_sqrt_colours.inc
wsuv_first:
INCLUDE tex_uv_coords.inc
INCLUDE wood_sqrt_uv_group.inc
        add   ebp, 16
        add   edi, 8
        jnz   wsuv_quad
; PMMX-END
        movq  woodIdx, mm0              ; the last group
        movq  woodT15, mm4
        movq  woodT15+8, mm5
INCLUDE wood_sqrt_colours.inc
wsuv_done:
        emms
        pop   ebp
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Wood_Sqrt_UV ENDP
