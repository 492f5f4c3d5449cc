; fast_ftol.asm -- the article's fast_ftol: float -> long, rounding to nearest.
;
; Source: "Real-Time Procedural Texturing Techniques Using MMX", Barad, Atkins,
; Gerlitz & Goehring, Gamasutra, 1 May 1998, fast_ftol ("ASM implementation");
; /work/shared/article/procedural-texturing-mmx.txt lines 634-646.
;
;   C declaration (as printed):  extern signed long fast_ftol(float d)
;   In:   [esp+4] = d, a REAL4 pushed by a cdecl caller (_d$ = 4).
;   Out:  EAX = d rounded by FISTP under the current control word: with the default
;         (round to nearest even) 0.5 -> 0, 1.5 -> 2, 2.5 -> 2, -2.5 -> -2; NaN, inf
;         and values outside the int32 range give 80000000h (integer indefinite).
;         Also writes the DWORD `result`. Caller pops the argument (ret 0).
;   A complete module: assembles on its own; fast_ftol_call.asm INCLUDEs it last.
;
; Errata (every change from the printed text; line numbers are this file's):
;   lines 24-25: `.586` and `.MODEL FLAT` added (32-bit flat model, FPU opcodes)
;   line 26: `_DATA SEGMENT` added before `result dd 0`, which the text says goes
;            "(in the data section)"
;   line 28: `_DATA ENDS` added after it
;   lines 32 and 39: the printed blank lines held indentation blanks; now empty
;   line 41: `END` added
;   (The code lines keep the printed indentation, mnemonics, spacing and comments.)

.586
.MODEL FLAT
_DATA SEGMENT
    result dd 0 ;(in the data section)
_DATA ENDS
    PUBLIC _fast_ftol
    _TEXT SEGMENT
    _d$ = 4

    _fast_ftol PROC NEAR
        fld   DWORD PTR _d$[esp]
        fistp DWORD PTR result
        mov   eax , DWORD PTR result
        ret 0
    _fast_ftol ENDP

   _TEXT ENDS
END
