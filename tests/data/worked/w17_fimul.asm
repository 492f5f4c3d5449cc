; W17: FILD + FIMUL vs FILD + FILD + FMUL [A00 §24], disputed: Agner states 9 vs 7 clocks;
; the Japanese translators' note says FIMUL already overlaps FILD by 2 clocks.
.586
.MODEL FLAT
.DATA
ALIGN 8
a   DD 3
b   DD 5
.CODE
w17 PROC
        CLD
; PMMX-BEGIN fimul
    FILD    [a]     ; clock cycle 1-3
    FIMUL   [b]     ; clock cycle 4-9
; PMMX-END
        CLD
        FSTP    ST(0)
        CLD
; PMMX-BEGIN split
    FILD    [a]     ; clock cycle 1-3
    FILD    [b]     ; clock cycle 2-4
    FMUL            ; clock cycle 5-7
; PMMX-END
        CLD
        FSTP    ST(0)
        RET
w17 ENDP
END w17
