; W23: loop 1.5, INC/JNC trick, perfect pairing [A00 ex. 1.5]. Stated: 3 clocks per
; iteration. P5/PMMX, L1.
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
w23 PROC
        MOV     EAX, DWORD PTR [arr_b]       ; the destination is cached too
        CLD
; PMMX-BEGIN w23
        MOV     EAX, [N]
        XOR     ECX, ECX
        SHL     EAX, 2                    ; 4 * N
        JZ      SHORT L3
        MOV     ESI, [A]
        MOV     EDI, [B]
        SUB     ECX, EAX                  ; - 4 * N
        ADD     ESI, EAX                  ; point to end of array A
        ADD     EDI, EAX                  ; point to end of array B
        JMP     SHORT L2
L1:     MOV     [EDI+ECX-4], EAX          ; u
L2:     MOV     EAX, [ESI+ECX]            ; v (pairs)
        XOR     EAX, -1                   ; u
        ADD     ECX, 4                    ; v (pairs)
        INC     EAX                       ; u
        JNC     L1                        ; v (pairs)
        MOV     [EDI+ECX-4], EAX
L3:
; PMMX-END
        CLD
        RET
w23 ENDP
END w23
