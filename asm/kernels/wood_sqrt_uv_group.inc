; wood_sqrt_uv_group.inc -- the MMX column of SIMD_Wood_Sqrt_UV for one group: q and 15 T
; of its four pixels (as SIMD_Wood_Sqrt's loop computes them).
; Expects MM0-MM3 = U, V of the group (tex_uv_coords.inc), [ESI+EDI] = its four T words.
; Sets    MM0 = q (words, 0..2047), MM4 = | 15 T2 | 15 T0 |, MM5 = | 15 T3 | 15 T1 |.
; Clobbers MM1-MM3. Keeps MM6, MM7.

        psrad mm0, 14
        psrad mm1, 14
        packssdw mm0, mm1               ; | u3 | u2 | u1 | u0 |
        psrad mm2, 14
        movq  mm4, [esi+edi]            ; T
        psrad mm3, 14
        movq  mm5, mm4
        packssdw mm2, mm3               ; | v3 | v2 | v1 | v0 |
        psubusw mm5, wood00FFW
        movq  mm1, mm0
        psubw mm4, mm5                  ; min(T, 255)
        punpcklwd mm0, mm2              ; | v1 | u1 | v0 | u0 |
        movq  mm5, mm4
        punpckhwd mm1, mm2              ; | v3 | u3 | v2 | u2 |
        pmaddwd mm0, mm0                ; u^2 + v^2
        pmaddwd mm1, mm1
        pmaddwd mm4, wood15Even         ; | 15 T2 | 15 T0 |
        pmaddwd mm5, wood15Odd          ; | 15 T3 | 15 T1 |
        psrld mm0, 8
        psrld mm1, 8
        packssdw mm0, mm1               ; q, saturated at 32767
        movq  mm1, mm0
        psubusw mm1, woodQMax
        psubw mm0, mm1                  ; min(q, 2047)
