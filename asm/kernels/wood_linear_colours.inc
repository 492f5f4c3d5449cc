; wood_linear_colours.inc -- the integer column of SIMD_Wood_Linear(_UV) for one group:
; its four colours from the indices the MMX column left in memory. The loop of
; SIMD_Wood_Linear interleaves these instructions with the next group's MMX column by
; hand; its last group (no next group to overlap) and the _UV loop INCLUDE them as here.
; Expects woodIdx  DQ 2  10 R + 15 T of pixels 0..3 (dwords, pixel 0 first)
;         ESI + EDI -> the words after the group (ESI = their end, EDI <= 0)
; Does    [ESI+EDI-8 + 2p] = woodTable[(10 R + 15 T) >> 2] for p = 0..3 (woodTable DD:
;         4 ((x) >> 2) = x AND NOT 3 is the entry's byte offset). Clobbers EAX-EDX.

        mov   eax, DWORD PTR woodIdx
        mov   ebx, DWORD PTR woodIdx+4
        mov   ecx, DWORD PTR woodIdx+8
        mov   edx, DWORD PTR woodIdx+12
        and   eax, 0FFFFFFFCh           ; 4 ((10 R + 15 T) >> 2): the entry's offset
        and   ebx, 0FFFFFFFCh
        and   ecx, 0FFFFFFFCh
        and   edx, 0FFFFFFFCh
        mov   eax, woodTable[eax]
        mov   ebx, woodTable[ebx]
        mov   ecx, woodTable[ecx]
        mov   edx, woodTable[edx]
        shl   ebx, 16
        shl   edx, 16
        or    eax, ebx
        or    ecx, edx
        mov   [esi+edi-8], eax
        mov   [esi+edi-4], ecx
