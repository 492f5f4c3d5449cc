; W21: loop 1.3, counter as index [A00 ex. 1.3]. Stated: 4 clocks per iteration (NEG does
; not pair). P5/PMMX, L1. Harness: [A], [B], [N] are variables holding the pointers and N.
.586
.MODEL FLAT
.DATA
ALIGN 32
arr_a   DD      64 DUP(7)
arr_b   DD      64 DUP(0)
A       DD      arr_a
B       DD      arr_b
N       DD      4
.CODE
w21 PROC
        MOV     EAX, DWORD PTR [arr_b]       ; the destination is cached too
        CLD
; PMMX-BEGIN w21
        MOV     ESI, [A]
        MOV     EDI, [B]
        MOV     ECX, [N]
        XOR     EDX, EDX
        TEST    ECX, ECX
        JZ      SHORT L2
L1:     MOV     EAX, [ESI+4*EDX]          ; u
        NEG     EAX                       ; u
        MOV     [EDI+4*EDX], EAX          ; u
        INC     EDX                       ; v (pairs)
        CMP     EDX, ECX                  ; u
        JB      L1                        ; v (pairs)
L2:
; PMMX-END
        CLD
        RET
w21 ENDP
END w21
