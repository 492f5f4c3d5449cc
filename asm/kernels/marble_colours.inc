; marble_colours.inc -- the integer column of SIMD_Marble(_UV) for one group: its four
; colours from the indices the MMX column left in mbIdx. SIMD_Marble's loop interleaves
; these instructions with the next group's MMX column by hand; its last group (no next
; group to overlap) and SIMD_Marble_UV INCLUDE them as here.
; Expects mbIdx  DQ  i0 | i1 | i2 | i3 (words, pixel 0 first), 0..4732
;         ESI + EDI -> the words after the group (ESI = their end, EDI <= 0)
; Does    [ESI+EDI-8 + 2p] = MarbleTable[ip] (MarbleTable DD: one colour per dword; two
;         colours joined with SHL/OR into one dword store). Clobbers EAX-EDX.

        mov   eax, DWORD PTR mbIdx      ; i0 | i1 << 16
        mov   ecx, DWORD PTR mbIdx+4
        mov   ebx, eax
        mov   edx, ecx
        shr   ebx, 16
        and   eax, 0FFFFh
        shr   edx, 16
        and   ecx, 0FFFFh
        mov   eax, MarbleTable[eax*4]
        mov   ebx, MarbleTable[ebx*4]
        mov   ecx, MarbleTable[ecx*4]
        mov   edx, MarbleTable[edx*4]
        shl   ebx, 16
        shl   edx, 16
        or    eax, ebx
        or    ecx, edx
        mov   [esi+edi-8], eax          ; colours of the group
        mov   [esi+edi-4], ecx
