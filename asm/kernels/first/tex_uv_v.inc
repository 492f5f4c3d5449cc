; tex_uv_v.inc -- the V of pixels 4k..4k+3 from the perspective coordinate table: as
; tex_uv_u.inc, for the V pair at [EBP+8] (V(4k+3)) and [EBP+12] (V(4k+1)), with
; TEX_PREVV. Sets MM2 = | V(4k+1) | V(4k) |, MM3 = | V(4k+3) | V(4k+2) |. Clobbers MM4-MM6.

        movd  mm4, DWORD PTR [ebp+12]
        movd  mm5, DWORD PTR [ebp+8]
        movd  mm2, DWORD PTR TEX_PREVV[esp]
        movd  DWORD PTR TEX_PREVV[esp], mm5
        movq  mm6, mm4
        psrad mm6, 1
        psrad mm2, 1
        paddd mm2, mm6
        punpckldq mm2, mm4
        movq  mm3, mm5
        psrad mm3, 1
        paddd mm3, mm6
        punpckldq mm3, mm5
