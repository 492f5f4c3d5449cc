; W11: three interleaved FADD chains with FXCH [A00 §24]. Stated: the last FXCH issues in
; clock 12 and FADD [c4] occupies 12-14; every FXCH is free (paired). P5/PMMX, cached.
.586
.MODEL FLAT
.DATA
ALIGN 8
a1 REAL8 1.0
a2 REAL8 2.0
a3 REAL8 3.0
a4 REAL8 4.0
b1 REAL8 1.5
b2 REAL8 2.5
b3 REAL8 3.5
b4 REAL8 4.5
c1 REAL8 0.5
c2 REAL8 0.25
c3 REAL8 0.125
c4 REAL8 0.0625
.CODE
w11 PROC
        CLD
; PMMX-BEGIN w11
    FLD     [a1]    ; clock cycle 1
    FADD    [a2]    ; clock cycle 2-4
    FLD     [b1]    ; clock cycle 3
    FADD    [b2]    ; clock cycle 4-6
    FLD     [c1]    ; clock cycle 5
    FADD    [c2]    ; clock cycle 6-8
    FXCH    ST(2)   ; clock cycle 6
    FADD    [a3]    ; clock cycle 7-9
    FXCH    ST(1)   ; clock cycle 7
    FADD    [b3]    ; clock cycle 8-10
    FXCH    ST(2)   ; clock cycle 8
    FADD    [c3]    ; clock cycle 9-11
    FXCH    ST(1)   ; clock cycle 9
    FADD    [a4]    ; clock cycle 10-12
    FXCH    ST(2)   ; clock cycle 10
    FADD    [b4]    ; clock cycle 11-13
    FXCH    ST(1)   ; clock cycle 11
    FADD    [c4]    ; clock cycle 12-14
    FXCH    ST(2)   ; clock cycle 12
; PMMX-END
        CLD
        FSTP    ST(0)
        FSTP    ST(0)
        FSTP    ST(0)
        RET
w11 ENDP
END w11
