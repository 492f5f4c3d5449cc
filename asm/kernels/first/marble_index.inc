; marble_index.inc -- the MarbleTable index of four pixels (article section 5, step 2:
; "i = u + 10 * turbulence(x)"), from U and the turbulence buffer (Q8).
; u is U >> 13, i.e. u in table entries (512 per texel = one period of the table's
; sine), wrapped mod 4096 = 8 periods (PAND: seamless, and signed U wraps correctly);
; the turbulence is the article's 0..63 offset times 4 (Q8), clamped to 0..255, so
;     i = u + 10 t/4 = (2u + 5t) >> 1   (floor) <= (8190 + 1275) >> 1 = 4732 < 5000.
; Expects MM0 = | U1 | U0 |, MM1 = | U3 | U2 | (10.22), EDI -> four turbulence words.
; Sets    MM4 = the four indices. Keeps MM0-MM3. Clobbers MM5, MM6.

        movq  mm4, mm0
        psrld mm4, 13
        movq  mm5, mm1
        psrld mm5, 13
        pand  mm4, marble0FFFD
        pand  mm5, marble0FFFD
        packssdw mm4, mm5               ; MM4 = | u3 | u2 | u1 | u0 |, 0..4095
        movq  mm5, [edi]                ; t
        movq  mm6, mm5
        psubusw mm6, marble00FFW
        psubw mm5, mm6                  ; min(t, 255)
        paddw mm4, mm4                  ; 2u
        pmullw mm5, marble5             ; 5t
        paddw mm4, mm5
        psrlw mm4, 1                    ; MM4 = u + 10 t / 4
