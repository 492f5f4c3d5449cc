; c_ftol.asm -- what C's float -> long conversion cost on the Pentium: truncation by
; switching the x87 rounding mode around FISTP, as MSVC's _ftol helper did
; (FNSTCW / FLDCW / FISTP / FLDCW). The article's fast_ftol (asm/article/fast_ftol.asm)
; exists to avoid exactly this; the pair is compared in `pentsim chart methods`.
;
; Computes  _c_ftol(d) = (long)d: d truncated toward zero; out of range or NaN gives the
;           integer indefinite 80000000h, like FISTP.
; Entry     _c_ftol (NEAR, cdecl): [esp+4] = d, a REAL4; returns EAX; the caller pops.
; Uses      saved_cw / trunc_cw (WORD) for the control words, result (DWORD).
; Differs from MSVC's _ftol only where our instruction set requires: _ftol takes d in ST(0)
; and returns a 64-bit EDX:EAX through a stack frame (LEAVE); this takes d on the stack like
; fast_ftol and stores a 32-bit result, so the two routines can be timed side by side.

.586
.MODEL FLAT

_DATA SEGMENT
saved_cw    DW  ?
trunc_cw    DW  ?
result      DD  ?
_DATA ENDS

_TEXT SEGMENT
_c_ftol PROC NEAR
        fld     DWORD PTR [esp+4]
        fnstcw  saved_cw            ; the caller's control word
        mov     ax, saved_cw
        or      ah, 0Ch             ; RC = 11b: round toward zero
        mov     trunc_cw, ax
        fldcw   trunc_cw
        fistp   DWORD PTR result
        fldcw   saved_cw            ; restore the caller's rounding mode
        mov     eax, result
        ret
_c_ftol ENDP
_TEXT ENDS

END
