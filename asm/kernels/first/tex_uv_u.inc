; tex_uv_u.inc -- the U of pixels 4k..4k+3 from the perspective coordinate table, which
; holds only the odd pixels (perspective_setup.asm's uv_out): the even pixels are averaged
; from their odd neighbours, as the article's perspective section says ("as the even
; pixels are averaged from the odd pixels, only ... pixels number one and three" are
; tracked): U(4k) = U(4k-1)/2 + U(4k+1)/2, U(4k+2) = U(4k+1)/2 + U(4k+3)/2 (PSRAD 1:
; signed, floored).
; Expects EBP -> row k: DWORD U(4k+3), DWORD U(4k+1) (then the V pair, tex_uv_v.inc);
;         TEX_PREVU[ESP] = U(4k-1) (for k = 0 the caller sets U(1): pixel 0 takes pixel 1's
;         coordinate, to its lowest bit).
; Sets    MM0 = | U(4k+1) | U(4k) |,  MM1 = | U(4k+3) | U(4k+2) |,  TEX_PREVU = U(4k+3).
; Clobbers MM4-MM6.

        movd  mm4, DWORD PTR [ebp+4]
        movd  mm5, DWORD PTR [ebp]
        movd  mm0, DWORD PTR TEX_PREVU[esp]
        movd  DWORD PTR TEX_PREVU[esp], mm5
        movq  mm6, mm4
        psrad mm6, 1
        psrad mm0, 1
        paddd mm0, mm6
        punpckldq mm0, mm4
        movq  mm1, mm5
        psrad mm1, 1
        paddd mm1, mm6
        punpckldq mm1, mm5
