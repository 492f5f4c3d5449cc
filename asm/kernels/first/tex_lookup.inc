; tex_lookup.inc -- four serial table reads: the colours of a group of four pixels. MMX
; has no gather, so the indices go through memory to the integer pipe ("although the
; reads are serial, they capture only a small amount of time", article section 5).
; Expects MM4 = four word indices (pixel 4k in the low word), ESI -> a WORD table,
;         EDI -> the group's four words (turbulence in, colours out).
; Does    [EDI + 2i] = table[index i]. Clobbers EAX-EDX and TEX_IDX[ESP].

        movq  QWORD PTR TEX_IDX[esp], mm4
        movzx eax, WORD PTR TEX_IDX[esp]
        movzx ebx, WORD PTR TEX_IDX[esp+2]
        movzx ecx, WORD PTR TEX_IDX[esp+4]
        movzx edx, WORD PTR TEX_IDX[esp+6]
        mov   ax, [esi+eax*2]
        mov   bx, [esi+ebx*2]
        mov   cx, [esi+ecx*2]
        mov   dx, [esi+edx*2]
        mov   [edi], ax
        mov   [edi+2], bx
        mov   [edi+4], cx
        mov   [edi+6], dx
