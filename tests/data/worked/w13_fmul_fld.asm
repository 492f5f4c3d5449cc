; W13: FMULs separated by FLDs [A00 §24]. Stated: the sequence ends at clock 12. P5/PMMX.
.586
.MODEL FLAT
.DATA
ALIGN 8
a1 REAL8 1.0
a2 REAL8 2.0
a3 REAL8 0.0
b1 REAL8 1.5
b2 REAL8 2.5
b3 REAL8 0.0
c1 REAL8 0.5
c2 REAL8 0.25
c3 REAL8 0.0
.CODE
w13 PROC
        MOV     EAX, DWORD PTR [a3]       ; the destination is cached too
        MOV     EAX, DWORD PTR [b3]       ; the destination is cached too
        MOV     EAX, DWORD PTR [c3]       ; the destination is cached too
        CLD
; PMMX-BEGIN w13
    FLD     [a1]    ; clock cycle 1
    FMUL    [a2]    ; clock cycle 2-4
    FLD     [b1]    ; clock cycle 3
    FMUL    [b2]    ; clock cycle 4-6
    FLD     [c1]    ; clock cycle 5
    FMUL    [c2]    ; clock cycle 6-8
    FXCH    ST(2)   ; clock cycle 6
    FSTP    [a3]    ; clock cycle 7-8
    FSTP    [b3]    ; clock cycle 9-10
    FSTP    [c3]    ; clock cycle 11-12
; PMMX-END
        CLD
        RET
w13 ENDP
END w13
