; wood_linear_uv_group.inc -- the MMX column of SIMD_Wood_Linear_UV for one group: 10 R
; + 15 T of its four pixels (as SIMD_Wood_Linear's loop computes them, from U - V).
; Expects MM0-MM3 = U, V of the group (tex_uv_coords.inc), [ESI+EDI] = its four T words.
; Sets    MM0 = | 10 R1 + 15 T1 | 10 R0 + 15 T0 |, MM1 the same for pixels 2, 3.
; Clobbers MM2-MM5. Keeps MM6, MM7.

        psubd mm0, mm2                  ; W = U - V, pixels 0, 1
        psubd mm1, mm3                  ; pixels 2, 3
        movq  mm2, mm0
        psrad mm2, 31
        movq  mm3, mm1
        psrad mm3, 31
        pxor  mm0, mm2
        pxor  mm1, mm3
        psubd mm0, mm2                  ; |W|
        psubd mm1, mm3
        pslld mm0, 3
        pslld mm1, 3
        movq  mm2, [esi+edi]            ; T
        pand  mm0, woodRHigh            ; | R1 | 0 | R0 | 0 |
        movq  mm3, mm2
        psubusw mm3, wood00FFW
        pand  mm1, woodRHigh
        psubw mm2, mm3                  ; min(T, 255)
        movq  mm3, mm2
        punpcklwd mm2, DWORD PTR woodZero        ; | 0 | T1 | 0 | T0 |
        punpckhwd mm3, woodZero
        por   mm0, mm2
        por   mm1, mm3
        pmaddwd mm0, wood10x15
        pmaddwd mm1, wood10x15
