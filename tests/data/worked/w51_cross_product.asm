; W51: unoptimized cross product [GPBB ch.63 L63-2...L63-6]. Stated: 36 cycles (start
; cycles in the comments, counted from 0). P5, operands in L1, default precision.
.586
.MODEL FLAT
.DATA
ALIGN 32
vec0    REAL4   1.0, 2.0, 3.0
vec1    REAL4   4.0, 5.0, 6.0
vec2    REAL4   3 DUP(0.0)
.CODE
w51 PROC
        MOV     EAX, DWORD PTR [vec2]       ; the destination is cached too
        CLD
; PMMX-BEGIN w51
        fld     [vec0+4]         ;starts & ends on cycle 0
        fmul    [vec1+8]         ;starts on cycle 1
        fld     [vec0+8]         ;starts & ends on cycle 2
        fmul    [vec1+4]         ;starts on cycle 3
                                 ;stalls for cycles 4-5
        fsubrp  st(1),st(0)      ;starts on cycle 6
                                 ;stalls for cycles 7-9
        fstp    [vec2+0]         ;starts on cycle 10,
                                 ; ends on cycle 11
        fld     [vec0+8]         ;starts & ends on cycle 12
        fmul    [vec1+0]         ;starts on cycle 13
        fld     [vec0+0]         ;starts & ends on cycle 14
        fmul    [vec1+8]         ;starts on cycle 15
                                 ;stalls for cycles 16-17
        fsubrp  st(1),st(0)      ;starts on cycle 18
                                 ;stalls for cycles 19-21
        fstp    [vec2+4]         ;starts on cycle 22,
                                 ; ends on cycle 23

        fld     [vec0+0]         ;starts & ends on cycle 24
        fmul    [vec1+4]         ;starts on cycle 25
        fld     [vec0+4]         ;starts & ends on cycle 26
        fmul    [vec1+0]         ;starts on cycle 27
                                 ;stalls for cycles 28-29
        fsubrp  st(1),st(0)      ;starts on cycle 30
                                 ;stalls for cycles 31-33
        fstp    [vec2+8]         ;starts on cycle 34,
                                 ; ends on cycle 35
; PMMX-END
        CLD
        RET
w51 ENDP
END w51
