; simd_marble.asm -- SIMD_Marble: the marble colours of a scanline from its turbulence,
; four pixels per iteration (and SIMD_Marble_UV for the perspective-corrected pass).
; TUNED (asm/kernels/first/simd_marble.asm is the routine as first written).
;
; Implements the article's section 5 ("Marble"), its table form: "1. Calculate
; turbulence(x). 2. Calculate index to the Marble table: i = u + 10 * turbulence(x).
; 3. Determine marble(x) by reading Marble[i]"; the sine, its [0,1] transform and the
; colour blend (steps 2-4 of the first form) are in MarbleTable, computed at set-up.
; The article's own code (Appendix C) is not in our copy; this is written here.
;
; Fixed point (the same bits as the first version, pentsim/reference/textures.py):
;   u   10.22 texels; the index uses u >> 13 = 512 entries per texel, wrapped mod 4096
;   t   turbulence, Q8, clamped to 0..255
;   i   (2 (u mod 4096) + 5 t) >> 1 = (u mod 4096) + (5 t >> 1) (2u is even), <= 4732
; Reads turbulenceBuf and overwrites it with the colours, as Listing 2 expects.
;
; How it is tuned (what the first version spent its clocks on, and what replaced it):
;   * The coordinates are held as U' = U << 7 (mod 2^32: stepping U' by du << 7 gives
;     U_p << 7 exactly), so u mod 4096 = U' >> 20: one PSRLD per pair, no PAND.
;   * MarbleTable holds one colour per DWORD (zero-extended), so the four lookups are
;     plain MOV r32, [table + 4i]: no 66h operand-size prefix (each costs two decode
;     clocks and decodes alone), no MOVZX (3 clocks, never pairs). Two colours are
;     joined with SHL/OR and stored as one DWORD (a word store would need 66h, and two
;     word stores to one dword cannot pair: the same bank).
;   * The indices reach the integer pipe through one QWORD (mbIdx) split by MOV/SHR/AND.
;   * Software pipelining: iteration k looks up and stores the colours of group k (integer
;     pipe) while it computes the indices of group k+1 (MMX), so each integer instruction
;     pairs with an MMX one; the last group's lookups follow the loop (mb_last).
;   * Constants live in MMX registers; the loop counter is the (negative) offset EDI
;     from the end of the words (ADD/JNZ); no stack frame.
;
; Entry   SIMD_Marble (NEAR, cdecl), the article's call:
;           SIMD_Marble(u_init, du, alignPixNum)
;         u_init, du   10.22, pixel p at u_init + p du (signed)
;         alignPixNum  pixels, a multiple of 4 (0 allowed), at most 1024
; Entry   SIMD_Marble_UV (NEAR, cdecl): SIMD_Marble_UV(uvTable, alignPixNum), uvTable as
;         for SIMD_Octave_UV (per group | U(4k+1) | U(4k+3) |, then the V pair); the even
;         pixels' U averaged from the odd ones, U(4k) = U(4k-1)/2 + U(4k+1)/2 (PSRAD 1,
;         floored), pixel 0 takes pixel 1's.
; Tables  MarbleTable DD 5000 (565 or 555 colours, zero-extended): written by the harness
;         (pentsim/kernels/tables.py, laid out as this declaration says).
;         turbulenceBuf is passes.asm's.
; Registers  preserves EBX, ESI, EDI, EBP; clobbers EAX, ECX, EDX, MM0-MM7; ends with EMMS.
; Module  INCLUDEd by passes.asm; no END here (see simd_wood.asm about EXTERN).
; Report  regions marble_loop, marble_uv_loop (one group of four pixels each).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Marble, SIMD_Marble_UV
EXTERN turbulenceBuf:WORD


.DATA
marble0FFFD DQ  00000FFF00000FFFh   ; u mod 4096, per dword (SIMD_Marble_UV)
marble00FFW DQ  00FF00FF00FF00FFh   ; 255 per word: t clamp
marble5     DQ  0005000500050005h   ; 5
mbIdx       DQ  ?                   ; the next group's four indices, for the integer pipe
MarbleTable DD  5000 DUP(0)

.CODE
; Arguments above the three pushes and the return address.
_mb_u$    = 16
_mb_du$   = 20
_mb_n$    = 24
_mbuv_uv$ = 20                      ; SIMD_Marble_UV pushes four
_mbuv_n$  = 24

SIMD_Marble PROC NEAR
        push  ebx
        push  esi
        push  edi
        movd  mm0, DWORD PTR _mb_u$[esp]
        movd  mm7, DWORD PTR _mb_du$[esp]
        mov   eax, _mb_n$[esp]
        pslld mm0, 7                    ; U' = U << 7
        pslld mm7, 7
        punpckldq mm0, mm0              ; | U'0 | U'0 |
        movq  mm4, mm7
        psllq mm4, 32                   ; | du' | 0 |
        punpckldq mm7, mm7              ; | du' | du' |
        paddd mm0, mm4                  ; MM0 = | U'1 | U'0 |
        pslld mm7, 1
        movq  mm1, mm0
        paddd mm1, mm7                  ; MM1 = | U'3 | U'2 |
        pslld mm7, 1                    ; MM7 = | 4du' | 4du' |
        test  eax, eax
        jz    mb_done
        movq  mm2, marble00FFW
        movq  mm3, marble5
        mov   edi, OFFSET turbulenceBuf
        lea   esi, [edi+eax*2]          ; ESI = end of the words
        sub   edi, esi                  ; EDI = -2 alignPixNum: [ESI+EDI] = this group
