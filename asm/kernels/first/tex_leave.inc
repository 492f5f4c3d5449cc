; tex_leave.inc -- epilogue of a texture routine: drops the locals of tex_enter.inc,
; restores EBX, ESI, EDI, EBP, EMMS, returns.

        mov   esp, TEX_ESP[esp]
        emms
        pop   ebp
        pop   edi
        pop   esi
        pop   ebx
        ret
