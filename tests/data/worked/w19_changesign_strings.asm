; W19: loop 1.1, naive string instructions [A00 §25.1 ex. 1.1]. Stated: 11 clocks per
; iteration. P5/PMMX, all data in L1. Agner's `PROCEDURE NEAR` is written PROC NEAR, and the
; text equates A, B, N (DWORD PTR [ESP+12/16/20]) are expanded where they are used.
.586
.MODEL FLAT
.DATA
ALIGN 32
arr_a   DD      64 DUP(7)
arr_b   DD      64 DUP(0)
count   DD      4
.CODE
w19 PROC
        PUSH    [count]
        PUSH    OFFSET arr_b
        PUSH    OFFSET arr_a
        MOV     EAX, DWORD PTR [arr_b]       ; the destination is cached too
        CLD
        CALL    _ChangeSign
        CLD
        ADD     ESP, 12
        RET
w19 ENDP

_ChangeSign PROC NEAR
; PMMX-BEGIN w19
        PUSH    ESI
        PUSH    EDI
        MOV     ECX, DWORD PTR [ESP+20]
        JECXZ   L2
        MOV     ESI, DWORD PTR [ESP+12]
        MOV     EDI, DWORD PTR [ESP+16]
        CLD
L1:     LODSD
        NEG     EAX
        STOSD
        LOOP    L1
L2:     POP     EDI
        POP     ESI
        RET                     ; (no extra pop needed in C calling convention)
; PMMX-END
_ChangeSign     ENDP
END w19
