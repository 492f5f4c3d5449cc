; wood_index.inc -- the woodTable index of four pixels (article section 4, step 3:
; "i = 10 * r + 15 * turbulence(x)"). In the formula's units r is Q7 texels (128 = 1.0,
; one ring per 12.8) and the turbulence is the article's colour offset "in the range of
; 0 to 63", i.e. Q6; both are held with two more bits, R = 4r (Q9, wood_r_*.inc) and the
; buffer's T = 4t (Q8, the "8-9 bit turbulence value" of section 7), so
;     i = 10 r + 15 t = (10 R + 15 T) >> 2      (floor),  T clamped to 0..255 first
; (PSUBUSW/PSUBW = min(T, 255)): with R <= 1023 (wrapped) i <= (10230 + 3825) >> 2 =
; 3513, inside the 6000-entry table, and no PMULLW/PADDW result leaves 16 bits.
; Expects MM4 = R words (0..1023), EDI -> the group's four turbulence words.
; Sets    MM4 = the four indices. Clobbers MM5, MM6.

        movq  mm5, [edi]                ; T
        movq  mm6, mm5
        psubusw mm6, wood00FFW
        psubw mm5, mm6                  ; min(T, 255)
        pmullw mm4, wood10
        pmullw mm5, wood15
        paddw mm4, mm5
        psrlw mm4, 2                    ; MM4 = (10 R + 15 T) / 4
