; W5: two read/modify/write instructions vs the split form [A00 §11]; W39's
; `AND [EBX],AL / AND [ECX],DL` is the same case [GPBB ch.20].
; Stated: 5 clocks for the RMW pair; 3 clocks for the split version (three perfect pairs).
; P5/PMMX, cached, mem1/mem2 in different banks (mem1 bank 0, mem2 bank 1).
.586
.MODEL FLAT
.DATA
ALIGN 32
mem1    DD      1
mem2    DD      2
pad     DD      6 DUP(0)
.CODE
w05 PROC
        MOV     EAX, 3
        MOV     EBX, 4
        CLD
; PMMX-BEGIN w05_rmw
        ADD [mem1],EAX
        ADD [mem2],EBX
; PMMX-END
        CLD
; PMMX-BEGIN w05_split
        MOV ECX,[mem1]
        MOV EDX,[mem2]
        ADD ECX,EAX
        ADD EDX,EBX
        MOV [mem1],ECX
        MOV [mem2],EDX
; PMMX-END
        CLD
        MOV     EBX, OFFSET mem1
        MOV     ECX, OFFSET mem2
        MOV     AL, 1
        MOV     DL, 2
        CLD
; PMMX-BEGIN w39_and_and
        AND [EBX],AL
        AND [ECX],DL
; PMMX-END
        CLD
        RET
w05 ENDP
END w05
