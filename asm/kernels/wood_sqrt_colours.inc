; wood_sqrt_colours.inc -- the integer column of SIMD_Wood_Sqrt(_UV) for one group: the
; sqrt lookups and the wood index and colours, from what the MMX column left in memory.
; Interleaved by hand in SIMD_Wood_Sqrt's loop; INCLUDEd as here for its last group and
; by the _UV loop.
; Expects woodIdx  DQ     q of pixels 0..3 (words, pixel 0 first), 0..2047
;         woodT15  DQ 2   15 T of pixels 0, 2, then of pixels 1, 3 (dwords)
;         ESI + EDI -> the words after the group (ESI = their end, EDI <= 0)
; Does    [ESI+EDI-8 + 2p] = woodTable[(sqrt10Table[q] + 15 T) >> 2], sqrt10Table[q] =
;         10 (sqrtTable[q] mod 1024) = 10 R. Clobbers EAX-EDX.

        mov   eax, DWORD PTR woodIdx
        mov   ecx, DWORD PTR woodIdx+4
        mov   ebx, eax
        mov   edx, ecx
        shr   ebx, 16
        and   eax, 0FFFFh               ; q0 .. q3
        shr   edx, 16
        and   ecx, 0FFFFh
        mov   eax, sqrt10Table[eax*4]   ; 10 R
        mov   ebx, sqrt10Table[ebx*4]
        mov   ecx, sqrt10Table[ecx*4]
        mov   edx, sqrt10Table[edx*4]
        add   eax, DWORD PTR woodT15    ; 10 R + 15 T
        add   ebx, DWORD PTR woodT15+8
        add   ecx, DWORD PTR woodT15+4
        add   edx, DWORD PTR woodT15+12
        and   eax, 0FFFFFFFCh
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
