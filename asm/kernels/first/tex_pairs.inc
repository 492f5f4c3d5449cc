; tex_pairs.inc -- the four coordinates of a group and their step, for linear stepping.
; Expects ECX = s (pixel 0), EDX = d (step per pixel), both 10.22. Sets
;     MM4 = | s + d  | s      |    pixels 0, 1
;     MM5 = | s + 3d | s + 2d |    pixels 2, 3
;     MM6 = | 4d     | 4d     |    the step per group
; (all ADDs wrap mod 2^32). Clobbers ECX, EDX.

        movd  mm4, ecx
        add   ecx, edx
        movd  mm6, ecx
        punpckldq mm4, mm6
        add   ecx, edx
        movd  mm5, ecx
        add   ecx, edx
        movd  mm6, ecx
        punpckldq mm5, mm6
        shl   edx, 2
        movd  mm6, edx
        punpckldq mm6, mm6
