; wood_r_linear.inc -- the linear wood's radius r = |u - v| for four pixels (article
; section 4: "step 1 in the algorithm can be replaced by: Calculate r = | u - v |").
; Expects MM0 = | U1 | U0 |, MM1 = | U3 | U2 |, MM2 = | V1 | V0 |, MM3 = | V3 | V2 | (10.22).
; Sets    MM4 = four words R = (|U - V| >> 13) mod 1024: Q9 texels (512 = 1.0), wrapped
;         (PAND 3FFh) because the rings repeat every 51.2 R (128 woodTable entries), so a
;         wrap at 1024 = 20 rings is seamless. U - V wraps mod 2^32 (PSUBD) and is taken
;         as signed; |-2^31| stays 2^31 (unsigned), which the shift handles.
; Keeps   MM0-MM3. Clobbers MM5, MM6.

        movq  mm4, mm0
        psubd mm4, mm2                  ; U - V, pixels 0, 1
        movq  mm6, mm4
        psrad mm6, 31
        pxor  mm4, mm6
        psubd mm4, mm6                  ; |U - V|
        psrld mm4, 13
        movq  mm5, mm1
        psubd mm5, mm3                  ; pixels 2, 3
        movq  mm6, mm5
        psrad mm6, 31
        pxor  mm5, mm6
        psubd mm5, mm6
        psrld mm5, 13
        pand  mm4, woodRWrap
        pand  mm5, woodRWrap
        packssdw mm4, mm5               ; MM4 = | R3 | R2 | R1 | R0 |
