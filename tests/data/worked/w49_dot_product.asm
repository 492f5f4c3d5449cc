; W49: unoptimized dot product [GPBB ch.63 L63-2...L63-6]. Stated: 17 cycles (start cycles
; in the comments, counted from 0). P5, operands in L1, default precision.
.586
.MODEL FLAT
.DATA
ALIGN 32
vec0    REAL4   1.0, 2.0, 3.0
vec1    REAL4   4.0, 5.0, 6.0
dot     REAL4   0.0
.CODE
w49 PROC
        MOV     EAX, DWORD PTR [dot]       ; the destination is cached too
        CLD
; PMMX-BEGIN w49
        fld     [vec0+0]        ;starts & ends on cycle 0
        fmul    [vec1+0]        ;starts on cycle 1
        fld     [vec0+4]        ;starts & ends on cycle 2
        fmul    [vec1+4]        ;starts on cycle 3
        fld     [vec0+8]        ;starts & ends on cycle 4
        fmul    [vec1+8]        ;starts on cycle 5
                                ;stalls for cycles 6-7
        faddp   st(1),st(0)     ;starts on cycle 8
                                ;stalls for cycles 9-10
        faddp   st(1),st(0)     ;starts on cycle 11
                                ;stalls for cycles 12-14
        fstp    [dot]           ;starts on cycle 15,
                                ; ends on cycle 16
; PMMX-END
        CLD
        RET
w49 ENDP
END w49
