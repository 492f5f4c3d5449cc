; W29: loop 1.13, DAXPY in x87 [A00 ex. 1.13]. Stated: 6 clocks per element. P5/PMMX, L1,
; DA/X/Y doubles aligned. `DSIZE PTR` (DSIZE = 8) is written QWORD PTR, which is what
; it means: pentsim takes only a type name before PTR.
.586
.MODEL FLAT
.DATA
ALIGN 8
DA      REAL8   0.75
xs      REAL8   64 DUP(1.5)
ys      REAL8   64 DUP(2.0)
X       DD      xs
Y       DD      ys
N       DD      4
.CODE
w29 PROC
        CLD
; PMMX-BEGIN w29
DSIZE   = 8                                      ; data size
        MOV     EAX, [N]                         ; number of elements
        MOV     ESI, [X]                         ; pointer to X
        MOV     EDI, [Y]                         ; pointer to Y
        XOR     ECX, ECX
        LEA     ESI, [ESI+DSIZE*EAX]             ; point to end of X
        SUB     ECX, EAX                         ; -N
        LEA     EDI, [EDI+DSIZE*EAX]             ; point to end of Y
        JZ      SHORT L3                         ; test for N = 0
        FLD     QWORD PTR [DA]
        FMUL    QWORD PTR [ESI+DSIZE*ECX]        ; DA * X[0]
        JMP     SHORT L2                         ; jump into loop
L1:     FLD     QWORD PTR [DA]
        FMUL    QWORD PTR [ESI+DSIZE*ECX]        ; DA * X[i]
        FXCH                                     ; get previous result
        FSTP    QWORD PTR [EDI+DSIZE*ECX-DSIZE]  ; store Y[i]
L2:     FSUBR   QWORD PTR [EDI+DSIZE*ECX]        ; subtract from Y[i]
        INC     ECX                              ; increment index
        JNZ     L1                               ; loop
        FSTP    QWORD PTR [EDI+DSIZE*ECX-DSIZE]  ; store last result
L3:
; PMMX-END
        CLD
        RET
w29 ENDP
END w29