; ---- the indices of group 0
        movq  mm6, [esi+edi]            ; t
        movq  mm5, mm6
        psubusw mm5, mm2
        psubw mm6, mm5                  ; min(t, 255)
        pmullw mm6, mm3                 ; 5t
        movq  mm4, mm0
        psrld mm4, 20                   ; u0, u1
        movq  mm5, mm1
        psrld mm5, 20                   ; u2, u3
        packssdw mm4, mm5               ; | u3 | u2 | u1 | u0 |
        paddd mm0, mm7
        paddd mm1, mm7
        psrlw mm6, 1                    ; 5t >> 1
        paddw mm4, mm6                  ; MM4 = | i3 | i2 | i1 | i0 |
        movq  mbIdx, mm4
        add   edi, 8
        jz    mb_last
mb_quad:
; PMMX-BEGIN marble_loop
        mov   eax, DWORD PTR mbIdx      ; i0 | i1 << 16  (group k)
        mov   ecx, DWORD PTR mbIdx+4    ; i2 | i3 << 16
        movq  mm6, [esi+edi]            ; t (group k+1)
        movq  mm4, mm0
        mov   ebx, eax
        movq  mm5, mm6
        mov   edx, ecx
        psubusw mm5, mm2
        shr   ebx, 16
        psrld mm4, 20
        shr   edx, 16
        psubw mm6, mm5                  ; min(t, 255)
        and   eax, 0FFFFh
        movq  mm5, mm1
        and   ecx, 0FFFFh
        pmullw mm6, mm3                 ; 5t
        mov   eax, MarbleTable[eax*4]
        psrld mm5, 20
        mov   ebx, MarbleTable[ebx*4]
        packssdw mm4, mm5
        mov   ecx, MarbleTable[ecx*4]
        paddd mm0, mm7
        mov   edx, MarbleTable[edx*4]
        paddd mm1, mm7
        shl   ebx, 16
        psrlw mm6, 1
        shl   edx, 16
        paddw mm4, mm6                  ; the indices of group k+1
        or    eax, ebx
        or    ecx, edx
        mov   [esi+edi-8], eax          ; colours of group k
        mov   [esi+edi-4], ecx
        movq  mbIdx, mm4
        add   edi, 8
        jnz   mb_quad
; PMMX-END
mb_last:
INCLUDE marble_colours.inc          ; the last group (EDI = 0)
mb_done:
        emms
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Marble ENDP

SIMD_Marble_UV PROC NEAR
        push  ebx
        push  esi
        push  edi
        push  ebp
        mov   eax, _mbuv_n$[esp]
        mov   ebp, _mbuv_uv$[esp]       ; EBP -> the row of the group the MMX code does
        test  eax, eax
        jz    mbuv_done
        movd  mm0, DWORD PTR [ebp+4]
        psrad mm0, 1                    ; MM0 = U(1) / 2: pixel 0 takes pixel 1's U
        movq  mm1, marble0FFFD
        movq  mm2, marble00FFW
        movq  mm3, marble5
        mov   edi, OFFSET turbulenceBuf
        lea   esi, [edi+eax*2]          ; ESI = end of the words
        sub   edi, esi                  ; EDI = -2 alignPixNum: [ESI+EDI] = this group
        jmp   mbuv_first
mbuv_quad:
; PMMX-BEGIN marble_uv_loop
INCLUDE marble_colours.inc          ; group k
mbuv_first:
        movq  mm4, [ebp]                ; | U(4k+1) | U(4k+3) |  (group k+1)
        movq  mm5, mm4
        psrlq mm5, 32
        punpckldq mm5, mm4              ; MM5 = | U3 | U1 |
        movq  mm6, mm5
        psrad mm6, 1                    ; | U3/2 | U1/2 |
        punpckldq mm0, mm6              ; | U1/2 | U(4k-1)/2 |
        paddd mm0, mm6                  ; | U2 | U0 |
        movq  mm4, mm0
        punpckldq mm4, mm5              ; | U1 | U0 |
        punpckhdq mm0, mm5              ; | U3 | U2 |
        psrld mm4, 13
        psrld mm0, 13
        pand  mm4, mm1
        pand  mm0, mm1
        packssdw mm4, mm0               ; | u3 | u2 | u1 | u0 |
        psrlq mm6, 32
        movq  mm0, mm6                  ; U(4k+3)/2 for the next group
        movq  mm6, [esi+edi]            ; t
        movq  mm5, mm6
        psubusw mm5, mm2
        psubw mm6, mm5
        pmullw mm6, mm3
        psrlw mm6, 1
        paddw mm4, mm6
        movq  mbIdx, mm4
        add   ebp, 16
        add   edi, 8
        jnz   mbuv_quad
; PMMX-END
INCLUDE marble_colours.inc          ; the last group (EDI = 0)
mbuv_done:
        emms
        pop   ebp
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Marble_UV ENDP
