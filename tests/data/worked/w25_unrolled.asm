; W25: loop 1.8, unrolled x2, AGI removed [A00 ex. 1.8]. Stated: 5 clocks per iteration
; (= 2 elements). P5/PMMX, L1. Kept verbatim (the odd-element prologue stores to
; [EDI+4*ECX-4] as printed).
.586
.MODEL FLAT
.DATA
ALIGN 32
arr_a   DD      64 DUP(7)
arr_b   DD      66 DUP(0)
A       DD      arr_a
B       DD      arr_b
N       DD      4
.CODE
w25 PROC
        MOV     EAX, DWORD PTR [arr_b]       ; the destination is cached too
        CLD
; PMMX-BEGIN w25
        MOV     ESI, [A]
        MOV     EAX, [N]
        MOV     EDI, [B]
        XOR     ECX, ECX
        LEA     ESI, [ESI+4*EAX]          ; point to end of array A
        SUB     ECX, EAX                  ; -N
        LEA     EDI, [EDI+4*EAX]          ; point to end of array A
        JZ      SHORT L3
        TEST    AL,1                      ; test if N is odd
        JZ      SHORT L2
        MOV     EAX, [ESI+4*ECX]          ; N is odd: do the odd one
        NEG     EAX                       ; no pairing opportunity
        MOV     [EDI+4*ECX-4], EAX
        INC     ECX                       ; make counter even
        JNZ     SHORT L2
        NOP                               ; add NOPs if JNZ L2 is not predictable
        NOP
        JMP     SHORT L3                  ; N = 1
L1:     NEG     EAX                       ; u
        NEG     EBX                       ; u
        MOV     [EDI+4*ECX-8], EAX        ; u
        MOV     [EDI+4*ECX-4], EBX        ; v (pairs)
L2:     MOV     EAX, [ESI+4*ECX]          ; u
        MOV     EBX, [ESI+4*ECX+4]        ; v (pairs)
        ADD     ECX, 2                    ; u
        JNZ     L1                        ; v (pairs)
        NEG     EAX
        NEG     EBX
        MOV     [EDI+4*ECX-8], EAX
        MOV     [EDI+4*ECX-4], EBX
L3:
; PMMX-END
        CLD
        RET
w25 ENDP
END w25
