; W15: FDIV overlapped with integer code [A00 §24]. Stated: FMUL [y] at clocks 40-42; the
; FXCH after FDIV is an imperfect pair (not followed by an FP instruction); FADD may start
; only in the last 2 clocks of FDIV. P5/PMMX, 64-bit precision (39-clock FDIV).
; Harness: three values on the x87 stack (FDIV pops one, FXCH needs two).
.586
.MODEL FLAT
.DATA
ALIGN 8
p   REAL8 3.0
q   REAL8 7.0
r   REAL8 1.25
x   REAL8 2.0
y   REAL8 0.5
.CODE
w15 PROC
        FLD     [r]
        FLD     [q]
        FLD     [p]
        CLD
; PMMX-BEGIN w15
    FDIV            ; clock cycle 1-39  (U-pipe)
    FXCH            ; clock cycle 1-2  (V-pipe, imperfect pair)
    SHR EAX,1       ; clock cycle 3  (U-pipe)
    INC EBX         ; clock cycle 3  (V-pipe)
    CMC             ; clock cycle 3-4  (not pairable)
    FADD [x]        ; clock cycle 38-40  (U-pipe, waits for FP unit to be free)
    FXCH            ; clock cycle 38  (V-pipe)
    FMUL [y]        ; clock cycle 40-42  (U-pipe, waits for FDIV result)
; PMMX-END
        CLD
        FSTP    ST(0)
        FSTP    ST(0)
        RET
w15 ENDP
END w15
