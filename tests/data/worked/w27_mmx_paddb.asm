; W27: loop 1.11, MMX PADDB, not unrolled [A00 ex. 1.11]. Stated: 4 clocks per iteration
; (PADDB MM0,[ESI], MMX with memory, cannot pair with ADD ESI,8). PMMX, L1.
.586
.MMX
.MODEL FLAT
.DATA
ALIGN   8
ADDENTS DQ      0202020202020202h       ; byte value to add, 8 times
A       DD      bytes                   ; address of byte array
N       DD      4                       ; number of iterations
ALIGN   32
bytes   DB      512 DUP(1)
.CODE
w27 PROC
        CLD
; PMMX-BEGIN w27
        MOV     ESI, [A]
        MOV     ECX, [N]
        MOVQ    MM2, [ADDENTS]
        JMP     SHORT L2
        ; top of loop
L1:     MOVQ    [ESI-8], MM0    ; store result
L2:     MOVQ    MM0, MM2        ; load addend
        PADDB   MM0, [ESI]      ; add 8 bytes in one operation
        ADD     ESI, 8
        DEC     ECX
        JNZ     L1
        MOVQ    [ESI-8], MM0    ; store last result
        EMMS
; PMMX-END
        CLD
        RET
w27 ENDP
END w27
