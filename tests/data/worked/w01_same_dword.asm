; W1: imperfect pair, two reads of the same location [A00 §10.2].
; Stated: 3 clocks for the sequence (the MOVs pair imperfectly: same dword). P5/PMMX, cached.
; Harness: ESI points at cached data; a CLD (never pairs) right before and after the region.
.586
.MODEL FLAT
.DATA
ALIGN 32
x       DD      8 DUP(1)
.CODE
w01 PROC
        MOV     ESI, OFFSET x
        CLD
; PMMX-BEGIN w01
L1:     MOV     EAX,[ESI]
        MOV     EBX,[ESI]
        INC     ECX
; PMMX-END
        CLD
        RET
w01 ENDP
END w01
