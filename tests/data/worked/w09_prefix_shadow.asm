; W9: prefix shadowing on the P5 [A00 §12]. `CLD / REP MOVSD`: the REP prefix decodes in the
; 2nd clock of the 2-clock CLD; with CLD far from it (here, three 1-clock pairs in between:
; the prefix decoder works at most three slots ahead) the REP costs 1 clock more.
; `CMP DWORD PTR [EBX],0 / MOV EAX,0 / SETNZ AL`: the 0Fh of SETNZ decodes in the 2nd clock
; of the 2-clock CMP: no extra clock on the P54C.
.586
.MODEL FLAT
.DATA
ALIGN 32
src     DD      8 DUP(5)
dst     DD      8 DUP(0)
.CODE
w09 PROC
        MOV     EAX, DWORD PTR [dst]       ; the destination is cached too
        MOV     ESI, OFFSET src
        MOV     EDI, OFFSET dst
        MOV     ECX, 2
        NEG     EAX
; PMMX-BEGIN near
        CLD
        REP MOVSD
; PMMX-END
        MOV     ESI, OFFSET src
        MOV     EDI, OFFSET dst
        MOV     ECX, 2
        NEG     EAX
; PMMX-BEGIN far
        CLD
        NOP
        NOP
        NOP
        NOP
        NOP
        NOP
        REP MOVSD
; PMMX-END
        MOV     EBX, OFFSET src
        CLD
; PMMX-BEGIN setnz
        CMP DWORD PTR [EBX],0
        MOV EAX,0
        SETNZ AL
; PMMX-END
        CLD
        RET
w09 ENDP
END w09
